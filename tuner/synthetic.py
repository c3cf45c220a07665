"""The generator of the bundled SYNTHETIC field measurements (problems/data/).

No public field recordings exist for the seat of paper 001, so tuner ships measurements made by
documented models instead, and says so wherever they appear. For each of 001's six driving
conditions (Sect. 2.1: highway 65/75/85 km/h, gravel road 40/50/60 km/h; 40 s at 200 Hz):

1. road: an ISO 8608 random road (waviness 2, band 0.011-2.83 cycles/m, sum of sinusoids on
   the record's FFT grid with uniform random phases; ``tuner.roads.iso8608``) of level Gd(n0);
2. truck: the linear pitch-plane 4x2 truck of ``tuner.roads.truck`` (15 t laden, both axles,
   wheelbase delay), solved exactly in the frequency domain -> cab-floor acceleration
   = the seat base acceleration ``base_acc``;
3. seat: the nonlinear seat model of 001 (Eq. 1-4) with Table 3's average parameters and the
   65 kg block (``tuner.models.seat`` defaults), simulated from rest by
   ``tuner.models.seat_simulator.simulate_seat`` driven by the noise-free base_acc -> ``seat_acc``
   and ``travel`` (the bench replay of 001 Sect. 2.1);
4. sensors: white Gaussian noise on each channel, independent: 0.5 % of the channel's RMS on the
   two accelerometers, 20 um RMS on the travel sensor (``NoiseModel``);
5. calibration: Gd(n0) is solved per condition (secant iterations on log wrms vs log Gd(n0))
   so that the paper's weighted RMS (``tuner.signals.paper.paper_wrms``, Eq. 7-8) of the
   *noisy* seat_acc matches Table 6's "before optimization" column to 0.1 %.

Randomness: one integer seed (DEFAULT_SEED) -> ``SeedSequence(seed, spawn_key=(i,))`` for
condition i of CONDITIONS (the i-th child of ``SeedSequence(seed).spawn``), itself spawned into
a road stream and a noise stream. A condition's data therefore depend only on (seed, its own
index), not on which other conditions are generated or in what order, and the calibration
re-creates both streams at every iteration so the final file is exactly
``measure_seat(make_base_acc(..., gd_n0, road_rng), ..., noise_rng)``.

Lower-level pieces are public for later generators (e.g. a blind case with an unmodelled
effect): ``make_road``, ``make_base_acc``, ``measure_seat`` (its ``seat_simulator`` hook swaps the
seat), ``calibrate_condition``, ``generate_condition``.
"""
from __future__ import annotations

import json
import math
import time as _time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .io.atomic import atomic_write_text
from .io.recording import Recording
from .models import seat
from .models.seat_simulator import simulate_seat
from .roads import iso8608
from .roads.truck import DEFAULT_TRUCK, TRUCK_PARAMETERS, TruckModel
from .signals.paper import paper_wrms

DEFAULT_SEED = 2026
FS_HZ = 200.0
DURATION_S = 40.0
CALIBRATION_RTOL = 1e-3        # calibrated wrms within 0.1 % of Table 6 (the acceptance is 3 %)
ACCEPTANCE_RTOL = 0.03
TRAVEL_LIMIT_M = 0.035         # 001 Eq. 12: [f_d] = 35 mm, sigma(f_d) <= [f_d] / 3
CSV_HEADER = "time,base_acc,seat_acc,travel"
SYNTHETIC_NOTICE = ("SYNTHETIC field measurement made by documented models (tuner.synthetic): "
                    "no public recording of this seat exists. See problems/data/README.md.")


@dataclass(frozen=True)
class RoadKind:
    name: str
    plausible_classes: tuple        # ISO 8608 classes a road of this kind usually falls in
    start_class: str                # where the calibration starts
    method: str = "sines"
    description: str = ""


ROADS: dict[str, RoadKind] = {
    "highway": RoadKind("highway", ("A", "B"), "A", "sines",
                        "ISO 8608 random road, w = 2; highways are usually class A-B"),
    "gravel": RoadKind("gravel", ("C", "D"), "C", "sines",
                       "ISO 8608 random road, w = 2; gravel roads are usually class C-D"),
}


