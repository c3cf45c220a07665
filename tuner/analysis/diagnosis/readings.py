"""The verdict read by place and shape: each named member's fit read as a ``ShapeReading``.

Every entry of ``verdict["effects"]`` (one per rung) gains ``place``, ``shape`` and ``reading``
(sentence, numbers and the fitted curves as numbers), and the verdict itself the first rung's place
and shape (``effect`` keeps naming the nearest library effect, so that readers of the report keep
working). A member is read at the FINAL set's fit -- the values every member has once all are in --
on the baseline refitted with them: what the verdict's model says, not what a rung said on its way.

The curves span what the records cover (``reading_context``): the largest |travel| and |relative
velocity| over the train and holdout records (measured travel, else the fitted baseline's simulated
travel on the holdout), at the 99.5th percentile so that one spike does not set the range.
"""
from __future__ import annotations

import numpy as np

from ...effects.sets import members
from ...effects.shapes import read

RANGE_PERCENTILE = 99.5


def reading_context(train, holdout, k: int, simulated_travel=None) -> dict:
    """{"travel_max_m", "velocity_max_m_s", "fs_hz"} of the records after sample ``k``: measured travel
    where the records have it, else ``simulated_travel`` (per holdout record) [m]."""
    travels = [np.asarray(r.travel, dtype=float)[k:] for r in list(train) + list(holdout) if r.travel is not None]
    if not travels and simulated_travel is not None:
        travels = [np.asarray(t, dtype=float)[k:] for t in simulated_travel]
    fs = float(holdout[0].fs_hz)
    if not travels:
        return {"fs_hz": fs}
    x = np.concatenate(travels)
    v = np.concatenate([np.gradient(t) * fs for t in travels])
    return {"travel_max_m": float(np.percentile(np.abs(x), RANGE_PERCENTILE)),
            "velocity_max_m_s": float(np.percentile(np.abs(v), RANGE_PERCENTILE)), "fs_hz": fs}


def read_set(candidate, result, base, context: dict) -> list:
    """One ``ShapeReading`` per member of ``candidate`` at ``result``'s fit (a ``CandidateResult``:
    ``params`` of every member, ``baseline_params`` of the refitted baseline's free parameters), None
    for a member that cannot be read (its error is no reason to lose the verdict)."""
    baseline = dict(base.fixed) | {n: v["value"] for n, v in result.baseline_params.items()}
    out = []
    for m in members(candidate):
        values = {p.name: result.params[p.name]["value"] for p in m.parameters}
        try:
            out.append(read(m, values, baseline, context))
        except (ValueError, KeyError, ZeroDivisionError, FloatingPointError):
            out.append(None)
    return out


def add_readings(verdict: dict, ladder, base, context: dict) -> None:
    """Add ``place``, ``shape`` and ``reading`` to each of ``verdict["effects"]`` (the ladder's rungs, in
    order) and the first rung's place and shape to the verdict, read at the final set's fit."""
    if not ladder.rungs or not verdict.get("effects"):
        verdict["place"], verdict["shape"] = None, None
        return
    final = ladder.rungs[-1]
    readings = read_set(final.raw["effect"], final.result, base, context)
    for entry, reading in zip(verdict["effects"], readings):
        entry["place"] = reading.place if reading else None
        entry["shape"] = reading.shape if reading else None
        entry["reading"] = reading.to_dict() if reading else None
    first = verdict["effects"][0]
    named = verdict.get("effect") not in ("none", "unexplained")
    verdict["place"] = first["place"] if named else None
    verdict["shape"] = first["shape"] if named else None


def shape_sentences(verdict: dict) -> str:
    """The readings of the named set as one sentence part: "the main spring hardens ...; the pivots ..."."""
    return "; ".join(e["reading"]["sentence"] for e in verdict.get("effects", []) if e.get("reading"))
