# The planar peg of the thesis, §2.4.5.1 (aluminium on aluminium).
kind: planar
name: planar-thesis
units: in
peg: {width: 0.995}     # d
hole: {width: 1.000}    # D
force_distance: 2.0     # L
mu: 0.9
initial_tilt: 0.2       # rad, the tilted two-point start (configuration 3)
uncertainty: 0.02       # position uncertainty epsilon
