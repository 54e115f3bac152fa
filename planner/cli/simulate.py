"""``chamferless simulate REPORT --trials N --seed S [--workers K]``: MuJoCo trials
(:mod:`planner.pipelines.simulate`).

Runs the report's strategy and the two baselines (thesis robot wrench,
straight push) from the same N perturbed starts, and adds to the report
folder: ``simulation.yaml`` (every trial), ``simulation.md`` (results
table), ``depth_vs_time.png``, plus a ``simulation`` section in report.yaml
and report.md.  Needs the optional extra ``sim`` (``pip install .[sim]``).
"""

from __future__ import annotations

from planner.cli.options import add_quiet_verbose, add_workers, resolve_workers
from planner.cli.summary import add_format


def register(sub) -> None:
    p = sub.add_parser("simulate", help="physics-simulated trials of a report's strategy (MuJoCo, Drake)")
    p.add_argument("report", help="report folder (or its report.yaml) from 'chamferless plan'")
    p.add_argument("--trials", type=int, default=20, help="number of perturbed trials (default 20)")
    p.add_argument("--seed", type=int, default=0,
                   help="random seed of the perturbed starts (default 0; reported)")
    add_workers(p, "the trials (or the size of --scheduler local)")
    add_quiet_verbose(p, "no progress bar")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT|local",
                   help="run the trials on Dask: an existing scheduler, or 'local' for an embedded "
                        "cluster of --workers processes (needs the extra 'sweep')")
    p.add_argument("--min-rate", type=float, default=None, metavar="R",
                   help="exit 3 when the planner strategy inserts in less than this fraction of "
                        "the trials (default: always exit 0 once the trials ran)")
    p.add_argument("--batch", type=int, default=None,
                   help="with --scheduler: trials per Dask task (default 10)")
    p.add_argument("--envelope", type=int, default=None, metavar="N",
                   help="also run N trials on every single-factor corner of the spec's robot "
                        "envelope (robot: section) and write envelope.md; exit 3 when a row falls "
                        "short of its required rate")
    p.add_argument("--joint", type=int, default=None, metavar="M",
                   help="with --envelope: M trials with every robot factor drawn at random "
                        "(default N)")
    p.add_argument("--engine", choices=("mujoco", "drake", "both"), default="mujoco",
                   help="physics engine: mujoco (default, extra 'sim'), drake (extra 'drake'), or "
                        "both: every strategy in MuJoCo and the planner's in Drake too, on the same "
                        "starts, side by side with the trials they disagree on (--min-rate then "
                        "holds in both)")
    add_format(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from planner.pipelines.simulate import simulate
    from planner.pipelines.types import SimulateRequest

    request = SimulateRequest(args.report, args.trials, args.seed, resolve_workers(args.workers),
                              progress=not args.quiet, scheduler=args.scheduler, batch=args.batch,
                              min_rate=args.min_rate, envelope=args.envelope, joint=args.joint,
                              engine=args.engine)
    return int(simulate(request, echo=print).exit_code)
