"""Spatial contact enumerator: the configurations of the rectangular peg and hole.

A *configuration* (thesis §3.2.1.5) is a set of single contacts, each naming
exactly which peg element touches which hole element
(:mod:`contacts.elements`).  Its *type* is the thesis's notation
``peg contacts : hole contacts`` (§3.2.2.2), e.g. ``SE1.BE2A:TE3``: the kinds
with their multiplicity and the A(djacent)/O(pposite) relation of a pair.

Spatial rules (``rules="thesis"``, the default; docs/enumeration.md)
-------------------------------------------------------------------
The three rules of §3.2.2.2 and the limit of four single contacts hold by
construction: every contact pairs one peg element with one hole element
(rule 1), a vertex only with a face (rule 2), an edge only with an edge
(rule 3), and the constraints of a configuration sum to at most
``max_contacts``.  Peg and hole groups must be entries of the thesis's
columns (``columns="thesis"``).  Two geometric rules, stated on the element
model, decide which of these combinations a single pose can realise:

* **Insertion rule** (§3.2.1.1).  Let ``I`` be the set of bottom vertices
  below the rim.  The bottom face is a plane, so the height of its vertices
  is affine on the rectangle and ``I`` is cut off by a line: empty, one
  vertex, two adjacent vertices, three, or all four -- never a diagonal pair.
  A side edge crosses the rim only above a vertex in ``I``; a bottom edge
  touches a top edge only where it crosses the rim, so exactly one of its
  ends is in ``I``; and (thesis §3.2.1.1) "all contacts between the peg and
  the hole are edge-edge until all four bottom corners of the peg have
  cleared the rim", so a vertex-face contact needs ``I`` = all four.
* **Lean rule**.  All side edges are parallel to the peg axis ``e3``.  A
  side edge touching top edge ``TE`` from inside the opening has its part
  below the rim in the cavity, so ``e3`` leans out over that edge:
  ``e3 . n < 0`` for the inward normal ``n`` of the face below ``TE``
  (``e3 . n = 0`` would lay the edge on the wall, a line-on-plane contact).
  A vertex touching face ``S`` with its side edge rising into the cavity has
  ``e3 . n > 0``.  A configuration needs one axis direction satisfying all of
  its lean conditions.

``rules="literal"`` drops both geometric rules (the most literal reading).

Planar rules live in :mod:`contacts.planar.enumeration`; the shared types in
:mod:`contacts.catalogue`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache, lru_cache
from itertools import combinations

from contacts import elements as E
from contacts.catalogue import (
    CONTACT_KINDS,
    HOLE_ORDER,
    PEG_ORDER,
    SPATIAL_DOF,
    Configuration,
    ConfigurationSet,
    Options,
)
from contacts.ids import format_id

# The thesis's columns (§3.2.2.2): kind -> {count: allowed A/O suffixes}.
THESIS_COLUMNS: dict[str, dict[int, tuple[str, ...]]] = {
    "SE": {1: ("",), 2: ("A",)},
    "BE": {1: ("",), 2: ("A", "O")},
    "V": {1: ("",), 2: ("A", "O")},
    "TE": {1: ("",), 2: ("A", "O"), 3: ("",), 4: ("",)},
    "S": {1: ("",), 2: ("A",)},
}


# --------------------------------------------------------------------------- spatial tables
# Insertion states: sets of bottom vertices below the rim that a plane can cut
# off the bottom rectangle (no diagonal pair: heights are affine, so the two
# diagonals have equal height sums).
_VNAMES = tuple(v.name for v in E.elements("V"))


def _insertion_sets() -> tuple[frozenset[str], ...]:
    out = []
    for k in range(5):
        for s in combinations(_VNAMES, k):
            if k == 2 and E.relation(*s) == "O":
                continue
            out.append(frozenset(s))
    return tuple(out)


ISETS = _insertion_sets()
_FULL_I = (1 << len(ISETS)) - 1


def _imask(pred) -> int:
    return sum(1 << i for i, s in enumerate(ISETS) if pred(s))


def _insertion_state(s: frozenset[str]) -> str:
    return "outside" if not s else ("inside" if len(s) == 4 else "partly")


# Lean states: the signs (-1, 0, +1) of the axis components along x' and y'.
_LEANS = tuple((a, b) for a in (-1, 0, 1) for b in (-1, 0, 1))
_FULL_LEAN = (1 << len(_LEANS)) - 1


def _lmask(axis: int, sign: int) -> int:
    return sum(1 << i for i, ab in enumerate(_LEANS) if ab[axis] == sign)


def _hole_axis_normal(h: E.Element) -> tuple[int, int]:
    """(axis, sign of the inward normal) of a top edge or side face."""
    axis = 0 if h.sig[0] else 1
    return axis, -h.sig[axis]


def _geometric_masks(p: E.Element, h: E.Element, kind: str) -> tuple[int, int]:
    """(insertion-state mask, lean mask) allowed by one contact (module docstring)."""
    imask, lmask = _FULL_I, _FULL_LEAN
    peg_verts = frozenset(v.name for v in E.vertices_of(p)) if p.kind in ("SE", "BE", "F") else None
    if p.kind == "SE":
        v = next(iter(peg_verts))
        imask &= _imask(lambda s: v in s)
    elif p.kind == "BE" and h.kind in ("TE", "C"):
        imask &= _imask(lambda s: len(peg_verts & s) == 1)
    elif p.kind in ("BE", "F"):  # lying on a side face / against a top edge
        imask &= _imask(lambda s: peg_verts <= s)
    elif p.kind == "V" and h.kind == "T":
        imask &= _imask(lambda s: p.name not in s)
    if h.kind == "S":  # §3.2.1.1: no contact with a side face before all corners are in
        imask &= _imask(lambda s: len(s) == 4)
    hole_edges = E.top_edges_at(h) if h.kind == "C" else (h,) if h.kind in ("TE", "S") else ()
    for t in hole_edges:
        axis, n = _hole_axis_normal(t)
        if p.kind in ("SE", "F") and h.kind in ("TE", "C"):
            lmask &= _lmask(axis, -n)
        elif p.kind == "SE" and h.kind == "S":
            lmask &= _lmask(axis, 0)
        elif p.kind == "V" and h.kind == "S":
            lmask &= _lmask(axis, n)
    return imask, lmask


@dataclass(frozen=True)
class _Pair:
    peg: E.Element
    hole: E.Element
    kind: str
    constraints: int
    imask: int
    lmask: int


@cache
def _pairs(kinds: tuple[str, ...]) -> tuple[_Pair, ...]:
    out = []
    for kind in kinds:
        pk, hk, n = CONTACT_KINDS[kind]
        for p in (e for e in E.SPATIAL.values() if e.kind in pk):
            for h in (e for e in E.SPATIAL.values() if e.kind in hk):
                if kind == "line-plane" and (p.kind == "F") != (h.kind == "TE"):
                    continue
                im, lm = _geometric_masks(p, h, kind)
                out.append(_Pair(p, h, kind, n, im, lm))
    order = {k: i for i, k in enumerate(PEG_ORDER + HOLE_ORDER)}
    names = list(E.SPATIAL)
    out.sort(key=lambda q: (order[q.peg.kind], names.index(q.peg.name),
                            order[q.hole.kind], names.index(q.hole.name)))
    return tuple(out)


def _group_ok(kind: str, members: Sequence[E.Element], columns: str) -> bool:
    if columns == "all" or kind not in THESIS_COLUMNS:
        return True
    allowed = THESIS_COLUMNS[kind].get(len(members))
    return allowed is not None and E.group_relation(members) in allowed


def _group_pairs(opts: Options) -> list[tuple[int, int]]:
    """The symmetry group acting on (peg, hole): a symmetry of the peg and one of
    the hole with equal determinant, so that the composite pose stays proper."""
    sq = opts.shape == "square"
    syms = E.rectangle_symmetries(square=sq)
    return [(i, j) for i, a in enumerate(syms) for j, b in enumerate(syms) if a.det == b.det]


def _compatibility(pairs: tuple[_Pair, ...], thesis: bool, columns: str) -> list[int]:
    """Per pair, the later pairs it may join as a bitset."""
    # Compatible: distinct elements, jointly realisable, and (for the thesis's
    # columns) a same-kind pair that is a listed entry.
    n = len(pairs)
    compat = [0] * n
    for i in range(n):
        a = pairs[i]
        for j in range(i + 1, n):
            b = pairs[j]
            if a.peg == b.peg or a.hole == b.hole:
                continue
            if thesis and (not a.imask & b.imask or not a.lmask & b.lmask):
                continue
            if a.peg.kind == b.peg.kind and not _group_ok(a.peg.kind, (a.peg, b.peg), columns):
                continue
            if a.hole.kind == b.hole.kind and not _group_ok(a.hole.kind, (a.hole, b.hole),
                                                             columns):
                continue
            compat[i] |= 1 << j
    return compat


def enumerate_spatial(opts: Options) -> ConfigurationSet:
    pairs = _pairs(opts.kinds)
    n = len(pairs)
    thesis = opts.rules == "thesis"
    limits = ({k: max(v) for k, v in THESIS_COLUMNS.items()} if opts.columns == "thesis" else {})
    compat = _compatibility(pairs, thesis, opts.columns)
    found: list[tuple[tuple[int, ...], int, str]] = []
    maxc = opts.max_contacts
    rel = _relation_table()
    order = PEG_ORDER + HOLE_ORDER
    type_names: dict[tuple, str] = {}

    def type_name(groups: dict[str, tuple[str, ...]]) -> str:
        sig = tuple((k, len(g), rel[g] if len(g) == 2 else "") for k in order
                    if (g := groups.get(k)))
        name = type_names.get(sig)
        if name is None:
            peg = ".".join(f"{k}{n}{r}" for k, n, r in sig if k in PEG_ORDER)
            hole = ".".join(f"{k}{n}{r}" for k, n, r in sig if k in HOLE_ORDER)
            name = type_names[sig] = f"{peg}:{hole}"
        return name

    def extend(chosen: tuple[int, ...], cand: int, im: int, lm: int, cons: int,
               groups: dict[str, tuple[str, ...]]) -> None:
        while cand:
            low = cand & -cand
            j = low.bit_length() - 1
            cand ^= low
            q = pairs[j]
            c2 = cons + q.constraints
            if c2 > maxc:
                continue
            im2, lm2 = (im & q.imask, lm & q.lmask) if thesis else (im, lm)
            if not im2 or not lm2:
                continue
            pk, hk = q.peg.kind, q.hole.kind
            gp, gh = groups.get(pk, ()) + (q.peg.name,), groups.get(hk, ()) + (q.hole.name,)
            if len(gp) > limits.get(pk, 99) or len(gh) > limits.get(hk, 99):
                continue
            groups2 = dict(groups)
            groups2[pk], groups2[hk] = gp, gh
            new = chosen + (j,)
            found.append((new, im2, type_name(groups2)))
            extend(new, cand & compat[j], im2, lm2, c2, groups2)

    extend((), (1 << n) - 1, _FULL_I, _FULL_LEAN, 0, {})
    return _finish_spatial(opts, pairs, found)


def _orbits(opts: Options, pairs: tuple[_Pair, ...], found: list[tuple[tuple[int, ...], int, str]],
            index: dict[tuple[int, ...], int], ids: list[str],
            pair_of: dict[tuple[str, str, str], int]) -> tuple[dict[int, int], dict[int, int]]:
    """Each found configuration's symmetry-orbit representative, and each orbit's size."""
    # Symmetry: permutations of pair indices, one per group element.
    syms = E.rectangle_symmetries(square=opts.shape == "square")
    perms = []
    for gi, hi in _group_pairs(opts):
        g, h = syms[gi], syms[hi]
        perms.append([pair_of[(g(q.peg).name, h(q.hole).name, q.kind)] for q in pairs])
    orbit_rep: dict[int, int] = {}
    orbit_size: dict[int, int] = {}
    for k, (key, _, _) in enumerate(found):
        if k in orbit_rep:
            continue
        members = {index[tuple(sorted([p[j] for j in key]))] for p in perms}
        rep = min(members, key=ids.__getitem__)
        for m in members:
            orbit_rep[m] = rep
        orbit_size[rep] = len(members)
    return orbit_rep, orbit_size


def _corner_swaps(pairs: tuple[_Pair, ...], pair_of: dict[tuple[str, str, str], int]
                  ) -> list[tuple[int, ...]]:
    """Per pair, the pairs its corner transitions lead to: one peg edge swaps to the top edge
    across a corner (none unless edge-edge)."""
    swaps: list[tuple[int, ...]] = []
    for q in pairs:
        if q.kind != "edge-edge":
            swaps.append(())
            continue
        swaps.append(tuple(pair_of[(q.peg.name, u.name, "edge-edge")] for u in E.elements("TE")
                           if E.relation(q.hole, u) == "A"))
    return swaps


def _finish_spatial(opts: Options, pairs: tuple[_Pair, ...],
                    found: list[tuple[tuple[int, ...], int, str]]) -> ConfigurationSet:
    names = [(q.peg.name, q.hole.name) for q in pairs]
    index = {key: k for k, (key, _, _) in enumerate(found)}
    # the one id syntax (contacts.ids); the keys are in its canonical order already
    ids = [format_id([names[j] for j in key], presorted=True) for key, _, _ in found]
    pair_of = {(q.peg.name, q.hole.name, q.kind): j for j, q in enumerate(pairs)}
    orbit_rep, orbit_size = _orbits(opts, pairs, found, index, ids, pair_of)
    swaps = _corner_swaps(pairs, pair_of)
    states_of: dict[int, tuple[str, ...]] = {}
    cons_of = [q.constraints for q in pairs]
    kind_of = [q.kind for q in pairs]
    out = []
    for k, (key, im, tname) in enumerate(found):
        partners = []
        for pos, j in enumerate(key):
            rest = key[:pos] + key[pos + 1:]
            for j2 in swaps[j]:
                m = index.get(tuple(sorted((*rest, j2))))
                if m is not None:
                    partners.append(ids[m])
        cons = sum([cons_of[j] for j in key])
        states = states_of.get(im)
        if states is None:
            states = states_of[im] = tuple(sorted(
                {_insertion_state(ISETS[i]) for i in range(len(ISETS)) if im >> i & 1},
                key=("outside", "partly", "inside").index))
        kinds = tuple([kind_of[j] for j in key])
        rep = orbit_rep[k]
        out.append(Configuration(
            id=ids[k], dim=3, type=tname, contacts=tuple([names[j] for j in key]),
            kinds=kinds, constraints=cons, dof=max(SPATIAL_DOF - cons, 0),
            # Each element is used once, so a corner contact is always explicit.
            has_corner_contact="edge-corner" in kinds,
            corner_transitions=tuple(sorted(partners)), orbit=ids[rep],
            orbit_size=orbit_size[rep], insertion=states))
    out.sort(key=lambda c: (len(c.contacts), c.type, c.id))
    items = tuple(out)
    return ConfigurationSet(opts, items, {c.id: c for c in items})


@lru_cache(maxsize=1)
def _relation_table() -> dict[tuple[str, str], str]:
    els = [e for e in E.SPATIAL.values() if any(e.sig)]
    return {(a.name, b.name): r for a in els for b in els
            if (r := E.relation(a, b)) is not None}
