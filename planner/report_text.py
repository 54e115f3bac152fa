"""Pieces of ``report.md`` every report kind writes the same way.

A report.md is read by the engineer who sets the robot up, so every number in
it carries its unit (:class:`contacts.units.Display`: the spec's ``units`` and
``angle_units``) and every figure has a one-line caption under it.  The
machine fields of report.yaml stay in the units its ``units:`` block names.
"""

from __future__ import annotations

import re

from contacts.units import Display

# "3@0.17501": a planar state as the planner labels it (configuration @ tilt in rad).
_STATE_TAG = re.compile(r"^(?P<config>[^@\s]+)@(?P<tilt>[-+0-9.eE]+)$")


def report_preamble(spec, command: str = "plan") -> dict:
    """The first keys of every plan report, in the order the files write them: the
    version, the command, the kind, the spec as read and its units."""
    from planner import __version__

    return {"chamferless_version": __version__, "command": command, "kind": spec.kind,
            "spec": spec.echo(),
            "units": {"length": spec.units, "angle": "rad", "m_over_f": spec.units},
            "robot": robot_section(spec)}


def robot_section(spec) -> dict:
    """The robot the strategy is for, as a report states it: the sensing period, each
    envelope entry's nominal and range (contacts.robot), and the start box."""
    from contacts.robot import robot_from_spec

    return {**robot_from_spec(spec).describe(), "units": "s, rad, factors x nominal",
            "start_box": {"position": spec.to_display(spec.uncertainty), "position_units": spec.units}}


def display(report: dict) -> Display:
    """The display units of a report: those of the spec the user wrote."""
    return Display.of_spec_echo(report.get("spec") or {})


def state_tag(tag: str, disp: Display) -> str:
    """A planar state label ``C@tilt`` (tilt in rad) as ``C at θ = tilt`` in display angles;
    anything else is returned as it is."""
    m = _STATE_TAG.match(str(tag))
    if m is None:
        return str(tag)
    return f"{m['config']} at θ = {disp.ang(float(m['tilt']))}"


def figure(file: str, caption: str) -> list[str]:
    """A figure and its one-line caption (the caption is also the image's alt text)."""
    one_line = " ".join(caption.split())
    return [f"![{one_line}]({file})", "", f"*{one_line}*", ""]


def force_note(disp: Display) -> str:
    """What the force unit of a tool-frame wrench is."""
    return (f"forces in {disp.force_unit}, moments in {disp.moment_unit} "
            f"(the spec is in {disp.length})")


def measured(report: dict) -> str:
    """What has been measured on this report's strategy, for the verdict: the dense
    check's verdict and the simulated success rate (``plan --verify`` or ``chamferless
    simulate``), or what to run to measure it."""
    out = []
    cert = (report.get("certification") or {}).get("verdict")
    if cert:
        out.append(f"`chamferless check`: **{cert}**.")
    ver = report.get("verification") or {}
    status = report.get("status") or {}
    row = ((report.get("simulation") or {}).get("summary") or {}).get("planner strategy")
    if ver.get("measured_success_rate") is not None:
        out.append(f"**Measured: {100 * ver['measured_success_rate']:.1f} % of {ver['trials']} "
                   f"simulated trials inserted** (`plan --verify`): {ver.get('verdict', '')}.")
    elif status.get("success_rate") is not None:
        out.append(f"**Measured: {100 * status['success_rate']:.1f} % of {status['trials']} "
                   f"simulated trials inserted** (`plan --verify`): {status.get('verdict', '')}.")
    elif row is not None:
        out.append(f"**Measured: {100 * row['success_rate']:.1f} % of {row['trials']} simulated "
                   "trials inserted** (`chamferless simulate`).")
    else:
        out.append("Not simulated yet: `chamferless simulate` (or `plan --verify N`) measures "
                   "how often it inserts.")
    env = envelope_verdict(report)
    if env:
        out.append(env)
    return " ".join(out)


def envelope_verdict(report: dict) -> str:
    """One sentence on the robot envelope once it has been measured (``simulate --envelope``):
    verified over the declared envelope, or which rows fall short; "" when not measured."""
    env = report.get("envelope") or {}
    rows = env.get("rows") or []
    if not rows:
        return ""
    worst = min(rows, key=lambda r: r["success_rate"])
    n = f"{worst['inserted']}/{worst['trials']}"
    if env.get("verified_over_declared_envelope"):
        return (f"**Robot envelope: verified** over the declared envelope ({len(rows)} conditions; "
                f"worst {worst['condition']}: {n}, 95 % lower bound "
                f"{100 * worst['lower_bound_95']:.0f} %).")
    return (f"**Robot envelope: NOT verified**: {', '.join(env.get('failing_conditions') or [])} "
            f"fall short (worst {worst['condition']}: {n}); see 'Robustness over the robot "
            "envelope'.")


def rates_sentence(st: dict) -> str:
    """The verification's rates with their denominators: over all its trials first (the one
    the exit code is decided on), then from the starts in the planned configuration."""
    if "inserted" not in st:  # a report written before the counts were kept
        return f"{100 * st['success_rate']:.0f} % from starts in the planned configuration"
    planned = st["starts_in_planned_configuration"]
    part = st["inserted_from_planned_starts"] / planned if planned else 0.0
    corners = st.get("on_envelope_corners")
    on_corners = "" if not corners else (
        f"; on the robot envelope's corners {corners['inserted']} of {corners['trials']} "
        f"({100 * corners['success_rate']:.0f} %, decided on too)")
    return (f"inserted {st['inserted']} of {st['trials']} trials "
            f"({100 * st['success_rate_all_starts']:.0f} %, the rate the exit code is decided "
            f"on); from starts in the planned configuration {st['inserted_from_planned_starts']} "
            f"of {planned} ({100 * part:.0f} %){on_corners}")


def figures_said(n: int) -> str:
    """``, 3 figures`` / ``, 1 figure`` / nothing, for a 'report written to' line."""
    return "" if n == 0 else f", {n} figure" + ("" if n == 1 else "s")
