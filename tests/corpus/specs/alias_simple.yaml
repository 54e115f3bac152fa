kind: planar
units: in
peg: &p {width: 0.995}
hole: *p