@dataclass(frozen=True)
class Condition:
    """One driving condition of 001 with its Table 6 "before optimization" weighted RMS."""

    index: int                      # fixed slot -> its own random streams
    road: str
    speed_kmh: float
    target_wrms: float              # [m/s^2], 001 Table 6, before optimization

    @property
    def name(self) -> str:
        return f"{self.road}_{self.speed_kmh:g}kmh"

    @property
    def file_name(self) -> str:
        return self.name + ".csv"

    @property
    def speed_m_s(self) -> float:
        return self.speed_kmh / 3.6


CONDITIONS: tuple[Condition, ...] = (
    Condition(0, "highway", 65.0, 0.51),
    Condition(1, "highway", 75.0, 0.56),
    Condition(2, "highway", 85.0, 0.59),
    Condition(3, "gravel", 40.0, 1.71),
    Condition(4, "gravel", 50.0, 1.97),
    Condition(5, "gravel", 60.0, 2.03),
)
CONDITIONS_BY_NAME = {c.name: c for c in CONDITIONS}


@dataclass(frozen=True)
class NoiseModel:
    """Independent white Gaussian sensor noise, added after the simulation.

    acc_relative: RMS of the noise on each accelerometer as a fraction of that channel's RMS
    (0.5 %: a good piezo/ICP accelerometer with its amplifier over 0-100 Hz at these levels).
    travel_m: RMS of the travel-sensor noise [m] (20 um: a draw-wire / LVDT with a 16-bit ADC).
    """

    acc_relative: float = 0.005
    travel_m: float = 20e-6


DEFAULT_NOISE = NoiseModel()
NO_NOISE = NoiseModel(0.0, 0.0)

SeatSimulator = Callable[[np.ndarray, float, np.ndarray], dict]


def table3_seat(base_acc: np.ndarray, fs_hz: float, params: np.ndarray) -> dict:
    """The default seat: 001's model (Eq. 1-4) by the batched simulator, from rest.
    Returns {"seat_acc": (T,), "travel": (T,)} for the single parameter row ``params``."""
    r = simulate_seat(params, base_acc, fs_hz, outputs=("seat_acc", "travel"), threads=1)
    if r.unstable[0]:
        raise ValueError("the seat parameters cannot be integrated stably at this sample rate")
    return {"seat_acc": r.outputs["seat_acc"][0].copy(), "travel": r.outputs["travel"][0].copy()}


# ------------------------------------------------------------------------------ random streams
def condition_streams(seed: int, condition: Condition) -> tuple[np.random.SeedSequence, np.random.SeedSequence]:
    """(road, noise) seed sequences of a condition: children of SeedSequence(seed, spawn_key=(index,))."""
    child = np.random.SeedSequence(int(seed), spawn_key=(int(condition.index),))
    road, noise = child.spawn(2)
    return road, noise


# ------------------------------------------------------------------------------ building blocks
def make_road(road_kind: str, speed_kmh: float, duration_s: float, fs_hz: float, gd_n0: float,
              rng: np.random.Generator) -> iso8608.PeriodicRoad:
    """The random road of ``road_kind`` ('highway' or 'gravel': ISO 8608, w = 2) at level
    Gd(n0) [m^3] as seen by the front wheel at ``speed_kmh``."""
    kind = _road_kind(road_kind)
    return iso8608.road_time_history(gd_n0, speed_kmh / 3.6, duration_s, fs_hz, rng, method=kind.method)


def make_base_acc(road_kind: str, speed_kmh: float, duration_s: float, fs_hz: float, gd_n0: float,
                  rng: np.random.Generator, truck: TruckModel = DEFAULT_TRUCK) -> np.ndarray:
    """Cab-floor (seat base) vertical acceleration [m/s^2]: road -> ``truck``, exact periodic
    steady state (the record is one period of the road seen at this speed)."""
    road = make_road(road_kind, speed_kmh, duration_s, fs_hz, gd_n0, rng)
    return truck.periodic_response(road, ("cab_acc",))["cab_acc"]


