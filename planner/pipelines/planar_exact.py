"""The planar exact pipeline (the default for planar specs): the exact damped Coulomb
model's steps, their report, and with ``verify`` the dense check and simulated trials.

Exit codes: 0 a strategy certified over the spec's declared robot envelope was
written; 3 (``NO_CERTIFIED_PATH``) no certified path exists from the start (the
report says which segment no wrench certifies and why), 3 (``ENVELOPE_NOT_MET``)
when the strategy is certified at the nominal robot but not over the declared
envelope (the report's Robot envelope table names the factors and the ranges
it covers), and also 3 with ``verify`` when the strategy failed its simulated
trials (measured rate below ``verify_rate``).  Bad input raises InputError.
"""

from __future__ import annotations

from pathlib import Path

from contacts.units import Display
from planner.feasibility.sim.coverage import start_coverage
from planner.output import dump_report, staged_output
from planner.pipelines.types import CheckRequest, ExitCode, PlanRequest, SimulateRequest, Transcript
from planner.planar.exact.envelope import certified_envelope
from planner.planar.exact.report import build_exact_markdown, build_exact_report
from planner.planar.exact.steps import NO_CERTIFIED_PATH, plan_exact
from planner.report_text import figures_said

VERIFY_FAILED = 3  # as NO_CERTIFIED_PATH: no working strategy
ENVELOPE_NOT_MET = 3  # a strategy, certified at the nominal robot only: not one the spec asks for
MAX_CANDIDATES = 3  # strategies verify measures before it reports that none works


def plan_planar_exact(spec, request: PlanRequest, say: Transcript) -> ExitCode:
    """Plan, write the report into ``request.out`` and (``request.verify``) verify it."""
    if "passive" in spec.extra:
        # validate the linkage section as the thesis formulation does (bad input: exit 2)
        from contacts.linkage import linkage_envelope
        from planner.planar.thesis.passive import passive_params

        pp = passive_params(spec)
        linkage_envelope(pp["l1"], pp["l2"], pp["theta2"], pp["phi"])
    if request.progress:
        import sys

        print("planning with the exact damped-Coulomb model", file=sys.stderr, flush=True)
    from planner.progress import Progress

    bar = Progress(request.progress)
    try:
        plan = plan_exact(spec, progress=lambda done, n: bar.update("segments evaluated", done, n,
                                                                      "segments"),
                          avoid=request.avoid)
    finally:
        bar.close()
    rc = write_plan(spec, plan, request, say)
    if rc == 0 and request.verify:
        rc = verify_with_fallback(spec, plan, request, say)
    if rc == 0 and not envelope_met(Path(request.out)):
        say("exit 3: the strategy is certified at the nominal robot but not over the spec's declared "
            "robot envelope (robot: section); the ranges it covers are above")
        rc = ENVELOPE_NOT_MET
    return ExitCode(rc)


def envelope_met(out: Path) -> bool:
    """Whether the report in ``out`` has its strategy certified over the declared envelope."""
    from planner.feasibility.sim.report_io import load_report

    rob = load_report(str(out)).data.get("robot_envelope") or {}
    return rob.get("covers_declared") is not False


def write_plan(spec, plan, request: PlanRequest, say: Transcript) -> int:
    """The report of ``plan`` written into ``request.out``, and its summary lines."""
    out = Path(request.out)
    covered = ("3", "1") if plan.opts.branch and plan.steps else ("3",)
    coverage = start_coverage(spec, plan.opts, covered=covered)
    with staged_output(out) as stage:
        figures = []
        if plan.steps and request.figures:
            from planner.planar.exact.figures import all_figures

            figures = all_figures(plan, stage)
        robot = certified_envelope(plan) if plan.steps else None
        report = build_exact_report(plan, coverage, figures, robot)
        (stage / "report.yaml").write_text(dump_report(report), encoding="utf-8")
        (stage / "report.md").write_text(build_exact_markdown(report), encoding="utf-8")
    st = report["strategy"]
    if not st["exists"]:
        say(f"strategy: none certified: {st['why']}")
        say(f"report written to {out / 'report.md'} (and report.yaml)")
        return NO_CERTIFIED_PATH
    parts = [_step_text(s, Display.of_spec(spec), spec.units) for s in st["steps"]]
    say(f"strategy: {len(parts)} steps: " + "; then ".join(parts)
        + f" along {' -> '.join(report['chosen_path']['segments'])}")
    say(envelope_line(report.get("robot_envelope")))
    say(f"report written to {out / 'report.md'} (and report.yaml{figures_said(len(figures))})")
    return 0


