{"kind": "spatial", "units": "in", "peg": {"length": 3.0, "width": 0.5}, "hole": {"length": 3.005, "width": 0.505}, "force_distance": 2.5, "mu": 0.5, "uncertainty": 0.02}
