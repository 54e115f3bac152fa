"""The robot-side policy: the wrench rules a controller evaluates from what it senses.

A strategy's feedback steps are written in the report as rules; a robot's
controller, and the simulator (:mod:`planner.feasibility.sim.driver`), execute
them with the classes here, so that one copy of each rule exists.
"""
