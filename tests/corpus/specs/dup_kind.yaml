kind: planar
kind: spatial
units: in
