kind: planar
mu: !!set {a: null}
