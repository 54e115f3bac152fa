"""The planar thesis pipeline (``formulation: thesis``): the thesis's δ model, one wrench
for the whole chosen path (:mod:`planner.planar.thesis.single_wrench`), and its report."""

from __future__ import annotations

import sys
from pathlib import Path

from contacts.units import Display
from planner.output import dump_report, staged_output
from planner.pipelines.types import ExitCode, PlanRequest, Transcript
from planner.report_text import figures_said


def _progress(show: bool):
    if not show:
        return None

    def shown(i, n, what):
        print(f"[{i}/{n}] evaluating path {what}", file=sys.stderr, flush=True)

    return shown


def plan_planar_thesis(spec, request: PlanRequest, say: Transcript,
                       refinement: dict | None = None) -> ExitCode:
    """Plan with the thesis's δ model and write the report into ``request.out``."""
    from planner.planar.thesis.report import build_markdown, build_report
    from planner.planar.thesis.single_wrench import plan_planar

    out = Path(request.out)
    res = plan_planar(spec, progress=_progress(request.progress), refinement=refinement)
    with staged_output(out) as stage:
        figures = []
        if request.figures:
            from planner.planar.thesis.figures import all_figures

            figures = all_figures(res, stage)
        report = build_report(res, figures)
        (stage / "report.yaml").write_text(dump_report(report), encoding="utf-8")
        (stage / "report.md").write_text(build_markdown(report), encoding="utf-8")
    st = report["strategy"]
    if st["exists"]:
        disp = Display.of_spec(spec)
        w = st["steps"][0]["wrench"]
        a = disp.ang_f(w["alpha"], 6 if disp.angle == "rad" else 3)
        path = " -> ".join(report["chosen_path"]["configurations"])
        say(f"strategy: single wrench alpha = {a}, M/F = {w['m_over_f']:.6g} {spec.units} "
            f"along {path}")
    else:
        say("strategy: no single wrench exists (see report.md for why)")
    say(f"report written to {out / 'report.md'} (and report.yaml{figures_said(len(figures))})")
    return ExitCode.OK
