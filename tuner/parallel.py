"""Evaluation backends: how a population's evaluations are spread over cores.

A backend maps a function over chunks of work. The simulator is bit-identical whatever the
chunking (see models/seat_kernel.py), so the number of workers never changes an answer.

- ``serial``: one core.
- ``joblib``: ``jobs`` threads via joblib; the numba kernel releases the GIL, so threads run
  on separate cores without the start-up and pickling cost of processes.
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


def make_backend(jobs: int | None = 1, backend: str | None = None):
    """``jobs`` workers (-1 or None: all cores)."""
    import os
    if jobs is None or jobs < 0:
        jobs = os.cpu_count() or 1
    if backend in (None, "auto"):
        backend = "serial" if jobs == 1 else "joblib"
    if backend == "serial":
        return SerialBackend(1)
    if backend == "joblib":
        return JoblibBackend(int(jobs))
    raise ValueError(f"unknown backend {backend!r}; use 'serial' or 'joblib'")


def split_rows(n: int, parts: int) -> list[slice]:
    """Contiguous row slices, at most ``parts``, none empty."""
    parts = max(1, min(parts, n))
    edges = np.linspace(0, n, parts + 1).round().astype(int)
    return [slice(a, b) for a, b in zip(edges[:-1], edges[1:]) if b > a]
