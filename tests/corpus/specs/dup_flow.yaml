{kind: planar, kind: planar}
