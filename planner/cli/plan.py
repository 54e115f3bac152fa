"""``chamferless plan SPEC --out DIR``: plan a strategy and write the report
(:mod:`planner.pipelines.plan` chooses and runs the pipeline)."""

from __future__ import annotations

from contacts.errors import InputError
from contacts.shipped import resolve
from contacts.spec import load_spec
from planner.cli.options import add_quiet_verbose, add_workers, resolve_workers, weight_pairs
from planner.cli.summary import add_format


def register(sub) -> None:
    p = sub.add_parser("plan", help="plan an insertion strategy for a part spec and write a report")
    p.add_argument("spec", nargs="?", help="YAML part spec (see configs/); with --refine-from "
                   "it defaults to the report's own spec")
    p.add_argument("-o", "--out", required=True, help="output directory (created; files replaced)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    add_quiet_verbose(p)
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
    p.add_argument("--graph-only", action="store_true",
                   help="3-D graph pipeline: where the exact model certifies no strategy along "
                        "the configuration graph, stop there (exit 3) instead of handing the "
                        "start to the pose-feedback policy")
    p.add_argument("--verify", type=int, default=None, metavar="N",
                   help="check the strategy and simulate it N times (MuJoCo); 3-D: refine it with "
                        "the simulator if it fails; exit 3 if it still does not work.  Default: "
                        "20 for a 3-D plan of the planner's own start (its re-aim and push only "
                        "simulation certifies), none otherwise")
    p.add_argument("--no-verify", action="store_true",
                   help="3-D: plan without the default verification in simulation (the report "
                        "then says the strategy is not verified)")
    p.add_argument("--verify-rate", type=float, default=0.8,
                   help="planar, with --verify: the measured success rate the strategy must reach")
    add_workers(p, "--verify's trials and refinement")
    p.add_argument("--envelope", type=int, default=None, metavar="M",
                   help="with --verify: also M trials on every corner of the spec's robot "
                        "envelope and M joint draws (simulate --envelope); exit 3 unless it passes")
    p.add_argument("--verify-engine", choices=("mujoco", "both"), default="mujoco",
                   help="with --verify: both also runs the verified strategy in Drake on the same "
                        "starts (simulate --engine both) and exits 3 unless both engines reach "
                        "the required rate (needs the extra 'drake')")
    p.add_argument("--refine-from", metavar="REPORT",
                   help="a simulated report: take its failed trials back as constraints")
    add_format(p)
    p.set_defaults(func=run)


def request_of(args):
    """The argv of ``plan`` as a typed request (the spec loaded, the weights parsed)."""
    from planner.pipelines.types import PlanRequest

    spec = load_spec(resolve(args.spec)) if args.spec is not None else None
    return PlanRequest(spec, args.out, figures=not args.no_figures, progress=not args.quiet,
                       weights=weight_pairs(args.weight), formulation=args.formulation,
                       start=args.start, verify=_verify(args), verify_rate=args.verify_rate,
                       envelope=args.envelope, verify_engine=args.verify_engine,
                       workers=resolve_workers(args.workers),
                       refine_from=args.refine_from, graph_only=args.graph_only)


def _verify(args) -> int | None:
    """``--verify N`` or ``--no-verify`` (0), not both; None for the pipeline's default."""
    if args.no_verify and args.verify is not None:
        raise InputError("--no-verify", True, f"cannot be given with --verify {args.verify}")
    if args.verify is not None and args.verify < 1:
        raise InputError("--verify", args.verify, "must be at least 1 (--no-verify skips it)")
    return 0 if args.no_verify else args.verify


def run(args) -> int:
    from planner.pipelines.plan import plan

    return int(plan(request_of(args), echo=print).exit_code)
