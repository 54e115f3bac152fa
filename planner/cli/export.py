"""``chamferless export REPORT --mjcf [--graphml] [--policy] [--out DIR]``: a report's
set-up, graph and strategy in the formats of other tools.

``--mjcf`` writes ``setup.xml``: the MuJoCo model that ``simulate`` runs, with a
``start`` keyframe at the report's start pose (open it with MuJoCo's viewer:
``python -m mujoco.viewer --mjcf setup.xml``).  ``--graphml`` writes
``graph.graphml``: the configuration graph the planner searched, with the
chosen path marked on its nodes and edges (networkx, readable by Gephi, yEd or
``networkx.read_graphml``), and ``graph.png``, a drawing of it.  ``--policy`` writes
``policy.json``: the strategy as a versioned document a controller in any language can
execute (:mod:`planner.policy.document`, schema in docs/policy.md).  Files go into
the report's folder unless ``--out`` names another, each written atomically.
"""

from __future__ import annotations

import sys
from pathlib import Path

from contacts.errors import InputError
from planner.cli.options import add_quiet_verbose
from planner.cli.summary import add_format


def register(sub) -> None:
    p = sub.add_parser("export", help="write a report's MuJoCo model (MJCF), its graph (GraphML) "
                       "or its strategy for a robot (policy.json)")
    p.add_argument("report", help="report folder (or its report.yaml) from 'chamferless plan'")
    p.add_argument("--mjcf", action="store_true", help="the simulated set-up as MuJoCo MJCF")
    p.add_argument("--graphml", action="store_true", help="the configuration graph as GraphML")
    p.add_argument("--policy", action="store_true",
                   help="the strategy as policy.json, for a controller (docs/policy.md)")
    p.add_argument("-o", "--out", default=None, help="folder for the files (default: the report's)")
    add_quiet_verbose(p, "print nothing on success")
    add_format(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from planner.feasibility.sim.report_io import load_report

    if not (args.mjcf or args.graphml or args.policy):
        raise InputError("export", "nothing", "give --mjcf, --graphml, --policy or several")
    rep = load_report(args.report)
    folder = Path(args.out) if args.out else rep.path.parent
    if args.out is not None and not args.out:
        raise InputError("--out", args.out, "must be a directory name")
    if folder.exists() and not folder.is_dir():
        raise InputError("--out", str(folder), "exists and is not a directory")
    # everything is built (and refused) before the first byte is written
    items: list = []
    if args.mjcf:
        from planner.feasibility.sim.export import mjcf

        text = mjcf(rep)
        items.append(("setup.xml", lambda p: p.write_text(text, encoding="utf-8")))
    if args.graphml:
        from planner.graph_export import graph_writers

        items += graph_writers(rep.data)
    if args.policy:
        items.append(("policy.json", _policy_writer(rep)))
    written = write_all(folder, items)
    if not args.quiet:
        print(f"written to {folder}: {', '.join(written)}")
    return 0


def _policy_writer(rep):
    """The writer of ``policy.json`` for a loaded report."""
    import json

    from planner.cli.summary import report_status
    from planner.policy import Policy
    from planner.policy.document import policy_document

    status = report_status(rep.data)
    if not status["works"]:  # written all the same (to study it), but never silently
        print(f"chamferless: warning: {rep.path.parent.name}'s strategy is not a working one "
              f"({status['verdict']}); policy.json says so in its status", file=sys.stderr)
    text = json.dumps(policy_document(Policy.from_report(rep.path), rep.kind, rep.path.name,
                                      status), indent=2, allow_nan=False) + "\n"
    return lambda p: p.write_text(text, encoding="utf-8")


def write_all(folder: Path, items: list) -> list[str]:
    """Write every ``(name, writer(path))`` into ``folder``, all or none: each to a temporary
    sibling first, renamed into place only when all are written; on any OS error (no space,
    no permission, a folder that cannot be made) nothing new is left, a folder made here is
    removed, and the error is one line naming --out."""
    import os
    import shutil
    import tempfile

    from planner.feasibility.sim.report_io import new_file_mode

    made = not folder.exists()
    tmps: list[tuple[Path, str]] = []
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for name, writer in items:
            stem, dot, ext = name.rpartition(".")
            fd, tmp = tempfile.mkstemp(prefix=f".{stem}.", suffix=f"{dot}{ext}", dir=folder)
            os.close(fd)
            tmps.append((Path(tmp), name))
            writer(Path(tmp))
            os.chmod(tmp, new_file_mode())
        for tmp, name in tmps:
            os.replace(tmp, folder / name)
    except OSError as exc:
        for tmp, _ in tmps:
            tmp.unlink(missing_ok=True)
        if made:
            shutil.rmtree(folder, ignore_errors=True)
        raise InputError("--out", str(folder), f"cannot be written ({exc.strerror or exc})") from None
    return [name for _, name in tmps]
