# IndustReal rectangular peg, 12 mm size (Tang et al. 2023; isaac-sim/IsaacGymEnvs,
# assets/industreal/yaml/industreal_asset_info_pegs.yaml, rectangular_peg_hole_12mm):
# peg 11.957 x 7.910 mm, hole width 12.1778 mm.  The asset file gives the hole's width
# only; its other side is the peg's depth plus the same clearance (0.2208 mm), as for the
# 8 mm pair of configs/industreal.yaml.  mu = 0.3 and the force point 50 mm above the tip
# (the peg is 50 mm long) as for the 8 mm pair.  The uncertainties are this project's
# assumption, not IndustReal's: 0.2 mm in position, 0.005 rad in orientation.
kind: spatial
name: industreal-12mm
units: mm
peg: {length: 11.957, width: 7.910}
hole: {length: 12.1778, width: 8.1308}
force_distance: 50.0
mu: 0.3
uncertainty: 0.2
orientation_uncertainty: 0.005
