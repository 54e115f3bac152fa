kind: planar
peg:
	width: 1
