"""``chamferless state``: print a spatial state (pose, contacts, normals, velocities, forces)."""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from contacts import ids
from contacts.errors import InputError
from contacts.shipped import resolve
from contacts.spatial import thesis_cases as tc
from contacts.spatial.contact_frames import ContactFrame, Motion, contact_frames, motion
from contacts.spatial.kinematics import (
    ANGLE_NAMES,
    POSE_NAMES,
    Configuration3D,
    Pose,
    build_configuration,
    qualified_names,
    solve_pose,
)
from contacts.spatial.statics import StaticsState, statics_state, thesis_point, thesis_regions
from contacts.spec import SpatialSpec, load_spec
from contacts.thesis_labels import thesis_label
from planner.cli.options import finite_float, number

MAX_STATE_VALUE = 1e3  # |angle| in rad or |length| in spec units of a state given on the line


def register(subparsers) -> None:
    p = subparsers.add_parser("state", help="print a spatial state (thesis §3.3)")
    p.add_argument("spec", nargs="?", help="spatial spec YAML (default: thesis-3d)")
    p.add_argument("--config", help="a configuration id as plan, enumerate and reports write "
                   "it: PEG/HOLE contacts joined by commas, e.g. SE--/C00,BEx-/C0w (any order; "
                   "PEG:HOLE is read too)")
    p.add_argument("--thesis-case", type=int, choices=(1, 2, 3, 4),
                   help="the state of one of the thesis's four 3-D cases (Appendix C): its "
                        "configuration, pose, rates and angles")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--angles", nargs="+", metavar="TX TY TZ",
                   help="roll-pitch-yaw angles (rad): three numbers TX TY TZ, or NAME=RAD pairs "
                        "for a subset (tx=.. ty=.. tz=..)")
    g.add_argument("--params", nargs="+", metavar="NAME=VALUE",
                   help="independent unknowns (angles rad, lengths in spec units); contact "
                        "parameters by their report name (SE--/TEy0:a) or letter (a)")
    p.add_argument("--rates", nargs="+", metavar="NAME=VALUE",
                   help="independent rates of the unknowns (rad/s for angles, spec length units "
                        "per s), for the contact velocities")
    p.add_argument("--phi", nargs="+", metavar="K=RAD", help="edge-corner angle of contact K")
    p.add_argument("--alpha", type=finite_float(-math.pi, math.pi), default=0.0,
                   help="force direction angle alpha (rad, in [-pi, pi])")
    p.add_argument("--beta", type=finite_float(-math.pi, math.pi), default=0.0,
                   help="force direction angle beta (rad, in [-pi, pi])")
    p.add_argument("--format", choices=("text", "yaml", "json"), default="text",
                   help="text (default, YAML with units and comments), yaml or json")
    p.add_argument("--plot", metavar="DIR",
                   help="with --rates or --thesis-case: write breaking_contact.png and "
                        "sliding_surfaces.png (the state's curves over α, β) into DIR")
    p.set_defaults(func=run)


def _pairs(items, field) -> dict[str, float]:
    out = {}
    for it in items or ():
        if "=" not in it:
            raise InputError(field, it, "must be NAME=VALUE")
        k, v = it.split("=", 1)
        out[k] = number(v, f"{field}.{k}", -MAX_STATE_VALUE, MAX_STATE_VALUE)
    return out


def _angles(items) -> dict[str, float]:
    """``--angles``: three bare numbers mean (tx, ty, tz); otherwise NAME=RAD pairs."""
    if items and len(items) == 3 and not any("=" in it for it in items):
        items = [f"{n}={v}" for n, v in zip(ANGLE_NAMES, items, strict=True)]
    out = _pairs(items, "--angles")
    for k in out:
        if k not in ANGLE_NAMES:
            raise InputError("--angles", k, f"angle names are {', '.join(ANGLE_NAMES)}")
    return out


def _contacts(text: str):
    """``--config``: any id ``plan``, ``enumerate`` or a report writes (contacts.ids, the
    one parser; the legacy PEG:HOLE is accepted), in canonical order, so that contact k
    and parameter letter k are those of the report's id."""
    return ids.parse_id(text, "--config", dim=3)


