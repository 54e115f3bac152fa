"""``chamferless enumerate``: list the contact configurations and count them.

JSON/YAML output is a list of configurations (``id``, ``type`` in the
thesis's notation, ``dof``, ...).  With ``--group-by`` the list is ordered by
group and ends with one element ``{"totals": {group: count, ...,
"configurations": N, "types": T, "contact_sets": S}}``.

``--catalogue thesis`` (default) is the thesis's view (§3.2.2.2: edge-edge and
vertex-face contacts, at most four); ``--catalogue planner`` the set the 3-D
planner searches (edge-corner contacts too, at most five constraints: the
thesis's Cases 2-4 are in it).  ``--realizable SPEC`` counts, by type, the
configurations of the catalogue that have a witness pose for the spec's
dimensions (:mod:`planner.spatial.graph.witness`) instead of listing them.
"""

from __future__ import annotations

import csv
import io
import json

from contacts.catalogue import CONTACT_KINDS, GROUP_BY
from contacts.configurations import enumerate_configurations
from contacts.errors import InputError
from planner.cli.options import add_quiet_verbose, add_workers, resolve_workers
from planner.cli.stdout import write_stdout
from planner.output import dump_yaml
from planner.spatial.graph.nodes import CATALOGUES

FORMATS = ("table", "json", "csv", "yaml")


def register(subparsers) -> None:
    p = subparsers.add_parser("enumerate", help="list the contact configurations of peg and hole")
    p.add_argument("--dim", type=int, choices=(2, 3), default=3, help="planar (2) or spatial (3)")
    p.add_argument("--format", choices=FORMATS, default="table",
                   help="table (default), json, csv or yaml")
    p.add_argument("--group-by", choices=GROUP_BY, default=None, dest="group_by",
                   help="count the configurations by type, dof, number of contacts or symmetry "
                        "orbit instead of listing them")
    p.add_argument("--rules", default="thesis",
                   help="thesis (geometric interpretation, default) or literal")
    p.add_argument("--max-contacts", type=int, default=None, dest="max_contacts",
                   help="maximum single constraints (default 4 in 3D, 2 in 2D)")
    p.add_argument("--kinds", default=None,
                   help=f"comma-separated contact kinds among {', '.join(CONTACT_KINDS)}")
    p.add_argument("--columns", default="thesis",
                   help="thesis (the notation columns of §3.2.2.2) or all (any group)")
    p.add_argument("--shape", default="rectangle", help="rectangle or square (symmetry orbits)")
    p.add_argument("--catalogue", choices=tuple(CATALOGUES), default="thesis",
                   help="3-D: thesis (the thesis's view, default) or planner (the set the 3-D "
                        "planner searches: edge-corner contacts too, at most 5 constraints)")
    p.add_argument("--realizable", metavar="SPEC",
                   help="3-D: count by type the configurations with a witness pose for this "
                        "spec (a file or a shipped name) instead of listing them")
    add_workers(p, "--realizable")
    add_quiet_verbose(p, "no progress output (--realizable)")
    p.set_defaults(func=run)


def _group_key(c, by: str) -> str:
    if by == "type":
        return c.type
    if by == "dof":
        return str(c.dof)
    if by == "contacts":
        return str(c.n_contacts)
    return c.orbit


def catalogue_options(args) -> dict:
    """The enumerator's options of ``--catalogue`` plus the explicit ones."""
    catalogue = getattr(args, "catalogue", "thesis")
    options = {"rules": args.rules, "columns": args.columns, "shape": args.shape,
               **CATALOGUES[catalogue]}
    if catalogue != "thesis" and args.dim == 2:
        raise InputError("--catalogue", catalogue, "is a 3-D catalogue (use --dim 3)")
    for name in ("max_contacts", "kinds"):
        value = getattr(args, name)
        if value is not None:
            if catalogue != "thesis":
                raise InputError(f"--{name.replace('_', '-')}", value,
                                 f"is fixed by --catalogue {catalogue}")
            options[name] = value
    if args.dim == 2 and args.columns != "thesis":
        raise InputError("--columns", args.columns, "planar contacts have no notation columns")
    return options


