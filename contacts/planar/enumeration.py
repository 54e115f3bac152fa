"""Planar configurations (thesis §2.4.2, Fig. 2.8) derived from rules.

Elements and frames are those of :mod:`contacts.elements` (Fig. 2.11).  A
contact is point on plane: a peg corner on a hole wall or top surface, or a
hole corner on a peg face.  The peg is tilted by a small angle ``theta > 0``
with tilt sign ``t`` (+1: top leaning right, unprimed; -1: primed).  In the
hole frame the peg's x axis is ``(cos, -t sin)`` and its y axis
``(t sin, cos)``, so the lowest corner is the one on the side ``t``.

Rules, each applied to every candidate (peg element, hole element, t):

* **Material rule.**  Near a contact point the material of each part must lie
  on its own side.  A peg corner on a hole surface with normal ``n`` needs
  both peg edges leaving the corner to point into ``n . d > 0``; a hole corner
  on a peg face with outward normal ``m`` needs both hole surfaces leaving the
  corner to point into ``m . d > 0``.  (This is what forbids VR on WR and CL
  on FL for a right-leaning peg, and puts only the lowest corner on a top
  surface.)
* **Insertion rule.**  ``I``, the set of peg corners below the rim, is empty,
  the lowest corner, or both.  A corner on a top surface is at the rim
  (``I`` empty); a corner on a wall is below it; a hole corner on a side face
  needs that face's corner below the rim; on the bottom face it needs exactly
  one corner below.
* **Compatibility.**  Contacts combine when they share the tilt sign and an
  insertion state, and use each element once; at most ``max_contacts``.

Labels: the thesis numbers configurations by figure position, not by any
property, so the numbering is a naming of the derived sets (``_NAMES``,
unprimed only; primes follow from the mirror).  The derivation never reads
it, and :func:`enumerate_planar` fails if rules and names disagree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from itertools import combinations

import numpy as np

from contacts import elements as E
from contacts import ids
from contacts.catalogue import Configuration, ConfigurationSet, Options

# The thesis's figure numbers for the unprimed (t = +1) configurations.
_NAMES: dict[frozenset[tuple[str, str]], str] = {
    frozenset({("VR", "TR")}): "1",
    frozenset({("FR", "CR")}): "2",
    frozenset({("FB", "CL"), ("FR", "CR")}): "3",
    frozenset({("FB", "CL")}): "4",
    frozenset({("VL", "WL"), ("FR", "CR")}): "5",
    frozenset({("VL", "WL")}): "6",
    frozenset({("VR", "TL")}): "7",
}
# Any small tilt gives the same signs; the rules use signs only.
_THETA = 0.1


def _axes(t: int) -> tuple[np.ndarray, np.ndarray]:
    c, s = math.cos(_THETA), math.sin(_THETA)
    return np.array([c, -t * s]), np.array([t * s, c])


def _peg_dirs(corner: str, t: int) -> list[np.ndarray]:
    """Directions of the two peg boundary edges leaving a bottom corner (hole frame)."""
    ex, ey = _axes(t)
    side = E.element(corner, 2).sig[0]
    return [ey, -side * ex]  # up the side face; along the bottom to the other corner


def _peg_normal(face: str, t: int) -> np.ndarray:
    ex, ey = _axes(t)
    return {"FL": -ex, "FR": ex, "FB": -ey}[face]


_HOLE_NORMALS = {"WL": np.array([1.0, 0]), "WR": np.array([-1.0, 0]),
                 "TL": np.array([0, 1.0]), "TR": np.array([0, 1.0])}


def _hole_dirs(corner: str) -> list[np.ndarray]:
    """Directions of the hole surfaces leaving a top corner: down the wall and
    outward along the top surface."""
    side = E.element(corner, 2).sig[0]
    return [np.array([0, -1.0]), np.array([side * 1.0, 0])]


def _lowest(t: int) -> str:
    return "VR" if t > 0 else "VL"


def _insertion_states(t: int) -> tuple[frozenset[str], ...]:
    return (frozenset(), frozenset({_lowest(t)}), frozenset({"VL", "VR"}))


@dataclass(frozen=True)
class _Single:
    peg: str
    hole: str
    t: int
    states: frozenset[int]  # indices into _insertion_states(t)


def _singles(t: int) -> list[_Single]:
    out = []
    states = _insertion_states(t)
    for p in E.elements(part="peg", dim=2):
        for h in E.elements(part="hole", dim=2):
            if p.kind == "PV" and h.kind in ("PW", "PT"):
                ok = all(np.dot(_HOLE_NORMALS[h.name], d) > 0 for d in _peg_dirs(p.name, t))
                if h.kind == "PT":
                    good = {i for i, s in enumerate(states) if not s}
                else:
                    good = {i for i, s in enumerate(states) if p.name in s}
            elif p.kind == "PF" and h.kind == "PC":
                m = _peg_normal(p.name, t)
                ok = all(np.dot(m, d) > 0 for d in _hole_dirs(h.name))
                ends = {v.name for v in E.elements("PV", dim=2) if E.planar_incident(v, p)}
                need = 1 if p.name == "FB" else len(ends)
                good = {i for i, s in enumerate(states) if len(ends & s) == need}
            else:
                continue
            if ok and good:
                out.append(_Single(p.name, h.name, t, frozenset(good)))
    return out


def planar_contact_sets(max_contacts: int = 2, rules: str = "thesis"
                        ) -> list[tuple[int, tuple[tuple[str, str], ...], frozenset[int]]]:
    """(tilt, contacts, insertion-state indices) of every rule-derived set.

    ``rules="literal"`` keeps every point-on-plane pairing and every
    combination of distinct elements (no material or insertion rule)."""
    out = []
    for t in (1, -1):
        if rules == "thesis":
            singles = _singles(t)
        else:
            singles = [_Single(p.name, h.name, t, frozenset({0, 1, 2}))
                       for p in E.elements(part="peg", dim=2)
                       for h in E.elements(part="hole", dim=2)
                       if (p.kind == "PV") != (h.kind == "PC")]
        for k in range(1, max_contacts + 1):
            for combo in combinations(singles, k):
                if len({s.peg for s in combo}) < k or len({s.hole for s in combo}) < k:
                    continue
                states = frozenset.intersection(*(s.states for s in combo))
                if not states:
                    continue
                out.append((t, tuple((s.peg, s.hole) for s in combo), states))
    return out


def _mirror_contacts(contacts):
    return frozenset((E.planar_mirror(p).name, E.planar_mirror(h).name) for p, h in contacts)


def enumerate_planar(opts: Options) -> ConfigurationSet:
    sets = planar_contact_sets(opts.max_contacts, opts.rules)
    labels: dict[tuple[int, frozenset], str] = {}
    for t, contacts, _ in sets:
        key = frozenset(contacts)
        base = key if t > 0 else _mirror_contacts(key)
        name = _NAMES.get(base)
        if name is None:  # beyond the thesis's 14 (literal rules or more contacts)
            name = "+".join(sorted(f"{p}/{h}" for p, h in base))
        labels[(t, key)] = name if t > 0 else name + "'"
    items = []
    state_names = ("outside", "partly", "inside")
    for t, contacts, states in sets:
        key = frozenset(contacts)
        cid = labels[(t, key)]
        mirror = labels.get((-t, _mirror_contacts(key)))
        order = {n: i for i, n in enumerate(E.PLANAR)}
        cs = tuple(sorted(contacts, key=lambda c: (order[c[0]], order[c[1]])))
        orbit = min(cid, mirror or cid)
        items.append(Configuration(
            id=cid, dim=2, type=_planar_type(cs), contacts=cs, kinds=("point-plane",) * len(cs),
            constraints=len(cs), dof=3 - len(cs), has_corner_contact=False,
            corner_transitions=tuple(sorted(_crossing_partners(cs, t, sets, labels))),
            orbit=orbit, orbit_size=2 if mirror and mirror != cid else 1,
            insertion=tuple(state_names[i] for i in sorted(states)), tilt=t, mirror=mirror))
    items.sort(key=lambda c: (c.id.rstrip("'").zfill(3), c.id))
    items = tuple(items)
    return ConfigurationSet(opts, items, {c.id: c for c in items})


@lru_cache(maxsize=1)
def _default_planar() -> ConfigurationSet:
    return enumerate_planar(Options.make(dim=2))


def _planar_type(contacts) -> str:
    # The thesis has no type notation in the plane (every planar configuration is
    # its own type): the type is the contacts, written as every id is (contacts.ids).
    return ids.JOIN.join(ids.format_contact(p, h) for p, h in contacts)


def _crossing_partners(contacts, t, sets, labels) -> list[str]:
    """Labels reached by a corner crossing (Fig. 2.10): a hole corner ``c`` on a
    peg face bounded by peg corner ``v`` becomes ``v`` on a hole surface bounded
    by ``c`` (or back), everything else unchanged, same tilt."""
    cs = set(contacts)
    out = []
    for t2, other, _ in sets:
        if t2 != t:
            continue
        os_ = set(other)
        a, b = cs - os_, os_ - cs
        if len(a) != 1 or len(b) != 1:
            continue
        (p1, h1), (p2, h2) = a.pop(), b.pop()
        for (pf, c), (v, s) in (((p1, h1), (p2, h2)), ((p2, h2), (p1, h1))):
            if (E.element(c, 2).kind == "PC" and E.element(v, 2).kind == "PV"
                    and E.planar_incident(v, pf) and E.planar_incident(c, s)):
                out.append(labels[(t, frozenset(other))])
    return out


@dataclass(frozen=True)
class Transition:
    """A special planar configuration expressed as a union of labelled ones."""

    kind: str  # "plane-plane" (Fig. 2.9) or "corner-crossing" (Fig. 2.10)
    labels: tuple[str, ...]
    contacts: tuple[tuple[str, str], ...]
    description: str


def planar_transitions() -> tuple[Transition, ...]:
    """Fig. 2.9's plane-plane contacts and Fig. 2.10's corner crossings as
    unions of the 14 configurations.

    Plane-plane: a peg face flat on a parallel hole surface (bottom face on a
    top surface, side face on a wall).  The contact segment's two ends are
    each a peg corner of the face on the surface or a hole corner of the
    surface on the face; the union pairs two single-contact configurations,
    one of each tilt (the face is flat at theta = 0, between the tilts).
    Corner crossing: a peg corner passing a hole corner (the union of the two
    configurations from :attr:`Configuration.corner_transitions`).
    """
    configs = _default_planar()
    singles = {c.contacts[0]: c for c in configs if c.n_contacts == 1}
    out = []
    parallel = [("FB", "TL"), ("FB", "TR"), ("FL", "WL"), ("FR", "WR")]
    for face, surf in parallel:
        ends = [(v.name, surf) for v in E.elements("PV", dim=2) if E.planar_incident(v, face)]
        ends += [(face, c.name) for c in E.elements("PC", dim=2) if E.planar_incident(c, surf)]
        found = [singles[e] for e in ends if e in singles]
        for a, b in combinations(found, 2):
            if a.tilt != b.tilt:
                out.append(Transition("plane-plane", tuple(sorted((a.id, b.id))),
                                      a.contacts + b.contacts, f"{face} flat on {surf}"))
    seen = set()
    for c in configs:
        for other in c.corner_transitions:
            pair = tuple(sorted((c.id, other)))
            if pair in seen:
                continue
            seen.add(pair)
            o = configs.get(other)
            union = tuple(dict.fromkeys(c.contacts + o.contacts))
            out.append(Transition("corner-crossing", pair, union,
                                  "a peg corner passes a hole corner"))
    return tuple(out)
