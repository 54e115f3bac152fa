# The rectangular peg of the thesis, §3.3 and Appendix C.
kind: spatial
name: thesis-3d
units: in
peg: {length: 1.250, width: 1.000}     # l, w
hole: {length: 1.255, width: 1.005}    # l', w'
force_distance: 2.0                    # L
mu: 0.5
uncertainty: 0.02
