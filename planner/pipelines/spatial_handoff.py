"""The hand-off of a configuration-graph start to the pose-feedback policy.

The graph pipeline plans from one given start (the thesis's Case 1 with ``--start thesis``,
or a spec's ``start:`` section) along the configuration graph.  Where the exact damped
Coulomb model certifies no strategy for that path (thesis-3d: the hold LP holds the peg in
the in-hole two-wall states 7-9 of the thesis's path), a robot that finds its peg there
would have nothing to do.  The hand-off (``spatial_graph.plan_handoff``) gives it the
corner-first pose-feedback policy (:mod:`planner.pipelines.spatial_corner`), planned as
usual, but verified and simulated
from the given start: its pivot rule is a feedback law on the sensed pose, so it applies
from any pose with the peg's low corner inside the opening, and the simulation says
whether it inserts from there.  The graph's report is kept beside it (``graph/``), and the
certificates say what the mechanics certifies: the pivot from its own configuration on,
not the move from the given start into it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

GRAPH_FOLDER = "graph"


@dataclass(frozen=True)
class GivenStart:
    """A start the graph pipeline was given and could not certify a strategy from.

    ``pose`` is (p, R) in the hole frame (m; p the peg frame's origin), as the simulator
    draws its starts around it; ``initial_condition`` the graph report's section, in spec
    units; ``contacts`` the start configuration's contacts (``SE--/TEy0`` ...), the ones the
    trials count as "in the planned configuration"; ``graph`` the summary of the graph
    search that goes into the report; ``files`` the graph report's files, by name under
    :data:`GRAPH_FOLDER`."""

    pose: tuple[np.ndarray, np.ndarray]
    initial_condition: dict
    contacts: tuple[str, ...]
    graph: dict
    files: dict[str, str] = field(default_factory=dict)


def given_start(spec, graph_report: dict) -> GivenStart:
    """The graph report's start as a :class:`GivenStart`."""
    from planner.feasibility.sim.spatial import spatial_start
    from planner.output import dump_report
    from planner.spatial.graph.report import build_markdown

    ic = graph_report["initial_condition"]
    pose, _ = spatial_start({"initial_condition": ic}, spec)
    return GivenStart(pose=pose, initial_condition=ic,
                      contacts=tuple(ic["configuration"].split(",")),
                      graph=graph_summary(graph_report),
                      files={"report.yaml": dump_report(graph_report),
                             "report.md": build_markdown(graph_report)})


def graph_summary(report: dict) -> dict:
    """What the graph search found from the given start, and why it has no strategy."""
    path = report["chosen_path"]
    st = report["strategy"]
    return {"start": report["initial_condition"]["configuration"],
            "thesis": report["initial_condition"].get("thesis"),
            "chosen_path": list(path["configurations"]),
            "thesis_labels": list(path.get("thesis") or []),
            "formulation": st.get("formulation"),
            "exact_steps": [{"segment": s["segment"], "margin": s["margin"]} for s in st["steps"]],
            "complete": bool(st["complete"]),
            "why": report["status"].get("why") or "; ".join(st.get("why_no_single_step") or []),
            "report": f"{GRAPH_FOLDER}/report.yaml"}


def handoff_sentence(given: GivenStart) -> str:
    """The report's ``chosen_by``: whose start this is and why the policy takes it."""
    g = given.graph
    who = f"{g['thesis']}: " if g.get("thesis") else ""
    return (f"the given start ({who}{g['start']}): the configuration graph's exact strategy "
            f"is blocked ({g['why']}); the pose-feedback policy takes over from the sensed "
            f"pose (the graph's report: {g['report']})")


def given_initial_condition(report: dict, given: GivenStart) -> dict:
    """The corner report's ``initial_condition`` for a given start: the given pose and
    contacts (the simulator draws its starts around them), the corner family kept (``check``
    certifies the pivot at it) and its pose as ``pivot_start``."""
    ic = report["initial_condition"]
    return {"configuration": given.initial_condition["configuration"],
            "thesis": given.initial_condition.get("thesis"),
            "start_contacts_accepted": list(given.contacts),
            "chosen_by": handoff_sentence(given),
            "given": True,
            "pose": dict(given.initial_condition["pose"]),
            "contact_parameters": dict(given.initial_condition.get("contact_parameters") or {}),
            "family": ic["family"],
            "offsets_scaled_by": ic.get("offsets_scaled_by"),
            "pivot_start": {"configuration": ic["configuration"], "pose": ic["pose"],
                            "contact_parameter": ic.get("contact_parameter"),
                            "chosen_by": ic["chosen_by"]}}


def demote_pivot(report: dict) -> None:
    """From a given start the pivot's certificate covers its own configuration on, not the
    move into it: a step certified by the mechanics becomes one certified in part, and a
    step certified in part says so too."""
    from planner.spatial.corner.strategy import demote_step, step_index

    st = report["status"]
    k = step_index(report["strategy"]["steps"], "pivot") + 1
    move = "; the move from the given start into the pivot configuration only by simulation"
    if k in st["certified_steps"]:
        demote_step(report, k, "mechanics in part: from the pivot configuration on" + move)
    elif k in (st.get("partly_certified_steps") or []):
        demote_step(report, k, report["strategy"]["steps"][k - 1]["certified_by"] + move)
