"""Hard input, round 3 (issue 22): each reproducer gives exit 2 and one line naming the field."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from contacts.errors import InputError
from planner.cli import main

ROOT = Path(__file__).resolve().parents[1]


def _one_line(capsys, prefix: str) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("chamferless: error: " + prefix), err
    assert "\n" not in err and "Traceback" not in err
    return err


def test_an_empty_list_element_in_vary_is_refused(tmp_path, capsys):
    out = tmp_path / "sw"
    assert main(["sweep", "planar-thesis", "--vary", "mu=0.3,,0.5", "--trials", "0", "-o", str(out),
                 "--quiet"]) == 2
    _one_line(capsys, "--vary: '0.3,,0.5': list has an empty value")
    assert not out.exists() and not Path(str(out) + ".partial").exists()


def _spatial(tmp_path, extra: dict) -> Path:
    raw = yaml.safe_load((ROOT / "configs" / "thesis-3d.yaml").read_text())
    raw.update(extra)
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(raw))
    return p


def test_a_planar_only_controller_field_is_refused_in_a_spatial_spec(tmp_path, capsys):
    spec = _spatial(tmp_path, {"controller": {"rotational_damping_length_range": [1, 2]}})
    assert main(["plan", str(spec), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    _one_line(capsys, "controller.rotational_damping_length_range:")
    assert not (tmp_path / "o").exists()


def test_the_controller_reader_refuses_it_too():
    """Specs built in Python (planner.api) are read by the same reader."""
    from contacts.controller import controller_values
    from contacts.shipped import resolve
    from contacts.spec import load_spec

    spec = load_spec(resolve("thesis-3d"))
    spec.extra["controller"] = {"rotational_damping_length_range": [1, 2]}
    with pytest.raises(InputError, match="^controller.rotational_damping_length_range: "):
        controller_values(spec)


def test_an_unknown_start_parameter_names_the_spec_field(tmp_path, capsys):
    spec = _spatial(tmp_path, {"start": {"configuration": "SE--/C00", "parameters": {"nosuch": 1}}})
    assert main(["plan", str(spec), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = _one_line(capsys, "start.parameters.nosuch: 1: is not a length parameter")
    assert "independent" not in err


# --------------------------------------------------------------------------- schedulers
@pytest.fixture
def listener():
    """A loopback listener that accepts and then either stays silent or answers garbage."""
    import socket
    import threading

    socks = []

    def start(reply: bytes | None) -> int:
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        s.listen(8)
        socks.append(s)

        def serve():
            while True:
                try:
                    c, _ = s.accept()
                except OSError:
                    return
                socks.append(c)
                if reply:
                    try:
                        c.sendall(reply)
                    except OSError:
                        pass

        threading.Thread(target=serve, daemon=True).start()
        return s.getsockname()[1]

    yield start
    for s in socks:
        s.close()


@pytest.mark.parametrize("reply, why", [(None, "no answer within 1 s"),
                                        (b"HTTP/1.1 400 Bad Request\r\n\r\n" * 40, "Dask protocol")])
def test_a_scheduler_that_does_not_answer_is_refused_and_leaves_nothing(listener, reply, why, tmp_path,
                                                                        capsys, monkeypatch):
    pytest.importorskip("distributed")
    import planner.cluster

    monkeypatch.setattr(planner.cluster, "CONNECT_TIMEOUT_S", 1)
    port = listener(reply)
    out = tmp_path / "sw"
    assert main(["sweep", "planar-thesis", "--vary", "mu=0.5", "--trials", "0", "--scheduler",
                 f"tcp://127.0.0.1:{port}", "-o", str(out), "--quiet"]) == 2
    err = _one_line(capsys, f"--scheduler: 'tcp://127.0.0.1:{port}': cannot be reached")
    assert why in err
    assert not out.exists() and not Path(str(out) + ".partial").exists()


def test_a_port_where_nothing_listens_is_refused_at_once_naming_why(tmp_path, capsys):
    """distributed retries a refused connection for its whole 10 s timeout and then blamed
    the protocol; the probe's own TCP connect names the refusal, at once."""
    import socket

    pytest.importorskip("distributed")
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # bound and closed: nothing listens on it
    out = tmp_path / "sw"
    assert main(["sweep", "planar-thesis", "--vary", "mu=0.5", "--trials", "0", "--scheduler",
                 f"tcp://127.0.0.1:{port}", "-o", str(out), "--quiet"]) == 2
    _one_line(capsys, f"--scheduler: 'tcp://127.0.0.1:{port}': cannot be reached (connection refused")
    assert not out.exists() and not Path(str(out) + ".partial").exists()


