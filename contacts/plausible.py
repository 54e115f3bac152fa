"""Physical plausibility of a spatial spec, checked at load.

The 3-D planner starts, unless the spec's ``start:`` section says otherwise,
from the three-point contact of thesis Appendix C Case 1 placed at the same
fractions of w' and L as the thesis's (``planner.spatial_plan.THESIS_START``).
A peg whose proportions or force distance leave that pose degenerate would
fail deep inside the planner with a message about a ``start`` section the user
never wrote; this module solves the pose once at load and names the field.
"""

from __future__ import annotations

from contacts.errors import MechanicsError, SpecError

# The same start as planner.spatial_plan (tests/test_schema.py asserts they agree).
DEFAULT_START = "BEy-/TExl,SE--/TEy0,BEx-/TEx0"
START_FRACTIONS = {"ap": 0.2666 / 1.005, "b": 0.2390 / 2.0, "cp": 0.1478 / 1.005}


def default_start_pose(spec):
    from contacts.spatial.kinematics import build_configuration, solve_pose

    written = tuple(tuple(part.split("/")) for part in DEFAULT_START.split(","))
    cfg = build_configuration(written, spec)
    ind = {"ap": START_FRACTIONS["ap"] * spec.wp, "b": START_FRACTIONS["b"] * spec.L,
           "cp": START_FRACTIONS["cp"] * spec.wp}
    return solve_pose(cfg, independent=ind)


def check_spatial(spec) -> None:
    """Refuse, naming the field, a spec whose default start pose does not exist."""
    if spec.extra.get("start"):
        return  # the user's own start is checked, under its own name, by the planner
    try:
        default_start_pose(spec)
    except MechanicsError as exc:
        to = spec.to_display
        why = str(exc)
        cut = why.rfind(": ")
        why = why[cut + 2:] if cut >= 0 else why
        hint = "give a start: section or change the field"
        if spec.L > 4 * spec.w:
            raise SpecError("force_distance", to(spec.L),
                            f"too long for the peg: the default start needs force_distance <= "
                            f"about 4 x peg.width = {to(4 * spec.w):.6g} ({why}; {hint})") from None
        if spec.l < spec.w:
            raise SpecError("peg.length", to(spec.l),
                            f"must be >= peg.width ({to(spec.w):.6g}) for the default start "
                            f"({why}; {hint})") from None
        if max(spec.lp - spec.l, spec.wp - spec.w) > 0.2 * spec.w:
            raise SpecError("hole", {"length": to(spec.lp), "width": to(spec.wp)},
                            f"clearance too large for the default start, more than 0.2 x "
                            f"peg.width ({why}; {hint})") from None
        raise SpecError("force_distance", to(spec.L),
                        f"the default start has no valid pose for this peg ({why}; {hint})") from None
