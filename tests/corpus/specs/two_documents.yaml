{"kind": "planar", "units": "in", "peg": {"width": 0.995}, "hole": {"width": 1.0}, "force_distance": 2.0, "mu": 0.9, "initial_tilt": 0.2, "uncertainty": 0.02, "robot": {"latency": 0.0, "response_time": 0.008, "damping_length_factor": 1.0, "friction_factor": 1.0, "tilt_noise": 0.0}}
---
{"kind": "planar", "units": "in", "peg": {"width": 0.995}, "hole": {"width": 1.0}, "force_distance": 2.0, "mu": 0.9, "initial_tilt": 0.2, "uncertainty": 0.02, "robot": {"latency": 0.0, "response_time": 0.008, "damping_length_factor": 1.0, "friction_factor": 1.0, "tilt_noise": 0.0}}