def test_a_sweep_on_a_full_disk_is_one_line_and_leaves_nothing(tmp_path, capsys, monkeypatch):
    pytest.importorskip("distributed")
    import errno

    import planner.sweep.table

    def full(*a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(planner.sweep.table, "write", full)
    out = tmp_path / "sw"
    assert main(["sweep", "planar-thesis", "--vary", "mu=0.5", "--trials", "0", "--workers", "1",
                 "-o", str(out), "--quiet"]) == 2
    # (a local cluster may warn on stderr about a busy dashboard port: only our line counts)
    err = capsys.readouterr().err
    ours = [ln for ln in err.splitlines() if ln.startswith("chamferless: error: ")]
    assert "Traceback" not in err and len(ours) == 1
    assert ours[0].startswith("chamferless: error: --out: ")
    assert "cannot be written (No space left on device)" in ours[0]
    assert not out.exists() and not Path(str(out) + ".partial").exists()


# --------------------------------------------------------------------------- staging left by SIGKILL
def test_staging_left_by_a_killed_run_is_reclaimed_by_the_next(tmp_path, capsys):
    """A SIGKILLed plan leaves .out.staging-*; the next run into the same folder removes it
    (it holds the folder's lock, so no live run owns it), and so does simulate's copy."""
    import os
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "out"
    # exit 3: certified at the nominal robot only, not over the default envelope (issue 20)
    assert main(["plan", "planar-thesis", "--out", str(out), "--no-figures", "--quiet"]) == 3
    proc = subprocess.Popen([sys.executable, "-m", "planner.cli", "plan", "planar-thesis", "--out",
                             str(out), "--quiet"], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and not list(tmp_path.glob(".out.staging-*")):
        time.sleep(0.05)
    assert list(tmp_path.glob(".out.staging-*")), "the run never staged"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert list(tmp_path.glob(".out.staging-*")) and (out / "report.yaml").is_file()
    # exit 3: certified at the nominal robot only, not over the default envelope (issue 20)
    assert main(["plan", "planar-thesis", "--out", str(out), "--no-figures", "--quiet"]) == 3
    assert not list(tmp_path.glob(".out.staging-*"))
    stale = tmp_path / ".out.staging-dead"
    stale.mkdir()
    (stale / "report.yaml").write_text("half")
    pytest.importorskip("mujoco")
    assert main(["simulate", str(out), "--trials", "1", "--quiet"]) == 0
    assert not stale.exists() and (out / "simulation.yaml").is_file()


@pytest.mark.parametrize("text, line", [
    ("", "spec: top level must be a mapping (the file holds an empty document)"),
    ("- 1\n- 2\n", "spec: top level must be a mapping (the file holds a list)"),
    ("kind: planar\nunits: in\npeg: {width: 0.995}\nhole: {width: 1.0}\nforce_distance: 2\n",
     "mu: is required"),
])
def test_a_spec_error_speaks_of_the_file_not_of_python(text, line, tmp_path, capsys):
    # no Python names in a user's message: not 'NoneType', not "mu: None: is required"
    spec = tmp_path / "s.yaml"
    spec.write_text(text, encoding="utf-8")
    assert main(["plan", str(spec), "-o", str(tmp_path / "o"), "--quiet"]) == 2
    err = _one_line(capsys, line)
    assert "NoneType" not in err and "None" not in err


@pytest.mark.parametrize("argv, line", [
    (["--max-contacts", "0"], "--max-contacts: 0: must be between 1 and 8"),
    (["--shape", "circle"], "--shape: 'circle': must be one of rectangle, square"),
    (["--rules", "foo"], "--rules: 'foo': must be one of thesis, literal"),
    (["--dim", "2", "--columns", "all"], "--columns: 'all': planar contacts have no notation columns"),
])
def test_enumerate_names_its_options_as_they_are_typed(argv, line, capsys):
    assert main(["enumerate", *argv]) == 2
    _one_line(capsys, line)
