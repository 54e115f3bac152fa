"""``chamferless check REPORT``: dense quasi-static certification of a strategy
(:mod:`planner.pipelines.check`).

Exit code 0 when every segment is certified, 3 when not (the verdict is in the
report either way), 2 for bad input.  A pose-feedback (3-D corner-first) strategy:
0 when its pivot is not refuted by the mechanics and its verification in simulation
passed, 3 otherwise (:mod:`planner.feasibility.check.pose`).
"""

from __future__ import annotations

from planner.cli.options import add_quiet_verbose
from planner.cli.summary import add_format


def register(sub) -> None:
    p = sub.add_parser("check", help="densely certify a report's strategy (quasi-static)")
    p.add_argument("report", help="report folder (or its report.yaml) from 'chamferless plan'")
    p.add_argument("--samples", type=int, default=None,
                   help="states per path segment (default 400 planar, 100 3-D)")
    add_quiet_verbose(p, "print the verdict line only")
    add_format(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from planner.pipelines.check import check
    from planner.pipelines.types import CheckRequest

    request = CheckRequest(args.report, args.samples, progress=not args.quiet,
                           verbose=not args.quiet)
    return int(check(request, echo=print).exit_code)
