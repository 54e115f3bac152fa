kind: planar
peg: {width: 0.995
hole: [1.0
