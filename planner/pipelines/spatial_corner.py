"""The 3-D corner-first pipeline (the default for spatial specs without a ``start:``
section): the planner's own start search, the pose-feedback steps, and the verification:
simulated trials (:data:`DEFAULT_VERIFY` unless the request says otherwise) and, when they
fall short, the simulator-guided refinement.

Exit codes: 0 a strategy was planned and inserted in at least
:data:`planner.feasibility.sim.refinement.REQUIRED` of the verification trials, over every
start they drew (or the verification was skipped: ``--no-verify``, or
MuJoCo is not installed; the status says so); **3** the planner has no working strategy
(no start family is valid, or the verification failed even after the simulator-guided
refinement); bad input raises InputError.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

from contacts.units import Display
from planner.feasibility.check.spatial import damping_metric
from planner.output import dump_report, staged_output
from planner.pipelines.types import ExitCode, PlanRequest, Transcript
from planner.report_text import figures_said, rates_sentence
from planner.spatial.corner.starts import pivot_damping_range

NO_WORKING_STRATEGY = 3
# Steps 2-3 of a corner-first plan have no model verdict: without a verification the exit
# code would say nothing about them, so the plan verifies by default (issue 23).
DEFAULT_VERIFY = 20


def default_verify(verify: int | None) -> tuple[int, str]:
    """The trials to verify with (``verify`` None: the default), and why there are none."""
    import importlib.util

    if verify == 0:
        return 0, "--no-verify"
    if verify is not None:
        return verify, ""
    if importlib.util.find_spec("mujoco") is None:
        return 0, ("the sim extra is not installed, so the default verification did not run: "
                   "pip install 'chamferless[sim]' and plan again")
    return DEFAULT_VERIFY, ""


def plain(x):
    """numpy scalars and arrays as YAML-safe Python numbers and lists."""
    import numpy as np

    if isinstance(x, dict):
        return {k: plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return [plain(v) for v in x.tolist()]
    if isinstance(x, np.generic):
        return x.item()
    return x


def _say(request: PlanRequest, msg: str) -> None:
    """A progress message on stderr (never on stdout)."""
    if request.progress:
        print(msg, file=sys.stderr, flush=True)


def no_strategy_report(spec, why: str) -> dict:
    """The report of a 3-D plan that found no start family: it says so, and why."""
    from planner import __version__

    return {"chamferless_version": __version__, "command": "plan", "kind": "spatial",
            "spec": spec.echo(), "status": {"verdict": "no working strategy", "why": why},
            "strategy": {"exists": False, "kind": "pose feedback", "why": why, "steps": []}}


def plan_spatial_corner(spec, request: PlanRequest, say: Transcript, given=None) -> ExitCode:
    """Search the start, plan the pose-feedback steps, verify them (``request.verify``) and
    write the report into ``request.out``.  ``given``: a
    :class:`planner.pipelines.spatial_handoff.GivenStart` the configuration graph handed
    over; the verification then draws its starts around it, not around the corner family's."""
    from planner.spatial.graph.route import Options

    Options.from_spec(spec)  # the planner:, tool: sections are refused here, as on every path
    C = damping_metric(spec)
    cp = _search(spec, C, request)
    out = Path(request.out)
    if cp is None:
        return _no_start(spec, out, say, given)
    report, rc, trials = _corner_report(spec, cp, C, request, given)
    with staged_output(out) as stage:
        if request.figures:
            from planner.feasibility.sim.corner_figures import corner_figures

            report["figures"] = corner_figures(spec, report, cp, trials, stage)
        _write(stage, report, given)
    st = report["status"]
    disp = Display.of_spec(spec)
    say(f"start: {report['initial_condition']['configuration']} ("
        f"{'the pivot family: ' if given is not None else ''}tilt "
        f"{disp.ang(cp.start.tilt, 4)}, corner {cp.start.corner}); pivot margin "
        f"{cp.margin['margin']:.3g} per unit force")
    say(f"status: {st['verdict']}" + (f"; {rates_sentence(st)}" if st["success_rate"] is not None
                                      else ""))
    say(f"report written to {out / 'report.md'} (and report.yaml"
        + figures_said(len(report.get("figures") or [])) + ")")
    return ExitCode(rc)


def _search(spec, C, request: PlanRequest):
    """The corner-first start search (None: no family is valid)."""
    from planner.progress import Progress
    from planner.spatial.corner.strategy import plan_corner

    _say(request, "searching corner-first start families")
    bar = Progress(request.progress)
    try:
        return plan_corner(spec, C, lambda done, n: bar.update("pivot rules of the best families",
                                                                done, n, "families"))
    finally:
        bar.close()


