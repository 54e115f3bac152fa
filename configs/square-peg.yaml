# A square peg (thesis §3.3 dimensions otherwise): planned without code changes.
kind: spatial
name: square-peg
units: in
peg: {length: 1.000, width: 1.000}
hole: {length: 1.005, width: 1.005}
force_distance: 2.0
mu: 0.5
uncertainty: 0.02
