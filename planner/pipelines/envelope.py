"""``simulate --envelope N``: the report's strategy on every robot of the declared envelope.

The robustness table (one row per single-factor corner of the spec's
``robot:`` envelope and one for the joint random draws, each with n, the rate
and its one-sided 95 % Wilson lower bound) goes into ``envelope.yaml``,
``envelope.md`` and an ``envelope`` section of report.yaml / report.md.  The
method is :mod:`planner.feasibility.sim.envelope`.
"""

from __future__ import annotations

from contacts.robot import ENTRIES, RobotEnvelope
from planner.output import dump_yaml


def _unit(k: str) -> str:
    u = ENTRIES[k][0]
    return f" {u}" if u else " x"


def envelope_report(rep, plan, env: RobotEnvelope, n: int, n_joint: int, workers: int,
                    progress: bool) -> tuple[dict, str]:
    """Run the envelope and write its files into the report's (staged) folder; the report
    section and its markdown."""
    from planner.feasibility.sim.envelope import (
        CORNER_RATE,
        NOMINAL_RATE,
        covered_box,
        run_envelope,
    )
    from planner.feasibility.sim.report_io import write_atomic

    rows = run_envelope(plan, env, n, n_joint, workers, progress)
    verified = all(r.passed for r in rows)
    nominal_ok = rows[0].passed
    box = covered_box(env, rows) if nominal_ok else None
    section = {
        "command": f"simulate --envelope {n} --joint {n_joint} --seed {plan.seed}",
        "seed": plan.seed, "trials_per_corner": n, "joint_draws": n_joint,
        "starts": "a stream of their own (not the starts of plan --verify or of simulate --seed)",
        "robot": env.describe(),
        "required": {"nominal": NOMINAL_RATE, "each corner and the joint draws": CORNER_RATE},
        "verified_over_declared_envelope": verified,
        "failing_conditions": [r.name for r in rows if not r.passed],
        "largest_verified_single_factor_ranges": box,
        "rows": [r.describe() for r in rows],
    }
    md = _markdown(section, rows, env)
    folder = rep.path.parent
    write_atomic(folder / "envelope.yaml", dump_yaml(section, "envelope"))
    write_atomic(folder / "envelope.md", "# Robustness over the robot envelope\n\n" + md)
    return section, md


def _markdown(section: dict, rows, env: RobotEnvelope) -> str:
    lines = [_verdict(section), "",
             f"Each corner: {section['trials_per_corner']} trials from the same starts; the joint "
             f"row: {section['joint_draws']} trials, each on its own robot drawn over every range "
             f"(seed {section['seed']}; {section['starts']}).  Lower bound: one-sided 95 % "
             "(Wilson).", "",
             "| condition | trials | inserted | rate | 95 % lower bound | required | outcomes | "
             "recovery begun |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        other = ", ".join(f"{k} {v}" for k, v in sorted(r.outcomes.items()) if k != "inserted") or "-"
        mark = "" if r.passed else " **(fails)**"
        lines.append(f"| {r.name}{mark} | {r.trials} | {r.inserted} | {100 * r.rate:.1f} % | "
                     f"{100 * r.lower:.1f} % | {100 * r.required:.0f} % | {other} | {r.recovered} |")
    lines += ["", "The declared robot (spec section `robot:`; nominal and range):", "",
              f"- sensing period: {env.sensing_period:g} s"]
    for k, e in env.entries().items():
        lines.append(f"- {k.replace('_', ' ')}: nominal {e.nominal:g}{_unit(k)}, "
                     f"range [{e.low:g}, {e.high:g}]")
    return "\n".join(lines)


def _verdict(section: dict) -> str:
    if section["verified_over_declared_envelope"]:
        return "**Verified over the declared envelope**: every row meets its required rate."
    fails = ", ".join(section["failing_conditions"])
    box = section["largest_verified_single_factor_ranges"]
    if box is None:
        return f"**Not verified**: the nominal robot itself falls short ({fails})."
    ranges = "; ".join(f"{k} [{lo:g}, {hi:g}]" for k, (lo, hi) in box.items())
    return (f"**Not verified over the declared envelope**: {fails} fall short.  Single-factor "
            f"ranges whose measured ends pass: {ranges}.")
