"""Every `chamferless` command shown in README.md, docs/guide.md and docs/sweeps.md runs as
documented: from a fresh folder (shipped specs reached by name or through a `configs`
link), in document order (a later example may read an earlier one's output), each ends
with exit 0 or 3 (a complete run that answers "no", docs/guide.md "Exit codes") and no
traceback.  docs/api.md's Python examples are run by tests/test_api.py."""

from __future__ import annotations

import itertools
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ("README.md", "docs/guide.md", "docs/sweeps.md")


def commands(doc: str) -> list[str]:
    """The chamferless command lines of a document's ```sh blocks (continuations joined)."""
    text = (ROOT / doc).read_text(encoding="utf-8")
    out = []
    for block in re.findall(r"```sh\n(.*?)```", text, re.S):
        joined = re.sub(r"\\\n\s*", " ", block)
        for line in joined.splitlines():
            line = line.strip().removeprefix("$ ")
            line = re.sub(r"^\S*\.venv/bin/", "", line)
            # a placeholder to fill in (tcp://SCHEDULER:8786) is not a runnable example
            if line.startswith("chamferless ") and "&&" not in line \
                    and not re.search(r"\b[A-Z]{4,}\b", line):
                out.append(line)
    return out


CASES = [(doc, i, cmd) for doc in DOCS for i, cmd in enumerate(commands(doc))]


def test_the_documents_show_commands():
    assert {doc for doc, _, _ in CASES} == set(DOCS)
    assert len(CASES) >= 12


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("docs")
    (d / "configs").symlink_to(ROOT / "configs")
    return d


@pytest.mark.parametrize("doc, i, cmd", CASES, ids=[f"{d}:{i}" for d, i, _ in CASES])
def test_documented_command_runs(folder, doc, i, cmd):
    argv = shlex.split(cmd)[1:]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run([sys.executable, "-m", "planner.cli", *argv], cwd=folder, env=env,
                       capture_output=True, text=True, timeout=900)
    assert r.returncode in (0, 3), f"{cmd}: exit {r.returncode}\n{r.stderr[-2000:]}"
    assert "Traceback" not in r.stderr


def shown_outputs(doc: str) -> list[tuple[str, list[str]]]:
    """The ``$ chamferless ...`` lines of a document's ```sh blocks that are followed by the
    output they print, with that output."""
    text = (ROOT / doc).read_text(encoding="utf-8")
    out = []
    for block in re.findall(r"```sh\n(.*?)```", text, re.S):
        lines = block.rstrip("\n").splitlines()
        for i, line in enumerate(lines):
            if line.startswith("$ ") and i + 1 < len(lines) and not lines[i + 1].startswith("$ "):
                shown = list(itertools.takewhile(lambda x: not x.startswith("$ "), lines[i + 1:]))
                out.append((re.sub(r"^\S*\.venv/bin/", "", line[2:]), shown))
    return out


def test_the_readme_shows_what_its_commands_print(tmp_path):
    """Issue 23 item 10: the README's example outputs are compared, not only run: each shown
    line is printed as shown (stdout and stderr, in order of the shown lines)."""
    shown = shown_outputs("README.md")
    assert shown, "the README shows no example output"
    (tmp_path / "configs").symlink_to(ROOT / "configs")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    for cmd, lines in shown:
        argv = shlex.split(cmd)[1:]
        r = subprocess.run([sys.executable, "-m", "planner.cli", *argv, "--quiet"], cwd=tmp_path,
                           env=env, capture_output=True, text=True, timeout=900)
        printed = (r.stdout + r.stderr).splitlines()
        assert [ln for ln in lines if ln not in printed] == [], f"{cmd}: printed\n{printed}"
