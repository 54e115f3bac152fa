# The thesis peg in a much looser hole (clearance 0.05 in instead of 0.005).
kind: spatial
name: loose-3d
units: in
peg: {length: 1.250, width: 1.000}
hole: {length: 1.300, width: 1.050}
force_distance: 2.0
mu: 0.5
uncertainty: 0.02
