"""``chamferless sweep SPEC --vary NAME=START:STOP:STEP ... --out DIR``: plan, check
and simulate at every point of a parameter grid (or a seeded random sample), on
Dask: an embedded local cluster by default, an existing one with
``--scheduler tcp://HOST:PORT``.  Writes ``table.csv``/``table.parquet`` (one row
per point), success-rate maps, ``sweep.md`` and ``sweep.yaml``.  Needs the
optional extra ``sweep``."""

from __future__ import annotations

from pathlib import Path

from contacts.errors import InputError
from contacts.shipped import resolve
from contacts.spec import load_yaml
from planner.cli.options import add_quiet_verbose, add_workers, resolve_workers
from planner.cli.summary import add_format


def register(sub) -> None:
    p = sub.add_parser("sweep", help="plan, check and simulate over a parameter grid (Dask)")
    p.add_argument("spec", help="YAML part spec (planar or spatial)")
    p.add_argument("--vary", action="append", required=True, metavar="NAME=START:STOP:STEP",
                   help="a numeric spec field (mu, force_distance, peg.width, ...; aliases L, eps, "
                        "clearance) over START..STOP (included) or a list V1,V2,...; repeat for a grid")
    p.add_argument("-o", "--out", required=True, help="output directory (replaced whole when done)")
    p.add_argument("--trials", type=int, default=20,
                   help="simulated trials per point and strategy (default 20; 0: none)")
    p.add_argument("--samples", type=int, default=None, help="check's states per segment")
    p.add_argument("--seed", type=int, default=0, help="seed of the trials and of --sample")
    p.add_argument("--sample", type=int, default=None, metavar="N",
                   help="N seeded random points instead of the grid")
    add_workers(p, "the local Dask cluster")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                   help="run on an existing Dask scheduler instead of a local cluster")
    p.add_argument("--resume", action="store_true", help="continue an interrupted sweep")
    p.add_argument("--engine", choices=("mujoco", "drake", "both"), default="mujoco",
                   help="the trials' physics engine (simulate --engine); both: the columns "
                        "drake_inserted and drake_rate give Drake's count of the planner's "
                        "strategy on the same starts")
    add_quiet_verbose(p, "no progress line")
    add_format(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from planner.sweep.run import SweepOptions, run_sweep

    if not 0 <= args.trials <= 100000:
        raise InputError("--trials", args.trials, "must be an integer in 0..100000")
    if args.samples is not None and not 10 <= args.samples <= 100000:
        raise InputError("--samples", args.samples, "must be an integer in 10..100000")
    if args.seed < 0:
        raise InputError("--seed", args.seed, "must be >= 0")
    if args.workers is not None and args.scheduler is not None:
        raise InputError("--workers", args.workers, "sizes the local cluster; not with --scheduler")
    if not args.out:
        raise InputError("--out", args.out, "must be a directory name")
    workers = None if args.scheduler is not None else resolve_workers(args.workers)
    if args.trials:
        from planner.feasibility.sim.engines import EngineChoice

        EngineChoice(args.engine).require()  # refused here, not once per point
    raw = load_yaml(resolve(args.spec))
    res = run_sweep(SweepOptions(args.spec, raw, args.vary, Path(args.out), args.trials, args.samples,
                                 args.seed, args.sample, workers, args.scheduler, args.resume,
                                 args.quiet, args.engine))
    s = res["summary"]
    print(f"sweep: {s['points']} points (" + ", ".join(f"{k}: {v}" for k, v in s["by_status"].items())
          + f"), {res['new_points']} run now in {res['wall_s']:.1f} s")
    if s["mean_planner_rate"] is not None:
        print(f"mean success rate over {s['rated_points']} points of {args.trials} trials each: "
              f"planner {100 * s['mean_planner_rate']:.1f} %, robot wrench "
              f"{100 * (s['mean_robot_rate'] or 0):.1f} %, straight push "
              f"{100 * (s['mean_push_rate'] or 0):.1f} %"
              + (f"; planner in Drake {100 * s['mean_drake_rate']:.1f} %" if "mean_drake_rate" in s else ""))
    print(f"table written to {Path(args.out) / 'table.csv'} (and table.parquet, sweep.md, "
          f"{len(res['figures'])} map{'' if len(res['figures']) == 1 else 's'})")
    return 0
