"""The verdict read by place and shape: each named member's fit read as a ``ShapeReading``.

Every entry of ``verdict["effects"]`` (one per rung) gains ``place``, ``shape`` and ``reading``
(sentence, numbers and the fitted curves as numbers), and the verdict itself the first rung's place
and shape (``effect`` keeps naming the nearest library effect, so that readers of the report keep
working). A member is read at the FINAL set's fit -- the values every member has once all are in --
on the baseline refitted with them: what the verdict's model says, not what a rung said on its way.

The curves span what the records cover (``reading_context``, ``tuner.effects.shapes.context``): |travel|,
|relative velocity| and |seat acceleration| over the train and holdout records (measured travel, else
the fitted baseline's simulated travel on the holdout), at the 99.5th percentile so that one spike
does not set the range.
"""
from __future__ import annotations

from ...effects.sets import members
from ...effects.shapes import context, read


def reading_context(train, holdout, k: int, simulated_travel=None) -> dict:
    """``shapes.context.reading_context`` of the train and holdout records after sample ``k`` (the
    baseline's simulated holdout travel where the records have none)."""
    records = list(train) + list(holdout)
    if all(r.travel is None for r in records):
        return context.reading_context(holdout, k, simulated_travel) if simulated_travel is not None else {
            "fs_hz": float(holdout[0].fs_hz)}
    return context.reading_context(records, k)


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
