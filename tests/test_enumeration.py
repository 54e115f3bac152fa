"""The contact enumerator: planar 14, spatial types and configurations, rules,
DOF, corner transitions and symmetry orbits.

The thesis's printed counts (14 planar; 23 types) are exact integers, so they
are tested exactly.  The thesis's 1060 configurations is *not* an oracle: no
principled reading reproduces it (docs/enumeration.md, docs/errata.md); the
derived count is pinned instead so that a change of rules is noticed.
"""

from __future__ import annotations

from collections import Counter

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from contacts import configuration, enumerate_configurations
from contacts import elements as E
from contacts.catalogue import contact_dof
from contacts.errors import InputError
from contacts.planar.enumeration import planar_transitions
from contacts.spatial.enumeration import THESIS_COLUMNS

SPATIAL = enumerate_configurations(dim=3)
LITERAL = enumerate_configurations(dim=3, rules="literal")
PLANAR = enumerate_configurations(dim=2)

# The lead's list of Fig. 2.8 (unprimed); primes are the mirror images.
FIG_2_8 = {
    "1": ({("VR", "TR")}, 2, "outside"),
    "7": ({("VR", "TL")}, 2, "outside"),
    "2": ({("FR", "CR")}, 2, "partly"),
    "4": ({("FB", "CL")}, 2, "partly"),
    "3": ({("FB", "CL"), ("FR", "CR")}, 1, "partly"),
    "6": ({("VL", "WL")}, 2, "inside"),
    "5": ({("VL", "WL"), ("FR", "CR")}, 1, "inside"),
}


def _mirror(pairs):
    return {(E.planar_mirror(p).name, E.planar_mirror(h).name) for p, h in pairs}


# --------------------------------------------------------------------------- planar
def test_planar_fourteen_from_rules():
    assert len(PLANAR) == 14
    expected = {}
    for k, (pairs, dof, inside) in FIG_2_8.items():
        expected[k] = (pairs, dof, 1, inside)
        expected[k + "'"] = (_mirror(pairs), dof, -1, inside)
    got = {c.id: (set(c.contacts), c.dof, c.tilt, c.inside) for c in PLANAR}
    assert got == expected
    for c in PLANAR:
        assert PLANAR.get(c.mirror).mirror == c.id
        assert c.dof == 3 - len(c.contacts)


def test_planar_transitions():
    tr = planar_transitions()
    crossings = {t.labels for t in tr if t.kind == "corner-crossing"}
    # Fig. 2.10: configuration 3 becomes 5 when VL passes CL
    assert ("3", "5") in crossings and ("3'", "5'") in crossings
    union = next(t for t in tr if t.labels == ("3", "5")).contacts
    assert set(union) == {("FB", "CL"), ("FR", "CR"), ("VL", "WL")}
    planes = [t for t in tr if t.kind == "plane-plane"]
    # Fig. 2.9: a face flat on a surface happens at zero tilt, between the tilts
    for t in planes:
        tilts = {PLANAR.get(label).tilt for label in t.labels}
        assert tilts == {1, -1}
    assert {t.description for t in planes} >= {"FB flat on TR", "FL flat on WL"}


def test_planar_literal_is_larger():
    lit = enumerate_configurations(dim=2, rules="literal")
    assert len(lit) > 14
    assert {frozenset(c.contacts) for c in PLANAR} <= {frozenset(c.contacts) for c in lit}


# --------------------------------------------------------------------------- spatial counts
def test_thesis_type_count_and_named_types():
    types = SPATIAL.types()
    assert len(types) == 23  # thesis §3.2.2.2, exact
    for name in ("SE1.BE2A:TE3", "SE2A.V1:TE2A.S1", "SE1.V1:TE1.S1"):
        assert name in types
    assert types["SE1:TE1"] == 16  # thesis: 4 x 4
    # derived count (documented in docs/enumeration.md; thesis prints 1060)
    assert len(SPATIAL) == 2568
    assert SPATIAL.contact_sets() == 984


def test_literal_reading_counts():
    assert len(LITERAL.types()) == 51
    assert LITERAL.contact_sets() == 10492
    assert len(LITERAL) == 39320
    assert set(SPATIAL.types()) <= set(LITERAL.types())


def test_limit_of_four_is_implied_by_thesis_rules():
    five = enumerate_configurations(dim=3, max_contacts=5)
    assert len(five) == len(SPATIAL)
    assert len(enumerate_configurations(dim=3, rules="literal", max_contacts=5)) > len(LITERAL)


@pytest.mark.parametrize("configs", [SPATIAL, LITERAL], ids=["thesis", "literal"])
def test_every_configuration_obeys_the_three_rules(configs):
    for c in configs:
        peg = [E.element(p) for p, _ in c.contacts]
        hole = [E.element(h) for _, h in c.contacts]
        # rule 1: peg contacts match hole contacts one to one
        assert len(set(peg)) == len(peg) == len(set(hole)) == len(hole)
        for p, h in zip(peg, hole, strict=True):
            if p.kind == "V":
                assert h.kind == "S"  # rule 2: vertex-face
            else:
                assert p.kind in ("SE", "BE") and h.kind == "TE"  # rule 3: edge-edge
        assert 1 <= len(c.contacts) <= 4
        assert c.dof == 6 - len(c.contacts)
        # every group is an entry of the thesis's columns, and the type says so
        groups = Counter(e.kind for e in peg + hole)
        for kind, n in groups.items():
            members = [e for e in peg + hole if e.kind == kind]
            assert E.group_relation(members) in THESIS_COLUMNS[kind][n]
            assert f"{kind}{n}{E.group_relation(members)}" in c.type


