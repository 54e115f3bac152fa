"""The thesis's δ model in 3-D: the regions in the 5-D force-moment space, single- and
multi-step wrenches (``--formulation thesis`` / ``lp``), and the sensitivity factor (eq. 3.84)."""
