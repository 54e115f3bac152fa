kind: planar
units: in
peg: {width: .inf}
hole: {width: 1.0}
force_distance: 2.0
mu: 0.9