def test_geometric_rules_hold():
    for c in SPATIAL:
        peg = [E.element(p) for p, _ in c.contacts]
        assert not ({"V", "BE"} <= {e.kind for e in peg})  # insertion rule
        se_tes = [E.element(h) for p, h in c.contacts if p.startswith("SE")]
        if len(se_tes) == 2:  # lean rule
            assert E.relation(*se_tes) == "A"
        assert c.needs_partly_inside


# --------------------------------------------------------------------------- DOF of the thesis's cases
def test_dof_of_cases_one_to_three():
    # Case 1 (SE1.BE2A:TE3): 3 DOF.  Case 2: a bottom edge moves into a corner,
    # two Case-1 configurations at once: 2 DOF.  Case 3: an adjacent side edge
    # into an adjacent corner, a third configuration: 1 DOF.  Exact integers.
    found = False
    for a in (c for c in SPATIAL if c.type == "SE1.BE2A:TE3"):
        assert a.dof == 3
        for bid in a.corner_transitions:
            b = SPATIAL.get(bid)
            (be, te_b), = set(b.contacts) - set(a.contacts)
            if not be.startswith("BE"):
                continue
            corner = E.corner_between(te_b, dict(a.contacts)[be])
            assert contact_dof(a.contacts + b.contacts) == 2
            for cid in a.corner_transitions:
                c3 = SPATIAL.get(cid)
                (se, te_c), = set(c3.contacts) - set(a.contacts)
                if not se.startswith("SE") or cid == bid:
                    continue
                corner2 = E.corner_between(te_c, dict(a.contacts)[se])
                if (E.vertices_of(se)[0] in E.vertices_of(be)
                        and E.relation(corner, corner2) == "A"):
                    assert contact_dof(a.contacts + b.contacts + c3.contacts) == 1
                    found = True
    assert found


# --------------------------------------------------------------------------- transitions, orbits, ids
def test_corner_transitions_are_symmetric_and_swap_one_edge_across_a_corner():
    for c in SPATIAL:
        for other in c.corner_transitions:
            o = SPATIAL.get(other)
            assert c.id in o.corner_transitions
            (p1, t1), = set(c.contacts) - set(o.contacts)
            (p2, t2), = set(o.contacts) - set(c.contacts)
            assert p1 == p2 and E.corner_between(t1, t2) is not None
            assert o.dof == c.dof


@pytest.mark.parametrize("shape", ["rectangle", "square"])
def test_orbits_partition_and_preserve_type(shape):
    configs = enumerate_configurations(dim=3, shape=shape)
    orbits = configs.orbits()
    members = [m for ms in orbits.values() for m in ms]
    assert sorted(members) == sorted(c.id for c in configs)
    for rep, ms in orbits.items():
        assert rep in ms and rep == min(ms)
        assert len({configs.get(m).type for m in ms}) == 1
        assert len({configs.get(m).dof for m in ms}) == 1
        assert all(configs.get(m).orbit_size == len(ms) for m in ms)


def test_square_has_fewer_orbits():
    sq = enumerate_configurations(dim=3, shape="square")
    assert len(sq) == len(SPATIAL)
    assert len(sq.orbits()) < len(SPATIAL.orbits())
    assert len(PLANAR.orbits()) == 7


_IDS = [c.id for c in SPATIAL]
_SYMS = E.rectangle_symmetries()


@settings(max_examples=200)
@given(st.sampled_from(_IDS), st.sampled_from(_SYMS), st.sampled_from(_SYMS))
def test_symmetry_images_are_configurations_in_the_same_orbit(cid, g, h):
    c = SPATIAL.get(cid)
    if g.det != h.det:  # a lone mirror of one part is not a rigid motion
        return
    image = sorted((g(p).name, h(q).name) for p, q in c.contacts)
    match = [x for x in SPATIAL if sorted(x.contacts) == image]
    assert len(match) == 1 and match[0].orbit == c.orbit


@given(st.sampled_from(_IDS))
def test_configuration_round_trip(cid):
    c = configuration(cid)
    assert c.id == cid and c is SPATIAL.get(cid)
    assert configuration("3").contacts == PLANAR.get("3").contacts


def test_objects_are_immutable():
    c = SPATIAL[0]
    with pytest.raises(AttributeError):
        c.dof = 0  # type: ignore[misc]


@pytest.mark.parametrize("bad", [dict(dim=4), dict(rules="x"), dict(max_contacts=0),
                                 dict(kinds="edge-edge,nope"), dict(shape="circle"),
                                 dict(columns="some")])
def test_bad_options_raise_input_error(bad):
    with pytest.raises(InputError):
        enumerate_configurations(**bad)


def test_options_extend_the_study():
    corner = enumerate_configurations(dim=3, kinds="edge-edge,vertex-face,edge-corner")
    assert any(c.has_corner_contact for c in corner)
    assert not any(c.has_corner_contact for c in SPATIAL)
    for c in corner:
        assert c.dof == contact_dof(c.contacts)
    assert len(corner) > len(SPATIAL)
    assert len(enumerate_configurations(dim=3, columns="all")) > len(SPATIAL)
    with pytest.raises(InputError):
        configuration("SE++/Sy0")
