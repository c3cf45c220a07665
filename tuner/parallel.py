"""Evaluation backends: how a population's evaluations are spread over cores.

A backend maps a function over chunks of work. The simulator is bit-identical whatever the
chunking (see tuner/simulation/codegen.py), so the number of workers never changes an answer.

- ``serial``: one core.
- ``joblib``: ``jobs`` threads via joblib; the numba kernel releases the GIL, so threads run
  on separate cores without the start-up and pickling cost of processes.
- ``dask``: a dask.distributed cluster (``scheduler`` = its address, e.g. ``tcp://10.0.0.5:8786``,
  or a ``Client``); each chunk of a population (for the GA: one chunk per worker of the whole
  generation of all islands) is one task. Same seed, same result as on one machine, because each
  parameter set's arithmetic does not depend on where it runs.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SerialBackend:
    jobs: int = 1
    name = "serial"

    def map(self, fn, items):
        return [fn(item) for item in items]


@dataclass(frozen=True)
class JoblibBackend:
    jobs: int = 2
    name = "joblib"

    def map(self, fn, items):
        from joblib import Parallel, delayed
        items = list(items)
        if len(items) <= 1 or self.jobs <= 1:
            return [fn(item) for item in items]
        return Parallel(n_jobs=self.jobs, backend="threading")(delayed(fn)(item) for item in items)


class DaskBackend:
    """Chunks of work as tasks on a dask.distributed cluster. ``jobs`` = number of chunks
    (default: the cluster's worker threads)."""

    name = "dask"

    def __init__(self, scheduler, jobs: int | None = None):
        try:
            from distributed import Client
        except ImportError:
            from .errors import TunerInputError
            raise TunerInputError("the dask backend needs dask.distributed",
                                  fix="pip install 'tuner[dask]' (or pip install 'dask[distributed]')") from None
        self.client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
        n = sum(self.client.nthreads().values()) or 1
        self.jobs = int(jobs) if jobs and jobs > 0 else n

    def map(self, fn, items):
        items = list(items)
        futures = self.client.map(fn, items, pure=False)
        return self.client.gather(futures)

    def close(self):
        self.client.close()


def make_backend(jobs: int | None = 1, backend: str | None = None, scheduler=None):
    """``jobs`` workers (-1 or None: all cores); ``backend`` 'serial' | 'joblib' | 'dask' (needs
    ``scheduler``: an address or a distributed.Client)."""
    import os
    if backend == "dask" or scheduler is not None:
        if scheduler is None:
            from .errors import TunerInputError
            raise TunerInputError("--backend dask needs the scheduler's address",
                                  fix="add --scheduler tcp://HOST:8786 (the address `dask scheduler` prints)")
        return DaskBackend(scheduler, jobs if jobs and jobs > 1 else None)   # default: one chunk per worker thread
    if jobs is None or jobs < 0:
        jobs = os.cpu_count() or 1
    if backend in (None, "auto"):
        backend = "serial" if jobs == 1 else "joblib"
    if backend == "serial":
        return SerialBackend(1)
    if backend == "joblib":
        return JoblibBackend(int(jobs))
    raise ValueError(f"unknown backend {backend!r}; use 'serial', 'joblib' or 'dask'")


def single_blas_thread():
    """Limit BLAS (numpy's, scipy's LAPACK) to one thread from here on; returns the limiter (use it
    as a context manager to restore the previous limits on exit, or drop it to keep the limit).

    Why: tuner parallelises over candidates, parameter sets and records; a BLAS that also threads
    each SVD of a least-squares polish oversubscribes the cores (on 2 cores, the benchmark's timing
    diagnosis took 45 s with OpenBLAS's default 2 threads and 26 s with 1), and its sums, split by
    thread count, made the fitted digits depend on the machine's core count. OpenBLAS's limit is
    process-wide: set it where no other thread of tuner's is running a fit, or set it again to the
    same value (a worker process)."""
    from threadpoolctl import threadpool_limits
    return threadpool_limits(limits=1, user_api="blas")


def split_rows(n: int, parts: int) -> list[slice]:
    """Contiguous row slices, at most ``parts``, none empty."""
    parts = max(1, min(parts, n))
    edges = np.linspace(0, n, parts + 1).round().astype(int)
    return [slice(a, b) for a, b in zip(edges[:-1], edges[1:]) if b > a]
