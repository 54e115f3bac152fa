# The thesis's planar peg (§2.4.5.1) with lubricated or harder parts: mu = 0.5.
# Everything else as planar-thesis.yaml.
kind: planar
name: planar-mu05
units: in
peg: {width: 0.995}     # d
hole: {width: 1.000}    # D
force_distance: 2.0     # L
mu: 0.5
initial_tilt: 0.2       # rad, the tilted two-point start (configuration 3)
uncertainty: 0.02       # position uncertainty epsilon
