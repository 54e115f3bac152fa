"""The thesis's case or figure number of a configuration id, for reports to print
beside the id.

Spatial: the four cases of §3.3.2 (Figs 3.10-3.13, Appendix C;
:mod:`contacts.spatial.thesis_cases`), matched by contact set, in any order.
Planar: the 14 configurations of Fig. 2.8 (a prime marks the mirror image);
configurations 3, 5 and 4 also have their force-equilibrium figures
(Figs 2.13-2.15).  Any other id has no thesis label (``None``).
"""

from __future__ import annotations

from functools import cache

from contacts import ids
from contacts.errors import InputError

# Fig. 3.10 is Case One, ... Fig. 3.13 Case Four (thesis §3.3.2).
CASE_FIGURES = {1: "3.10", 2: "3.11", 3: "3.12", 4: "3.13"}
FIG_2_8 = "thesis Fig. 2.8"
# The planar configurations whose equilibrium the thesis draws (§2.5).
PLANAR_EQUILIBRIUM_FIGURES = {"3": "2.13", "5": "2.14", "4": "2.15"}


@cache
def _cases() -> dict[frozenset, int]:
    from contacts.spatial.thesis_cases import CASES

    return {frozenset(c.contacts): n for n, c in CASES.items()}


def thesis_case(cid) -> int | None:
    """The thesis's 3-D case number (1-4) whose contacts are exactly ``cid``'s, else None."""
    try:
        contacts = ids.parse_id(cid, dim=3)
    except InputError:
        return None
    return _cases().get(frozenset(contacts))


def thesis_label(cid) -> str | None:
    """``"thesis Case 2 (Fig. 3.11)"``, ``"thesis Fig. 2.8, configuration 5'"``, or None.

    ``cid`` is an id in any accepted form (:func:`contacts.ids.parse_id`);
    strings that are not ids (``inserted``, a planar ``2 or 6'``) have no label."""
    if not isinstance(cid, str):
        return None
    if ids.dim_of(cid) == 3:
        n = thesis_case(cid)
        return None if n is None else f"thesis Case {n} (Fig. {CASE_FIGURES[n]})"
    try:
        label = ids.parse_id(cid, dim=2)
    except InputError:
        return None
    out = f"{FIG_2_8}, configuration {label}"
    base = label.rstrip("'")
    if base in PLANAR_EQUILIBRIUM_FIGURES:
        mirror = " mirrored" if label.endswith("'") else ""
        out += f"; equilibrium Fig. {PLANAR_EQUILIBRIUM_FIGURES[base]}{mirror}"
    return out


def with_label(cid) -> str:
    """``cid`` followed by its thesis label in parentheses when it has one (for text)."""
    label = thesis_label(cid)
    return f"{cid} ({label})" if label else str(cid)
