{"kind": "planar", "units": "mm", "peg": {"width": 25.273}, "hole": {"clearance": 0.127}, "force_distance": 50.8, "mu": 0.9, "initial_tilt": 0.2, "uncertainty": 0.5}
