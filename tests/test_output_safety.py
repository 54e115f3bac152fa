"""Output folders replaced whole; signals, locks, unwritable targets, file modes, pipes."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from planner import output
from planner.cli import main

ROOT = Path(__file__).resolve().parent.parent
SPEC = str(ROOT / "tests" / "corpus" / "specs" / "planar_ok.yaml")


def _plan(out: Path, *extra: str) -> int:
    return main(["plan", SPEC, "--out", str(out), "--quiet", "--no-figures", *extra])


def test_replan_replaces_the_folder_whole(tmp_path):
    out = tmp_path / "out"
    out.mkdir(mode=0o750)
    for n in ("report.yaml", "simulation.yaml", "certification.yaml", "state_07.png"):
        (out / n).write_text("an earlier run\n")
    assert _plan(out) == 0
    assert sorted(p.name for p in out.iterdir()) == ["report.md", "report.yaml"]
    assert (out.stat().st_mode & 0o777) == 0o750
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


def test_a_failure_while_swapping_keeps_the_old_folder(tmp_path, monkeypatch, capsys):
    out = tmp_path / "out"
    assert _plan(out) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    (out / "report.yaml").write_text("old\n")
    before["report.yaml"] = b"old\n"
    monkeypatch.setattr(output, "_exchange", lambda a, b: False)
    real = os.rename
    calls = []

    def flaky(a, b):
        calls.append((a, b))
        if len(calls) == 2:  # the stage into place
            raise OSError(28, "No space left on device")
        return real(a, b)

    monkeypatch.setattr(os, "rename", flaky)
    assert _plan(out) == 2
    err = capsys.readouterr().err
    assert err.startswith("chamferless: error: --out:") and "No space left" in err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


def test_unwritable_target_is_a_clean_exit_2(tmp_path, monkeypatch, capsys):
    def denied(*a, **k):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(output.tempfile, "mkdtemp", denied)
    assert _plan(tmp_path / "out") == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("chamferless: error: --out:") and "Permission denied" in err
    assert len(err.splitlines()) == 1


def test_a_concurrent_run_into_the_same_folder_is_refused(tmp_path, capsys):
    import fcntl

    out = tmp_path / "out"
    lock = tmp_path / ".out.lock"
    fd = os.open(lock, os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX)
    try:
        assert _plan(out) == 2
        assert "another chamferless run is writing" in capsys.readouterr().err
        assert not out.exists()
    finally:
        os.close(fd)
    assert _plan(out) == 0  # a stale lock file (no holder) does not block
    assert not lock.exists()


def test_check_keeps_file_modes(tmp_path):
    out = tmp_path / "out"
    assert _plan(out) == 0
    os.chmod(out / "report.yaml", 0o640)
    os.chmod(out / "report.md", 0o604)
    assert main(["check", str(out), "--samples", "10"]) in (0, 3)  # 3: not certified
    assert (out / "report.yaml").stat().st_mode & 0o777 == 0o640
    assert (out / "report.md").stat().st_mode & 0o777 == 0o604
    assert (out / "certification.yaml").stat().st_mode & 0o777 == 0o666 & ~_umask()


def _umask() -> int:
    um = os.umask(0)
    os.umask(um)
    return um


def test_dump_yaml_refuses_non_finite_numbers_naming_the_path():
    import numpy as np

    with pytest.raises(output.NonFiniteError) as exc:
        output.dump_yaml({"strategy": {"steps": [{"wrench": {"alpha": 0.1}},
                                                 {"wrench": {"alpha": np.float64("nan")}}]}})
    assert str(exc.value).startswith("report.strategy.steps[1].wrench.alpha: nan:")
    with pytest.raises(output.NonFiniteError, match="^report.cost: inf"):
        output.dump_yaml({"cost": float("inf")})


def _spawn(*args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", "import sys; from planner.cli import main; "
                             "sys.exit(main(sys.argv[1:]))", *args], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_signal_during_plan_cleans_the_staging_folder(tmp_path, sig):
    out = tmp_path / "out"
    (out).mkdir()
    (out / "report.yaml").write_text("the previous run\n")
    # the thesis formulation with its five figures stays in the staging folder long enough
    proc = _spawn("plan", SPEC, "--out", str(out), "--quiet", "--formulation", "thesis")
    deadline = time.time() + 60
    while time.time() < deadline and not any(p.name.startswith(".out.staging-")
                                             for p in tmp_path.iterdir()):
        time.sleep(0.02)
    assert any(p.name.startswith(".out.staging-") for p in tmp_path.iterdir()), "no staging seen"
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    if proc.returncode == 0:  # finished before the signal landed: nothing to test
        pytest.skip("the run finished before the signal")
    assert proc.returncode == 128 + sig, (proc.returncode, err)
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    assert (out / "report.yaml").read_text() == "the previous run\n"


@pytest.mark.parametrize("fmt", ["table", "json", "csv"])
def test_closed_pipe_is_exit_141_even_for_a_large_output(fmt):
    # 2.7 MB of catalogue into a reader that leaves after 10 bytes: one write larger than
    # the pipe used to lose its EPIPE and exit 0 (issue 22, item 13)
    cmd = (f"{sys.executable} -c 'import sys; from planner.cli import main; "
           "sys.exit(main(sys.argv[1:]))' enumerate --dim 3 --catalogue planner "
           f"--format {fmt} | head -c 10 >/dev/null; exit ${{PIPESTATUS[0]}}")
    proc = subprocess.run(["bash", "-c", cmd], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.stderr == "", proc.stderr
    assert proc.returncode == 141
