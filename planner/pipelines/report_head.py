"""The planner's part of report.md rebuilt after ``check``, ``simulate`` or ``plan --verify``
added a measurement, so that the verdict at the top says what was measured."""

from __future__ import annotations


def head_markdown(data: dict) -> str:
    """report.md's head (everything the planner wrote) for the report ``data``."""
    if data.get("kind") == "planar" and data.get("formulation") == "exact":
        from planner.planar.exact.report import build_exact_markdown

        return build_exact_markdown(data)
    if data.get("kind") == "planar":
        from planner.planar.thesis.report import build_markdown

        return build_markdown(data)
    if (data.get("strategy") or {}).get("kind") == "pose feedback":
        from planner.spatial.corner.strategy import corner_markdown

        return corner_markdown(data)
    from planner.spatial.graph.report import build_markdown as spatial_markdown

    return spatial_markdown(data)


def refresh_head(rep) -> None:
    """Rewrite report.md's head from report.yaml; the added sections stay.  A report
    written before the head carried its ``parts`` (an older chamferless) keeps its head."""
    from planner.feasibility.sim.report_io import rewrite_head

    try:
        md = head_markdown(rep.data)
    except (KeyError, TypeError):
        return
    rewrite_head(rep, md)
