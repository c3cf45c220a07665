"""The held-out truth forms of every round (benchmarks/truths/heldout/forms.py, round2/forms.py, ...;
issue 31): they construct at every strength, switch off exactly where they say so, are new against the
development forms and every earlier round's, and every case of a round's plan simulates to finite records.
Checks the truth only; no diagnosis is run here (each round's held-out run happens once)."""

import importlib
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import holdout_road_records

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

from truths import forms as forms_mod  # noqa: E402
from truths.cases import SEAT_LINEAR, TABLE3, benchmark_case  # noqa: E402
from truths.seat_ode import BASELINE_SLOTS, SeatODE  # noqa: E402

FS = 200.0
PLACES = ("main_spring", "damper", "damper_mount", "cushion", "frame", "pivots", "sensor")
SHAPES = (
    "linear",
    "hardening",
    "softening",
    "asymmetric",
    "dead_zone",
    "knee",
    "stick_slip",
    "hysteretic",
    "frequency_dependent",
    "gain_error",
    "time_skew",
    "drift",
)
# round -> (its forms' module, its plan's first seed: diagnose_heldout's 9701 + 100 (round - 1))
ROUNDS = {
    1: ("truths.heldout.forms", 9701),
    2: ("truths.heldout.round2.forms", 9801),
    3: ("truths.heldout.round3.forms", 9901),
    4: ("truths.heldout.round4.forms", 10001),
    5: ("truths.heldout.round5.forms", 10101),
    6: ("truths.heldout.round6.forms", 10201),
}
MODULES = {k: importlib.import_module(m) for k, (m, _) in ROUNDS.items()}
CASES = [(k, c, b) for k, mod in MODULES.items() for c in mod.HELD_OUT_FORMS for b in c.baselines]


@pytest.fixture(scope="module", autouse=True)
def registered():
    """As diagnose_heldout.plan() does: the held-out forms join the truths' registry for this process."""
    every = [c for mod in MODULES.values() for c in mod.HELD_OUT_FORMS]
    added = [c.name for c in every if c.name not in forms_mod.FORMS]
    for c in every:
        forms_mod.FORMS[c.name] = c
    yield
    for n in added:
        forms_mod.FORMS.pop(n, None)


@pytest.fixture(scope="module")
def records():
    return holdout_road_records(3.0, 3)


@pytest.mark.parametrize("round_", ROUNDS)
def test_forms_are_new_and_labelled(round_):
    from truths.forms import _CLASSES

    HELD_OUT_FORMS = MODULES[round_].HELD_OUT_FORMS
    earlier = {c.name for k, mod in MODULES.items() if k < round_ for c in mod.HELD_OUT_FORMS}
    dev = {c.name for c in _CLASSES} | earlier
    names = [c.name for c in HELD_OUT_FORMS]
    assert len(names) == len(set(names)) >= 8
    assert not set(names) & dev
    dev_expected = {c.expected_for(b) for c in _CLASSES for b in c.baselines}
    for c in HELD_OUT_FORMS:
        assert c.place in PLACES and c.shapes and set(c.shapes) <= set(SHAPES), c.name
        assert c.__doc__ and "Source" in c.__doc__ and "Not a development law" in c.__doc__, c.name
        for b in c.baselines:
            assert c.expected_for(b) in dev_expected, c.name
            assert c.slot in BASELINE_SLOTS[b]


@pytest.mark.parametrize("round_, cls, baseline", CASES, ids=[f"r{k}-{c.name}-{b}" for k, c, b in CASES])
def test_construct_off_and_simulate(records, round_, cls, baseline):
    base = TABLE3 if baseline == "seat" else SEAT_LINEAR
    b = records["gravel_60kmh"]
    ref = SeatODE(baseline, base).simulate(b, FS)["seat_acc"]
    rms = float(np.sqrt(np.mean(ref**2)))
    for s in (0.0, 0.5, 1.0):
        p = forms_mod.form_params(cls.name, s, base, baseline)
        assert set(p) == set(cls.units) and all(not math.isnan(v) for v in p.values())
        out = SeatODE(baseline, base, [forms_mod.make_form(cls.name, s, base, baseline)]).simulate(b, FS)
        assert np.all(np.isfinite(out["seat_acc"])) and np.all(np.isfinite(out["travel"]))
        assert np.max(np.abs(out["seat_acc"])) < 50.0 * rms
    off = SeatODE(baseline, base, [forms_mod.make_form(cls.name, "off", base, baseline)]).simulate(b, FS)["seat_acc"]
    if cls.exact_off_for(baseline):
        np.testing.assert_allclose(off, ref, rtol=0, atol=1e-9 * rms)
    strong = SeatODE(baseline, base, [forms_mod.make_form(cls.name, 1.0, base, baseline)]).simulate(b, FS)["seat_acc"]
    assert np.sqrt(np.mean((strong - ref) ** 2)) > 0.01 * rms  # the form does something


@pytest.mark.parametrize("round_", ROUNDS)
def test_plan_cases_build_and_simulate(round_):
    HELD_OUT_FORMS, HELD_OUT_PLAN = MODULES[round_].HELD_OUT_FORMS, MODULES[round_].HELD_OUT_PLAN
    singles = [e for e in HELD_OUT_PLAN if e["kind"] == "single"]
    compounds = [e for e in HELD_OUT_PLAN if e["kind"] == "compound"]
    assert {n for e in singles for n, _ in e["forms"]} == {c.name for c in HELD_OUT_FORMS}
    assert len(compounds) >= 6
    by_name = {c.name: c for c in HELD_OUT_FORMS}
    for e in compounds:
        places = [by_name[n].place for n, _ in e["forms"]]
        assert len(places) == len(set(places)) >= 2, e["name"]
    for i, e in enumerate(HELD_OUT_PLAN):
        case = benchmark_case(e, seed=ROUNDS[round_][1] + i, duration_s=1.5)
        for rec in case.train + case.holdout:
            assert np.all(np.isfinite(rec.seat_acc)) and np.all(np.isfinite(rec.base_acc))
            assert np.all(np.isfinite(rec.travel))
        assert set(case.places) == {n for n, _ in e["forms"]} | {n for n, _ in e["faults"]}
