"""Benchmark: enumerating all spatial configurations (target < 50 ms).

Prints the time of the uncached enumeration (thesis rules, all derived
properties: DOF, orbits, corner transitions) against the 50 ms target, and
against a naive baseline measured in the same run: generating every
combination of element choices and matchings of the literal reading and
filtering it by the same rules afterwards.
"""

from __future__ import annotations

import itertools as it
import sys
from pathlib import Path

from contacts import elements as E
from contacts.catalogue import Options
from contacts.configurations import enumerate_uncached
from contacts.spatial.enumeration import _geometric_masks

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import best  # noqa: E402  (benchmarks/timing.py)

TARGET_S = 0.050



def _best(fn, repeat: int = 7) -> float:
    return best(fn, repeat)


def naive() -> int:
    """Every matching of <= 4 candidate pairs, then the same rules as a filter."""
    pairs = [(p, h) for p in E.SPATIAL.values() for h in E.SPATIAL.values()
             if (p.kind in ("SE", "BE") and h.kind == "TE") or (p.kind == "V" and h.kind == "S")]
    masks = [_geometric_masks(p, h, "edge-edge" if h.kind == "TE" else "vertex-face")
             for p, h in pairs]
    n = 0
    for k in range(1, 5):
        for combo in it.combinations(range(len(pairs)), k):
            if len({pairs[i][0] for i in combo}) < k or len({pairs[i][1] for i in combo}) < k:
                continue
            im = lm = -1
            for i in combo:
                im &= masks[i][0]
                lm &= masks[i][1]
            if im and lm:
                n += 1
    return n


def main() -> None:
    opts = Options.make(dim=3)
    enumerate_uncached(opts)  # warm the per-options pair table
    t = _best(lambda: enumerate_uncached(opts))
    t_naive = _best(naive, repeat=1)
    n = len(enumerate_uncached(opts))
    print(f"spatial enumeration: {n} configurations in {t * 1e3:.1f} ms")
    print(f"  ratio to the 50 ms target: {t / TARGET_S:.2f} ({'PASS' if t < TARGET_S else 'FAIL'})")
    print(f"  naive generate-and-filter (counts only, no columns/properties): "
          f"{naive()} sets in {t_naive * 1e3:.0f} ms; speed-up {t_naive / t:.1f}x")


if __name__ == "__main__":
    main()
