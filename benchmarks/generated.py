"""Outcomes on generated specs: plan each of N seeded random pegs (contacts/specgen.py) as a
user would, then measure its strategy in simulation on a seed no planning step used.

    python benchmarks/generated.py --kind planar -n 20 --seed 0 --trials 30 -o gen-planar

For spec i: ``chamferless plan SPEC -o DIR`` with its defaults (a 3-D plan verifies itself
on seeds 1, 2 and 7), then, when a strategy was written, ``chamferless simulate DIR
--trials T --seed 1000+i``: starts that neither selection nor verification saw.  Writes
``generated.md`` (one row per spec: its parts, plan's exit code and why, inserted of n
with the one-sided 95 % Wilson lower bound, all starts and the planned configuration's
starts apart) and ``generated.yaml`` into the output folder, and prints the table.

Not a speed benchmark: it prints no ratio.  It lives here beside them because, like
them, it is run by hand and its numbers go into the docs (docs/generated.md).
"""

from __future__ import annotations

import argparse
import math
import shutil
import subprocess
import sys
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from contacts.specgen import clearance_fraction, generated_specs  # noqa: E402
from planner.cli.summary import report_status  # noqa: E402
from planner.feasibility.sim.envelope import wilson_lower  # noqa: E402

FRESH_SEED = 1000  # + the spec's index: above every seed plan uses (1, 2, 7, 11)


def _cli(*args: str, timeout: float) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "planner.cli", *args], capture_output=True,
                          text=True, timeout=timeout, cwd=ROOT)


def _brief(text: str, limit: int = 160) -> str:
    """``text`` cut to about ``limit`` characters at a clause boundary (``;``, ``:`` or a
    closing bracket), never mid-word, with an ellipsis when cut: the table's cell names the
    reason, and report.md has it whole."""
    if len(text) <= limit:
        return text
    head = text[:limit]
    cut = max(head.rfind("; "), head.rfind(": "), head.rfind(") "))
    if cut < limit // 2:
        cut = head.rfind(" ")
    if cut <= 0:  # one long word: cut it
        cut = limit - 1
    return text[:cut + 1].rstrip(" ;:") + " …"


def _why(out: Path, stderr: str) -> str:
    path = out / "report.yaml"
    if not path.is_file():
        return _brief(stderr.strip().splitlines()[-1]) if stderr.strip() else "no report"
    rep = yaml.safe_load(path.read_text())
    why = (rep.get("strategy") or {}).get("why") or report_status(rep)["verdict"]
    return _brief(str(why))


def run_one(data: dict, index: int, folder: Path, trials: int, workers: int,
            plan_timeout: float = 3600) -> dict:
    name = data["name"]
    spec = folder / "specs" / f"{name}.yaml"
    spec.parent.mkdir(parents=True, exist_ok=True)
    spec.write_text(yaml.safe_dump(data, sort_keys=False))
    out = folder / name
    t0 = time.monotonic()
    try:
        plan = _cli("plan", str(spec), "-o", str(out), "-q", "--no-figures", "--workers",
                    str(workers), timeout=plan_timeout)
    except subprocess.TimeoutExpired:
        return {"spec": name, "plan_exit": "timeout", "plan_s": plan_timeout,
                "why": f"plan still running after {plan_timeout:g} s (stopped)", **_parts(data)}
    row = {"spec": name, "plan_exit": plan.returncode, "plan_s": round(time.monotonic() - t0, 1),
           "why": _why(out, plan.stderr), **_parts(data)}
    rep = yaml.safe_load((out / "report.yaml").read_text()) if (out / "report.yaml").is_file() else {}
    st = rep.get("strategy") or {}
    if not st.get("exists", st.get("complete", False)):
        return row
    sim = _cli("simulate", str(out), "--trials", str(trials), "--seed", str(FRESH_SEED + index),
               "-q", "--workers", str(workers), timeout=7200)
    row["simulate_exit"] = sim.returncode
    summary = (yaml.safe_load((out / "report.yaml").read_text()).get("simulation") or {}).get("summary")
    planner = (summary or {}).get("planner strategy") or {}
    if planner:
        ip = planner.get("in_plan_start") or {}
        row.update(inserted=planner["inserted"], trials=planner["trials"],
                   lower_bound_95=round(wilson_lower(planner["inserted"], planner["trials"]), 3),
                   in_plan_inserted=ip.get("inserted"), in_plan_trials=ip.get("trials"),
                   jammed=planner["jammed"], contact_lost=planner["contact lost"],
                   timeout=planner["timeout"])
    return row