def measure_seat(base_acc, fs_hz: float, params=None, rng: np.random.Generator | None = None,
                 noise: NoiseModel = DEFAULT_NOISE, seat_simulator: SeatSimulator = table3_seat,
                 source: str = "<synthetic>") -> Recording:
    """The bench replay of 001: drive the seat with the (noise-free) ``base_acc`` and 'measure'
    base_acc, seat_acc and travel with sensor noise.

    params: (1, 9) seat parameters (default: Table 3 averages); seat_simulator(base_acc, fs_hz,
    params) -> {"seat_acc", "travel"} is the hook for other seats (e.g. with an unmodelled effect).
    rng draws the noise as one (3, T) standard-normal block (base, seat, travel), whatever the
    noise levels; rng=None requires a noise-free ``noise``. The noise-free signals are in
    ``meta["clean"]``.
    """
    base_acc = np.asarray(base_acc, dtype=float)
    params = seat.parameter_matrix() if params is None else np.atleast_2d(np.asarray(params, float))
    sim = seat_simulator(base_acc, fs_hz, params)
    clean = {"base_acc": base_acc, "seat_acc": np.asarray(sim["seat_acc"], float),
             "travel": np.asarray(sim["travel"], float)}
    if rng is None:
        if noise.acc_relative or noise.travel_m:
            raise ValueError("measure_seat needs an rng to draw sensor noise (or noise=NO_NOISE)")
        eps = np.zeros((3, base_acc.size))
    else:
        eps = rng.standard_normal((3, base_acc.size))
    sigma = (noise.acc_relative * _rms(clean["base_acc"]), noise.acc_relative * _rms(clean["seat_acc"]),
             noise.travel_m)
    noisy = {k: clean[k] + s * e for (k, s, e) in zip(("base_acc", "seat_acc", "travel"), sigma, eps)}
    return Recording(time=np.arange(base_acc.size) / fs_hz, base_acc=noisy["base_acc"],
                     seat_acc=noisy["seat_acc"], travel=noisy["travel"], source=source,
                     meta={"synthetic": True, "clean": clean, "noise_sigma": dict(zip(clean, sigma))})


# ------------------------------------------------------------------------------ calibration
@dataclass(frozen=True)
class Calibration:
    gd_n0: float
    wrms: float
    iterations: int
    history: tuple                    # ((gd_n0, wrms), ...) in evaluation order
    recording: Recording


def synthesize(condition: Condition, gd_n0: float, seed: int = DEFAULT_SEED, *,
               duration_s: float = DURATION_S, fs_hz: float = FS_HZ, truck: TruckModel = DEFAULT_TRUCK,
               params=None, noise: NoiseModel = DEFAULT_NOISE,
               seat_simulator: SeatSimulator = table3_seat) -> Recording:
    """The measurement of ``condition`` at road level ``gd_n0``, from fresh streams of ``seed``."""
    road_ss, noise_ss = condition_streams(seed, condition)
    base = make_base_acc(condition.road, condition.speed_kmh, duration_s, fs_hz, gd_n0,
                         np.random.default_rng(road_ss), truck)
    return measure_seat(base, fs_hz, params, np.random.default_rng(noise_ss), noise, seat_simulator,
                        source=condition.file_name)


def calibrate_condition(condition: Condition, seed: int = DEFAULT_SEED, *, rtol: float = CALIBRATION_RTOL,
                        max_iter: int = 30, **kw) -> Calibration:
    """Solve Gd(n0) so that paper_wrms(noisy seat_acc) = condition.target_wrms within ``rtol``.

    Secant on (log Gd, log wrms), starting at the road kind's start class mean and a linear-seat
    step (wrms ~ sqrt(Gd)); the slope is kept within [0.2, 1] (the seat is nonlinear but wrms
    grows monotonically with the road level). ``kw`` goes to ``synthesize``.
    """
    fs = kw.get("fs_hz", FS_HZ)
    target = math.log(condition.target_wrms)

    def evaluate(log_gd):
        rec = synthesize(condition, math.exp(log_gd), seed, **kw)
        w = float(paper_wrms(rec.seat_acc, fs))
        history.append((math.exp(log_gd), w))
        return math.log(w) - target, rec

    history: list = []
    x0 = math.log(iso8608.class_mean(_road_kind(condition.road).start_class))
    y0, rec = evaluate(x0)
    x1 = x0 - y0 / 0.5
    for _ in range(max_iter):
        y1, rec = evaluate(x1)
        if abs(math.expm1(y1)) <= rtol:
            return Calibration(math.exp(x1), history[-1][1], len(history), tuple(history), rec)
        slope = (y1 - y0) / (x1 - x0) if x1 != x0 else 0.5
        slope = min(max(slope, 0.2), 1.0)
        x0, y0, x1 = x1, y1, x1 - y1 / slope
    raise RuntimeError(f"{condition.name}: calibration did not converge in {max_iter} iterations; "
                       f"history (Gd(n0), wrms) = {history}")


