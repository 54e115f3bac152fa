{"kind": "spatial", "units": "in", "peg": {"length": 0.01, "width": 0.01}, "hole": {"clearance": 0.005}, "force_distance": 0.02, "mu": 0.5, "uncertainty": 0.02}