def envelope_line(rob: dict | None) -> str:
    """One line: over which part of the declared robot envelope the mechanics certifies."""
    if not rob or not rob.get("nominal_certified", False):
        return "robot envelope: not certified at the nominal robot"
    if rob["covers_declared"]:
        return "robot envelope: the mechanics certifies the whole declared envelope"
    short = [f"{k} [{v['certified'][0]:.3g}, {v['certified'][1]:.3g}] of [{v['declared'][0]:.3g}, "
             f"{v['declared'][1]:.3g}]" for k, v in rob["entries"].items()
             if v["certified"] != v["declared"]]
    return ("robot envelope: certified at the nominal robot, not over the declared envelope: "
            + "; ".join(short) + " (report.md 'Robot envelope'; measure with simulate --envelope N)")


def _step_text(s: dict, disp: Display, units: str) -> str:
    """One step of the summary line: its wrench and its switch."""
    w = s["wrench"]
    sw = s["switch_condition"] or {}
    until = (f" until tilt < {disp.ang(sw['tilt_below'], 4)}" if "tilt_below" in sw else
             f" until the low corner is {sw['low_corner_depth']:.4g} {units} below the rim"
             if "low_corner_depth" in sw else
             f" until contact {','.join(sw['contacts'])}"
             + (f" or tilt < {disp.ang(sw['or_tilt_below'], 4)}" if sw.get("or_tilt_below") else "")
             if "contacts" in sw else "")
    gain = f" - {w['tilt_gain']:.4g} {units}/rad x tilt" if w.get("tilt_gain") else ""
    frac = (f" at {w['force_fraction']:g} of the force" if w.get("force_fraction", 1.0) != 1.0 else "")
    return (("(branch) " if s.get("branch") else "")
            + f"alpha = {disp.ang_f(w['alpha'], 6 if disp.angle == 'rad' else 3)}, "
            f"M/F = {w['m_over_f']:.6g} {units}" + gain + frac + until)


def verify_with_fallback(spec, plan, request: PlanRequest, say: Transcript) -> int:
    """``verify`` with fallback: when the chosen strategy does not work, plan the next
    candidate, whose main-step forces differ by at least AVOID_ALPHA in α from every one
    measured before, and verify that; up to MAX_CANDIDATES.  The report written is the
    last candidate's, with every candidate tried and its measured rate."""
    from planner.feasibility.sim.report_io import load_report

    out = Path(request.out)
    tried = []
    while True:
        rc = verify(out, request, say)
        ver = load_report(str(out)).data["verification"]
        main = [st for st in plan.steps if not st.branch]
        tried.append({"candidate": len(tried) + 1,
                      "main_step_alphas": [float(st.alpha) for st in main],
                      "check_verdict": ver["check_verdict"],
                      "measured_success_rate": ver["measured_success_rate"],
                      "verdict": ver["verdict"]})
        if rc == 0 or len(tried) >= MAX_CANDIDATES:
            break
        avoid = tuple(tuple(t["main_step_alphas"][i] for t in tried) for i in range(len(main)))
        nxt = plan_exact(spec, avoid=avoid)
        if nxt.steps is None:
            tried.append({"candidate": len(tried) + 1, "none": nxt.why_none})
            break
        say(f"verify: candidate {len(tried)} does not work; planning candidate {len(tried) + 1}")
        plan = nxt
        write_plan(spec, plan, request, say)
    if rc == 0 and len(tried) > 1:
        # the seed-1 starts chose this candidate among others: accept it on fresh ones
        from planner.feasibility.sim.refinement import ACCEPT_SEED

        say(f"verify: candidate {len(tried)} chosen on the verification starts; measuring it on "
            f"fresh starts (seed {ACCEPT_SEED})")
        rc = verify(out, request, say, ACCEPT_SEED)
    _record_candidates(out, request.verify, tried)
    return rc