def generate_condition(condition: Condition, seed: int = DEFAULT_SEED, **kw) -> tuple[Recording, dict]:
    """Calibrate and 'measure' one condition: (Recording, report dict without the file path)."""
    t0 = _time.perf_counter()
    cal = calibrate_condition(condition, seed, **kw)
    rec = cal.recording
    fs = kw.get("fs_hz", FS_HZ)
    kind = _road_kind(condition.road)
    letter = iso8608.classify(cal.gd_n0)
    wrms = float(paper_wrms(rec.seat_acc, fs))
    travel_std = float(np.std(rec.travel))
    report = {
        "name": condition.name,
        "road": condition.road,
        "road_model": kind.description,
        "speed_kmh": condition.speed_kmh,
        "duration_s": rec.duration_s,
        "fs_hz": fs,
        "samples": int(rec.time.size),
        "gd_n0_m3": cal.gd_n0,
        "gd_n0_1e-6_m3": cal.gd_n0 * 1e6,
        "iso_class": letter,
        "iso_class_position": iso8608.class_position(cal.gd_n0),
        "plausible_classes": list(kind.plausible_classes),
        "class_plausible": letter in kind.plausible_classes,
        "target_wrms_m_s2": condition.target_wrms,
        "achieved_wrms_m_s2": wrms,
        "relative_error": wrms / condition.target_wrms - 1.0,
        "calibration_iterations": cal.iterations,
        "base_wrms_m_s2": float(paper_wrms(rec.base_acc, fs)),
        "base_rms_m_s2": _rms(rec.base_acc),
        "seat_rms_m_s2": _rms(rec.seat_acc),
        "travel_std_m": travel_std,
        "travel_std_over_limit": travel_std / TRAVEL_LIMIT_M,
        "seed": int(seed),
        "spawn_key": [int(condition.index)],
        "generation_time_s": _time.perf_counter() - t0,
    }
    return rec, report


# ------------------------------------------------------------------------------ files
def write_recording_csv(recording: Recording, path, comments=(SYNTHETIC_NOTICE,)) -> Path:
    """CSV with '#' comment lines, header time,base_acc,seat_acc,travel and %.17g values (exact
    round trip), written atomically (temp file in the same folder + os.replace)."""
    cols = np.column_stack([recording.time, recording.base_acc, recording.seat_acc, recording.travel])
    lines = [f"# {c}" for c in comments] + [CSV_HEADER]
    lines += [",".join("%.17g" % v for v in row) for row in cols.tolist()]
    atomic_write_text(path, "\n".join(lines) + "\n")
    return Path(path)


def read_recording_csv(path) -> np.ndarray:
    """(T, 4) array (time, base_acc, seat_acc, travel) of a file written by ``write_recording_csv``."""
    with open(path, encoding="utf-8") as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    if not lines or lines[0].strip() != CSV_HEADER:
        raise ValueError(f"{path}: header is {lines[0].strip() if lines else ''!r}, expected {CSV_HEADER!r}")
    return np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])


