"""The Recording: one uniformly sampled measurement in SI units."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Recording:
    """time [s], base_acc [m/s^2] (seat base / cab floor), seat_acc [m/s^2] (seat pan),
    optional travel [m] (seat minus base). ``source`` names the file it came from."""

    time: np.ndarray
    base_acc: np.ndarray
    seat_acc: np.ndarray | None = None
    travel: np.ndarray | None = None
    source: str = "<memory>"
    meta: dict = field(default_factory=dict, compare=False)

    @property
    def dt_s(self) -> float:
        return float(self.time[1] - self.time[0])

    @property
    def fs_hz(self) -> float:
        return 1.0 / self.dt_s

    @property
    def duration_s(self) -> float:
        return float(self.time[-1] - self.time[0] + self.dt_s)

    @property
    def name(self) -> str:
        from pathlib import Path
        return Path(self.source).stem

    @classmethod
    def from_base_acc(cls, base_acc, fs_hz: float, **kw) -> "Recording":
        base_acc = np.asarray(base_acc, dtype=float)
        return cls(time=np.arange(base_acc.size) / fs_hz, base_acc=base_acc, **kw)

    def segment(self, start_s: float, stop_s: float) -> "Recording":
        """The samples with start_s <= t < stop_s (time keeps its original origin)."""
        sel = (self.time >= start_s) & (self.time < stop_s)
        pick = (lambda a: None if a is None else a[sel])
        return Recording(self.time[sel], self.base_acc[sel], pick(self.seat_acc), pick(self.travel),
                         self.source, dict(self.meta))