def _corner_report(spec, cp, C, request: PlanRequest, given) -> tuple[dict, int, list]:
    """The report of the plan ``cp`` (verified from ``given`` if given), its exit code and
    the verification's trial records."""
    from planner.pipelines.spatial_handoff import demote_pivot, given_initial_condition
    from planner.spatial.corner.strategy import build_corner_report, status_verdict

    report = build_corner_report(spec, cp, C)
    if given is not None:
        report["initial_condition"] = given_initial_condition(report, given)
        report["graph_search"] = given.graph
    pose = _start_pose(spec, cp, given)
    report["start_coverage"] = _coverage(spec, cp, report["options"]["orientation_uncertainty"],
                                         pose)
    rc = 0
    n, skipped = default_verify(request.verify)
    trials: list = []  # the verification's trial records, for its figure
    if n:
        rc = _verify_corner(spec, cp, report, dataclasses.replace(request, verify=n), trials,
                            pose)
    else:
        report["status"]["not_verified_because"] = skipped
    rule, poses = _final_pivot(spec, cp, report)
    dense = _dense_pivot(spec, cp, report, C, rule)
    if given is not None:
        demote_pivot(report)
    report["status"]["verdict"] = status_verdict(report["status"], rc == 0)
    report["verdicts_side_by_side"] = _side_by_side(spec, cp, report, C, rule, poses, dense)
    report["controller"]["certified_rotational_damping_length"] = pivot_damping_range(
        spec, poses, rule, damping_metric)
    return plain(report), rc, trials


def _start_pose(spec, cp, given) -> tuple:
    """The start (p, R) the trials draw around: the given one, or the corner family's."""
    if given is not None:
        return given.pose
    p, R, _ = cp.start.pose(spec)
    return p, R


def _write(stage: Path, report: dict, given) -> None:
    """report.yaml and report.md into ``stage``, and a given start's graph report beside."""
    from planner.spatial.corner.strategy import corner_markdown

    (stage / "report.yaml").write_text(dump_report(report), encoding="utf-8")
    (stage / "report.md").write_text(corner_markdown(report), encoding="utf-8")
    _write_graph(stage, given)


def _write_graph(stage: Path, given) -> None:
    """The graph pipeline's report of a given start, under ``graph/`` (nothing otherwise)."""
    if given is None:
        return
    from planner.pipelines.spatial_handoff import GRAPH_FOLDER

    (stage / GRAPH_FOLDER).mkdir()
    for name, text in given.files.items():
        (stage / GRAPH_FOLDER / name).write_text(text, encoding="utf-8")


def _no_start(spec, out: Path, say: Transcript, given=None) -> ExitCode:
    """The report of a plan that found no valid start family, and exit 3."""
    none = ("no lean toward a hole corner puts the low corner inside the opening with a "
            "certified pivot")
    why = (f"no corner-first start family is valid for these parts: {none} (give a start: "
           "section, or plan from the thesis's start with --start thesis)" if given is None else
           f"the configuration graph has no exact strategy from the given start "
           f"({given.graph['why']}), and no pose-feedback policy takes over: {none}")
    report = no_strategy_report(spec, why)
    if given is not None:
        report["graph_search"] = given.graph
    with staged_output(out) as stage:
        (stage / "report.yaml").write_text(dump_report(report), encoding="utf-8")
        (stage / "report.md").write_text(
            f"# {spec.name or 'spatial spec'}: no working strategy\n\n{why}.\n", encoding="utf-8")
        _write_graph(stage, given)
    say(f"no working strategy: {why}")
    say(f"report written to {out / 'report.md'} (and report.yaml)")
    return ExitCode.NO_STRATEGY


def _coverage(spec, cp, unc: float, pose: tuple | None = None) -> dict:
    """Which start classes of the box the plan has a step for (geometry only, sampled as
    the trials draw their starts; report.yaml ``start_coverage``)."""
    from planner.feasibility.sim.coverage import spatial_start_coverage
    from planner.feasibility.sim.settings import settings_from_spec

    tilt = settings_from_spec(spec).tilt_uncertainty
    pose = pose if pose is not None else _start_pose(spec, cp, None)
    return spatial_start_coverage(spec, pose, unc if tilt is None else tilt,
                                  "alpha_0" in cp.params)


def _final_pivot(spec, cp, report):
    """The final (possibly refined) pivot rule and the poses it is certified at."""
    from planner.policy.pose import PoseRule
    from planner.spatial.corner.starts import pivot_poses

    par = report["strategy"]["parameters"]
    return (PoseRule(par["alpha_1"], par["m_1"] * spec.scale),
            pivot_poses(spec, cp.start, report["options"]["orientation_uncertainty"]))


