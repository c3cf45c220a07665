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
        return (
            context.reading_context(holdout, k, simulated_travel)
            if simulated_travel is not None
            else {"fs_hz": float(holdout[0].fs_hz)}
        )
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


def reads_linear(candidate, result, name: str, base, context: dict) -> bool:
    """Whether member ``name`` of ``candidate`` reads ``linear`` at ``result``'s fit (``read_set``) over
    ``context`` (the verdict's own: ``reading_context``): it found no shape where the records reach, so
    what it gains is the baseline's own parameters refitted through it, and it names nothing
    (``ladder.climb``). Why not the largest magnitudes, where an end stop met only by the top half
    percent of the travel would still show: a pivots shape's loop friction grows with the stroke it
    is read over, and at the largest stroke a pivots shape read linear in the verdict passed as a
    shape (a development case, 9706, kept its pivots rung); the rung and its reading must agree."""
    names = [m.name for m in members(candidate)]
    reading = read_set(candidate, result, base, context)[names.index(name)]
    return reading is not None and reading.shape == "linear"


# Places that no record can tell apart for a shape: every baseline the diagnosis fits has ONE travel
# coordinate between the base and the seat (seat_rhs: k_s1 x + k_s3 x^3 + c_s v + k_b y + F_0 sgn(v)
# in one sum; the air seat's Q_spring and Q_friction are generalised forces on its one height h), and
# the main spring and the pivots both act across it. A friction force or a rate-independent loop on
# that travel is the same term in the equations whether it sits in the scissor's pins or inside the
# spring (a leaf stack's interleaf friction, a rubber spring's loss): only the sum reaches the data,
# so a reading of that kind at the pivots names the main spring too (and says why). An elastic curve
# (hardening, a knee) is no friction: the pivots carry none, so the main spring's readings name no other.
EQUIVALENT_PLACES = {
    ("pivots", "hysteretic"): ("main_spring",),
    ("pivots", "stick_slip"): ("main_spring",),
}
# Where the damper acts on that travel itself (a baseline with no damper chain: seat_linear's C_s v),
# a damper's friction (a valve's or a seal's breakaway, a yield force) is that same term too, and so
# is the pivots' for a friction read at the damper. Where the damper sits in a chain of bushings (001's
# K_b), its friction passes through their compliance first and is not the same term, so not added.
DIRECT_DAMPER_EQUIVALENT = {
    ("pivots", "hysteretic"): ("damper",),
    ("pivots", "stick_slip"): ("damper",),
    ("damper", "stick_slip"): ("pivots", "main_spring"),
}
EQUIVALENT_CLAUSE = {
    "main_spring": "or, the same force on the same travel, friction inside the main spring (interleaf or "
    "material friction in parallel with its rate), which no record of the seat's one travel can tell apart",
    "damper": "or, the same force on the same travel, friction inside the damper (a seal's or a valve's "
    "breakaway, a yield force), which no record can tell apart where the damper acts on the travel itself",
    "pivots": "or, the same force on the same travel, friction in the pivots, which no record can tell apart "
    "where the damper acts on the travel itself",
}


def damper_on_the_travel(base) -> bool:
    """Whether ``base``'s damper acts on the one travel itself: a viscous C_s with no chain of bushings
    in series (seat_linear; the air seat has no C_s, its damper acting through its linkage's varying
    ratio)."""
    features = getattr(base, "features", ()) or ()
    return "C_s" in features and "damper_chain" not in features


def equivalent_places(place, shape, base=None) -> tuple:
    """The places whose force the records cannot tell apart from ``place``'s for a reading of ``shape``
    on ``base`` (``EQUIVALENT_PLACES``, and ``DIRECT_DAMPER_EQUIVALENT`` where the damper acts on the
    travel itself; empty for most)."""
    found = EQUIVALENT_PLACES.get((place, shape), ())
    if base is not None and damper_on_the_travel(base):
        found = found + DIRECT_DAMPER_EQUIVALENT.get((place, shape), ())
    return found


