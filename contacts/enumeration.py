"""Contact enumerator: the planar and spatial configurations of peg and hole.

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

Planar rules live in :mod:`contacts.enum_planar`.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from functools import cache, lru_cache
from itertools import combinations

from . import elements as E
from .errors import InputError

RULES = ("thesis", "literal")
COLUMNS = ("thesis", "all")
SHAPES = ("rectangle", "square")
DEFAULT_KINDS = ("edge-edge", "vertex-face")
# Contact kind -> (peg element kinds, hole element kinds, constraints removed).
CONTACT_KINDS: dict[str, tuple[tuple[str, ...], tuple[str, ...], int]] = {
    "edge-edge": (("SE", "BE"), ("TE",), 1),
    "vertex-face": (("V",), ("S",), 1),
    # A peg edge in a hole corner as one contact (thesis §3.2.1.4): two constraints.
    "edge-corner": (("SE", "BE"), ("C",), 2),
    # A peg edge lying on a side face, or a top edge lying on a peg side face.
    "line-plane": (("SE", "BE", "F"), ("S", "TE"), 2),
    # A bottom vertex on the surface around the opening (§3.2.1.1 footnote 2).
    "vertex-top": (("V",), ("T",), 1),
}
GROUP_BY = ("type", "dof", "contacts", "orbit")

# The thesis's columns (§3.2.2.2): kind -> {count: allowed A/O suffixes}.
THESIS_COLUMNS: dict[str, dict[int, tuple[str, ...]]] = {
    "SE": {1: ("",), 2: ("A",)},
    "BE": {1: ("",), 2: ("A", "O")},
    "V": {1: ("",), 2: ("A", "O")},
    "TE": {1: ("",), 2: ("A", "O"), 3: ("",), 4: ("",)},
    "S": {1: ("",), 2: ("A",)},
}
PEG_ORDER = ("SE", "BE", "V", "F")
HOLE_ORDER = ("TE", "C", "S", "T")
SPATIAL_DOF = 6


@dataclass(frozen=True)
class Options:
    """Validated enumeration options (see :func:`enumerate_configurations`)."""

    dim: int = 3
    rules: str = "thesis"
    max_contacts: int = 4
    kinds: tuple[str, ...] = DEFAULT_KINDS
    columns: str = "thesis"
    shape: str = "rectangle"

    @staticmethod
    def make(dim: int = 3, rules: str = "thesis", max_contacts: int | None = None,
             kinds: Sequence[str] | str | None = None, columns: str = "thesis",
             shape: str = "rectangle") -> Options:
        if dim not in (2, 3):
            raise InputError("dim", dim, "must be 2 or 3")
        if rules not in RULES:
            raise InputError("rules", rules, f"must be one of {', '.join(RULES)}")
        if columns not in COLUMNS:
            raise InputError("columns", columns, f"must be one of {', '.join(COLUMNS)}")
        if shape not in SHAPES:
            raise InputError("shape", shape, f"must be one of {', '.join(SHAPES)}")
        if max_contacts is None:
            max_contacts = 4 if dim == 3 else 2
        if isinstance(max_contacts, bool) or not isinstance(max_contacts, int):
            raise InputError("max_contacts", max_contacts, "must be an integer")
        top = 8 if dim == 3 else 3
        if not 1 <= max_contacts <= top:
            raise InputError("max_contacts", max_contacts, f"must be between 1 and {top}")
        if kinds is None:
            kinds = DEFAULT_KINDS
        if isinstance(kinds, str):
            kinds = tuple(k.strip() for k in kinds.split(",") if k.strip())
        kinds = tuple(dict.fromkeys(kinds))
        if not kinds:
            raise InputError("kinds", kinds, "must name at least one contact kind")
        for k in kinds:
            if k not in CONTACT_KINDS:
                raise InputError("kinds", k, f"must be among {', '.join(CONTACT_KINDS)}")
        if dim == 2 and (kinds != DEFAULT_KINDS or columns != "thesis"):
            raise InputError("kinds", ",".join(kinds),
                             "planar contacts are point on plane only (thesis §2.4.2)")
        return Options(dim, rules, max_contacts, tuple(sorted(kinds, key=list(CONTACT_KINDS).index)),
                       columns, shape)


@dataclass(frozen=True)
class Configuration:
    """One configuration: which peg element touches which hole element.

    ``contacts`` are ``(peg element, hole element)`` name pairs in a canonical
    order; ``kinds`` the contact kind of each.  ``dof`` is 6 (3 in the plane)
    minus the independent constraints; a peg edge against a hole corner counts
    two.  ``orbit`` is the id of the orbit's representative under the
    symmetries of the rectangle(s) (option ``shape``); ``corner_transitions``
    lists the configurations reached when one peg edge moves across a hole
    corner onto the adjacent top edge (the thesis's Case 2 transition).
    ``insertion`` lists the insertion states ("outside": no bottom vertex
    below the rim, "partly", "inside": all below) in which the configuration
    can occur under the insertion rule; ``inside`` is the first of them.
    Planar configurations also carry ``tilt`` (+1: top leaning right) and
    ``mirror`` (the label of the mirror image); both are ``None`` in 3D.
    """

    id: str
    dim: int
    type: str
    contacts: tuple[tuple[str, str], ...]
    kinds: tuple[str, ...]
    constraints: int
    dof: int
    has_corner_contact: bool
    corner_transitions: tuple[str, ...]
    orbit: str
    orbit_size: int
    insertion: tuple[str, ...]
    tilt: int | None = None
    mirror: str | None = None

    @property
    def inside(self) -> str:
        return self.insertion[0] if self.insertion else "impossible"

    @property
    def needs_partly_inside(self) -> bool:
        """True when no pose with the peg wholly outside the opening realises it."""
        return "outside" not in self.insertion

    @property
    def n_contacts(self) -> int:
        return len(self.contacts)

    def to_dict(self) -> dict:
        d = {"id": self.id, "type": self.type, "dof": self.dof,
             "contacts": [list(c) for c in self.contacts], "kinds": list(self.kinds),
             "constraints": self.constraints, "has_corner_contact": self.has_corner_contact,
             "corner_transitions": list(self.corner_transitions), "orbit": self.orbit,
             "orbit_size": self.orbit_size, "inside": self.inside,
             "needs_partly_inside": self.needs_partly_inside}
        if self.dim == 2:
            d["tilt"], d["mirror"] = self.tilt, self.mirror
        return d


@dataclass(frozen=True)
class ConfigurationSet(Sequence[Configuration]):
    """An immutable, ordered collection of configurations with lookup by id."""

    options: Options
    items: tuple[Configuration, ...]
    _by_id: dict[str, Configuration] = field(repr=False, compare=False, hash=False)

    def __getitem__(self, i):  # type: ignore[override]
        return self.items[i]

    def __len__(self) -> int:
        return len(self.items)

    def __iter__(self) -> Iterator[Configuration]:
        return iter(self.items)

    def get(self, cid: str) -> Configuration:
        try:
            return self._by_id[cid]
        except KeyError:
            raise InputError("id", cid, "is not a configuration under these options") from None

    def types(self) -> dict[str, int]:
        """Contact type -> number of configurations, in order of first appearance."""
        out: dict[str, int] = {}
        for c in self.items:
            out[c.type] = out.get(c.type, 0) + 1
        return out

    def contact_sets(self) -> int:
        """Configurations counted by element choice only (which elements touch, not
        which touches which): the number of distinct (peg set, hole set) pairs."""
        return len({(frozenset(p for p, _ in c.contacts), frozenset(h for _, h in c.contacts))
                    for c in self.items})

    def orbits(self) -> dict[str, tuple[str, ...]]:
        out: dict[str, list[str]] = {}
        for c in self.items:
            out.setdefault(c.orbit, []).append(c.id)
        return {k: tuple(v) for k, v in out.items()}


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


def _enumerate_spatial(opts: Options) -> ConfigurationSet:
    pairs = _pairs(opts.kinds)
    n = len(pairs)
    thesis = opts.rules == "thesis"
    limits = ({k: max(v) for k, v in THESIS_COLUMNS.items()} if opts.columns == "thesis" else {})
    # Pairwise compatibility as bitsets: distinct elements, jointly realisable,
    # and (for the thesis's columns) a same-kind pair that is a listed entry.
    compat = [0] * n
    for i in range(n):
        a = pairs[i]
        for j in range(i + 1, n):
            b = pairs[j]
            if a.peg == b.peg or a.hole == b.hole:
                continue
            if thesis and (not a.imask & b.imask or not a.lmask & b.lmask):
                continue
            if a.peg.kind == b.peg.kind and not _group_ok(a.peg.kind, (a.peg, b.peg), opts.columns):
                continue
            if a.hole.kind == b.hole.kind and not _group_ok(a.hole.kind, (a.hole, b.hole),
                                                             opts.columns):
                continue
            compat[i] |= 1 << j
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


def _finish_spatial(opts: Options, pairs: tuple[_Pair, ...],
                    found: list[tuple[tuple[int, ...], int, str]]) -> ConfigurationSet:
    names = [(q.peg.name, q.hole.name) for q in pairs]
    index = {key: k for k, (key, _, _) in enumerate(found)}
    ids = [",".join([f"{names[j][0]}/{names[j][1]}" for j in key]) for key, _, _ in found]
    pair_of = {(q.peg.name, q.hole.name, q.kind): j for j, q in enumerate(pairs)}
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
    # Corner transitions: one peg edge swaps to the top edge across a corner.
    swaps: list[tuple[int, ...]] = []
    for q in pairs:
        if q.kind != "edge-edge":
            swaps.append(())
            continue
        swaps.append(tuple(pair_of[(q.peg.name, u.name, "edge-edge")] for u in E.elements("TE")
                           if E.relation(q.hole, u) == "A"))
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


# --------------------------------------------------------------------------- public API
def contact_dof(contacts: Sequence[tuple[str, str]], dim: int = 3) -> int:
    """Degrees of freedom left by a set of contacts, possibly a union of
    configurations (a transition such as the thesis's Cases 2 and 3).

    Each edge-edge, vertex-face or planar point contact removes one degree of
    freedom; a peg edge against a hole corner -- the edge on both top edges of
    the corner, or an explicit edge-corner contact -- removes two; line on
    plane removes two.  Duplicate contacts count once.
    """
    total = SPATIAL_DOF if dim == 3 else 3
    removed = 0
    for p, h in dict.fromkeys(tuple(c) for c in contacts):
        pe, he = E.element(p, dim), E.element(h, dim)
        if dim == 3 and he.kind == "C":
            removed += 2
        elif dim == 3 and (pe.kind == "F" or (pe.kind in ("SE", "BE") and he.kind == "S")):
            removed += 2
        else:
            removed += 1
    return max(total - removed, 0)


def enumerate_configurations(dim: int = 3, **options) -> ConfigurationSet:
    """All configurations of the planar (``dim=2``) or spatial (``dim=3``) peg.

    Options (spatial): ``rules`` ("thesis" | "literal"), ``max_contacts``
    (default 4, counting constraints: an edge-corner or line-on-plane contact
    counts two), ``kinds`` (contact kinds allowed, default edge-edge and
    vertex-face; add "edge-corner", "line-plane", "vertex-top"), ``columns``
    ("thesis": the thesis's notation columns; "all": any group, e.g. SE2O,
    V3), ``shape`` ("rectangle" | "square": the symmetry group used for
    orbits).  The planar model takes ``rules`` and ``max_contacts`` (default
    2).  Results are cached per options; the objects are immutable.
    """
    opts = Options.make(dim=dim, **options)
    return _enumerate_cached(opts)


@lru_cache(maxsize=32)
def _enumerate_cached(opts: Options) -> ConfigurationSet:
    return enumerate_uncached(opts)


def enumerate_uncached(opts: Options) -> ConfigurationSet:
    """The enumeration without the cache (for benchmarks)."""
    if opts.dim == 2:
        from .enum_planar import enumerate_planar
        return enumerate_planar(opts)
    return _enumerate_spatial(opts)


def configuration(cid: str, dim: int | None = None, **options) -> Configuration:
    """The configuration with this id (a planar label such as ``"3"`` or
    ``"5'"``, or a spatial id such as ``"SE++/TEy0"``) under the options."""
    if dim is None:
        dim = 3 if "/" in cid else 2
    return enumerate_configurations(dim=dim, **options).get(cid)


__all__ = ["Configuration", "ConfigurationSet", "Options", "CONTACT_KINDS", "GROUP_BY",
           "contact_dof", "enumerate_configurations", "configuration", "enumerate_uncached"]
