# A planar tab-and-slot in millimetres: a 10.0 mm tab in a 10.1 mm slot, steel on steel.
kind: planar
name: tab-slot-mm
units: mm
peg: {width: 10.0}
hole: {width: 10.1}
force_distance: 30.0
mu: 0.3
initial_tilt: 0.2
uncertainty: 0.2
