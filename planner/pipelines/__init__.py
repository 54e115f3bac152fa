"""The library's pipelines: one typed call per job, under the command line and the API.

* :func:`planner.pipelines.plan.plan`: a :class:`~planner.pipelines.types.PlanRequest` in,
  the pipeline it names (planar exact, planar thesis, 3-D graph, 3-D corner-first) run,
  a :class:`~planner.pipelines.types.RunResult` out;
* :func:`planner.pipelines.check.check` and :func:`planner.pipelines.simulate.simulate`:
  the dense certification and the simulated trials of a written report.

Nothing here reads argv or exits the process: bad input raises
:class:`contacts.errors.InputError` with its one-line message.
"""
