"""Which simulated starts count as the plan's own start (3-D).

The outcome rules themselves live in the driver
(:func:`planner.feasibility.sim.driver.corners_inside_opening` for ``inserted``; the
depth of the highest bottom corner for ``contact lost``); this module decides whether
a perturbed, lowered start is in the planned configuration, so that ``simulate`` can
report those starts apart (:func:`start_matches`).
"""

from __future__ import annotations


def start_matches(names: set[str], planned: str | None) -> bool:
    """Whether the simulated start contacts ``names`` are the planned configuration's
    (``planned`` a configuration id, e.g. ``SE--/C00``); None or empty: no claim."""
    if not planned:
        return True
    want = {c.strip() for c in planned.split(",")}
    return bool(names) and names <= want
