"""The element model: names, incidence, A/O relations, symmetries and geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from contacts import elements as E

DIMS = dict(l=1.25, w=1.0, L=2.0, lp=1.255, wp=1.005)


def test_names_are_the_agreed_ones():
    assert [e.name for e in E.elements("V")] == ["V++", "V+-", "V-+", "V--"]
    assert {e.name for e in E.elements("BE")} == {"BEy-", "BEy+", "BEx-", "BEx+"}
    assert {e.name for e in E.elements("SE")} == {"SE++", "SE+-", "SE-+", "SE--"}
    assert {e.name for e in E.elements("TE")} == {"TEy0", "TEyw", "TEx0", "TExl"}
    assert {e.name for e in E.elements("S")} == {"Sy0", "Syw", "Sx0", "Sxl"}
    assert {e.name for e in E.elements("C")} == {"C00", "Cl0", "C0w", "Clw"}
    assert {e.name for e in E.elements(part="peg", dim=2)} == {"VL", "VR", "FL", "FR", "FB"}
    assert {e.name for e in E.elements(part="hole", dim=2)} == {
        "CL", "CR", "WL", "WR", "TL", "TR"}


def test_incidence_matches_geometry():
    g = E.spatial_geometry(**DIMS)
    for be in E.elements("BE"):
        ends = {tuple(np.round(g[be.name].at(s), 12)) for s in (g[be.name].s0, g[be.name].s1)}
        assert ends == {tuple(np.round(g[v.name].p, 12)) for v in E.vertices_of(be)}
    for v in E.elements("V"):
        assert np.allclose(g[E.side_edge_at(v).name].p, g[v.name].p)
        for be in E.bottom_edges_at(v):
            assert v in E.vertices_of(be)
    for te in E.elements("TE"):
        ends = {tuple(np.round(g[te.name].at(s), 12)) for s in (g[te.name].s0, g[te.name].s1)}
        assert ends == {tuple(np.round(g[c.name].p, 12)) for c in E.corners_of(te)}
        face = g[E.face_of(te).name]
        # the top edge bounds its face: it lies in the face's plane at z' = 0
        assert abs(face.signed_distance(g[te.name].at(0.3))) < 1e-12
        assert E.top_edge_of(E.face_of(te)) == te
    for c in E.elements("C"):
        a, b = E.top_edges_at(c)
        assert E.corner_between(a, b) == c


def test_thesis_named_elements():
    g = E.spatial_geometry(**DIMS)
    # thesis §3.3.1: R1 = (l/2 - a, -w/2, -L) lies on the BE along x on the -y side
    a = 0.2
    assert np.allclose(g["BEy-"].at(DIMS["l"] / 2 - a), [DIMS["l"] / 2 - a, -DIMS["w"] / 2, -2.0])
    assert np.allclose(g["TEy0"].u, [1, 0, 0]) and np.allclose(g["TEy0"].p, [0, 0, 0])
    # inner side faces: normals point into the cavity (centre of the opening)
    centre = np.array([DIMS["lp"] / 2, DIMS["wp"] / 2, -0.1])
    for s in E.elements("S"):
        assert g[s.name].signed_distance(centre) > 0
    peg_centre = np.array([0, 0, -1.0])
    for f in ("Fx+", "Fx-", "Fy+", "Fy-", "Fb"):
        assert g[f].signed_distance(peg_centre) < 0


def test_relations():
    assert E.relation("BEy-", "BEx+") == "A"
    assert E.relation("BEy-", "BEy+") == "O"
    assert E.relation("V++", "V+-") == "A"
    assert E.relation("V++", "V--") == "O"
    assert E.relation("SE++", "SE-+") == "A"
    assert E.relation("TEy0", "TEx0") == "A"
    assert E.relation("Sy0", "Syw") == "O"
    assert E.relation("V++", "V++") is None
    assert E.relation("V++", "BEy-") is None
    for kind in ("V", "BE", "SE", "TE", "S", "C"):
        els = E.elements(kind)
        for x in els:
            # each element of a 4-set has two adjacent and one opposite partner
            rels = sorted(E.relation(x, y) for y in els if y != x)
            assert rels == ["A", "A", "O"]


@given(st.sampled_from([s for s in E.rectangle_symmetries(square=True)]),
       st.sampled_from(sorted(n for n, e in E.SPATIAL.items() if any(e.sig))),
       st.sampled_from(sorted(n for n, e in E.SPATIAL.items() if any(e.sig))))
def test_symmetries_preserve_relations(sym, a, b):
    ea, eb = E.element(a), E.element(b)
    if ea.kind != eb.kind:
        return
    assert E.relation(sym(ea), sym(eb)) == E.relation(ea, eb)


def test_symmetry_groups():
    rect, sq = E.rectangle_symmetries(), E.rectangle_symmetries(square=True)
    assert len(rect) == 4 and len(sq) == 8
    assert sorted(s.det for s in rect) == [-1, -1, 1, 1]
    # a rectangle symmetry never swaps the long and the short bottom edges
    for s in rect:
        assert s(E.element("BEy-")).sig[0] == 0


@given(st.floats(0.1, 10), st.floats(0.1, 10), st.floats(0.1, 10))
def test_geometry_units_are_unit_vectors(l, w, L):
    g = E.spatial_geometry(l=l, w=w, L=L, lp=l * 1.01, wp=w * 1.01)
    for x in g.values():
        if isinstance(x, E.EdgeGeom):
            assert math.isclose(np.linalg.norm(x.u), 1.0)
        elif isinstance(x, E.FaceGeom):
            m = np.array([x.u, x.v, x.n])
            assert np.allclose(m @ m.T, np.eye(3))


def test_planar_model():
    g = E.planar_geometry(d=0.995, D=1.0, L=2.0)
    assert np.allclose(g["VR"].p, [0.4975, -2.0])
    assert np.allclose(g["CR"].p, [1.0, 0.0])
    assert E.planar_mirror("CL").name == "CR" and E.planar_mirror("FB").name == "FB"
    assert E.planar_incident("VL", "FB") and E.planar_incident("VL", "FL")
    assert not E.planar_incident("VL", "FR")
    assert E.planar_incident("CL", "WL") and E.planar_incident("CL", "TL")


def test_geometry_needs_dimensions():
    with pytest.raises(TypeError):
        E.spatial_geometry(l=1.0)
