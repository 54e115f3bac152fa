"""Nodes of the 3-D configuration graph: contact sets, their ids, the
enumerated catalogue they are drawn from, their kinematic models and the goal.

A node is a set of single contacts ``(peg element, hole element)`` in the
element names of :mod:`contacts.elements`, in a canonical order; its id is the
enumerator's (``peg/hole`` pairs joined by commas).  Lengths in metres.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from contacts import elements as E
from contacts import ids
from contacts.configurations import enumerate_configurations
from contacts.spatial.kinematics import Configuration3D, build_configuration, rpy_matrix
from contacts.spec import SpatialSpec

ENUM_KINDS = ("edge-edge", "vertex-face", "edge-corner")
MAX_CONSTRAINTS = 5
# The enumerator's options of each catalogue ``enumerate --catalogue`` shows: the
# thesis's view (§3.2.2.2, its defaults) and the set this planner searches.
CATALOGUES: dict[str, dict] = {"thesis": {},
                               "planner": {"kinds": ENUM_KINDS, "max_contacts": MAX_CONSTRAINTS}}

Contacts = ids.Contacts
# One id syntax everywhere (contacts.ids): the enumerator's order, so node ids are its ids.
canonical = ids.canonical


def node_id(contacts: Contacts) -> str:
    """The id of a node (its contacts are in canonical order): ``peg/hole`` pairs
    joined by commas (:func:`contacts.ids.format_id`)."""
    return ids.format_id(contacts, presorted=True)


def parse_id(cid: str, field: str = "configuration") -> Contacts:
    """A spatial id in any accepted form (:func:`contacts.ids.parse_id`), canonical."""
    return ids.parse_id(cid, field, dim=3)  # type: ignore[return-value]


@lru_cache(maxsize=4)
def catalog(shape: str = "rectangle") -> dict[frozenset, object]:
    """Enumerated contact sets (candidates for nodes) keyed by frozenset of contacts."""
    cs = enumerate_configurations(dim=3, kinds=ENUM_KINDS, max_contacts=MAX_CONSTRAINTS,
                                  shape=shape)
    return {frozenset(c.contacts): c for c in cs}


@lru_cache(maxsize=4096)
def _model(contacts: Contacts, spec: SpatialSpec) -> Configuration3D:
    return build_configuration(contacts, spec)


def model(contacts: Contacts, spec: SpatialSpec) -> Configuration3D:
    return _model(canonical(contacts), spec)


def param_index(cfg: Configuration3D) -> list[tuple[int, str, int, int]]:
    """``(contact index, 'peg'|'hole', component, index into x)`` for every contact parameter."""
    out = []
    k = 6
    for i, c in enumerate(cfg.contacts):
        for j in range(c.peg.dim):
            out.append((i, "peg", j, k))
            k += 1
        for j in range(c.hole.dim):
            out.append((i, "hole", j, k))
            k += 1
    return out


@lru_cache(maxsize=64)
def _geometry(spec: SpatialSpec) -> dict:
    return E.spatial_geometry(spec)


def bottom_vertex_heights(spec: SpatialSpec, x: np.ndarray) -> dict[str, float]:
    """Height z' of each bottom vertex in the hole frame (negative = below the rim)."""
    C = rpy_matrix(*x[:3])
    geom = _geometry(spec)
    return {v.name: float((C.T @ (geom[v.name].p - x[3:6]))[2]) for v in E.elements("V")}


GOAL_DEFINITION = (
    "a realizable configuration whose every contact is a side edge on a top edge or "
    "in a corner (SE/TE, SE/C) or a bottom vertex on a side face (V/S), with at least "
    "two contacts and at least one side-edge contact, whose witness pose has all four "
    "bottom vertices below the rim (z' < 0): the peg is in the hole, sliding on its side "
    "edges (the thesis's Case 4 is such a configuration)")


def is_goal(contacts: Contacts, spec: SpatialSpec, x: np.ndarray) -> bool:
    kinds = [(E.element(p).kind, E.element(h).kind) for p, h in contacts]
    if len(contacts) < 2 or not any(pk == "SE" for pk, _ in kinds):
        return False
    if not all((pk == "SE" and hk in ("TE", "C")) or (pk == "V" and hk == "S")
               for pk, hk in kinds):
        return False
    return all(z < 0 for z in bottom_vertex_heights(spec, x).values())
