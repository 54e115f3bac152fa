"""``chamferless plan SPEC --out DIR``: plan a strategy and write the report."""

from __future__ import annotations

import sys
from pathlib import Path

from contacts.errors import InputError
from contacts.spec import load_spec
from planner.output import dump_yaml, staged_output


def register(sub) -> None:
    p = sub.add_parser("plan", help="plan an insertion strategy for a part spec and write a report")
    p.add_argument("spec", nargs="?", help="YAML part spec (see configs/); with --refine-from "
                   "it defaults to the report's own spec")
    p.add_argument("--out", required=True, help="output directory (created; files replaced)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--weight", action="append", metavar="NAME=VALUE",
                   help="3-D only: override a heuristic weight (step, dof, corner, move, break); "
                        "rejected for planar specs")
    p.add_argument("--formulation", choices=("thesis", "lp"),
                   help="3-D only: sliding model, the thesis's (default) or the stricter LP")
    p.add_argument("--start", choices=("choose", "thesis"), default=None,
                   help="3-D only: 'choose' (default without a start: section) searches the "
                        "corner-first start families; 'thesis' plans from the thesis's Case 1")
    p.add_argument("--verify", type=int, default=0, metavar="N",
                   help="3-D only: simulate the chosen strategy N times (MuJoCo); refine it with "
                        "the simulator if it fails; exit 3 if it still does not work")
    p.add_argument("--workers", type=int, default=1, help="worker processes for --verify")
    p.add_argument("--refine-from", metavar="REPORT",
                   help="a simulated report: take its failed trials back as constraints")
    p.set_defaults(func=run)


def _progress(quiet: bool):
    if quiet:
        return None

    def show(i, n, what):
        print(f"[{i}/{n}] evaluating path {what}", file=sys.stderr, flush=True)

    return show


def run(args) -> int:
    refinement = None
    if args.spec is None and not getattr(args, "refine_from", None):
        raise InputError("spec", None, "is required (or give --refine-from REPORT)")
    spec = load_spec(args.spec) if args.spec is not None else None
    if getattr(args, "refine_from", None):
        from planner.feasibility.refine import load_refinement

        spec, refinement = load_refinement(args.refine_from, spec)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError("--out", str(out), "exists and is not a directory")
    if spec.kind == "planar":
        for opt in ("weight", "formulation"):
            if getattr(args, opt, None):
                raise InputError(f"--{opt}", getattr(args, opt), "applies to spatial specs only")
        return _plan_planar(spec, out, args, refinement)
    if getattr(args, "verify", 0) and not 1 <= args.verify <= 10000:
        raise InputError("--verify", args.verify, "must be an integer in 1..10000")
    if getattr(args, "start", None) != "thesis" and "start" not in spec.extra:
        from planner.cli.plan_corner import run_corner

        return run_corner(spec, out, args)
    from planner.spatial.plan import run as run_spatial

    rc = run_spatial(spec, out, args)
    if rc == 0 and getattr(args, "verify", 0):
        from planner.cli.plan_corner import verify_thesis

        rc = verify_thesis(out, args)
    if rc == 0 and refinement is not None:
        from planner.feasibility.refine import record_spatial

        record_spatial(out, refinement)
    return rc


def _plan_planar(spec, out: Path, args, refinement=None) -> int:
    from planner.planar.plan import plan_planar
    from planner.planar.report import build_markdown, build_report

    res = plan_planar(spec, progress=_progress(args.quiet), refinement=refinement)
    with staged_output(out) as stage:
        figures = []
        if not args.no_figures:
            from planner.planar.figures import all_figures

            figures = all_figures(res, stage)
        report = build_report(res, figures)
        (stage / "report.yaml").write_text(dump_yaml(report), encoding="utf-8")
        (stage / "report.md").write_text(build_markdown(report), encoding="utf-8")
    st = report["strategy"]
    if st["exists"]:
        w = st["steps"][0]["wrench"]
        print(f"strategy: single wrench alpha = {w['alpha']:.6f} rad, M/F = {w['m_over_f']:.6g} "
              f"{spec.units} along {' -> '.join(report['chosen_path']['configurations'])}")
    else:
        print("strategy: no single wrench exists (see report.md for why)")
    print(f"report written to {out / 'report.md'} (and report.yaml, {len(figures)} figures)")
    return 0
