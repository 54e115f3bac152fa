"""The one id syntax for configurations and contacts, in every command, input and output.

Spatial (3-D)
    A contact is ``PEG/HOLE`` in the element names of :mod:`contacts.elements`
    (``BEx-/C0w``: the bottom edge at x = -l/2 in the hole corner C0w).  A
    configuration is its contacts joined by commas, in the canonical order
    (peg element kind SE, BE, V, F, FB; then element; then the hole element):
    ``SE--/C00,BEx-/C0w``.  That is the enumerator's id, the graph's node id and
    what ``plan`` prints.  On input the order is free, spaces around the
    separators are ignored, and the legacy separator ``PEG:HOLE`` (which
    ``state`` printed before) is accepted and normalised; output is always
    canonical.
Planar (2-D)
    A configuration is its thesis number (Fig. 2.8): ``1`` .. ``7``, with a
    prime for the mirror image, ``1'`` .. ``7'`` (14 in all).  A typographic
    prime (’ or ′) is read as ``'``.

Contact *types* (``SE1.BE2A:TE3``) are not ids: they are the thesis's notation
for a class of configurations (§3.2.2.2, "contacts of the peg : contacts of the
hole"), written as the thesis writes them.

Contact parameters in reports and in ``state`` are keyed ``PEG/HOLE:NAME``: the
contact, then the parameter's name in that configuration (contact k of the
canonical id has peg parameter letter k and hole parameter letter k + ``p``).

:func:`parse_id` is the only parser; :func:`format_id` the only formatter.
"""

from __future__ import annotations

import re

from contacts import elements as E
from contacts.errors import InputError

PAIR = "/"
LEGACY_PAIR = ":"
JOIN = ","
PLANAR_BASE = tuple(str(i) for i in range(1, 8))
PLANAR_IDS = PLANAR_BASE + tuple(f"{i}'" for i in PLANAR_BASE)
_PRIMES = ("\u2019", "\u2032")  # ’ and ′, as a copy from a PDF may write the prime
# The enumerator's order of element kinds; node ids are its ids.
_KIND_ORDER = ("SE", "BE", "V", "F", "FB", "TE", "C", "S", "T")
_NAMES = list(E.SPATIAL)
EXAMPLE = "SE--/TEy0,BEy-/TExl,BEx-/TEx0"
# A contact type (SE1.BE2A:TE3): kinds with multiplicities, not element names.
_GROUP = r"[A-Z]{1,2}\d[AO]?"
_TYPE = re.compile(rf"{_GROUP}(\.{_GROUP})*[:/]{_GROUP}(\.{_GROUP})*")

Contacts = tuple[tuple[str, str], ...]


def canonical(contacts) -> Contacts:
    """Contacts in the fixed order (peg element kind and name, then hole element)."""
    def key(c):
        p, h = E.element(c[0]), E.element(c[1])
        return (_KIND_ORDER.index(p.kind), _NAMES.index(p.name), _KIND_ORDER.index(h.kind),
                _NAMES.index(h.name))
    return tuple(sorted((tuple(c) for c in contacts), key=key))


def format_id(config: Contacts | str, presorted: bool = False) -> str:
    """The canonical id of a spatial contact list or a planar label.

    ``presorted``: the contacts are already in canonical order (the graph's
    nodes always are), so the sort is skipped in the search's inner loop."""
    if isinstance(config, str):
        return parse_id(config, dim=2)  # type: ignore[return-value]
    return JOIN.join(f"{p}{PAIR}{h}" for p, h in (config if presorted else canonical(config)))


def format_contact(peg: str, hole: str) -> str:
    """One contact, ``PEG/HOLE``."""
    return f"{peg}{PAIR}{hole}"


def dim_of(text: str) -> int:
    """3 for a spatial id (it names contacts), 2 for a planar label."""
    return 3 if (PAIR in text or LEGACY_PAIR in text) else 2


def parse_id(text, field: str = "configuration", dim: int | None = None,
             keep_order: bool = False) -> Contacts | str:
    """Read an id written in any accepted form.

    Returns the canonical contact tuple for a spatial id (``keep_order``: the
    contacts in the order written, for parameter names given by position) and
    the canonical label (``"5'"``) for a planar one.  Raises :class:`InputError`
    naming ``field`` for anything else.
    """
    if not isinstance(text, str):
        raise InputError(field, text, "must be a configuration id string, e.g. " + EXAMPLE)
    text = text.strip()
    if dim is None:
        dim = dim_of(text)
    if dim == 2:
        label = text
        for p in _PRIMES:
            label = label.replace(p, "'")
        if label not in PLANAR_IDS:
            raise InputError(field, text, "must be a planar configuration 1..7 or 1'..7' "
                             "(thesis Fig. 2.8; a prime marks the mirror image)")
        return label
    if _TYPE.fullmatch(text):
        raise InputError(field, text, "is a contact type in the thesis's notation, not a "
                         "configuration id; ids are PEG/HOLE pairs joined by commas, e.g. "
                         + EXAMPLE)
    pairs = []
    for part in text.split(JOIN):
        part = part.strip()
        sep = PAIR if PAIR in part else LEGACY_PAIR
        bits = [b.strip() for b in part.split(sep)]
        if len(bits) != 2 or not all(bits):
            raise InputError(field, text, "must be PEG/HOLE pairs joined by commas, e.g. "
                             + EXAMPLE)
        peg, hole = bits
        for name, part_ in ((peg, "peg"), (hole, "hole")):
            el = E.SPATIAL.get(name)
            if el is None or el.part != part_:
                names = ", ".join(e.name for e in E.SPATIAL.values() if e.part == part_)
                raise InputError(field, text, f"{name!r} is not a {part_} element ({names})")
        pairs.append((peg, hole))
    if len(set(pairs)) != len(pairs):
        raise InputError(field, text, "names a contact twice")
    return tuple(pairs) if keep_order else canonical(pairs)


def normalise_id(text, field: str = "configuration", dim: int | None = None) -> str:
    """``format_id(parse_id(text))``: the canonical form of an id given in any form."""
    return format_id(parse_id(text, field, dim))
