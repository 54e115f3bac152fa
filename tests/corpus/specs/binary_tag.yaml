kind: planar
mu: !!binary aGVsbG8=
