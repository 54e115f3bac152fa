"""Vectorised formulation (a) on a 200 x 200 (alpha, beta) grid vs per-point LP (b).

Prints the ratio (LP time / vectorised time), both measured in this run.
Target: >= 100x.  The LP baseline is timed on a subsample and scaled to the grid.
"""

import time

import numpy as np

from contacts.spatial import thesis_cases as tc
from contacts.spatial.statics import lp_check, thesis_regions, wrench_from


def main() -> None:
    state = tc.state_statics("case1")
    al, be = np.meshgrid(np.linspace(-1.5, 1.5, 200), np.linspace(-1.5, 1.5, 200))
    t0 = time.perf_counter()
    reg = thesis_regions(state, al, be)
    _ = reg.contact_kept & reg.sliding("Mx", -1.23) & reg.sliding("My", 1.07)
    t_vec = time.perf_counter() - t0
    idx = np.random.default_rng(0).choice(al.size, 200, replace=False)
    t0 = time.perf_counter()
    for k in idx:
        lp_check(state, wrench_from(al.flat[k], be.flat[k], (-1.23, 1.07, -0.07)))
    t_lp = (time.perf_counter() - t0) / len(idx) * al.size
    print(f"vectorised (a) on 200x200: {t_vec:.4f} s; per-point LP (b), {len(idx)} points "
          f"scaled to 40000: {t_lp:.1f} s; ratio {t_lp / t_vec:.0f}x (target >= 100x)")


if __name__ == "__main__":
    main()
