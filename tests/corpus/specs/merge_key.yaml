kind: planar
units: in
<<: {mu: 0.9}
