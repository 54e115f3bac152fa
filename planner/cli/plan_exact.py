"""``chamferless plan`` for planar specs with the exact formulation (the default).

Exit codes: 0 a certified strategy was written; 3 (``NO_CERTIFIED_PATH``) no
certified path exists from the start (the report says which segment no
wrench certifies and why), and also 3 with ``--verify N`` when the strategy was
certified but failed its simulated trials (measured rate below the
``--verify-rate`` threshold).  Bad input exits 2 as everywhere.
"""

from __future__ import annotations

import sys
from pathlib import Path

from contacts.units import Display
from planner.feasibility.sim.coverage import start_coverage
from planner.output import dump_yaml, staged_output
from planner.planar.exact_report import build_exact_markdown, build_exact_report
from planner.planar.steps import NO_CERTIFIED_PATH, plan_exact

VERIFY_FAILED = 3  # as NO_CERTIFIED_PATH: no working strategy


def plan_planar_exact(spec, out: Path, args) -> int:
    if "passive" in spec.extra:
        # validate the linkage section as the thesis formulation does (bad input: exit 2)
        from contacts.linkage import linkage_envelope
        from planner.planar.passive import passive_params

        pp = passive_params(spec)
        linkage_envelope(pp["l1"], pp["l2"], pp["theta2"], pp["phi"])
    if not args.quiet:
        print("planning with the exact damped-Coulomb model", file=sys.stderr, flush=True)
    from planner.progress import Progress

    bar = Progress(not getattr(args, "quiet", False))
    try:
        plan = plan_exact(spec, progress=lambda done, n: bar.update("segments evaluated", done, n,
                                                                      "segments"))
    finally:
        bar.close()
    covered = ("3", "1") if plan.opts.branch and plan.steps else ("3",)
    coverage = start_coverage(spec, plan.opts, covered=covered)
    with staged_output(out) as stage:
        figures = []
        if plan.steps and not getattr(args, "no_figures", False):
            from planner.planar.exact_figures import all_figures

            figures = all_figures(plan, stage)
        report = build_exact_report(plan, coverage, figures)
        (stage / "report.yaml").write_text(dump_yaml(report), encoding="utf-8")
        (stage / "report.md").write_text(build_exact_markdown(report), encoding="utf-8")
    st = report["strategy"]
    if not st["exists"]:
        print(f"strategy: none certified: {st['why']}")
        print(f"report written to {out / 'report.md'} (and report.yaml)")
        return NO_CERTIFIED_PATH
    disp = Display.of_spec(spec)
    parts = []
    for s in st["steps"]:
        w = s["wrench"]
        sw = s["switch_condition"] or {}
        until = (f" until tilt < {disp.ang(sw['tilt_below'], 4)}" if "tilt_below" in sw else
                 f" until the low corner is {sw['low_corner_depth']:.4g} {spec.units} below the rim"
                 if "low_corner_depth" in sw else
                 f" until contact {','.join(sw['contacts'])}" if "contacts" in sw else "")
        parts.append(("(branch) " if s.get("branch") else "")
                     + f"alpha = {disp.ang_f(w['alpha'], 6 if disp.angle == 'rad' else 3)}, "
                     f"M/F = {w['m_over_f']:.6g} {spec.units}" + until)
    print(f"strategy: {len(parts)} steps: " + "; then ".join(parts)
          + f" along {' -> '.join(report['chosen_path']['segments'])}")
    print(f"report written to {out / 'report.md'} (and report.yaml, {len(figures)} figures)")
    n = getattr(args, "verify", None)
    if n:
        return verify(out, spec, n, args)
    return 0


def verify(out: Path, spec, n: int, args) -> int:
    """``--verify N``: dense check and N simulated trials of the chosen strategy; the measured
    rate is written beside the prediction (``verification`` section)."""
    from types import SimpleNamespace

    from planner.cli.check import run as run_check
    from planner.cli.report_head import refresh_head
    from planner.cli.simulate import run as run_sim
    from planner.feasibility.sim.report_io import add_to_report, load_report

    run_check(SimpleNamespace(report=str(out), samples=None))
    run_sim(SimpleNamespace(report=str(out), trials=n, seed=0, workers=getattr(args, "workers", 1),
                            quiet=args.quiet))
    rep = load_report(str(out))
    cert = rep.data.get("certification", {}).get("verdict")
    row = rep.data["simulation"]["summary"]["planner strategy"]
    rate = row["success_rate"]
    cov = rep.data.get("start_coverage", {}).get("covered_fraction")
    covered = rep.data.get("start_coverage", {}).get("covered_configurations", ["3"])
    section = {"trials": n, "seed": 0, "check_verdict": cert, "measured_success_rate": rate,
               "predicted": "certified for starts in configuration "
                            + " or ".join(covered)
                            + (f" ({100 * cov:.1f} % of the start box)" if cov is not None else ""),
               "measured_in_plan_start": row.get("in_plan_start", {}).get("success_rate"),
               "threshold": args.verify_rate}
    ok = cert == "certified" and rate >= args.verify_rate
    section["verdict"] = "works" if ok else "does not work"
    add_to_report(rep, "verification", section, "Verification (check + simulated trials)",
                  f"check: {cert}; measured success {100 * rate:.1f} % over {n} trials (seed 0) "
                  f"against the prediction: {section['predicted']}.  Verdict: **{section['verdict']}**.")
    refresh_head(rep)  # the measured rate in the verdict at the top
    print(f"verify: check {cert}, {100 * rate:.1f} % inserted over {n} trials: {section['verdict']}")
    return 0 if ok else VERIFY_FAILED
