"""``chamferless enumerate``: list the contact configurations and count them.

JSON/YAML output is a list of configurations (``id``, ``type`` in the
thesis's notation, ``dof``, ...).  With ``--group-by`` the list is ordered by
group and ends with one element ``{"totals": {group: count, ...,
"configurations": N, "types": T, "contact_sets": S}}``.
"""

from __future__ import annotations

import csv
import io
import json
import sys

from contacts.catalogue import CONTACT_KINDS, GROUP_BY
from contacts.configurations import enumerate_configurations
from contacts.errors import InputError
from planner.output import dump_yaml

FORMATS = ("table", "json", "csv", "yaml")


def register(subparsers) -> None:
    p = subparsers.add_parser("enumerate", help="list the contact configurations of peg and hole")
    p.add_argument("--dim", type=int, choices=(2, 3), default=3, help="planar (2) or spatial (3)")
    p.add_argument("--format", choices=FORMATS, default="table")
    p.add_argument("--group-by", choices=GROUP_BY, default=None, dest="group_by")
    p.add_argument("--rules", default="thesis",
                   help="thesis (geometric interpretation, default) or literal")
    p.add_argument("--max-contacts", type=int, default=None, dest="max_contacts",
                   help="maximum single constraints (default 4 in 3D, 2 in 2D)")
    p.add_argument("--kinds", default=None,
                   help=f"comma-separated contact kinds among {', '.join(CONTACT_KINDS)}")
    p.add_argument("--columns", default="thesis",
                   help="thesis (the notation columns of §3.2.2.2) or all (any group)")
    p.add_argument("--shape", default="rectangle", help="rectangle or square (symmetry orbits)")
    p.set_defaults(func=run)


def _group_key(c, by: str) -> str:
    if by == "type":
        return c.type
    if by == "dof":
        return str(c.dof)
    if by == "contacts":
        return str(c.n_contacts)
    return c.orbit


def run(args) -> int:
    options = {"rules": args.rules, "columns": args.columns, "shape": args.shape}
    if args.max_contacts is not None:
        options["max_contacts"] = args.max_contacts
    if args.kinds is not None:
        options["kinds"] = args.kinds
    if args.dim == 2 and args.columns != "thesis":
        raise InputError("columns", args.columns, "planar contacts have no notation columns")
    configs = enumerate_configurations(dim=args.dim, **options)
    items = list(configs)
    totals: dict[str, int] | None = None
    if args.group_by:
        keys = {c.id: _group_key(c, args.group_by) for c in items}
        first: dict[str, int] = {}
        for i, c in enumerate(items):
            first.setdefault(keys[c.id], i)
        order = sorted(first, key=lambda k: (_numeric(k, args.group_by), first[k]))
        rank = {k: i for i, k in enumerate(order)}
        items.sort(key=lambda c: rank[keys[c.id]])
        totals = {k: 0 for k in order}
        for c in items:
            totals[keys[c.id]] += 1
    summary = {"configurations": len(configs), "types": len(configs.types()),
               "contact_sets": configs.contact_sets() if args.dim == 3 else len(configs)}
    sys.stdout.write(_render(items, args, totals, summary))
    return 0


def _numeric(key: str, by: str):
    return int(key) if by in ("dof", "contacts") else 0


def _render(items, args, totals, summary) -> str:
    fmt, by = args.format, args.group_by
    rows = [c.to_dict() for c in items]
    if by:
        for r, c in zip(rows, items, strict=True):
            r["group"] = _group_key(c, by)
    if fmt in ("json", "yaml"):
        data: list = rows
        if totals is not None:
            data = rows + [{"totals": {**totals, **summary}}]
        if fmt == "json":
            return json.dumps(data, indent=1) + "\n"
        return dump_yaml(data)
    cols = ["id", "type", "dof", "n", "orbit", "inside", "corner_transitions"]
    if args.dim == 2:
        cols = ["id", "type", "dof", "tilt", "mirror", "inside", "corner_transitions"]
    if by:
        cols = ["group"] + cols

    def cell(r, k):
        v = len(r["contacts"]) if k == "n" else r[k]
        return " ".join(v) if isinstance(v, list) else str(v)

    if fmt == "csv":
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(cols)
        for r in rows:
            w.writerow([cell(r, k) for k in cols])
        if totals is not None:
            for k, v in {**totals, **summary}.items():
                w.writerow(["TOTAL", k, v])
        return buf.getvalue()
    lines = []
    width = {k: max([len(k)] + [len(cell(r, k)) for r in rows]) for k in cols if k != cols[-1]}
    lines.append("  ".join(k.ljust(width.get(k, 0)) for k in cols).rstrip())
    current = None
    for r in rows:
        if by and r["group"] != current:
            current = r["group"]
            lines.append(f"# {by} {current}: {totals[current]}")
        lines.append("  ".join(cell(r, k).ljust(width.get(k, 0)) for k in cols).rstrip())
    if totals is not None:
        lines.append(f"# totals by {by}:")
        lines += [f"#   {k}: {v}" for k, v in totals.items()]
    lines.append("# " + ", ".join(f"{k} {v}" for k, v in summary.items()))
    return "\n".join(lines) + "\n"
