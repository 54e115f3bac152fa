kind: planar
units: in
peg: {width: 0.995}
hole: {width: 0.99}
force_distance: 2.0
mu: 0.9
