# IndustReal rectangular peg (Tang et al. 2023): 7.964 x 6.910 mm in an 8.144 x 7.090 mm hole.
kind: spatial
name: industreal
units: mm
peg: {length: 7.964, width: 6.910}
hole: {length: 8.144, width: 7.090}
force_distance: 50.0
mu: 0.3
uncertainty: 0.5
