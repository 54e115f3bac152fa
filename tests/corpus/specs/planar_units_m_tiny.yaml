{"kind": "planar", "units": "m", "peg": {"width": 1e-07}, "hole": {"width": 2e-07}, "force_distance": 2.0, "mu": 0.9, "initial_tilt": 0.2, "uncertainty": 0.02}
