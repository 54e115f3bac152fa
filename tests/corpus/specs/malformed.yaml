kind: planar
peg: {width: [