def _named(given: dict[str, float], cfg, field: str) -> dict[str, float]:
    """Parameters given by their report name (``SE--/TEy0:a``) or by their name in
    this configuration (``a``; the thesis's names with --thesis-case)."""
    mine = {q: n for n, q in qualified_names(cfg).items()}
    out = {}
    for k, v in given.items():
        n = mine.get(k, k)
        if n not in cfg.unknowns:
            raise InputError(f"{field}.{k}", v, "is not an unknown of this configuration ("
                             + ", ".join(list(cfg.unknowns[:6]) + sorted(mine)) + ")")
        out[n] = v
    return out


def _witness_independent(cfg, spec) -> dict[str, float]:
    """Independent unknowns of a witness pose: the columns a pivoted QR of the contact
    Jacobian leaves out of a well-conditioned basis, at the witness's values."""
    from scipy.linalg import qr

    from planner.spatial.graph.witness import witness

    contacts = tuple((c.peg.name, c.hole.name) for c in cfg.contacts)
    x = witness(contacts, spec)
    if x is None:
        raise InputError("--config", ids.format_id(contacts), "no valid pose found for these "
                         "dimensions (enumerate --realizable); give --params or --angles")
    J = cfg.jacobian(x)
    _, _, piv = qr(J, pivoting=True)
    free = sorted(piv[J.shape[0]:])  # the dependent unknowns are the first rank columns
    return {cfg.unknowns[k]: float(x[k]) for k in free}


def build(args: argparse.Namespace) -> dict:
    """The state the command line names: its report (plain values), statics and spec."""
    spec = _spatial_spec(args)
    cfg, ind, rates, phi, labels = _case_or_config(args, spec)
    ind, rates, phi = _line_values(args, cfg, spec.scale, ind, rates, phi)
    note = None
    if not ind and not args.thesis_case:
        ind = _witness_independent(cfg, spec)
        note = ("a witness pose of the configuration (enumerate --realizable's search); "
                "give --params or --angles to choose the pose")
    pose = solve_pose(cfg, independent=ind)
    out = _pose_report(cfg, pose, spec, labels, note)
    frames = contact_frames(pose)
    mot = motion(pose, rates) if rates else None
    for i, fr in enumerate(frames):
        out["contacts"].append(_contact_record(cfg.contacts[i], fr, mot, i, spec.scale))
    state = None
    if mot is not None:
        out["theta_dot"] = list(mot.theta_dot)
        state = _statics(args, pose, rates, phi, labels, out)
    return {"report": _plain(out), "state": state, "spec": spec}


def _spatial_spec(args: argparse.Namespace) -> SpatialSpec:
    """The spec on the line (default: the thesis's), which must be a spatial one."""
    spec = load_spec(resolve(args.spec)) if args.spec else tc.thesis_spec()
    if not isinstance(spec, SpatialSpec):
        raise InputError("spec", args.spec, "must be a spatial spec (kind: spatial)")
    return spec


def _case_or_config(args: argparse.Namespace, spec: SpatialSpec) -> tuple:
    """(configuration, independent values, rates, phi, thesis labels) of ``--thesis-case``
    (SI), or the ``--config`` configuration with nothing given yet."""
    s = spec.scale
    if args.thesis_case:
        key = f"case{args.thesis_case}"
        st = tc.STATES[key]
        cfg = tc.configuration(args.thesis_case, spec)
        ind = {k: (v if k in ANGLE_NAMES else v * s) for k, v in st.independent.items()}
        rates = {k: (v if k in ANGLE_NAMES else v * s) for k, v in st.rates.items()}
        phi = dict(st.phi)
        labels = tc.CASES[args.thesis_case].labels
    else:
        if not args.config:
            raise InputError("--config", None, "is required without --thesis-case")
        cfg = build_configuration(_contacts(args.config), spec)
        ind, rates, phi, labels = {}, {}, {}, None
    return cfg, ind, rates, phi, labels


def _line_values(args: argparse.Namespace, cfg: Configuration3D, s: float, ind: dict, rates: dict,
                 phi: dict) -> tuple[dict, dict, dict]:
    """``ind``, ``rates`` and ``phi`` with what ``--angles``/``--params``, ``--rates`` and
    ``--phi`` give in their place (lengths scaled to SI by ``s``)."""
    given = _angles(args.angles) if args.angles else _named(_pairs(args.params, "--params"),
                                                            cfg, "--params")
    if given:
        ind = {k: (v if k in ANGLE_NAMES else v * s) for k, v in given.items()}
    if args.rates:
        rates = {k: (v if k in ANGLE_NAMES else v * s)
                 for k, v in _named(_pairs(args.rates, "--rates"), cfg, "--rates").items()}
    if args.phi:
        phi = {}
        for k, v in _pairs(args.phi, "--phi").items():
            if not k.isdigit() or not 1 <= int(k) <= len(cfg.contacts):
                raise InputError("--phi", k, f"contact number must be 1..{len(cfg.contacts)}")
            phi[int(k) - 1] = v
    return ind, rates, phi


