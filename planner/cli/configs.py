"""``chamferless configs``: the shipped part specs, by name (any of them can be
given to ``plan``, ``study``, ``state`` or ``sweep`` instead of a path)."""

from __future__ import annotations

import json

from contacts.errors import SpecError
from contacts.shipped import shipped
from contacts.spec import load_spec, load_yaml


def register(sub) -> None:
    p = sub.add_parser("configs", help="list the shipped part specs (usable by name)")
    p.add_argument("--format", choices=("table", "json"), default="table",
                   help="table (default) or json")
    p.add_argument("--path", metavar="NAME", help="print the file path of one shipped spec")
    p.set_defaults(func=run)


def _describe(path) -> dict:
    raw = load_yaml(path)
    try:
        spec = load_spec(path)
    except SpecError as exc:  # a shipped spec that does not load is a bug: say so, do not hide it
        return {"name": path.stem, "kind": raw.get("kind"), "path": str(path), "error": str(exc)}
    if spec.kind == "planar":
        size = f"peg {spec.to_display(spec.d):g} {spec.units}, hole {spec.to_display(spec.D):g} {spec.units}"
    else:
        size = (f"peg {spec.to_display(spec.l):g} x {spec.to_display(spec.w):g} {spec.units}, hole "
                f"{spec.to_display(spec.lp):g} x {spec.to_display(spec.wp):g} {spec.units}")
    return {"name": path.stem, "kind": spec.kind, "size": size, "mu": spec.mu,
            "force_distance": spec.to_display(spec.L), "units": spec.units, "path": str(path)}


def run(args) -> int:
    from contacts.shipped import shipped_path

    if args.path:
        print(shipped_path(args.path))
        return 0
    rows = [_describe(p) for p in shipped().values()]
    if args.format == "json":
        print(json.dumps(rows, indent=2))
        return 0
    for r in rows:
        what = r.get("error") or f"{r['size']}, mu = {r['mu']:g}, L = {r['force_distance']:g} {r['units']}"
        print(f"{r['name']:<16} {r['kind']:<8} {what}")
    return 0
