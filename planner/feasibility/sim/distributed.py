"""Simulated trials on Dask (``chamferless simulate --scheduler``): the same
trials as :func:`planner.feasibility.sim.trials.run_trials`, sent to a cluster in
batches of consecutive trial indices, so that one task is long enough for the
scheduler's overhead to stay small.  The seed of trial i is still ``[seed, i]``:
the results do not depend on the cluster, the batch size or the order in
which batches finish."""

from __future__ import annotations

from planner.feasibility.sim.trials import TrialPlan, run_trial

DEFAULT_BATCH = 10


def _batch(plan: TrialPlan, indices: list[int]) -> list[dict]:
    return [run_trial(plan, i) for i in indices]


def run_trials_dask(plan: TrialPlan, n: int, scheduler: str | None, workers: int | None,
                    batch: int = DEFAULT_BATCH, progress: bool = True) -> list[dict]:
    """n trials in index order; ``scheduler`` None or ``"local"`` starts an embedded
    local cluster of ``workers`` processes."""
    from distributed import as_completed

    from planner.cluster import dask_client
    from planner.progress import Progress

    address = None if scheduler in (None, "local") else scheduler
    results: list[dict] = [None] * n  # type: ignore[list-item]
    chunks = [list(range(s, min(s + batch, n))) for s in range(0, n, batch)]
    bar = Progress(progress)
    with dask_client(address, workers) as client:
        # after the scheduler answered: a refusal is then the only line on stderr
        bar.update("simulating on dask", 0, n, "trials")
        remote_plan = client.scatter(plan, broadcast=True)
        futures = [client.submit(_batch, remote_plan, c, pure=False) for c in chunks]
        done = 0
        for fut in as_completed(futures):
            for r in fut.result():
                results[r["index"]] = r
                done += 1
            bar.update("simulating on dask", done, n, "trials")
    bar.close()
    return results