def generate_bundled(out_dir: Path, seed: int = DEFAULT_SEED, progress: Callable[[str], None] | None = None,
                     conditions=CONDITIONS) -> list[dict]:
    """(Re)make the bundled data in ``out_dir``: one CSV per condition, conditions.json and
    README.md. Bit-identical for the same seed (on the same platform). ``progress`` gets one
    line of text per condition. Returns the per-condition reports (with "file")."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = _time.perf_counter()
    reports = []
    for cond in conditions:
        rec, rep = generate_condition(cond, seed)
        comments = (SYNTHETIC_NOTICE,
                    f"condition {cond.name}: {cond.road} road at {cond.speed_kmh:g} km/h, "
                    f"ISO 8608 Gd(n0) = {rep['gd_n0_m3']:.4g} m^3 (class {rep['iso_class']}), seed {seed}; "
                    f"seat weighted RMS (001 Eq. 7-8) {rep['achieved_wrms_m_s2']:.4f} m/s^2 "
                    f"(Table 6: {cond.target_wrms:g})")
        path = write_recording_csv(rec, out_dir / cond.file_name, comments)
        rep = {"file": path.name, **rep}
        reports.append(rep)
        if progress:
            progress(f"{cond.name}: Gd(n0) = {rep['gd_n0_1e-6_m3']:.2f}e-6 m^3 (class {rep['iso_class']}), "
                     f"wrms {rep['achieved_wrms_m_s2']:.4f} m/s^2 vs {cond.target_wrms:g} "
                     f"({100 * rep['relative_error']:+.2f} %), {rep['calibration_iterations']} iterations "
                     f"-> {path}")
    total = _time.perf_counter() - t0
    doc = bundle_description(seed, reports)
    doc["speed_trend"] = speed_trend(reports, seed)
    # timings vary run to run: keep them out of the files so that they are bit-identical
    stable = [{k: v for k, v in r.items() if k != "generation_time_s"} for r in reports]
    doc["conditions"] = stable
    atomic_write_text(out_dir / "conditions.json", json.dumps(doc, indent=2) + "\n")
    atomic_write_text(out_dir / "README.md", render_readme(doc))
    if progress:
        progress(f"{len(reports)} conditions in {total:.1f} s -> {out_dir}")
    return reports


def speed_trend(reports, seed: int = DEFAULT_SEED) -> dict:
    """Per road kind: the seat wrms of each condition on ONE common road level (the geometric
    mean of the calibrated levels), next to Table 6 and to the sqrt(v) law of a linear chain on a
    w = 2 road. Shows how much of the level spread the chain's own speed trend explains."""
    out = {}
    for road in dict.fromkeys(r["road"] for r in reports):
        rs = [r for r in reports if r["road"] == road]
        common = float(np.exp(np.mean([np.log(r["gd_n0_m3"]) for r in rs])))
        rows = []
        for r in rs:
            rec = synthesize(CONDITIONS_BY_NAME[r["name"]], common, seed)
            rows.append({"speed_kmh": r["speed_kmh"], "table6_wrms_m_s2": r["target_wrms_m_s2"],
                         "wrms_at_common_level_m_s2": float(paper_wrms(rec.seat_acc, FS_HZ))})
        out[road] = {"common_gd_n0_m3": common, "conditions": rows}
    return out


def bundle_description(seed: int, reports=None) -> dict:
    """Everything needed to remake the bundle, as JSON-ready data."""
    return {
        "synthetic": True,
        "notice": SYNTHETIC_NOTICE,
        "generator": "tuner.synthetic.generate_bundled",
        "seed": int(seed),
        "random_streams": "condition i: SeedSequence(seed, spawn_key=(i,)).spawn(2) -> (road, noise)",
        "fs_hz": FS_HZ,
        "duration_s": DURATION_S,
        "calibration": {"quantity": "paper_wrms (001 Eq. 7-8) of the noisy seat_acc",
                        "target": "001 Table 6, before optimization", "rtol": CALIBRATION_RTOL,
                        "method": "secant on (log Gd(n0), log wrms)"},
        "road": {"standard": "ISO 8608", "n0_cycles_per_m": iso8608.N0, "waviness": iso8608.WAVINESS,
                 "band_cycles_per_m": list(iso8608.ISO_BAND),
                 "method": "sum of sinusoids on the record's FFT grid, amplitudes sqrt(2 Gd dn), "
                           "uniform random phases (exactly periodic over the 40 s record)",
                 "kinds": {k: asdict(v) for k, v in ROADS.items()}},
        "truck": {"model": "linear pitch-plane 4x2 truck, 5 DOF (tuner.roads.truck)",
                  "parameters": [asdict(p) for p in TRUCK_PARAMETERS],
                  "modes_hz_zeta": DEFAULT_TRUCK.modes(),
                  "solution": "exact periodic steady state, irfft((H_f + H_r exp(-i w L/v)) Z)"},
        "seat": {"model": "001 Eq. 1-4 (tuner.models.seat), from rest, RK4 (tuner.models.seat_simulator)",
                 "parameters": {p.name: {"value": p.default, "unit": p.unit} for p in seat.SEAT_PARAMETERS},
                 "friction_width_m_s": seat.FRICTION_WIDTH_M_S},
        "noise": asdict(DEFAULT_NOISE),
    }