def add_readings(verdict: dict, ladder, base, context: dict) -> None:
    """Add ``place``, ``shape``, ``reading`` and ``equivalent_places`` (``EQUIVALENT_PLACES``: the places
    the records cannot tell apart from it for that shape, the reading's sentence saying so) to each of
    ``verdict["effects"]`` (the ladder's rungs, in order) and the first rung's place and shape to the
    verdict, read at the final set's fit."""
    if not ladder.rungs or not verdict.get("effects"):
        verdict["place"], verdict["shape"], verdict["equivalent_places"] = None, None, []
        return
    final = ladder.rungs[-1]
    readings = read_set(final.raw["effect"], final.result, base, context)
    for entry, reading in zip(verdict["effects"], readings):
        entry["place"] = reading.place if reading else None
        entry["shape"] = reading.shape if reading else None
        entry["reading"] = reading.to_dict() if reading else None
        entry["equivalent_places"] = list(equivalent_places(entry["place"], entry["shape"], base))
        for other in entry["equivalent_places"]:
            entry["reading"]["sentence"] += f" ({EQUIVALENT_CLAUSE[other]})"
    first = verdict["effects"][0]
    named = verdict.get("effect") not in ("none", "unexplained")
    verdict["place"] = first["place"] if named else None
    verdict["shape"] = first["shape"] if named else None
    verdict["equivalent_places"] = list(first["equivalent_places"]) if named else []


def shape_sentences(verdict: dict) -> str:
    """The readings of the named set as one sentence part: "the main spring hardens ...; the pivots ..."."""
    return "; ".join(e["reading"]["sentence"] for e in verdict.get("effects", []) if e.get("reading"))


# The library effect nearest to a reading, by place and shape class (the baseline's name where the two
# baselines' libraries differ): what ``effect`` says for a form-free shape, so that readers of the
# report that know the library's names keep working. The reading (place, shape) is the finding.
NEAREST = {
    ("main_spring", "knee"): "end_stop",
    ("main_spring", "hardening"): "cubic_stiffness",
    ("main_spring", "softening"): "cubic_stiffness",
    ("main_spring", "asymmetric"): "asymmetric_stiffness",
    ("main_spring", "dead_zone"): "free_play",
    ("damper", "softening"): {"seat": "digressive_damping", "": "asymmetric_damping"},
    ("damper", "asymmetric"): "asymmetric_damping",
    ("damper", "hardening"): "asymmetric_damping",
    ("damper", "stick_slip"): {"seat": "stiction", "": "coulomb_friction"},
    ("pivots", "stick_slip"): {"seat": "stiction", "": "coulomb_friction"},
    ("pivots", "hysteretic"): "hysteresis",
    ("damper_mount", "frequency_dependent"): "bushing_compliance",
    ("damper_mount", "hardening"): "bushing_compliance",
    ("damper_mount", "dead_zone"): "free_play",
    ("cushion", "frequency_dependent"): "payload_compliance",
    ("cushion", "hardening"): "payload_compliance",
    ("frame", "frequency_dependent"): "frame_mode",
    ("frame", "hysteretic"): "frame_mode",
    ("frame", "hardening"): "frame_mode",
    ("frame", "softening"): "frame_mode",
    ("frame", "asymmetric"): "frame_mode",
}


def nearest_library_effect(place, shape, baseline_name: str):
    """The library effect nearest to a (place, shape) reading, None when there is none (a linear reading)."""
    name = NEAREST.get((place, shape))
    if isinstance(name, dict):
        name = name.get(baseline_name, name[""])
    return name


def name_shapes_by_library(verdict: dict, baseline_name: str) -> None:
    """For entries fitted by a form-free shape (``tuner.effects.FORM_FREE``): ``candidate`` keeps the
    shape's name, ``effect`` becomes the nearest library effect of its reading; the verdict's
    ``effect`` follows its first entry. Called last, once nothing else looks candidates up by name."""
    from ...effects import FORM_FREE

    for entry in verdict.get("effects", []):
        if entry["effect"] in FORM_FREE:
            entry["candidate"] = entry["effect"]
            entry["effect"] = (
                nearest_library_effect(entry.get("place"), entry.get("shape"), baseline_name) or entry["effect"]
            )
    if verdict.get("effects") and verdict.get("effect") in FORM_FREE:
        verdict["candidate"] = verdict["effect"]
        verdict["effect"] = verdict["effects"][0]["effect"]
