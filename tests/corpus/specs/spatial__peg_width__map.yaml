{"kind": "spatial", "units": "in", "peg": {"length": 1.25, "width": {a: 1}}, "hole": {"length": 1.255, "width": 1.005}, "force_distance": 2.0, "mu": 0.5, "uncertainty": 0.02}
