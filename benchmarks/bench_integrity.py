"""Benchmark: what round 3 of hard input (issue 22) adds to plan and to the readers.

Each cost is timed against a baseline doing the same work without it, in the same run:
- the integrity mark of report.yaml: ``dump_report`` (YAML text + SHA-256 mark) against
  ``dump_yaml`` of the same report, and that difference against the whole ``plan`` of the
  same spec (target: under 2 % of plan);
- reading the report back: ``read_report`` (text, mark check, parse) against parsing the
  same file with the same strict reader and no mark check;
- the closed-pipe-safe stdout of ``enumerate``: the 2.7 MB 3-D catalogue written in
  flushed 16 Ki-character pieces against one write, both into /dev/null.

    .venv/bin/python benchmarks/bench_integrity.py
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import best  # noqa: E402  (benchmarks/timing.py)

from contacts import yaml_strict
from planner.feasibility.report_check import MAX_REPORT_BYTES, MAX_REPORT_NODES, read_report
from planner.output import dump_report, dump_yaml

SPEC = "tab-slot-mm"


def _plan(out: Path) -> tuple[float, dict]:
    from planner.api import load_spec, plan

    t = time.perf_counter()
    p = plan(load_spec(SPEC), out=out, figures=False)
    return time.perf_counter() - t, p.to_dict()


def _stdout_ratio() -> tuple[float, float]:
    from planner.cli.stdout import write_stdout

    text = "x" * 2_729_478  # the size of `enumerate --dim 3 --catalogue planner`
    saved = sys.stdout
    with open(os.devnull, "w", encoding="utf-8") as sink:
        sys.stdout = sink
        try:
            pieces = best(lambda: write_stdout(text))
            whole = best(lambda: (sink.write(text), sink.flush()))
        finally:
            sys.stdout = saved
    return pieces, whole


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        t_plan, data = _plan(Path(tmp) / "p")
        marked = best(lambda: dump_report(data))
        plain = best(lambda: dump_yaml(data))
        path = Path(tmp) / "p" / "report.yaml"
        read = best(lambda: read_report(path))
        parse = best(lambda: yaml_strict.load_file(path, what="REPORT", max_bytes=MAX_REPORT_BYTES,
                                                   max_nodes=MAX_REPORT_NODES, aliases=True))
    extra = max(marked - plain, 0.0)
    print(f"plan {SPEC}: {t_plan:.2f} s; report.yaml {len(dump_report(data)) / 1e3:.0f} kB")
    print(f"write: dump_report {marked * 1e3:.1f} ms vs dump_yaml {plain * 1e3:.1f} ms "
          f"(ratio {marked / plain:.3f}); the mark is {100 * extra / t_plan:.3f} % of plan "
          f"(target < 2 %): {'met' if extra < 0.02 * t_plan else 'NOT met'}")
    print(f"read: read_report {read * 1e3:.1f} ms vs the same parse unchecked {parse * 1e3:.1f} ms "
          f"(ratio {read / parse:.3f})")
    pieces, whole = _stdout_ratio()
    print(f"stdout: 2.7 MB in flushed pieces {pieces * 1e3:.2f} ms vs one write {whole * 1e3:.2f} ms "
          f"(ratio {pieces / whole:.2f})")


if __name__ == "__main__":
    main()
