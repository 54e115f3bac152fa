kind: planar
units: in
peg:
  width: 0.995
  width: 0.5
hole: {width: 1.0}
force_distance: 2.0
mu: 0.9
