"""The catalogue's vocabulary: enumeration options, one configuration, an
immutable set of them, and the degrees of freedom a contact set leaves.  Shared
by the planar (:mod:`contacts.planar.enumeration`) and spatial
(:mod:`contacts.spatial.enumeration`) enumerators;
:func:`contacts.configurations.enumerate_configurations` is the public entry.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

from contacts import elements as E
from contacts.errors import InputError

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