OPTION_FIELDS = ("max_contacts", "kinds", "shape", "rules", "columns", "catalogue")


def run(args) -> int:
    options = catalogue_options(args)
    try:
        configs = enumerate_configurations(dim=args.dim, **options)
    except InputError as exc:
        # the library names its keyword arguments; the command line names its options
        if exc.field not in OPTION_FIELDS:
            raise
        raise InputError(f"--{exc.field.replace('_', '-')}", exc.value, exc.rule) from None
    if getattr(args, "realizable", None) is not None:
        return _realizable(args, configs)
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
    write_stdout(_render(items, args, totals, summary))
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
    if args.dim == 3 and getattr(args, "catalogue", "thesis") == "thesis":
        lines.append("# the thesis (§3.2.2.2) prints 23 types and 1060 configurations; why the "
                     "derivation gives 2568: docs/enumeration.md")
    return "\n".join(lines) + "\n"


def _realizable(args, configs) -> int:
    """``--realizable SPEC``: per type, the configurations with a witness pose."""
    import time

    from contacts.shipped import resolve
    from contacts.spec import SpatialSpec, load_spec
    from planner.progress import Progress
    from planner.spatial.graph.witness import realizable_counts

    if args.dim != 3:
        raise InputError("--realizable", args.realizable, "applies to --dim 3")
    spec = load_spec(resolve(args.realizable))
    if not isinstance(spec, SpatialSpec):
        raise InputError("--realizable", args.realizable, "must be a spatial spec (kind: spatial)")
    if args.group_by not in (None, "type"):
        raise InputError("--group-by", args.group_by, "--realizable counts by type only")
    args.workers = resolve_workers(args.workers)
    if not 1 <= args.workers <= 64:
        raise InputError("--workers", args.workers, "must be an integer in 1..64")
    bar = Progress(not args.quiet)
    t0 = time.monotonic()
    try:
        res = realizable_counts(configs, spec, lambda done, n: bar.update(
            "searching witness poses", done, n, "symmetry orbits"), args.workers)
    finally:
        bar.close()
    seconds = time.monotonic() - t0
    summary = {"spec": spec.name or args.realizable, "catalogue": args.catalogue,
               "configurations": res["configurations"], "realizable": res["realizable"],
               "orbits": res["orbits"], "orbits_realizable": res["orbits_realizable"],
               "seconds": round(seconds, 1), "workers": args.workers, "types": res["types"],
               "rule": "a configuration counts when a pose is found with every contact point "
                       "inside its elements (not at an end), no penetration and crossing "
                       "edges; one pose per symmetry orbit; a lower bound"}
    if args.format == "json":
        write_stdout(json.dumps(summary, indent=1) + "\n")
    elif args.format == "yaml":
        write_stdout(dump_yaml(summary))
    elif args.format == "csv":
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["type", "configurations", "realizable"])
        for t, c in res["types"].items():
            w.writerow([t, c["configurations"], c["realizable"]])
        w.writerow(["TOTAL", res["configurations"], res["realizable"]])
        write_stdout(buf.getvalue())
    else:
        width = max(len("type"), *(len(t) for t in res["types"]))
        lines = [f"{'type'.ljust(width)}  configurations  realizable"]
        lines += [f"{t.ljust(width)}  {c['configurations']:>14}  {c['realizable']:>10}"
                  for t, c in res["types"].items()]
        lines.append(f"# {summary['spec']}, catalogue {args.catalogue}: {res['realizable']} of "
                     f"{res['configurations']} configurations realizable ({res['orbits_realizable']} "
                     f"of {res['orbits']} orbits), {seconds:.1f} s")
        lines.append("# " + summary["rule"])
        write_stdout("\n".join(lines) + "\n")
    return 0