def _dense_pivot(spec, cp, report, C, rule) -> dict:
    """The final pivot rule certified densely (:mod:`planner.spatial.corner.dense`, as
    ``check`` does with more tilts); where it is not certified at every tilt, step 1 is
    certified by the mechanics in part only, and the status and the step say so."""
    from planner.spatial.corner.dense import PLAN_TILTS, dense_pivot, pivot_sentence

    par = report["strategy"]["parameters"]
    d = dense_pivot(spec, cp.start, report["options"]["orientation_uncertainty"],
                    par["switch_1"], rule, C, PLAN_TILTS)
    report["pivot_check"] = {"tilts": PLAN_TILTS, "poses": d["states_checked"],
                             "certified": d["certified"], "refuted": d["refuted"],
                             "certified_down_to": d["certified_down_to"],
                             "other_contact_tilts": d["other_contact_tilts"],
                             "first_failure": d["first_failure"], "summary": pivot_sentence(d)}
    from planner.spatial.corner.strategy import demote_step, step_index

    k = step_index(report["strategy"]["steps"], "pivot") + 1  # the report's step number
    if d["certified"] or k not in report["status"]["certified_steps"]:
        return d
    demote_step(report, k, "simulation only (the mechanics refutes it)" if d["refuted"] else
                "mechanics in part (pivot_check), simulation only where another contact is made",
                refuted=d["refuted"])
    return d


def _side_by_side(spec, cp, report, C, rule, poses, dense: dict) -> dict:
    """The pivot's verdict under the exact model beside the thesis's δ test, at the final
    pivot rule."""
    from planner.feasibility.check.thesis_beside import thesis_beside_pivot

    # the pivot's exact margin is already known: the start search's, or the re-certified
    # one of a rule refined by --verify
    refined = (report.get("verification") or {}).get("refined")
    margin = float(refined["pivot_margin"] if refined else cp.margin["margin"])
    from planner.spatial.corner.strategy import step_index

    steps = report["strategy"]["steps"]
    k = step_index(steps, "pivot") + 1
    return {"step": k, "later_steps": list(range(k + 1, len(steps) + 1)),
            "exact": {"model": "damped Coulomb, complementarity mode",
                                 "margin_per_unit_force": margin,
                                 "verdict": _exact_verdict(margin, dense)},
            "thesis": thesis_beside_pivot(spec, poses, rule, C),
            "steps_after": "no model verdict in either formulation: certified only by simulation"}


def _exact_verdict(margin: float, dense: dict) -> str:
    """The pivot's exact-model verdict: the start search's margin and the dense check."""
    if margin <= 0 or dense["refuted"]:
        return "not certified"
    return "certified" if dense["certified"] else \
        "certified in part (pivot_check: another contact is made at some tilts)"


def _verification_summary(final: dict, seed: int, refined: bool, corners: dict | None) -> str:
    """The verification's result in one sentence, with its n and 95 % lower bound."""
    from planner.feasibility.sim.envelope import wilson_lower

    on_corners = "" if corners is None else (
        f"; on the robot envelope's single-factor corners (cycled) {corners['inserted']} of "
        f"{corners['trials']} (95 % lower bound "
        f"{100 * wilson_lower(corners['inserted'], corners['trials']):.0f} %)")
    return (f"{final['inserted']} of {final['trials']} trials inserted at the nominal robot (seed "
            f"{seed}; 95 % lower bound {100 * wilson_lower(final['inserted'], final['trials']):.0f}"
            f" %); from starts in the planned configuration {final['inserted_from_planned_starts']}"
            f" of {final['starts_in_planned_configuration']}{on_corners}"
            f"{'; after simulator-guided refinement, on starts it never saw' if refined else ''}.")


def _rates(spec, start, params, request: PlanRequest, seed: int, accepted, robots,
           trials: list, what: str) -> tuple[dict, dict | None]:
    """The verification's rates at ``seed``: at the nominal robot, and on the envelope's
    corners (``robots``; None when the envelope is one robot)."""
    from planner.feasibility.sim.refinement import rate

    n, w = request.verify, max(1, request.workers)
    nominal = rate(spec, start, params, n, seed, accepted, w, request.progress, what, keep=trials)
    corners = None if robots is None else rate(
        spec, start, params, len(robots), seed, accepted, w, request.progress,
        what + " on the robot envelope's corners", robots=robots)
    if corners is not None:
        corners["robots"] = "trial i on single-factor corner i mod m of the declared envelope"
    return nominal, corners


def _passes(nominal: dict, corners: dict | None) -> bool:
    """Both rates (rate dicts) pass (:func:`planner.feasibility.sim.refinement.passes`)."""
    from planner.feasibility.sim.refinement import passes

    return passes(nominal["success_rate"], None if corners is None else corners["success_rate"])


