{"kind": "planar", "units": "in", "peg": {"width": 0.995}, "hole": {"width": 1.0}, "force_distance": 2.0, "mu": 0b11, "initial_tilt": 0.2, "uncertainty": 0.02}
