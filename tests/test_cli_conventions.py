"""Command-line conventions shared by every command (issue 23, item 10): one
``--workers`` default, ``-q`` / ``-v``, and ``-v``'s log of phases and trials."""

from __future__ import annotations

import io
import os

import pytest

from contacts.errors import InputError
from planner.cli import main
from planner.cli.entry import build_parser
from planner.cli.options import WORKERS_ENV, default_workers, usable_cores


def _subparsers():
    parser = build_parser()
    action = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    return action.choices


def test_every_workers_option_shares_one_default(monkeypatch):
    with_workers = {name: p for name, p in _subparsers().items()
                    if any("--workers" in a.option_strings for a in p._actions)}
    assert set(with_workers) == {"plan", "simulate", "sweep", "enumerate"}
    for name, p in with_workers.items():
        opt = next(a for a in p._actions if "--workers" in a.option_strings)
        assert opt.default is None and "default auto" in opt.help, name
        assert opt.type("auto") is None and opt.type("3") == 3
    monkeypatch.delenv(WORKERS_ENV, raising=False)
    assert default_workers() == usable_cores() == len(os.sched_getaffinity(0))
    monkeypatch.setenv(WORKERS_ENV, "3")
    assert default_workers() == 3
    monkeypatch.setenv(WORKERS_ENV, "auto")
    assert default_workers() == usable_cores()


@pytest.mark.parametrize("value", ["0", "two", "-1", "1.5"])
def test_a_bad_workers_environment_is_one_line_naming_it(monkeypatch, value):
    monkeypatch.setenv(WORKERS_ENV, value)
    with pytest.raises(InputError) as e:
        default_workers()
    assert WORKERS_ENV in str(e.value) and value in str(e.value) and "\n" not in str(e.value)


def test_a_bad_workers_option_is_refused_in_one_line(capsys):
    with pytest.raises(SystemExit) as e:
        main(["simulate", "nowhere", "--workers", "many"])
    err = capsys.readouterr().err
    assert e.value.code == 2 and "--workers" in err and "auto" in err and err.count("\n") == 1


def test_quiet_and_verbose_are_one_or_the_other(capsys):
    for command in (["simulate", "r"], ["plan", "planar-thesis", "-o", "x"], ["check", "r"]):
        with pytest.raises(SystemExit) as e:
            main([*command, "-q", "-v"])
        assert e.value.code == 2 and "not allowed with" in capsys.readouterr().err


def test_verbose_logs_every_trial_and_the_phase_times(tmp_path_factory, capsys):
    from conftest import plan_shipped

    report = plan_shipped(tmp_path_factory, "planar-thesis.yaml")
    assert main(["simulate", str(report), "--trials", "2", "--seed", "5", "-v"]) == 0
    err = capsys.readouterr().err
    trials = [ln for ln in err.splitlines() if ln.startswith("chamferless: trial ")]
    assert [t.split(" (")[0] for t in trials] == ["chamferless: trial 0", "chamferless: trial 1"]
    assert all("planner strategy" in t and "straight push" in t for t in trials)
    assert any(ln.startswith("chamferless: simulating: ") and ln.endswith(" s")
               for ln in err.splitlines())
    assert main(["simulate", str(report), "--trials", "2", "--seed", "5"]) == 0
    assert "chamferless: trial" not in capsys.readouterr().err  # not without -v


def test_tick_repeats_a_stalled_count_on_a_pipe_and_redraws_on_a_terminal(monkeypatch):
    from planner import progress

    clock = [100.0]
    monkeypatch.setattr(progress.time, "monotonic", lambda: clock[0])
    pipe = io.StringIO()
    bar = progress.Progress(True, stream=pipe)
    bar.update("verifying", 0, 4, "trials")
    bar.update("verifying", 1, 4, "trials")  # on a pipe not at once: the first line is < 10 s old
    clock[0] += 5
    bar.tick()  # too soon: nothing
    clock[0] += 6
    bar.tick()
    assert pipe.getvalue().splitlines()[-1].endswith("1/4 trials (11 s so far)")
    assert len(pipe.getvalue().splitlines()) == 2

    class Tty(io.StringIO):
        def isatty(self):
            return True

    tty = Tty()
    bar = progress.Progress(True, stream=tty)
    bar.update("verifying", 1, 4, "trials")
    clock[0] += 3
    bar.tick()
    assert tty.getvalue().count("\r\x1b[K") == 2 and tty.getvalue().endswith("~9 s left")


def _within(condition, seconds: float = 20.0) -> bool:
    """Whether ``condition()`` comes true within ``seconds`` (polled): a beat is awaited, not
    expected at a fixed sleep, so that a slow shared machine delays the test, not fails it."""
    import time

    end = time.monotonic() + seconds
    while not condition():
        if time.monotonic() > end:
            return False
        time.sleep(0.05)
    return True


def test_the_heartbeat_keeps_a_piped_log_alive_and_only_the_innermost_bar_speaks(monkeypatch):
    """No line for PIPE_EVERY s while the run is alive: the newest line again, from the
    innermost open bar only (a plan's phase bar is quiet while its trial bar counts)."""
    import time

    from planner import progress

    monkeypatch.setattr(progress, "PIPE_EVERY", 1.5)  # writes once a line is 0.5 s old
    monkeypatch.setattr(progress, "BEAT_POLL", 0.05)
    outer_s, inner_s = io.StringIO(), io.StringIO()
    outer = progress.Progress(True, stream=outer_s, heartbeat=True)
    outer.phase("verifying in simulation")
    assert _within(lambda: len(outer_s.getvalue().splitlines()) > 1)
    beats = outer_s.getvalue().splitlines()[1:]
    assert all(b.startswith("verifying in simulation (") and b.endswith(" s so far)") for b in beats)
    inner = progress.Progress(True, stream=inner_s, heartbeat=True)
    inner.update("simulating", 0, 3, "trials")
    inner.update("simulating", 1, 3, "trials")
    n_outer = len(outer_s.getvalue().splitlines())
    assert _within(lambda: any(ln.startswith("simulating [##########") and ln.endswith(" s so far)")
                               for ln in inner_s.getvalue().splitlines()))
    assert len(outer_s.getvalue().splitlines()) == n_outer  # only the inner bar spoke
    inner.close()
    assert _within(lambda: len(outer_s.getvalue().splitlines()) > n_outer)  # the outer one again
    outer.close()
    n = len(outer_s.getvalue().splitlines())
    time.sleep(0.8)  # more than the 0.5 s a beat needs: a closed bar would have spoken by now
    assert len(outer_s.getvalue().splitlines()) == n  # closed: silent


def test_every_option_of_every_command_has_help_text():
    missing = [f"{name} {'/'.join(a.option_strings) or a.dest}"
               for name, p in _subparsers().items() for a in p._actions
               if not a.help and a.dest != "help"]
    assert missing == []


def test_a_foreign_output_folder_is_refused_before_any_planning(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("mine")
    assert main(["plan", "planar-thesis", "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "notes.txt" in err and "did not write" in err and err.count("\n") == 1  # nothing ran
    assert (tmp_path / "notes.txt").read_text() == "mine"