def _parts(d: dict) -> dict:
    w = d["peg"]["width"]
    c = d["hole"]["width"] - w
    return {"units": d["units"], "width": w,
            "aspect": round(d["peg"].get("length", w) / w, 3),
            "clearance_pct": round(100 * clearance_fraction(d), 3), "mu": d["mu"],
            "L_over_w": round(d["force_distance"] / w, 2), "eps_over_c": round(d["uncertainty"] / c, 2)}


def markdown(rows: list[dict], args) -> str:
    lines = [f"# Generated {args.kind} specs: seed {args.seed}, {len(rows)} specs, "
             f"{args.trials} trials each on seed 1000 + index\n",
             "| spec | units | width | l/w | clearance % of w | μ | L/w | ε/clearance | plan exit (time) | "
             "why (exit 3) | inserted / n (95 % lower bound) | from the planned configuration |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        rate = (f"{r['inserted']}/{r['trials']} ({100 * r['lower_bound_95']:.0f} %)"
                if "inserted" in r else "not simulated")
        ip = (f"{r['in_plan_inserted']}/{r['in_plan_trials']}" if r.get("in_plan_trials") else "—")
        why = str(r["why"]).replace("|", "/") if r["plan_exit"] != 0 else ""
        lines.append(f"| {r['spec']} | {r['units']} | {r['width']:g} | {r['aspect']:g} | "
                     f"{r['clearance_pct']:g} | {r['mu']:g} | {r['L_over_w']:g} | "
                     f"{r['eps_over_c']:g} | {r['plan_exit']} ({r['plan_s']:.0f} s) | {why} | "
                     f"{rate} | {ip} |")
    ok = [r for r in rows if r["plan_exit"] == 0]
    good = [r for r in ok if "inserted" in r and r["inserted"] >= math.ceil(0.9 * r["trials"])]
    sim = [r for r in rows if "inserted" in r]
    good_all = [r for r in sim if r["inserted"] >= math.ceil(0.9 * r["trials"])]
    lines += ["", f"plan exit 0 on {len(ok)} of {len(rows)}; of those, {len(good)} insert in at "
                  f"least 90 % of their {args.trials} fresh trials.  Of the {len(sim)} with a "
                  f"strategy to simulate (exit 0 or 3), {len(good_all)} reach 90 %."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--kind", choices=("planar", "spatial"), default="planar")
    p.add_argument("-n", type=int, default=20)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--trials", type=int, default=30)
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("-o", "--out", required=True)
    p.add_argument("--plan-timeout", type=float, default=3600, metavar="S",
                   help="stop a plan after S seconds and record it as such")
    p.add_argument("--only", default=None, metavar="I,J",
                   help="re-run these indices only, into the folder's generated.yaml")
    args = p.parse_args(argv)
    folder = Path(args.out)
    folder.mkdir(parents=True, exist_ok=True)
    table = folder / "generated.yaml"
    only = None if args.only is None else {int(x) for x in args.only.split(",")}
    rows: list = yaml.safe_load(table.read_text()) if only and table.is_file() else []
    rows += [None] * (args.n - len(rows))
    for i, data in enumerate(generated_specs(args.kind, args.n, args.seed)):
        if only is not None and i not in only:
            continue
        if (folder / data["name"]).exists():
            shutil.rmtree(folder / data["name"])
        rows[i] = run_one(data, i, folder, args.trials, args.workers, args.plan_timeout)
        print(f"[{i + 1}/{args.n}] {rows[i]['spec']}: plan exit {rows[i]['plan_exit']}"
              + (f", {rows[i]['inserted']}/{rows[i]['trials']} inserted" if "inserted" in rows[i]
                 else ""), file=sys.stderr, flush=True)
        table.write_text(yaml.safe_dump(rows, sort_keys=False))
    rows = [r for r in rows if r is not None]
    text = markdown(rows, args)
    (folder / "generated.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
