"""contacts.controller.certified_run: the run of damping-length samples around the spec's
own length over which a certificate holds (used by the planar and the 3-D reports)."""

from __future__ import annotations

import math

from hypothesis import given
from hypothesis import strategies as st

from contacts.controller import certified_run

FACTORS = tuple(math.exp(x) for x in (-1.6, -1.2, -0.8, -0.4, 0.0, 0.4, 0.8, 1.2, 1.6))


@given(st.lists(st.booleans(), min_size=len(FACTORS), max_size=len(FACTORS)))
def test_the_run_is_the_maximal_one_through_the_spec_length(flags):
    seen = []

    def ok(j):
        seen.append(j)
        return flags[j]

    run = certified_run(ok, FACTORS)
    j0 = 4  # factor 1
    if not flags[j0]:
        assert run is None and seen == [j0]
        return
    lo, hi = run
    assert lo <= j0 <= hi and all(flags[lo:hi + 1])
    assert lo == 0 or not flags[lo - 1]
    assert hi == len(FACTORS) - 1 or not flags[hi + 1]
    # nothing beyond the first failure on either side is evaluated
    assert all(lo - 1 <= j <= hi + 1 for j in seen)
