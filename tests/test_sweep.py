"""chamferless sweep: the grid, the seeds, and a small sweep on a local Dask
cluster whose table must not depend on the number of workers or on being
killed and resumed (issue 14)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from contacts.errors import InputError
from contacts.spec import load_yaml, spec_from_dict
from planner.sweep import grid

ROOT = Path(__file__).resolve().parent.parent
PLANAR = ROOT / "configs" / "planar-thesis.yaml"
SPATIAL = ROOT / "configs" / "thesis-3d.yaml"
pytest.importorskip("distributed")
pytest.importorskip("pyarrow")


def test_range_includes_stop_and_lists_keep_order():
    assert grid.parse_variation("mu=0.5:0.9:0.2")[1] == (0.5, 0.7, 0.9)
    assert grid.parse_variation("mu=0.9,0.3")[1:3] == ((0.9, 0.3), 0.3)


@pytest.mark.parametrize("text, rule", [
    ("mu", "NAME=START"), ("mu=1:0:0.1", "START <= STOP"), ("mu=0:1:0", "STEP > 0"),
    ("mu=0:1", "three numbers"), ("mu=a,b", "must be a number"), ("mu=nan,1", "finite"),
    ("mu=0:1e6:1e-6", "more than"),
    ("mu=0:1e308:1e-308", "magnitude"), ("mu=1e300", "finite"), ("1x=0,1", "spec field"),
])
def test_bad_variations_are_one_line_errors(text, rule):
    with pytest.raises(InputError) as e:
        grid.resolve(load_yaml(PLANAR), [text])
    assert rule in str(e.value) and "\n" not in str(e.value)


def test_only_numeric_fields_of_the_spec_can_vary():
    raw = load_yaml(PLANAR)
    for bad in ("kind=1,2", "nosuch=1,2", "peg.depth=1,2"):
        with pytest.raises(InputError, match="numeric field"):
            grid.resolve(raw, [bad])
    with pytest.raises(InputError, match="twice"):
        grid.resolve(raw, ["L=1,2", "force_distance=3"])


def test_point_specs_load_and_carry_the_values():
    raw = load_yaml(SPATIAL)
    vs = grid.resolve(raw, ["clearance=0.01,0.02", "L=1.5,2.5", "peg.width=0.9"])
    pts = grid.points(vs)
    assert len(pts) == 4 and pts[1] == {"clearance": 0.01, "L": 2.5, "peg.width": 0.9}
    spec = spec_from_dict(grid.point_spec(raw, vs, pts[1]))
    assert spec.lp - spec.l == pytest.approx(0.01 * 0.0254)
    assert spec.wp - spec.w == pytest.approx(0.01 * 0.0254)
    assert spec.L == pytest.approx(2.5 * 0.0254) and spec.w == pytest.approx(0.9 * 0.0254)
    assert raw["force_distance"] == 2.0  # the base spec is not modified
    assert grid.base_value(raw, vs[0]) == pytest.approx(0.005)
    assert grid.base_value(raw, vs[1]) == 2.0


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**31), st.integers(1, 40))
def test_random_sample_is_a_function_of_the_seed(seed, n):
    vs = grid.resolve(load_yaml(PLANAR), ["mu=0.1:0.9:0.1", "L=1,2,3"])
    a, b = grid.points(vs, n, seed), grid.points(vs, n, seed)
    assert a == b and len(a) == n
    assert all(0.1 <= p["mu"] <= 0.9 and p["L"] in (1, 2, 3) for p in a)


@given(st.integers(0, 10**6), st.integers(0, 10**5))
def test_point_seeds_depend_on_the_point_only(seed, index):
    s = grid.point_seed(seed, index)
    assert s == grid.point_seed(seed, index) and 0 <= s < 2**31
    assert s != grid.point_seed(seed, index + 1) or s != grid.point_seed(seed + 1, index)


ARGS = ["--vary", "mu=0.5,0.7,0.9", "--vary", "clearance=0.005,0.01", "--trials", "2",
        "--samples", "10", "--seed", "3"]


def _sweep(out: Path, *extra: str, **kw) -> subprocess.Popen | subprocess.CompletedProcess:
    argv = [sys.executable, "-m", "planner.cli", "sweep", str(PLANAR), *ARGS, "--out", str(out),
            "--quiet", *extra]
    if kw.get("background"):
        return subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                start_new_session=True)
    return subprocess.run(argv, capture_output=True, text=True, timeout=600)


def _table(out: Path):
    import pandas as pd

    df = pd.read_parquet(out / "table.parquet")
    return df.drop(columns=["plan_s", "check_s", "simulate_s"])


@pytest.fixture(scope="module")
def two_workers(tmp_path_factory):
    out = tmp_path_factory.mktemp("sw") / "two"
    r = _sweep(out, "--workers", "2")
    assert r.returncode == 0, r.stderr
    return out


def test_sweep_writes_table_maps_and_summary(two_workers):
    df = _table(two_workers)
    assert len(df) == 6 and list(df["point"]) == list(range(6))
    assert set(df["status"]) <= {"ok", "no strategy"}
    assert df["planner_rate"].notna().all() and df["push_rate"].between(0, 1).all()
    assert (df["trials"] == 2).all()
    csv = (two_workers / "table.csv").read_text()
    assert "nan" not in csv.lower() and csv.count("\n") == 7
    assert (two_workers / "map_mu_clearance.png").stat().st_size > 10_000
    md = (two_workers / "sweep.md").read_text()
    assert "map_mu_clearance.png" in md and "| 6 |" in md
    assert not two_workers.with_name("two.partial").exists()


def test_one_worker_gives_the_same_table(two_workers, tmp_path):
    r = _sweep(tmp_path / "one", "--workers", "1")
    assert r.returncode == 0, r.stderr
    assert _table(tmp_path / "one").equals(_table(two_workers))


def test_killed_then_resumed_on_one_worker_gives_the_two_worker_table(two_workers, tmp_path):
    # One sweep covers both rules: the points done before the kill ran on 2 workers, the
    # rest on 1 after the resume; the whole table must equal the uninterrupted 2-worker one.
    out = tmp_path / "killed"
    part = tmp_path / "killed.partial"
    p = _sweep(out, "--workers", "2", background=True)
    t0 = time.time()
    try:
        while not (part / "table.parquet").exists() and p.poll() is None and time.time() - t0 < 300:
            time.sleep(0.2)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
        p.wait()
    assert part.exists() and not out.exists(), "the sweep finished before it could be killed"
    done = len(__import__("pandas").read_parquet(part / "table.parquet"))
    assert 1 <= done < 6
    r = _sweep(out, "--workers", "2")
    assert r.returncode == 2 and "--resume" in r.stderr  # no silent restart over a partial sweep
    r = _sweep(out, "--workers", "1", "--resume")
    assert r.returncode == 0, r.stderr
    assert f"{6 - done} run now" in r.stdout
    assert _table(out).equals(_table(two_workers))


def test_resume_refuses_a_different_sweep(two_workers, tmp_path):
    import shutil

    out = tmp_path / "other"
    shutil.copytree(two_workers, out)
    argv = [sys.executable, "-m", "planner.cli", "sweep", str(PLANAR), "--vary", "mu=0.5,0.7",
            "--out", str(out), "--resume", "--trials", "2"]
    r = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "different sweep" in r.stderr and r.stderr.count("\n") == 1


def test_format_json_gives_every_point_of_the_table(two_workers, tmp_path):
    import csv
    import json
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(two_workers, out)  # --resume of a finished sweep: no point is run again
    r = _sweep(out, "--resume", "--format", "json", "--workers", "1")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    with (out / "table.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert doc["command"] == "sweep" and len(doc["points"]) == len(rows) == 6
    assert sum(doc["by_status"].values()) == 6
    for p, row in zip(doc["points"], rows, strict=True):
        assert p["point"] == int(row["point"]) and p["mu"] == float(row["mu"])
        assert p["trials"] == 2 and (p["planner_inserted"] is None or 0 <= p["planner_inserted"] <= 2)


def test_a_long_point_keeps_the_piped_log_alive(monkeypatch):
    """While no point finishes, the sweep says so at least every PIPE_EVERY seconds."""
    import io

    import distributed

    from planner import progress
    from planner.sweep import run

    clock = [0.0]
    monkeypatch.setattr(progress.time, "monotonic", lambda: clock[0])

    class Done:
        key = "chamferless-point-0-0"

        def result(self):
            return {"point": 0}

        def release(self):
            pass

    calls = []

    def wait(pending, timeout, return_when):
        calls.append(timeout)
        clock[0] += timeout
        if len(calls) < 3:  # two silent intervals, then the point is done
            raise TimeoutError
        return set(pending), set()

    monkeypatch.setattr(distributed, "wait", wait)
    stream = io.StringIO()
    bar = progress.Progress(True, stream=stream)
    bar.update("sweep", 0, 1, "points")
    got = []
    run._collect([Done()], got.append, bar)
    lines = stream.getvalue().splitlines()
    assert got == [{"point": 0}] and calls == [progress.PIPE_EVERY] * 3
    assert lines == ["sweep [..............................] 0/1 points",
                     "sweep [..............................] 0/1 points (10 s so far)",
                     "sweep [..............................] 0/1 points (20 s so far)"]


def test_the_local_cluster_starts_no_dashboard_and_no_warning_when_8787_is_taken():
    """distributed hosts its scheduler's HTTP server on 8787 by default and warns in 4 lines on
    stderr when that port is taken (any other Dask user on the machine): ours takes a free port."""
    import socket
    import warnings

    from planner.cluster import dask_client

    held = socket.socket()
    try:
        held.bind(("127.0.0.1", 8787))
        held.listen()
    except OSError:
        pass  # someone else holds it already: the case itself
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            with dask_client(None, 1) as client:
                assert client.submit(sum, [20, 22]).result() == 42
                info = client.scheduler_info()
                assert "bokeh" not in str(info.get("services", {}))
    finally:
        held.close()
