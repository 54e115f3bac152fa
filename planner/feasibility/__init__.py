"""Is a strategy feasible?  The dense quasi-static check (:mod:`.check`), the
simulated trials (:mod:`.sim`), and feeding failures back to the planner
(:mod:`.refine`).
"""