def _pose_report(cfg: Configuration3D, pose: Pose, spec: SpatialSpec, labels: tuple[str, ...] | None,
                 note: str | None) -> dict:
    """The report's configuration, pose and contact parameters (display units), its
    contacts still to list."""
    shown = pose.display()
    qual = qualified_names(cfg)
    cid = ids.format_id([(c.peg.name, c.hole.name) for c in cfg.contacts])
    out = {"configuration": cid, "thesis": thesis_label(cid),
           "units": spec.units, "pose": {k: shown[k] for k in POSE_NAMES},
           # keyed as report.yaml keys them (contacts.ids): the same letters everywhere
           "contact_parameters": {qual[n]: shown[n] for n in cfg.param_names},
           "contacts": []}
    if labels:
        out["thesis_parameters"] = {n: qual[n] for n in cfg.param_names}
    if note:
        out["pose_note"] = note
    return out


def _contact_record(c, fr: ContactFrame, mot: Motion | None, i: int, s: float) -> dict:
    """Contact ``i`` of the report: its points (spec units), normal(s) and unit velocity."""
    d = {"contact": ids.format_contact(c.peg.name, c.hole.name), "kind": fr.kind,
         "point_peg": list(fr.point / s), "point_hole": list(fr.point_hole / s)}
    if fr.normals is not None:
        d["normals"] = [list(fr.normals[0]), list(fr.normals[1])]
    else:
        d["normal"] = list(fr.normal)
    if mot is not None:
        d["unit_velocity"] = list(mot.unit_velocities[i])
    return d


def _statics(args: argparse.Namespace, pose: Pose, rates: dict, phi: dict,
             labels: tuple[str, ...] | None, out: dict) -> StaticsState:
    """The state's statics (thesis labels when given); its normal forces under the force
    direction (alpha, beta) go into ``out`` when the thesis's point solution exists."""
    state = statics_state(pose, rates, phi)
    if labels:
        state = type(state)(state.points, state.normals, state.velocities, state.mu,
                            state.phi, labels)
    pt = thesis_point(state, args.alpha, args.beta, (0.0, 0.0, 0.0)) if state.n <= 3 else None
    if pt is not None:
        out["normal_forces"] = {"alpha": args.alpha, "beta": args.beta, **pt["forces"]}
    return state


def _plain(x):
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return float(x)
    return x


