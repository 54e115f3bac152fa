"""Shared fixtures helpers: planning a shipped spec once per test module."""

import os
from pathlib import Path

from planner.cli import main

# The suite already runs in parallel (pytest-xdist, one process per core): the commands it
# runs keep to one worker process each unless a test asks for more, rather than the
# command line's default of one per core (nested pools would only contend, and spawned
# workers would not see a test's monkeypatches).  tests/test_cli_conventions.py tests
# the default itself.
os.environ.setdefault("CHAMFERLESS_WORKERS", "1")

ROOT = Path(__file__).resolve().parent.parent


def plan_shipped(tmp_path_factory, config: str, *extra: str) -> Path:
    """Plan ``configs/<config>`` (no figures, quiet) into a fresh folder and return it.

    Planar specs are planned with ``--formulation thesis`` and 3-D specs from the
    thesis's Case 1 start (``--start thesis``, ``--formulation thesis``): the tests using
    this fixture test the
    thesis pipeline; the exact planar formulation and the 3-D planner's own start
    choice (the defaults since issues 10 and 11) have their own tests."""
    out = tmp_path_factory.mktemp("plan") / "p"
    args = ["plan", str(ROOT / "configs" / config), "--out", str(out), "--no-figures", "--quiet"]
    if config.startswith("planar"):
        args += ["--formulation", "thesis"]
    if "3d" in config or "square" in config:
        args += ["--start", "thesis"]
        if "--formulation" not in extra:
            args += ["--formulation", "thesis"]
    assert main(args + list(extra)) == 0
    return out


def shipped_spec(robot=None, name="planar-thesis"):
    """A shipped spec, loaded, with its ``robot:`` section replaced when ``robot`` is given."""
    from contacts.shipped import resolve
    from contacts.spec import load_spec

    spec = load_spec(resolve(name))
    if robot is not None:
        spec.extra["robot"] = robot
    return spec


def write_edited_report(path: Path, data: dict) -> None:
    """Write ``data`` as a report.yaml edited on purpose: its last line ``integrity: edited``
    (planner/integrity.py) lets the readers validate it field by field."""
    import yaml

    body = {k: v for k, v in data.items() if k != "integrity"}
    path.write_text(yaml.safe_dump(body, sort_keys=False) + "integrity: edited\n", encoding="utf-8")
