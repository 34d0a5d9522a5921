"""The engine: batches of samples run on Dask distributed.

By default a :class:`distributed.LocalCluster` with ``workers`` worker processes of one
thread each (runs are CPU-bound Python); with ``scheduler="tcp://host:8786"`` an
existing cluster, started with::

    dask scheduler                      # prints its address, tcp://HOST:8786
    dask worker tcp://HOST:8786 --nworkers 4 --nthreads 1   # on every machine

(each worker needs ``pathinvariant`` importable). One task is one batch of samples, so
the scheduler's per-task cost (about a millisecond) is spread over the batch.

>>> with Engine(workers=1) as engine:                        # doctest: +SKIP
...     for key, rows in engine.map(run_batch, {0: batch0, 1: batch1}, scenario):
...         ...
"""

from __future__ import annotations

import logging

__all__ = ["Engine", "default_batch_size", "warm_up"]


def warm_up() -> None:
    """Import what a run needs (sympy, scipy, the simulator, the controllers: about 2 s
    in a fresh process), so that the first task of a worker is not slower than the
    others."""
    import importlib

    for module in (
        "pathinvariant.pipeline",
        "pathinvariant.sweep.worker",
        "pathinvariant.hybrid",
        "pathinvariant.control",
        "pathinvariant.scenarios.assembly",
        "pathinvariant.supervisor",
        "pathinvariant.planning.planner",
        "pathinvariant.analysis.metrics",
    ):
        importlib.import_module(module)


def default_batch_size(samples: int, workers: int, *, lockstep: bool = False) -> int:
    """Samples per task: about 8 tasks per worker (load balance), at most 50 samples
    (a killed sweep loses at most one batch per worker), at least 1. With ``lockstep``
    (a task's runs simulated together, cheaper per run the more there are) one task
    per worker, at most 500 samples (about 0.5 MB of trajectory each in memory).

    >>> default_batch_size(10000, 2), default_batch_size(20, 2), default_batch_size(1, 4)
    (50, 2, 1)
    >>> default_batch_size(10000, 2, lockstep=True), default_batch_size(300, 2, lockstep=True)
    (500, 150)
    """
    if lockstep:
        return max(1, min(500, -(-samples // max(workers, 1))))
    return max(1, min(50, -(-samples // (8 * max(workers, 1)))))


class Engine:
    """A Dask client for a sweep; a context manager that closes what it opened.

    Parameters
    ----------
    workers : int
        Worker processes of the LocalCluster (ignored with ``scheduler``).
    scheduler : str, optional
        Address of an existing Dask scheduler.
    """

    def __init__(self, workers: int = 2, scheduler: str | None = None):
        if scheduler is None and (
            isinstance(workers, bool) or not isinstance(workers, int) or workers < 1
        ):
            raise ValueError(f"workers = {workers!r}: expected an integer >= 1")
        self.workers = workers
        self.scheduler = scheduler
        self.client = None
        self._cluster = None

    def __enter__(self) -> Engine:
        from distributed import Client, LocalCluster

        if self.scheduler is not None:
            try:
                self.client = Client(self.scheduler, timeout="10s")
            except OSError as exc:
                raise OSError(f"--scheduler {self.scheduler}: cannot connect ({exc})") from None
        else:
            self._cluster = LocalCluster(
                n_workers=self.workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                silence_logs=logging.ERROR,
            )
            self.client = Client(self._cluster)
        self.client.run(warm_up)  # each worker's imports, once, before the first task
        return self

    def __exit__(self, *exc) -> None:
        if self.client is not None:
            self.client.close()
        if self._cluster is not None:
            self._cluster.close()
        self.client = self._cluster = None

    @property
    def worker_count(self) -> int:
        return len(self.client.scheduler_info(n_workers=-1)["workers"])

    def map(self, function, batches: dict, *arguments):
        """Submit ``function(*arguments, batch)`` for every batch; yield
        ``(key, result)`` as tasks finish (in completion order). An exception in a task
        is raised here, naming the batch."""
        from distributed import as_completed

        # hash=False: a fresh key per call (a content key is released with an earlier call)
        shared = [self.client.scatter([a], broadcast=True, hash=False)[0] for a in arguments]
        futures = {
            self.client.submit(function, *shared, batch, pure=False): key
            for key, batch in batches.items()
        }
        for future in as_completed(futures):
            key = futures[future]
            try:
                result = future.result()
            except Exception as exc:
                raise RuntimeError(
                    f"batch {key} failed on a worker: {type(exc).__name__}: {exc}"
                ) from exc
            yield key, result
