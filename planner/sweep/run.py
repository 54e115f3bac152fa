"""Running a sweep: points -> Dask tasks -> the table, maps and summary.

Folder protocol.  While a sweep runs, its results grow in ``DIR.partial/``
(``sweep.yaml``, ``table.csv``, ``table.parquet``; every row is complete and
each file is replaced atomically, at most every ``FLUSH_S`` seconds and at the
end).  When every point is done the maps and ``sweep.md`` are drawn there and
the folder is swapped in as ``DIR`` whole, so ``DIR`` is never a mix of two
runs.  An interrupted sweep leaves ``DIR.partial/``; the same command with
``--resume`` runs only the points not yet in its table.  Results do not depend
on the number of workers or the order of completion: each point's simulation
seed comes from the sweep's seed and the point's index (``grid.point_seed``).
"""

from __future__ import annotations

import logging
import os
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

from contacts.errors import InputError
from planner import __version__
from planner.output import dump_yaml
from planner.progress import PIPE_EVERY, Progress
from planner.sweep import grid, table
from planner.sweep.point import PointTask, run_point

LOG = logging.getLogger(__name__)

FLUSH_S = 2.0


@dataclass
class SweepOptions:
    spec_path: str
    raw_spec: dict
    vary: list[str]
    out: Path
    trials: int = 20
    samples: int | None = None
    seed: int = 0
    sample: int | None = None
    workers: int | None = None
    scheduler: str | None = None
    resume: bool = False
    quiet: bool = False
    engine: str = "mujoco"  # the trials' engine: mujoco, drake, or both (Drake beside MuJoCo)


def _meta(o: SweepOptions, variations: list[grid.Variation], n: int) -> dict:
    """What defines the sweep's results (compared on ``--resume``); not the workers."""
    return {"chamferless_version": __version__, "spec": o.raw_spec,
            "vary": [{"name": v.name, "field": v.path, "values": list(v.values)} for v in variations],
            "mode": "grid" if o.sample is None else f"random sample of {o.sample}",
            "seed": o.seed, "trials": o.trials, "check_samples": o.samples, "points": n,
            # named only when it is not the default, so that earlier sweeps still resume
            **({} if o.engine == "mujoco" else {"engine": o.engine})}


def _partial(out: Path) -> Path:
    return out.with_name(out.name + ".partial")


def _prepare(o: SweepOptions, meta: dict) -> tuple[Path, list[dict]]:
    import yaml

    part = _partial(o.out)
    if o.out.exists() and not o.out.is_dir():
        raise InputError("--out", str(o.out), "exists and is not a directory")
    if part.exists() and not o.resume:
        raise InputError("--out", str(o.out), f"an interrupted sweep is in {part.name}: give "
                         "--resume to continue it, or remove it")
    if o.resume and not part.exists() and (o.out / "sweep.yaml").is_file():
        shutil.copytree(o.out, part)  # continue from a finished sweep's table
    if part.exists():
        try:
            old = yaml.safe_load((part / "sweep.yaml").read_text(encoding="utf-8"))
        except (OSError, yaml.YAMLError):
            old = None
        if old != meta:
            raise InputError("--resume", str(part), "was made by a different sweep (spec, --vary, "
                             "--seed, --trials, --samples or --sample differ)")
        params = [v["name"] for v in meta["vary"]]
        return part, table.read(part, params)
    part.mkdir(parents=True)
    (part / "sweep.yaml").write_text(dump_yaml(meta), encoding="utf-8")
    return part, []