def render_readme(doc: dict) -> str:
    """problems/data/README.md from the bundle description."""
    conds = doc["conditions"]
    rows = "\n".join(
        f"| `{c['file']}` | {c['road']} | {c['speed_kmh']:g} | {c['gd_n0_1e-6_m3']:.2f} | {c['iso_class']} "
        f"({c['iso_class_position']:+.2f}) | {'yes' if c['class_plausible'] else '**no**'} | "
        f"{c['target_wrms_m_s2']:.2f} | {c['achieved_wrms_m_s2']:.4f} | {100 * c['relative_error']:+.2f} | "
        f"{c['base_wrms_m_s2']:.3f} | {1e3 * c['travel_std_m']:.2f} |" for c in conds)
    implausible = [c for c in conds if not c["class_plausible"]]
    if implausible:
        honesty = ("**Outside the plausible class:** " + "; ".join(
            f"{c['name']} calibrated to class {c['iso_class']} (plausible for a {c['road']} road: "
            f"{', '.join(c['plausible_classes'])})" for c in implausible) +
            ". The level was solved to hit Table 6, not chosen; with this truck model the seat's "
            "weighted RMS needs that road level. Treat the class as a property of the synthetic "
            "chain (truck parameters are estimates), not as a statement about 001's roads.")
    else:
        honesty = ("Every calibrated level falls in the ISO 8608 class that is plausible for its road "
                   "kind (highway A-B, gravel C-D).")
    trend_lines = []
    for road, tr in doc.get("speed_trend", {}).items():
        rows_ = tr["conditions"]
        if len(rows_) < 2:
            continue
        lo, hi = rows_[0], rows_[-1]
        levels = [c["gd_n0_1e-6_m3"] for c in conds if c["road"] == road]
        trend_lines.append(
            f"- {road}: calibrated Gd(n0) {min(levels):.2f}-{max(levels):.2f} e-6 m³ "
            f"(max/min {max(levels) / min(levels):.2f}). From {lo['speed_kmh']:g} to {hi['speed_kmh']:g} km/h "
            f"Table 6 rises ×{hi['table6_wrms_m_s2'] / lo['table6_wrms_m_s2']:.3f}, √v gives "
            f"×{math.sqrt(hi['speed_kmh'] / lo['speed_kmh']):.3f}, and our chain on one road level "
            f"({1e6 * tr['common_gd_n0_m3']:.2f}e-6 m³) gives ×"
            f"{hi['wrms_at_common_level_m_s2'] / lo['wrms_at_common_level_m_s2']:.3f} "
            f"(wrms {', '.join('%.3f' % r['wrms_at_common_level_m_s2'] for r in rows_)} m/s²).")
    trend = "\n".join(trend_lines)
    truck_rows = "\n".join(
        f"| `{p['name']}` | {p['value']:g} | {p['unit']} | {p['description']} | "
        f"{p['plausible'][0]:g}-{p['plausible'][1]:g} |" for p in doc["truck"]["parameters"])
    modes = ", ".join(f"{f:.2f} Hz (zeta {z:.2f})" for f, z in doc["truck"]["modes_hz_zeta"])
    seat_rows = "\n".join(f"| `{k}` | {v['value']:g} | {v['unit']} |" for k, v in doc["seat"]["parameters"].items())
    noise = doc["noise"]
    return f"""# Bundled recordings — SYNTHETIC

**These files are synthetic field measurements made by documented models. They are not
recordings of a real truck or seat: no public field recordings of the seat of paper 001 exist.**
Every CSV says so in its first comment line. They stand in for 001's six driving conditions
(Sect. 2.1) so that identification and damper tuning can be run and tested end to end; the truck
and the road levels are our assumptions, the seat is 001's model with 001's Table 3 parameters.

Remake them bit-identically (same platform) with

    PYTHONPATH=. python -c "from pathlib import Path; from tuner.synthetic import generate_bundled; generate_bundled(Path('problems/data'), seed={doc['seed']})"

(the `tuner generate` command calls the same function).

## Files

`<road>_<speed>kmh.csv`: `{doc['duration_s']:g}` s at `{doc['fs_hz']:g}` Hz (8000 rows), columns
`time` [s], `base_acc` [m/s²] (cab floor = seat base, vertical), `seat_acc` [m/s²] (seat pan),
`travel` [m] (seat pan minus base), full precision (`%.17g`); `#` comment lines above the header.
`conditions.json`: everything below as data (the per-condition report and all model parameters).

| file | road | km/h | Gd(n0) [1e-6 m³] | ISO class (position) | class plausible | Table 6 wrms [m/s²] | achieved wrms [m/s²] | error [%] | base wrms [m/s²] | σ(travel) [mm] |
|---|---|---|---|---|---|---|---|---|---|---|
{rows}

Weighted RMS = 001 Eq. 7-8 (`tuner.signals.paper.paper_wrms`) of the file's (noisy) `seat_acc`.
ISO class position: 0 = class A's geometric mean (16e-6 m³), 1 = B's (64e-6), ...; ±0.5 are the
class limits. σ(travel) is to be compared with 001's limit [f_d]/3 = 11.7 mm (Eq. 12).

{honesty}

Speed trend. A linear chain on a w = 2 road (white road velocity) gives wrms ∝ √(v·Gd(n0)), so one
road level per road kind would reproduce a √v trend; our chain departs from √v through the
seat's nonlinearity (friction, cubic spring, asymmetric damper) and the speed-dependent wheelbase
filter of the truck. The levels differ between speeds as follows:

{trend}

Where Table 6 rises more slowly with speed than the chain does (the gravel road, above all from
50 to 60 km/h), the calibrated level falls with speed. 001 does not say whether its gravel runs
were on the same stretch; we calibrate each condition on its own, as Table 6 is the target, and
do not force one level per road.

## How they were made

1. **Road** — ISO 8608: Gd(n) = Gd(n0)·(n/n0)^-2, n0 = 0.1 cycles/m, band
   {doc['road']['band_cycles_per_m'][0]}-{doc['road']['band_cycles_per_m'][1]} cycles/m; {doc['road']['method']}
   (`tuner.roads.iso8608.road_time_history`). The rear wheel sees the front wheel's road
   L/v later. Highway and gravel are the same kind of road at different levels.
2. **Truck** — {doc['truck']['model']}: front and rear axles on tyres (point contact), chassis +
   payload in bounce and pitch on leaf springs and dampers, cab in bounce on its mounts; the
   seat base is the cab floor. Solution: {doc['truck']['solution']} — exact, no transient. 001 gives the truck
   only as "4x2, gross vehicle weight 5 t, load capacity 10 t, fully laden"; we read this as 5 t kerb
   + 10 t payload = 15 t laden. The values are estimates within textbook ranges, not data:

| parameter | value | unit | meaning | typical range |
|---|---|---|---|---|
{truck_rows}

   Modes: {modes}.
3. **Seat** — {doc['seat']['model']}, driven by the noise-free cab-floor acceleration, starting at
   rest (as 001's bench replay does), friction smoothed over {1e3 * doc['seat']['friction_width_m_s']:g} mm/s.
   Parameters (001 Table 3 averages, SI):

| parameter | value | unit |
|---|---|---|
{seat_rows}

4. **Sensor noise** — independent white Gaussian noise added to each channel after simulation:
   {100 * noise['acc_relative']:g} % of the channel RMS on `base_acc` and `seat_acc`, {1e6 * noise['travel_m']:g} µm RMS
   on `travel`. So `base_acc` in the file is noisy while the seat was driven by the clean one
   (errors in the input, as with a real sensor): a perfect model with the true parameters does not
   reproduce `seat_acc` exactly.
5. **Calibration** — per condition, Gd(n0) solved by secant iterations on (log Gd, log wrms)
   until the file's seat wrms is within {100 * doc['calibration']['rtol']:g} % of 001 Table 6 ("before optimization");
   the tests accept 3 %.
6. **Randomness** — seed `{doc['seed']}`; {doc['random_streams']}. A condition's data depend only on
   the seed and its own index, not on the other conditions.

## Known simplifications

- The road is exactly periodic over the 40 s record (FFT-grid sinusoids), and stationary; no
  joints, potholes or speed changes. The seat starts from rest, so its first ~1 s contains the
  start-up transient (as a bench replay would).
- No engine, driveline or frame-bending vibration on the cab floor; no tyre enveloping; cab bounce
  only (no cab pitch/roll at the seat position); both wheel tracks in phase.
- The seat is exactly 001's model with Table 3 values; real seats have effects the model does not
  (see the effects library), so identification on these files is easier than on real data.
"""


# ------------------------------------------------------------------------------ helpers
def _rms(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x)))


def _road_kind(name: str) -> RoadKind:
    try:
        return ROADS[name]
    except KeyError:
        raise ValueError(f"unknown road kind {name!r}; choose from {', '.join(ROADS)}") from None
