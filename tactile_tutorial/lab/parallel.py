"""Independent, seeded jobs in worker processes, one per core (results, sweeps, benchmarks)."""
from __future__ import annotations

from tactile_tutorial.checks import check_number


def one_thread() -> None:
    """Torch on one thread (evaluating PPO: policy inference is tiny, and more threads only contend with the other
    core); ``extras.MissingExtra`` naming the install command when torch is missing."""
    from tactile_tutorial.extras import require

    require("torch", purpose="evaluating PPO").set_num_threads(1)


def as_finished(tasks: list, jobs: int):
    """Yield ``(index, f(*args))`` for each ``(f, args)`` of ``tasks`` as it finishes, in ``jobs`` spawned
    processes when ``jobs`` > 1 (in order, in this process, when 1)."""
    check_number("as_finished: jobs", jobs, low=1, integer=True)
    if jobs == 1 or len(tasks) <= 1:
        for k, (f, a) in enumerate(tasks):
            yield k, f(*a)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    with ProcessPoolExecutor(min(jobs, len(tasks)), mp_context=multiprocessing.get_context("spawn"),
                             initializer=one_thread) as pool:
        futures = {pool.submit(f, *a): k for k, (f, a) in enumerate(tasks)}
        for future in as_completed(futures):
            yield futures[future], future.result()


def map_tasks(tasks: list, jobs: int) -> list:
    """``[f(*args) for f, args in tasks]``, in ``jobs`` spawned processes when ``jobs`` > 1, in order."""
    check_number("map_tasks: jobs", jobs, low=1, integer=True)
    results = dict(as_finished(tasks, jobs))
    return [results[k] for k in range(len(tasks))]