def run_sweep(o: SweepOptions) -> dict:
    from planner.cluster import validate

    validate(o.scheduler, o.workers)
    variations = grid.resolve(o.raw_spec, o.vary)
    pts = grid.points(variations, o.sample, o.seed)
    params = [v.name for v in variations]
    tasks = [PointTask(i, p, grid.point_spec(o.raw_spec, variations, p), o.trials, o.samples,
                       grid.point_seed(o.seed, i), o.engine) for i, p in enumerate(pts)]
    _check_first_spec(tasks[0].spec)
    meta = _meta(o, variations, len(tasks))
    fresh = not _partial(o.out).exists()
    part, rows = _prepare(o, meta)
    try:
        return _run_points(o, tasks, rows, part, params, variations, meta)
    except (InputError, OSError) as exc:
        # a refused or failed run leaves nothing of its own behind; a sweep that had points
        # done keeps them in DIR.partial for --resume, and says so
        kept = not fresh or bool(_done_rows(part))
        if not kept:
            shutil.rmtree(part, ignore_errors=True)
        if isinstance(exc, InputError):
            raise
        raise InputError("--out", str(o.out), f"cannot be written ({exc.strerror or exc})"
                         + (f"; the points done are kept in {part.name} (--resume)" if kept else "")
                         ) from None


def _done_rows(part: Path) -> bool:
    """Whether DIR.partial holds any point's results."""
    return part.exists() and any(f.name != "sweep.yaml" for f in part.iterdir())


def _run_points(o: SweepOptions, tasks, rows, part: Path, params, variations, meta) -> dict:
    """Run the points not done yet on Dask, then write the table, maps and sweep.md."""
    from planner.cluster import dask_client

    done_ids = {r["point"] for r in rows}
    todo = [t for t in tasks if t.index not in done_ids]
    started = time.perf_counter()
    bar = Progress(not o.quiet)
    label = "sweep" if not rows else f"sweep (resumed: {len(rows)} of {len(tasks)} points done before)"
    try:
        if todo:
            with dask_client(o.scheduler, o.workers) as client:
                # after the scheduler answered: a refusal is then the only line on stderr
                bar.update(label, 0, len(todo), "points")
                futures = [client.submit(run_point, t, key=f"chamferless-point-{t.index}-{o.seed}",
                                         pure=False) for t in todo]
                _collect(futures, _Rows(rows, part, params, bar, label, len(todo),
                                        flushed=started).add, bar)
    finally:
        bar.close()
    df = table.write(part, rows, params)
    base = {v.name: grid.base_value(o.raw_spec, v) for v in variations}
    from planner.sweep.maps import all_maps

    figures = all_maps(df, params, base, o.sample is None, part,
                       str(o.raw_spec.get("name") or Path(o.spec_path).stem),
                       str(o.raw_spec.get("units", "")))
    summary = _summary(df, params)
    (part / "sweep.md").write_text(_markdown(meta, summary, figures, base), encoding="utf-8")
    _swap_in(part, o.out)
    return {"summary": summary, "figures": [f["file"] for f in figures],
            "wall_s": time.perf_counter() - started, "new_points": len(todo)}


def _collect(futures: list, add, bar: Progress) -> None:
    """``add(row)`` for each point as it finishes; while none does, ``bar.tick()`` at least
    every :data:`planner.progress.PIPE_EVERY` s (a point can take minutes: the log must
    not go silent)."""
    from distributed import wait

    pending = set(futures)
    while pending:
        try:
            done, pending = wait(pending, timeout=PIPE_EVERY, return_when="FIRST_COMPLETED")
        except TimeoutError:
            bar.tick()
            continue
        for fut in sorted(done, key=lambda f: f.key):
            add(fut.result())
            fut.release()


@dataclass
class _Rows:
    """The table as points arrive: counted on the bar, flushed to disk every
    :data:`FLUSH_S` s (a kill loses at most that much)."""

    rows: list[dict]
    part: Path
    params: list[str]
    bar: Progress
    label: str
    todo: int
    new: int = 0
    flushed: float = 0.0

    def add(self, row: dict) -> None:
        self.rows.append(row)
        self.new += 1
        _log_point(row, self.params)
        self.bar.update(self.label, self.new, self.todo, "points")
        if time.perf_counter() - self.flushed > FLUSH_S:
            table.write(self.part, self.rows, self.params)
            self.flushed = time.perf_counter()


