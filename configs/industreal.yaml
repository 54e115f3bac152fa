# IndustReal rectangular peg (Tang et al. 2023): 7.964 x 6.910 mm in an 8.144 x 7.090 mm hole,
# mu = 0.3, the force point 50 mm above the tip.  The uncertainties are this project's
# assumption (not from IndustReal): 0.2 mm in position, 0.005 rad in orientation (about the
# force point 50 mm up, 0.005 rad moves the tip by 0.25 mm).
kind: spatial
name: industreal
units: mm
peg: {length: 7.964, width: 6.910}
hole: {length: 8.144, width: 7.090}
force_distance: 50.0
mu: 0.3
uncertainty: 0.2
orientation_uncertainty: 0.005
