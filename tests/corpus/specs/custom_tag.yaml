kind: planar
mu: !foo 0.5
