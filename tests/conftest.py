"""Shared fixtures helpers: planning a shipped spec once per test module."""

from pathlib import Path

from planner.cli import main

ROOT = Path(__file__).resolve().parent.parent


def plan_shipped(tmp_path_factory, config: str) -> Path:
    """Plan ``configs/<config>`` (no figures, quiet) into a fresh folder and return it.

    Planar specs are planned with ``--formulation thesis``: the fixtures reproduce the
    thesis's single-wrench strategy (the exact formulation has its own tests)."""
    out = tmp_path_factory.mktemp("plan") / "p"
    extra = ["--formulation", "thesis"] if config.startswith("planar") else []
    assert main(["plan", str(ROOT / "configs" / config), "--out", str(out),
                 "--no-figures", "--quiet", *extra]) == 0
    return out
