"""The exact damped Coulomb formulation of the 3-D graph pipeline (the default): its regions,
its steps and the side-by-side verdict."""
