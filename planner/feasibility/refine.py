"""``chamferless plan --refine-from REPORT``: take simulated failures back to the planner.

Issue 5, item 5.  A report that ``chamferless simulate`` has run on carries,
under ``simulation.failures_of_planner_strategy.trials``, where each failed
trial of the planner's strategy ended (final contacts, pose, configuration)
and the modelling assumption the failure points at.  This module turns them
into constraints for a new plan:

* planar reports: every failure whose final contact set is a planar
  configuration becomes an extra state ``{configuration, tilt}`` (the final
  tilt clipped to the configuration's tilt range, duplicates within
  ``TILT_TOL`` merged, at most ``MAX_STATES`` spread over the sorted tilts)
  that :func:`planner.planar.thesis.single_wrench.plan_planar` (keyword ``refinement``) adds
  to the discretisation of every candidate path containing that
  configuration, so the region of the new plan must contain the state where
  the simulation failed.  The new report says so under ``refined_from``.
* 3-D reports: the failures are written as refinement data
  (``refinement.yaml`` in the new plan's folder and a ``refinement`` section
  of its report): per failure the final contact set, the configuration id
  when the contacts name a configuration of the 3-D catalogue, the final
  pose as ``simulate`` writes it (force point x, y, z in metres, thesis
  angles tx, ty, tz in radians), the outcome and the assumption.  The 3-D
  planner does not read it in this version; see docs/simulation.md for how
  it is meant to consume it.

A report without a simulation section, or whose spec kind does not match a
given spec, is rejected (exit 2).
"""

from __future__ import annotations

import math
from pathlib import Path

from contacts.errors import InputError

TILT_TOL = 1e-4  # rad: failures closer than this in tilt give one state
MAX_STATES = 25


def load_refinement(report_arg: str, spec=None) -> tuple[object, dict]:
    """(spec to plan, refinement dict) from a simulated report."""
    from planner.feasibility.sim.report_io import load_report

    rep = load_report(report_arg)
    if spec is not None and spec.kind != rep.kind:
        raise InputError("--refine-from", report_arg,
                         f"is a {rep.kind} report; the spec given is {spec.kind}")
    sim = rep.data.get("simulation")
    if not isinstance(sim, dict) or "failures_of_planner_strategy" not in sim:
        raise InputError("--refine-from", report_arg,
                         "has no simulation section: run 'chamferless simulate' on it first")
    fails = sim["failures_of_planner_strategy"].get("trials") or []
    full = rep.path.with_name("simulation.yaml")  # every failure (report.yaml keeps 50)
    if full.exists() and int(sim["failures_of_planner_strategy"].get("count", 0)) > len(fails):
        from planner.feasibility.report_check import read_simulation

        extra = read_simulation(full)
        if isinstance(extra, dict) and isinstance(extra.get("all_failures"), list):
            fails = extra["all_failures"]
    spec = spec if spec is not None else rep.spec
    base = {"source": str(rep.path), "seed": sim.get("seed"), "trials": sim.get("trials"),
            "failures": int(sim["failures_of_planner_strategy"].get("count", len(fails))),
            "by_assumption": dict(sim["failures_of_planner_strategy"].get("by_assumption") or {})}
    if rep.kind == "planar":
        return spec, {**base, "extra_states": planar_states(fails, spec)}
    return spec, {**base, "kind": "spatial", "failed_states": spatial_states(fails)}


def planar_states(fails: list[dict], spec) -> list[dict]:
    from contacts.planar.model import CONFIGS, tilt_range

    by_label: dict[str, list[float]] = {}
    for f in fails:
        label = f.get("configuration")
        tilt = f.get("tilt")
        if label not in CONFIGS or not isinstance(tilt, (int, float)) or not math.isfinite(tilt):
            continue
        lo, hi = tilt_range(label, spec)
        t = min(max(abs(float(tilt)), lo), hi)
        if t <= 0:
            continue
        by_label.setdefault(label, []).append(t)
    out = []
    for label, tilts in sorted(by_label.items()):
        uniq: list[float] = []
        for t in sorted(tilts):
            if not uniq or t - uniq[-1] > TILT_TOL:
                uniq.append(t)
        if len(uniq) > MAX_STATES:
            idx = [round(i * (len(uniq) - 1) / (MAX_STATES - 1)) for i in range(MAX_STATES)]
            uniq = [uniq[i] for i in sorted(set(idx))]
        out += [{"configuration": label, "tilt": t} for t in uniq]
    return out


def spatial_states(fails: list[dict]) -> list[dict]:
    from planner.spatial.graph import catalog, node_id, parse_id

    known = catalog()
    out = []
    for f in fails:
        names = [str(c) for c in f.get("contacts") or []]
        cid = None
        if names:
            try:
                contacts = parse_id(",".join(names))
                if frozenset(contacts) in known:
                    cid = node_id(contacts)
            except (InputError, KeyError, ValueError):
                cid = None
        out.append({"trial": f.get("trial"), "outcome": f.get("outcome"), "contacts": names,
                    "configuration": cid, "final_pose": f.get("final_pose"),
                    "assumption": f.get("assumption")})
    return out


def record_spatial(out_dir: Path, refinement: dict) -> None:
    """Write the 3-D refinement data into a new plan's folder (atomically)."""
    from planner.feasibility.sim.report_io import add_to_report, load_report, write_atomic
    from planner.output import dump_yaml, updated_folder

    with updated_folder(out_dir, "--out") as stage:
        rep = load_report(str(stage))
        data = {k: v for k, v in refinement.items()}
        data["consumed_by_planner"] = False
        data["note"] = ("recorded for the 3-D planner, which does not read it in this version: "
                        "the plan above is unchanged by it (docs/simulation.md, refine-from)")
        write_atomic(rep.path.with_name("refinement.yaml"), dump_yaml(data))
        n = len(data.get("failed_states", []))
        known = sum(1 for s in data.get("failed_states", []) if s.get("configuration"))
        md = (f"Refinement data from {data['source']} (seed {data.get('seed')}, {data.get('trials')} "
              f"trials): {n} failed trial(s) of the planner's strategy, {known} ending in a named "
              f"configuration; by assumption: {data.get('by_assumption')}.  Written to "
              "refinement.yaml.  **Not consumed by the 3-D planner in this version** — this plan "
              "does not depend on it.\n")
        add_to_report(rep, "refinement", data, "Refinement from simulated failures", md)
