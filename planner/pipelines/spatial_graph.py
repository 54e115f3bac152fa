"""The 3-D configuration-graph pipeline (``start: thesis`` or a spec's ``start:``
section): the k-best search from the start, states and error cones, and the wrenches of
the exact damped Coulomb model (default) or of the thesis's δ model
(:mod:`planner.spatial.graph.route`), the report, and with ``verify`` simulated trials."""

from __future__ import annotations

from pathlib import Path

from planner.output import dump_report, staged_output
from planner.pipelines.types import ExitCode, PlanRequest, Transcript
from planner.progress import Progress
from planner.report_text import figures_said


def plan_spatial_graph(spec, request: PlanRequest, say: Transcript) -> ExitCode:
    """Plan along the configuration graph and write the report into ``request.out``.

    3: no complete strategy along the chosen path (the report says where it breaks); in
    the exact formulation this is "nothing certified", as for the planar pipeline, and the
    start is handed to the pose-feedback policy (:mod:`planner.pipelines.spatial_handoff`)
    unless ``request.graph_only``.  With ``request.verify`` a graph strategy is simulated."""
    from planner.spatial.graph.report import build_markdown, build_report
    from planner.spatial.graph.route import Options, plan

    overrides: dict = {}
    if request.weights:
        overrides["weights"] = dict(request.weights)
    if request.formulation:
        overrides["formulation"] = str(request.formulation)
    opts = Options.from_spec(spec, overrides)
    bar = Progress(request.progress)
    try:
        builder, res, plans, start = plan(spec, opts, bar)
    finally:
        bar.close()
    out = Path(request.out)
    bar.phase("writing the report (with the sensitivities of every path)")
    report = build_report(spec, opts, builder, res, plans, start)
    if _hands_off(opts, request) and not _certified(report):
        _summary(report, opts, out, 0, say, written=False)
        return plan_handoff(spec, request, say, report)
    with staged_output(out) as stage:
        figures = []
        if request.figures:
            bar.phase("drawing the figures")
            figures = _figures(plans, spec, opts, stage)
            report["figures"] = figures  # the report lists them; nothing else depends on them
        (stage / "report.yaml").write_text(dump_report(report), encoding="utf-8")
        (stage / "report.md").write_text(build_markdown(report), encoding="utf-8")
    _summary(report, opts, out, len(figures), say)
    code = ExitCode.OK if _certified(report) else ExitCode.NO_STRATEGY
    if code == ExitCode.OK and request.verify:
        code = verify_graph(request, say)
    return code


def plan_handoff(spec, request: PlanRequest, say: Transcript, graph_report: dict) -> ExitCode:
    """The pose-feedback policy, verified from the graph report's start
    (:mod:`planner.pipelines.spatial_handoff`)."""
    from planner.pipelines.spatial_corner import plan_spatial_corner
    from planner.pipelines.spatial_handoff import given_start

    given = given_start(spec, graph_report)
    say("handing the start to the pose-feedback policy (corner-first pivot, re-aim, push), "
        "verified from the given start; --graph-only stops at the graph's strategy")
    return plan_spatial_corner(spec, request, say, given=given)


def _certified(report: dict) -> bool:
    """The graph report's verdict: a complete strategy (certified, in the exact model)."""
    return bool(report["status"].get("certified", report["strategy"]["complete"]))


def _hands_off(opts, request: PlanRequest) -> bool:
    """Whether a graph plan without an exact strategy hands the start to the pose-feedback
    policy: in the exact formulation (the thesis's δ strategy is reported as planned), unless
    the request asks for the graph's own strategy only or refines a graph report."""
    return opts.formulation == "exact" and not request.graph_only and request.refine_from is None


def _figures(plans, spec, opts, stage: Path) -> list:
    """The report's figures, drawn into the staging folder."""
    from planner.spatial.graph.figures import all_figures
    from planner.spatial.graph.report import chosen_plan
    from planner.spatial.thesis.strategy import alpha_beta_grid

    A, B = alpha_beta_grid(opts.grid)
    return all_figures(plans, chosen_plan(plans), spec, A, B, stage)


def _summary(report: dict, opts, out: Path, n_figures: int, say: Transcript,
             written: bool = True) -> None:
    """The chosen path, the strategy and (``written``) where the report went."""
    st = report["strategy"]
    say(f"chosen path: {' -> '.join(report['chosen_path']['configurations'])}")
    if not st["complete"] and opts.formulation == "exact":
        say("no exact strategy: the damped Coulomb model (the one `chamferless check` tests "
            "with) certifies no wrench for the whole path; " + "; ".join(
                st["why_no_single_step"][-1:] or ["no reason recorded"]))
    say(f"single-step strategy: {'yes' if st['single_step_exists'] else 'no'}; "
        f"{len(st['steps'])} step{'' if len(st['steps']) == 1 else 's'}, "
        f"{'complete' if st['complete'] else 'not complete'}")
    if written:
        say(f"report written to {out / 'report.md'} (and report.yaml{figures_said(n_figures)})")


def verify_graph(request: PlanRequest, say: Transcript) -> ExitCode:
    """``verify`` on a graph-pipeline report: simulate it and report the rate at the top."""
    from planner.feasibility.sim.refinement import REQUIRED, VERIFY_SEED
    from planner.feasibility.sim.report_io import add_to_report, load_report
    from planner.pipelines.report_head import refresh_head
    from planner.pipelines.simulate import simulate_report

    rep = load_report(str(request.out))
    section, md, _files = simulate_report(rep, request.verify, VERIFY_SEED, max(1, request.workers),
                                          progress=False)
    row = section["summary"]["planner strategy"]
    ok = row["success_rate"] >= REQUIRED
    status = {"verdict": ("works only by simulation" if ok else
                          "not at all: no working strategy (the thesis-formulation strategy does "
                          "not insert in simulation)"),
              "success_rate": row["success_rate"], "trials": request.verify}
    add_to_report(rep, "status", status, "Status", f"**{status['verdict']}**; measured success "
                  f"rate {100 * row['success_rate']:.0f} % of {request.verify} trials.\n\n" + md)
    refresh_head(rep)  # the measured rate beside the verdict
    say(f"status: {status['verdict']}; success rate {100 * row['success_rate']:.0f} %")
    return ExitCode.OK if ok else ExitCode.NO_STRATEGY