def _record_candidates(out: Path, n: int, tried: list[dict]) -> None:
    """The verification section with every candidate measured."""
    from planner.feasibility.sim.report_io import add_to_report, load_report

    rep = load_report(str(out))
    ver = dict(rep.data["verification"])
    ver["candidates"] = tried
    lines = [f"- candidate {t['candidate']}: " + (
        f"main-step α {', '.join(f'{a:.4g}' for a in t['main_step_alphas'])} rad; check "
        f"{t['check_verdict']}; {100 * t['measured_success_rate']:.1f} % inserted: {t['verdict']}"
        if "main_step_alphas" in t else f"none: {t['none']}") for t in tried]
    add_to_report(rep, "verification", ver, "Verification (check + simulated trials)",
                  f"check: {ver['check_verdict']}; measured success "
                  f"{100 * ver['measured_success_rate']:.1f} % over {n} trials (seed {ver['seed']}) "
                  "against the "
                  f"prediction: {ver['predicted']}.  Verdict: **{ver['verdict']}**.\n\n"
                  "Candidates measured (a next one is planned only when the one before does not "
                  "work):\n\n" + "\n".join(lines))


def verify(out: Path, request: PlanRequest, say: Transcript, seed: int | None = None) -> int:
    """``verify``: dense check and N simulated trials of the chosen strategy (on ``seed``,
    default VERIFY_SEED); the measured rate is written beside the prediction
    (``verification`` section)."""
    from planner.feasibility.sim.refinement import VERIFY_SEED
    from planner.feasibility.sim.report_io import add_to_report, load_report

    seed = VERIFY_SEED if seed is None else seed
    from planner.pipelines.check import check
    from planner.pipelines.report_head import refresh_head
    from planner.pipelines.simulate import simulate

    n = request.verify
    check(CheckRequest(str(out)), echo=say)
    # Verified on seed VERIFY_SEED, not the seed 0 of a later `simulate --seed 0`, so that the
    # candidate chosen here is not also the one measured on the same starts.
    simulate(SimulateRequest(str(out), n, seed, request.workers, progress=request.progress), echo=say)
    rep = load_report(str(out))
    cert = rep.data.get("certification", {}).get("verdict")
    row = rep.data["simulation"]["summary"]["planner strategy"]
    rate = row["success_rate"]
    cov = rep.data.get("start_coverage", {}).get("covered_fraction")
    covered = rep.data.get("start_coverage", {}).get("covered_configurations", ["3"])
    section = {"trials": n, "seed": seed, "check_verdict": cert, "measured_success_rate": rate,
               "predicted": "certified for starts in configuration "
                            + " or ".join(covered)
                            + (f" ({100 * cov:.1f} % of the start box)" if cov is not None else ""),
               "measured_in_plan_start": row.get("in_plan_start", {}).get("success_rate"),
               "threshold": request.verify_rate}
    ok = cert == "certified" and rate >= request.verify_rate
    section["verdict"] = "works" if ok else "does not work"
    add_to_report(rep, "verification", section, "Verification (check + simulated trials)",
                  f"check: {cert}; measured success {100 * rate:.1f} % over {n} trials (seed {seed}) "
                  f"against the prediction: {section['predicted']}.  Verdict: **{section['verdict']}**.")
    refresh_head(rep)  # the measured rate in the verdict at the top
    say(f"verify: check {cert}, {100 * rate:.1f} % inserted over {n} trials: {section['verdict']}")
    return 0 if ok else VERIFY_FAILED


__all__ = ["plan_planar_exact", "write_plan", "verify", "verify_with_fallback"]
