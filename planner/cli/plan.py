"""``chamferless plan SPEC --out DIR``: plan a strategy and write the report."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from contacts.errors import InputError
from contacts.shipped import resolve
from contacts.spec import load_spec
from planner.cli.options import weights
from planner.cli.summary import add_format
from planner.output import dump_yaml, out_path, staged_output


def register(sub) -> None:
    p = sub.add_parser("plan", help="plan an insertion strategy for a part spec and write a report")
    p.add_argument("spec", nargs="?", help="YAML part spec (see configs/); with --refine-from "
                   "it defaults to the report's own spec")
    p.add_argument("-o", "--out", required=True, help="output directory (created; files replaced)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--weight", action="append", metavar="NAME=VALUE",
                   help="3-D only: override a heuristic weight (step, dof, corner, move, break, margin); "
                        "rejected for planar specs")
    p.add_argument("--formulation", choices=("exact", "thesis", "lp"),
                   help="planar: exact damped-Coulomb model (default) or the thesis's delta model "
                        "(reproduces the thesis's figures); 3-D graph pipeline (--start thesis): "
                        "exact damped-Coulomb regions (default), the thesis's delta model, or it "
                        "with the stricter LP")
    p.add_argument("--start", choices=("choose", "thesis"), default=None,
                   help="3-D only: 'choose' (default without a start: section) searches the "
                        "corner-first start families; 'thesis' plans from the thesis's Case 1")
    p.add_argument("--verify", type=int, default=None, metavar="N",
                   help="check the strategy and simulate it N times (MuJoCo); 3-D: refine it with "
                        "the simulator if it fails; exit 3 if it still does not work")
    p.add_argument("--verify-rate", type=float, default=0.8,
                   help="planar, with --verify: the measured success rate the strategy must reach")
    p.add_argument("--workers", type=int, default=1, help="worker processes for --verify")
    p.add_argument("--refine-from", metavar="REPORT",
                   help="a simulated report: take its failed trials back as constraints")
    add_format(p)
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
    spec = load_spec(resolve(args.spec)) if args.spec is not None else None
    if getattr(args, "refine_from", None):
        from planner.feasibility.refine import load_refinement

        spec, refinement = load_refinement(args.refine_from, spec)
    out_path(args.out)
    out = Path(args.out)
    if getattr(args, "verify", None) is not None and not 1 <= args.verify <= 10000:
        raise InputError("--verify", args.verify, "must be an integer in 1..10000")
    rate = getattr(args, "verify_rate", 0.8)
    if not (isinstance(rate, float) and math.isfinite(rate) and 0.0 <= rate <= 1.0):
        raise InputError("--verify-rate", rate, "must be a success rate from 0 to 1")
    if spec.kind == "planar":
        if getattr(args, "weight", None):
            raise InputError("--weight", args.weight, "applies to spatial specs only")
        if getattr(args, "start", None):
            raise InputError("--start", args.start, "applies to spatial specs only")
        # --refine-from feeds failed states back into the thesis's discrete states: it implies
        # the thesis formulation unless another is asked for.
        form = getattr(args, "formulation", None) or ("thesis" if refinement is not None else "exact")
        if form == "lp":
            raise InputError("--formulation", form, "planar specs take exact or thesis")
        if form == "exact":
            if refinement is not None:
                raise InputError("--refine-from", args.refine_from,
                                 "applies to --formulation thesis for planar specs")
            from planner.cli.plan_exact import plan_planar_exact

            return plan_planar_exact(spec, out, args)
        return _plan_planar(spec, out, args, refinement)
    if getattr(args, "weight", None):
        from planner.spatial.heuristics import DEFAULT_WEIGHTS

        weights(args.weight, tuple(DEFAULT_WEIGHTS))  # refused here, before any planning
    if getattr(args, "start", None) != "thesis" and "start" not in spec.extra:
        if getattr(args, "formulation", None):
            raise InputError("--formulation", args.formulation,
                             "applies to the 3-D graph pipeline (--start thesis or a start: "
                             "section); the corner-first start is certified by its own pivot "
                             "model")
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
        from contacts.units import Display

        disp = Display.of_spec(spec)
        w = st["steps"][0]["wrench"]
        a = disp.ang_f(w["alpha"], 6 if disp.angle == "rad" else 3)
        path = " -> ".join(report["chosen_path"]["configurations"])
        print(f"strategy: single wrench alpha = {a}, M/F = {w['m_over_f']:.6g} {spec.units} "
              f"along {path}")
    else:
        print("strategy: no single wrench exists (see report.md for why)")
    print(f"report written to {out / 'report.md'} (and report.yaml, {len(figures)} figures)")
    return 0