def plot(state, out_dir, spec: SpatialSpec | None = None, contacts: list[str] | None = None) -> None:
    """``--plot DIR``: the breaking-contact curves and the sliding surfaces over the force
    direction, α (tilt from the peg axis) horizontally and β (azimuth) vertically as in the
    3-D report's strategy figures, angles in the spec's ``angle_units`` and M/F in its
    length unit (the statics work in radians and metres); each force named with its contact
    (``contacts``, in the order of the forces), the legend below the axes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    from contacts.units import Display
    from planner.output import staged_output

    disp = Display.of_spec(spec) if spec is not None else Display("in", "rad")
    scale = spec.scale if spec is not None else 1.0
    au = disp.angle_label
    b = np.linspace(-1.57, 1.57, 200)
    al, be = np.meshgrid(b, b, indexing="ij")
    reg = thesis_regions(state, al, be)
    A, B = disp.angle_value(al), disp.angle_value(be)

    def labels(ax):
        ax.set_xlabel(f"α, force tilt from the peg axis ({au})")
        ax.set_ylabel(f"β, force azimuth ({au})")

    with staged_output(out_dir, "--plot") as stage:
        fig, ax = plt.subplots(figsize=(6.4, 6.2))
        # an opaque hatched patch with a legend entry of the same look (not a translucent fill)
        ax.contourf(A, B, reg.contact_kept.astype(float), levels=[0.5, 1.5], colors=["0.88"],
                    hatches=[".."])
        handles = [Patch(facecolor="0.88", edgecolor="0.3", hatch="..",
                         label="all contacts kept (every f ≥ 0)")]
        for i, lab in enumerate(state.labels):
            ax.contour(A, B, reg.forces[i], levels=[0.0], colors=f"C{i}")
            on = f" (contact {i + 1}, {contacts[i]})" if contacts and i < len(contacts) else ""
            handles.append(plt.Line2D([], [], color=f"C{i}", label=f"{lab} = 0{on}"))
        labels(ax)
        # below the axes: inside, it covered the curves
        ax.legend(handles=handles, fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13),
                  ncol=2, frameon=False)
        ax.set_title("Breaking-contact curves over the force direction", fontsize=10)
        fig.tight_layout()
        fig.savefig(stage / "breaking_contact.png"), plt.close(fig)
        fig, axes = plt.subplots(1, len(reg.surfaces), figsize=(5 * len(reg.surfaces), 4.2))
        for ax, s in zip(np.atleast_1d(axes), reg.surfaces, strict=True):
            cs = ax.contour(A, B, reg.values[s.row] / scale, levels=15)
            ax.clabel(cs, fontsize=6)
            ax.set_title(f"{s.row}/F surface ({disp.length}; sliding {s.sliding_side})",
                         fontsize=9)
            labels(ax)
        fig.tight_layout()
        fig.savefig(stage / "sliding_surfaces.png"), plt.close(fig)


def run(args) -> int:
    from planner.output import check_finite

    res = build(args)
    rep = res["report"]
    check_finite(rep, "state")
    if args.plot is not None:
        if res["state"] is None:
            raise InputError("--plot", args.plot, "needs --rates (or --thesis-case)")
        plot(res["state"], args.plot, res["spec"], [c["contact"] for c in rep["contacts"]])
        # on stderr: stdout is the state itself, which scripts parse
        print(f"figures written to {args.plot} (breaking_contact.png, sliding_surfaces.png)",
              file=sys.stderr)
    if args.format == "json":
        print(json.dumps(rep, indent=1))
    elif args.format == "yaml":
        from planner.output import dump_yaml

        print(dump_yaml(rep), end="")
    else:
        label = f"  [{rep['thesis']}]" if rep["thesis"] else ""
        print("configuration:", rep["configuration"], f"({rep['units']}){label}")
        print("pose:", "  ".join(f"{k}={v:.6g}" for k, v in rep["pose"].items()),
              f"(tx ty tz: roll-pitch-yaw, rad; Rx Ry Rz: position, {rep['units']})")
        if "pose_note" in rep:
            print("  (" + rep["pose_note"] + ")")
        print("contact parameters:", "  ".join(f"{k}={v:.6g}" for k, v
                                               in rep["contact_parameters"].items()))
        if "thesis_parameters" in rep:
            print("thesis names:", "  ".join(f"{k} = {v}" for k, v
                                             in rep["thesis_parameters"].items()))
        for i, c in enumerate(rep["contacts"], 1):
            print(f"contact {i} {c['contact']} [{c['kind']}]: point {np.round(c['point_peg'], 6).tolist()}"
                  f" normal {np.round(c.get('normal', c.get('normals')), 6).tolist()}"
                  + (f" v {np.round(c['unit_velocity'], 6).tolist()}" if "unit_velocity" in c
                     else ""))
        if "normal_forces" in rep:
            print(_forces_line(rep["normal_forces"], [c["contact"] for c in rep["contacts"]]))
    return 0


def _forces_line(nf: dict, contacts: list[str]) -> str:
    """The normal forces per unit applied force, for the wrench direction (alpha, beta), the
    i-th on contact i; a negative one means that contact would break under that wrench."""
    forces = {k: v for k, v in nf.items() if k not in ("alpha", "beta")}
    text = "  ".join(f"{k}={float(v):.6g}" for k, v in forces.items())
    on = dict(zip(forces, contacts, strict=False))
    neg = [f"{k} < 0: contact {list(forces).index(k) + 1} {on.get(k, '')}".rstrip()
           for k, v in forces.items() if isinstance(v, (int, float)) and v < 0]
    note = f"  ({'; '.join(neg)}: that contact breaks under this wrench)" if neg else ""
    return (f"normal forces per unit force at alpha={nf.get('alpha', 0.0):.6g} rad, "
            f"beta={nf.get('beta', 0.0):.6g} rad: {text}{note}")
