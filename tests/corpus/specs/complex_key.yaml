? [a, b]
: 1
kind: planar
