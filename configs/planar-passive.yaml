# The passive insertion mechanism of thesis §4.1 (Figs 4.1-4.3): aluminium parts,
# 0.002 in clearance, measured static friction about 0.6.  The thesis does not
# print the peg width or L for this experiment: d = 0.998 in (D = 1.000 in) and
# L = 1.5 in are assumptions of this spec.
kind: planar
name: planar-passive
units: in
peg: {width: 0.998}
hole: {clearance: 0.002}
force_distance: 1.5
mu: 0.6
initial_tilt: 0.15
uncertainty: 0.05
passive:
  l1: 5.50          # linkage lengths, §4.1
  l2: 2.80
  theta2_deg: [40.0, 80.0]
  phi_deg: [2.0, 30.0]
