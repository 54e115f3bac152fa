"""Shared fixtures helpers: planning a shipped spec once per test module."""

from pathlib import Path

from planner.cli import main

ROOT = Path(__file__).resolve().parent.parent


def plan_shipped(tmp_path_factory, config: str) -> Path:
    """Plan ``configs/<config>`` (no figures, quiet) into a fresh folder and return it."""
    out = tmp_path_factory.mktemp("plan") / "p"
    assert main(["plan", str(ROOT / "configs" / config), "--out", str(out),
                 "--no-figures", "--quiet"]) == 0
    return out