def _verify_corner(spec, cp, report, request: PlanRequest, trials: list,
                   start: tuple | None = None) -> int:
    """Simulate the strategy at the nominal robot and on the envelope's corners, from
    ``start`` ((p, R), drawn around by the start box; None: the corner family's); refine it
    with the simulator when either falls short."""
    from planner.feasibility.sim.refinement import (
        ACCEPT_SEED,
        CORNER_TRIALS,
        VERIFY_SEED,
        corner_robots,
        refine,
    )

    p, R = start if start is not None else _start_pose(spec, cp, None)
    accepted = report["initial_condition"]["start_contacts_accepted"]
    n = request.verify
    robots = corner_robots(spec, CORNER_TRIALS * n)
    first, first_c = _rates(spec, (p, R), cp.params, request, VERIFY_SEED, accepted, robots,
                            trials, "verifying in simulation")
    ver = {"seed": VERIFY_SEED, "first": first, "first_on_envelope_corners": first_c,
           "refined": None}
    params = cp.params
    final, final_c = first, first_c
    # Decided on every start the uncertainty drew: those outside the planned configuration
    # are starts the strategy must cover too, not ones to excuse (a generated peg accepted on
    # its planned starts inserted in 19 of 30 fresh trials, docs/generated.md).
    # Over an envelope the parameters are always chosen by the refinement: the corner
    # trials are too few to see one bad corner (refinement.CORNER_TRIALS).  A strategy
    # that fails at the nominal robot is refined there first, on the smaller set of
    # starts: over the envelope every candidate of a peg that nothing inserts ran all 80
    # (a generated spec's plan passed 300 s).
    nominal_ok = _passes(first, None)
    if robots is not None or not nominal_ok:
        over = robots is not None and nominal_ok
        _say(request, "choosing the step parameters over the robot envelope with the simulator"
             if over else "verification failed; refining the step parameters with the simulator")
        params, hist = refine(spec, (p, R), cp.params, accepted, max(1, request.workers),
                              request.progress, envelope=over)
        # accepted (or not) on fresh starts: the ones that triggered and guided the
        # refinement would flatter it
        trials.clear()  # the figure shows the trials that accepted (or refused) it
        final, final_c = _rates(spec, (p, R), params, request, ACCEPT_SEED, accepted, robots,
                                trials, "accepting on fresh starts")
        ver["refined"] = {"over": "robot envelope" if over else "nominal robot",
                          "parameters": params, "history": hist, "result": final,
                          "result_on_envelope_corners": final_c, "accepted_on_seed": ACCEPT_SEED}
    _record(spec, cp, report, params, ver, final, final_c, n)
    return 0 if _passes(final, final_c) else NO_WORKING_STRATEGY


def _record(spec, cp, report, params, ver, final, final_c, n: int) -> None:
    """The verified (possibly refined) strategy, its certificates, verification and status
    into the report."""
    from planner.feasibility.sim.refinement import ACCEPT_SEED, VERIFY_SEED
    from planner.spatial.corner.recovery import recovery_section
    from planner.spatial.corner.strategy import certified_lists, display_params, strategy_steps

    refined = ver["refined"] is not None
    cert = {"pivot": "mechanics" + (" (rule refined by simulation: re-certify)" if refined else "")}
    if refined:
        from planner.policy.pose import PoseRule
        from planner.spatial.corner.starts import pivot_margin, pivot_poses

        mg = pivot_margin(spec, pivot_poses(spec, cp.start, report["options"]["orientation_uncertainty"]),
                          PoseRule(params["alpha_1"], params["m_1"]), damping_metric(spec))
        cert["pivot"] = "mechanics" if mg["margin"] > 0 else "simulation only"
        ver["refined"]["pivot_margin"] = float(mg["margin"])
    report["strategy"]["parameters"] = display_params(params, spec.scale)
    report["strategy"]["steps"] = strategy_steps(params, spec, cert)
    report["strategy"]["recovery"] = recovery_section(params, spec, report["strategy"]["steps"])
    if refined:  # the corner search again, under the refined rules
        from planner.spatial.corner.strategy import corner_path

        report["path"] = corner_path(spec, dataclasses.replace(cp, params=params),
                                     damping_metric(spec), min(spec.l, spec.w) / 2)
    mech, sim = certified_lists(report["strategy"]["steps"])
    ver["summary"] = _verification_summary(final, ACCEPT_SEED if refined else VERIFY_SEED, refined,
                                           final_c)
    report["verification"] = ver
    report["status"] = {"verdict": None, "certified_steps": mech, "simulation_only_steps": sim,
                        "success_rate": final["success_rate"],
                        "success_rate_all_starts": final["success_rate"],
                        "success_rate_from_planned_starts": final["success_rate_from_planned_starts"],
                        "trials": n,
                        "inserted": final["inserted"],
                        "starts_in_planned_configuration": final["starts_in_planned_configuration"],
                        "inserted_from_planned_starts": final["inserted_from_planned_starts"],
                        "verified_at_nominal": _passes(final, None),
                        "on_envelope_corners": None if final_c is None else
                        {k: final_c[k] for k in ("trials", "inserted", "success_rate")}}
