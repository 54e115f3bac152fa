"""The exact planar formulation (the default): the peg's real motion segments, the steps
chosen over them with the damped Coulomb model, the report and its figures."""