def _log_point(row: dict, params: list[str]) -> None:
    """``-v``: one line per finished point, with its status and the planner's rate and n."""
    if not LOG.isEnabledFor(logging.INFO):
        return
    where = ", ".join(f"{p} = {row.get(p)}" for p in params)
    rate = row.get("planner_inserted")
    said = f", planner {rate}/{row.get('trials')} inserted" if rate is not None else ""
    LOG.info("point %s (%s): %s%s%s", row.get("point"), where, row.get("status"), said,
             f" ({row['message']})" if row.get("message") else "")


def _check_first_spec(spec: dict) -> None:
    """A typo in --vary that makes every spec invalid is refused before any work."""
    from contacts.errors import SpecError
    from contacts.spec import spec_from_dict

    try:
        spec_from_dict(spec)
    except SpecError as exc:
        raise InputError("--vary", "the first point", f"gives a spec that is refused: {exc}") from None


def _swap_in(part: Path, out: Path) -> None:
    old = None
    if out.exists():
        old = out.with_name(f".{out.name}.old-{os.getpid()}")
        os.replace(out, old)
    os.replace(part, out)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def _summary(df, params: list[str]) -> dict:
    status = df["status"].value_counts().to_dict()
    out = {"points": int(len(df)), "by_status": {str(k): int(v) for k, v in sorted(status.items())}}
    for col in ("planner_rate", "robot_rate", "push_rate"):
        vals = df[col].dropna()
        out[f"mean_{col}"] = float(vals.mean()) if len(vals) else None
    out["rated_points"] = int(df["planner_rate"].notna().sum())
    drake = df["drake_rate"].dropna() if "drake_rate" in df else []
    if len(drake):  # --engine both: Drake's mean over the same points, beside MuJoCo's
        out["mean_drake_rate"] = float(drake.mean())
    cert = df["certified"].dropna()
    out["certified_points"] = int(cert.sum()) if len(cert) else 0
    beat = df.dropna(subset=["planner_rate", "robot_rate", "push_rate"])
    out["points_where_planner_beats_both_baselines"] = int(
        ((beat["planner_rate"] > beat["robot_rate"]) & (beat["planner_rate"] > beat["push_rate"])).sum())
    return out


def _markdown(meta: dict, summary: dict, figures: list[dict], base: dict) -> str:
    lines = ["# Sweep", "",
             f"Spec `{meta['spec'].get('name', '')}`, {meta['points']} points ({meta['mode']}), "
             f"{meta['trials']} simulated trials per point and strategy, seed {meta['seed']}.", "",
             "| varied | values | base spec |", "|---|---|---|"]
    for v in meta["vary"]:
        vals = v["values"]
        shown = ", ".join(f"{x:g}" for x in vals[:8]) + (" ..." if len(vals) > 8 else "")
        b = base.get(v["name"])
        lines.append(f"| {v['name']} (`{v['field']}`) | {shown} | {'—' if b is None else f'{b:g}'} |")

    def pct(x):
        return "—" if x is None else f"{100 * x:.1f} %"

    lines += ["", "| points | by status | certified | mean success: planner | robot wrench | "
              "straight push | planner beats both |", "|---|---|---|---|---|---|---|",
              f"| {summary['points']} | " + ", ".join(f"{k}: {v}" for k, v in
                                                      summary["by_status"].items())
              + f" | {summary['certified_points']} | {pct(summary['mean_planner_rate'])} | "
              f"{pct(summary['mean_robot_rate'])} | {pct(summary['mean_push_rate'])} | "
              f"{summary['points_where_planner_beats_both_baselines']} |", "",
              "Every point's row is in `table.csv` and `table.parquet`.", ""]
    for f in figures:
        lines += [f"![{f['caption']}]({f['file']})", "", f"*{f['caption']}*", ""]
    return "\n".join(lines)
