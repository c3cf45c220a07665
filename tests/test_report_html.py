"""report.html of each run kind and `tuner report` (issue 29, items 1 and 2), checked without a browser.

What a page plots is read back from the page itself (``embedded_figures``: the traces plotly draws)
and compared with truths made apart from the report code: the landscape's contour values against a
direct simulation (``simulate_seat`` + the paper's weighted RMS), the identification's measured trace
against the CSV and its simulated one against a second simulation, the transmissibility against the
analytic SDOF T(jw). Then (item 6) the same pages opened as a person opens them: headless Chromium
from disk, every request that is not the page's own file refused and failing the test, no console
error, every plot area inked (a blank plot fails); two pages made to fail show that the checks can.
The browser tests are skipped only where /usr/bin/chromium is absent; .ci/run installs it."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from cli_inputs import TINY_PROBLEM, assert_refused, make_inputs, run, tiny_csv_text

from tuner.report.browser import chromium_path
from tuner.report.html import embedded_figures

needs_chromium = pytest.mark.skipif(
    chromium_path() is None, reason="Chromium is not installed (apt-get install -y chromium; .ci/run does it)"
)

OPTIMIZE = """[problem]
name = "tiny_match"
kind = "optimize"
model = "seat"

[records]
files = ["rec.csv"]

[objective]
name = "wrms"
weighting = "paper"

[[constraints]]
name = "travel_ratio"
limit_m = 0.035
max_ratio = 0.3333333333333333

[parameters.fixed]
m = 65.0

[parameters.free]
C_1 = { initial = 653.6, lower = 500, upper = 1100, unit = "N s/m" }
C_2 = { initial = 429.5, lower = 100, upper = 600, unit = "N s/m" }

[solver]
name = "ga"

[solver.ga]
islands = 2
subpopulation = 4
generations = 2
"""


def _optimize(folder: Path, seed: int) -> Path:
    prob, _ = make_inputs(folder, OPTIMIZE, tiny_csv_text(8.0))
    out = folder / f"run{seed}"
    code, _, err = run(["optimize", prob, "--out", out, "--quiet", "--seed", seed])
    assert code == 0, err
    return out


@pytest.fixture(scope="module")
def optimize_runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("opt")
    return _optimize(folder, 1), _optimize(folder, 2)


@pytest.fixture(scope="module")
def identify_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ident")
    prob, rec = make_inputs(folder, TINY_PROBLEM, tiny_csv_text(6.0))
    out = folder / "run"
    code, _, err = run(["identify", prob, "--out", out, "--quiet"])
    assert code == 0, err
    return out, rec


def diagnosis_document(gap_after: float = 0.02) -> dict:
    """A diagnosis document of one rung with a restoring-force curve, in ``DiagnosisReport.to_dict``'s
    shape (a real diagnosis to a verdict takes minutes): a main spring of 20 kN/m hardening beyond 20 mm."""
    x = np.linspace(-0.03, 0.03, 41)
    force = 2e4 * x + 4e6 * np.maximum(abs(x) - 0.02, 0) * np.sign(x)
    return {
        "model": "seat",
        "gap_metric": "time_residual",
        "time_s": 1.0,
        "baseline": {"holdout_gap": 0.2, "noise_floor": 0.01, "per_record_gap": {"gravel": 0.2}},
        "where": {"summary": "3.15 Hz band"},
        "candidates": [
            {
                "effect": "end_stop",
                "holdout_gap": gap_after,
                "train_gap": gap_after,
                "shrink_pct": 90.0,
                "excess_shrink_pct": 94.7,
                "qualifies": True,
                "n_params": 2,
            }
        ],
        "verdict": {
            "effect": "end_stop",
            "confidence": 0.9,
            "summary": "end stops explain the gap",
            "effects": [
                {
                    "effect": "end_stop",
                    "gap_after": gap_after,
                    "per_record_gap": {"gravel": gap_after},
                    "place": "main_spring",
                    "shape": "hardening_knee",
                    "reading": {
                        "sentence": "the main spring hardens beyond +-20 mm",
                        "curves": [
                            {
                                "against": "deflection",
                                "x_unit": "m",
                                "x": x.tolist(),
                                "force_unit": "N",
                                "force": force.tolist(),
                                "baseline": (2e4 * x).tolist(),
                            }
                        ],
                    },
                }
            ],
        },
    }


def diagnosis_folder(folder: Path, doc: dict) -> Path:
    from tuner.report.pages import write_run_report

    folder.mkdir(parents=True, exist_ok=True)
    (folder / "diagnose.json").write_text(json.dumps(doc))
    write_run_report(folder, folder / "report.html")
    return folder


RANGE = """[problem]
name = "tiny_range"
kind = "optimize"
model = "seat"

[conditions]
payloads_kg = [55.0, 98.0]
records = ["rec.csv"]
aggregation = "worst"
suspended_fraction = 1.0
frame_mass_kg = 0.0
equilibrium = "relevelled"

[[objectives]]
name = "wrms"
weighting = "paper"

[[objectives]]
name = "travel_std"

[parameters.free]
C_1 = { initial = 653.6, lower = 300, upper = 1500, unit = "N s/m" }
C_2 = { initial = 429.5, lower = 100, upper = 1000, unit = "N s/m" }

[solver]
name = "nsga2"

[solver.nsga2]
population = 12
generations = 3
"""


@pytest.fixture(scope="module")
def pareto_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("range")
    prob, _ = make_inputs(folder, RANGE, tiny_csv_text(6.0))
    code, _, err = run(["optimize", prob, "--out", folder / "run", "--quiet"])
    assert code == 0, err
    return folder / "run"


def test_pareto_set_with_each_design_on_hover(pareto_run):
    frame = pd.read_csv(pareto_run / "pareto.csv")
    traces = next(t for _, t in figures_of(pareto_run / "report.html") if t[0].get("name") == "Pareto designs")
    designs = traces[0]
    F = np.column_stack([designs["x"], designs["y"]]).astype(float)
    assert F == pytest.approx(frame[["wrms_m_per_s2", "travel_std_m"]].to_numpy())
    # what a front must be, checked apart from the solver: no plotted design dominates another
    for i in range(len(F)):
        assert not np.any(np.all(F <= F[i], axis=1) & np.any(F < F[i], axis=1)), i
    hover = np.asarray(designs["customdata"], dtype=float)
    assert hover[:, :2] == pytest.approx(frame[["C_1_Ns_per_m", "C_2_Ns_per_m"]].to_numpy())
    assert "C_1_Ns_per_m %{customdata[0]" in designs["hovertemplate"]
    knee = next(t for t in traces if t.get("name") == "knee")
    assert [knee["x"][0], knee["y"][0]] == pytest.approx(
        frame.loc[frame.knee, ["wrms_m_per_s2", "travel_std_m"]].to_numpy()[0]
    )


def sdof_record(path: Path, gain: float = 1.0):
    """A linear SDOF seat (test_transmissibility's exact discretisation) on band noise, 120 s at 200 Hz."""
    from test_transmissibility import FS_HZ, SEAT, random_base, sdof, simulate_random

    m, k, c = sdof(**SEAT)
    x = random_base(120.0, seed=11)
    y = gain * simulate_random(x, m, k, c)
    pd.DataFrame({"time": np.arange(x.size) / FS_HZ, "base_acc": x, "seat_acc": y}).to_csv(path, index=False)
    return m, k, c


@pytest.fixture(scope="module")
def transmissibility_runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tr")
    m, k, c = sdof_record(folder / "seat_a.csv")
    sdof_record(folder / "seat_b.csv", gain=0.9)
    outs = []
    for name, files in (("one", ["seat_a.csv", "seat_b.csv"]), ("two", ["seat_b.csv"])):
        code, _, err = run(
            [
                "transmissibility",
                *[folder / f for f in files],
                "--json",
                folder / f"{name}.json",
                "--out",
                folder / name,
                "--segment-s",
                "10",
            ]
        )
        assert code == 0, err
        outs.append(folder / name)
    return outs, (m, k, c)


def figures_of(path: Path) -> list:
    return embedded_figures(Path(path).read_text(encoding="utf-8"))


def test_the_page_opens_without_network_and_says_the_verdict_first(optimize_runs):
    page = (optimize_runs[0] / "report.html").read_text(encoding="utf-8")
    res = json.loads((optimize_runs[0] / "result.json").read_text())
    # plotly's script is inside the page (once); the rest of it loads nothing: no <script src=...>, no
    # address (the browser test routes every request and fails on any)
    from plotly.offline import get_plotlyjs

    assert page.count(get_plotlyjs()) == 1
    rest = page.replace(get_plotlyjs(), "")
    assert "<script src" not in rest and "http" not in rest and "<link" not in rest
    verdict = page[page.index('class="verdict"') : page.index("</div>", page.index('class="verdict"'))]
    assert f"wrms = {res['f']:.6g} m/s^2" in verdict and "N s/m" in verdict
    assert page.index('class="verdict"') < page.index("<h2>")


def test_landscape_values_are_the_objective_of_a_direct_simulation(optimize_runs):
    from tuner.io.load import load_recording
    from tuner.models import seat
    from tuner.models.seat_simulator import simulate_seat
    from tuner.signals.paper import paper_wrms

    out = optimize_runs[0]
    ((_, traces),) = [f for f in figures_of(out / "report.html") if any(t.get("type") == "contour" for t in f[1])][:1]
    contour = traces[0]
    c1, c2, z = np.asarray(contour["x"]), np.asarray(contour["y"]), np.asarray(contour["z"], dtype=float)
    assert c1.size == c2.size == 31 and z.shape == (31, 31)  # z[j, i] at (C_1[i], C_2[j])
    rec = load_recording(out.parent / "rec.csv")
    picks = [(0, 0), (30, 30), (12, 25), (25, 7)]
    params = np.vstack([seat.parameter_matrix({"C_1": c1[i], "C_2": c2[j], "m": 65.0}) for i, j in picks])
    acc = simulate_seat(params, rec.base_acc, rec.fs_hz, outputs=("seat_acc",))["seat_acc"]
    for (i, j), a in zip(picks, acc):
        assert z[j, i] == pytest.approx(paper_wrms(a, rec.fs_hz), rel=1e-6)
    # the flat region's outline is drawn at 1.01 x the best feasible grid value, on the grid's best
    outline = next(t for t in traces if str(t.get("name", "")).startswith("flat region"))
    res = json.loads((out / "result.json").read_text())
    assert outline["contours"]["start"] == pytest.approx(1.01 * res["grid"]["best_f"], rel=1e-12)
    assert res["grid"]["best_f"] == pytest.approx(
        np.nanmin(np.where(np.asarray(res["grid"]["g_max"]) <= 0, np.asarray(res["grid"]["f"], dtype=float), np.inf)),
        rel=1e-12,
    )


def test_identify_overlays_the_recording_and_a_second_simulation(identify_run):
    from tuner.io.load import load_recording
    from tuner.models import seat
    from tuner.models.seat_simulator import simulate_seat

    out, rec_path = identify_run
    res = json.loads((out / "result.json").read_text())
    rec = load_recording(rec_path)
    figs = figures_of(out / "report.html")
    time_fig = next(t for _, t in figs if [tr.get("name") for tr in t] == ["measured", "simulated"])
    t_s = np.asarray(time_fig[0]["x"], dtype=float)
    k = np.rint(t_s * rec.fs_hz).astype(int)
    assert np.allclose(time_fig[0]["y"], rec.seat_acc[k], rtol=0, atol=1e-12)  # the CSV's own samples
    params = seat.parameter_matrix({"m": 65.0, **{n: v["value"] for n, v in res["params"].items()}})
    sim = simulate_seat(params, rec.base_acc, rec.fs_hz, outputs=("seat_acc",))["seat_acc"][0]
    assert np.allclose(time_fig[1]["y"], sim[k], rtol=1e-9, atol=1e-9)
    spectrum = next(t for _, t in figs if any(tr.get("name") == "measured |H1|" for tr in t))
    layout_axes = Path(out / "report.html").read_text().count('"type":"log"')
    assert layout_axes >= 3  # frequency (both rows) and |H1| on log axes
    assert {"measured |H1|", "simulated |H1|", "measured coherence"} <= {tr.get("name") for tr in spectrum}


def test_transmissibility_of_every_file_on_one_log_plot_is_the_analytic_sdof(transmissibility_runs):
    from test_transmissibility import analytic_t

    (one, _), (m, k, c) = transmissibility_runs
    ((_, traces),) = figures_of(one / "report.html")
    mags = [t for t in traces if str(t["name"]).endswith(": |H1|")]
    assert [t["name"] for t in mags] == ["seat_a.csv: |H1|", "seat_b.csv: |H1|"]
    f = np.asarray(mags[0]["x"], dtype=float)
    band = (f >= 0.5) & (f <= 15.0)
    truth = np.abs(analytic_t(f[band], m, k, c))
    assert np.asarray(mags[0]["y"])[band] == pytest.approx(truth, rel=0.04)
    assert np.asarray(mags[1]["y"])[band] == pytest.approx(0.9 * truth, rel=0.04)
    page = (one / "report.html").read_text()
    assert page.count('"type":"log"') >= 4  # three frequency axes and |H1|
    # the bins below 0.3 Hz carry no base power (the input's band): shaded, and named once in the legend
    from tuner.report.html import embedded_calls

    ((_, _, layout),) = embedded_calls(page)
    shades = [sh for sh in layout["shapes"] if sh["name"] == "seat_a.csv: coherence < 0.8 or base not excited"]
    assert sum(bool(sh.get("showlegend")) for sh in shades) == 1  # one legend entry for all its spans
    # shaded are exactly the bins of the run's JSON with coherence < 0.8 or a base 30 dB under its peak
    f = json.loads((one / "transmissibility.json").read_text())["files"][0]
    freq = np.asarray(f["f_hz"], dtype=float)
    psd = np.asarray(f["base_psd_m2_s4_per_hz"], dtype=float)
    low = (np.asarray(f["coherence"], dtype=float) < 0.8) | (psd < 1e-3 * psd.max())
    shaded = np.array([any(sh["x0"] <= v <= sh["x1"] for sh in shades) for v in freq])
    assert low[freq > 0].any() and np.array_equal(shaded[freq > 0], low[freq > 0])


def test_without_out_only_the_json_is_written_and_the_command_says_so(tmp_path, capsys):
    """A page is a run folder's file: transmissibility (and diagnose, damper) write report.html with --out
    only, never a file beside --json that nobody named; the last line and --help say so."""
    sdof_record(tmp_path / "seat.csv")
    before = set(os.listdir(tmp_path))
    code, out, err = run(["transmissibility", tmp_path / "seat.csv", "--json", tmp_path / "t.json"])
    assert code == 0, err
    assert set(os.listdir(tmp_path)) - before == {"t.json"}
    assert "no report.html: add --out DIR" in out
    from tuner.cli import _parser

    sub = next(a for a in _parser()._actions if a.dest == "command").choices
    for command in ("transmissibility", "diagnose", "damper"):
        out_help = next(a.help for a in sub[command]._actions if a.dest == "out")
        assert "report.html" in out_help and "without --out, only --json is written" in out_help, command


@pytest.fixture(scope="module")
def diagnose_run(tmp_path_factory):
    """001's story on short segments (test_cli's): identify on highway, hold out gravel."""
    from cli_inputs import DATA

    from tuner.io.load import load_recording
    from tuner.io.save import save_recording_csv

    folder = tmp_path_factory.mktemp("diag")
    paths = {}
    for name in ("highway_85kmh", "gravel_60kmh"):
        paths[name] = folder / f"{name}.csv"
        save_recording_csv(load_recording(DATA / f"{name}.csv").segment(0, 10), paths[name])
    (folder / "plots").mkdir()
    code, _, err = run(
        [
            "diagnose",
            "--train",
            paths["highway_85kmh"],
            "--holdout",
            paths["gravel_60kmh"],
            "--effects",
            "end_stop",
            "--no-swapped-split",
            "--json",
            folder / "plots" / "diagnose.json",
            "--out",
            folder / "plots",
        ]
    )  # --json the folder's own copy: one file, tuner's
    assert code == 0, err
    (folder / "stderr.txt").write_text(err)
    return folder


def test_diagnose_says_the_candidates_compile_apart_before_counting_their_fits(diagnose_run):
    err = (diagnose_run / "stderr.txt").read_text()
    ready = err.index("candidates: 1 simulator kernel ready in")
    assert ready < err.index("fitting candidate end_stop") < err.index("candidate end_stop fitted: 1/1 candidates")


def test_diagnose_writes_its_page_from_the_document_it_reports(diagnose_run):
    plots = diagnose_run / "plots"
    from tuner.io.outputs import read_manifest, sha256_of

    doc = json.loads((plots / "diagnose.json").read_text())
    assert read_manifest(plots)["files"]["diagnose.json"] == sha256_of(plots / "diagnose.json")
    page = (plots / "report.html").read_text()
    ladder = next(t for _, t in embedded_figures(page) if t[0].get("name") == "holdout gap")
    assert list(ladder[0]["x"]) == ["baseline"] and ladder[0]["y"][0] == doc["baseline"]["holdout_gap"]
    import html

    assert html.escape(f"Verdict: {doc['verdict']['effect']!r}") in page
    again = diagnose_run / "again.html"
    code, _, err = run(["report", plots, "--out", again])
    assert code == 0, err
    assert again.read_bytes() == (plots / "report.html").read_bytes()


@pytest.fixture(scope="module")
def sensitivity_run(tmp_path_factory):
    from cli_inputs import ROOT

    folder = tmp_path_factory.mktemp("sens")
    (folder / "rec.csv").write_text(tiny_csv_text(6.0))
    code, _, err = run(
        ["sensitivity", ROOT / "problems" / "c1c2_match.toml", "--records", folder / "rec.csv", "--out", folder / "s"]
    )
    assert code == 0, err
    return folder


def test_sensitivity_page_shows_eq10_of_a_direct_simulation(sensitivity_run):
    from tuner.io.load import load_recording
    from tuner.models import seat
    from tuner.models.seat_simulator import simulate_seat
    from tuner.signals.paper import paper_wrms

    tmp_path = sensitivity_run
    ((_, bars),) = embedded_figures((tmp_path / "s" / "report.html").read_text())
    assert [b["name"] for b in bars] == ["rec"]  # one condition: no "average" bars beside it
    shown = dict(zip(bars[0]["x"], bars[0]["y"]))
    rec = load_recording(tmp_path / "rec.csv")
    base = {n: v for n, v in seat.DEFAULTS.items()} | {"C_1": 653.6, "C_2": 429.5, "m": 65.0}
    for name in ("K_s1", "F_0", "C_2"):
        rows = np.vstack([seat.parameter_matrix(base | {name: base[name] * f}) for f in (1.0, 1.1, 0.9)])
        acc = simulate_seat(rows, rec.base_acc, rec.fs_hz, outputs=("seat_acc",))["seat_acc"]
        s0, sp, sm = (paper_wrms(a, rec.fs_hz) for a in acc)
        s_plus, s_minus = (sp - s0) / s0 / 0.1, (sm - s0) / s0 / -0.1
        assert shown[name] == pytest.approx(np.sqrt(0.5 * (abs(s_plus) + abs(s_minus))), rel=1e-6), name


def test_report_renders_a_run_again_exactly(optimize_runs, tmp_path):
    again = tmp_path / "again.html"
    code, out, err = run(["report", optimize_runs[0], "--out", again])
    assert code == 0, err
    assert again.read_bytes() == (optimize_runs[0] / "report.html").read_bytes()


def test_compare_two_runs_puts_their_numbers_side_by_side(optimize_runs, tmp_path):
    a, b = optimize_runs
    page = tmp_path / "ab.html"
    code, _, err = run(["report", a, b, "--out", page])
    assert code == 0, err
    text = page.read_text()
    ra, rb = (json.loads((r / "result.json").read_text()) for r in (a, b))
    pa = {p["name"]: p["value"] for p in ra["parameters"]}
    pb = {p["name"]: p["value"] for p in rb["parameters"]}
    for name in ("C_1", "C_2"):
        change = f"{100 * (pb[name] - pa[name]) / abs(pa[name]):+.3g} %"
        assert f"<td>{name}</td><td>N s/m</td><td>{pa[name]:.5g}</td><td>{pb[name]:.5g}</td><td>{change}</td>" in text
    assert f"{ra['f']:.6g}" in text and f"{rb['f']:.6g}" in text
    figs = embedded_figures(text)
    conv = next(t for _, t in figs if t[0].get("name") == "run1")
    assert [t["name"] for t in conv] == ["run1", "run2"]
    landscape = next(t for _, t in figs if t[0].get("type") == "contour")
    stars = {t["name"]: [t["x"][0], t["y"][0]] for t in landscape if str(t.get("name", "")).endswith("ga optimum")}
    assert stars == {"run1: ga optimum": pytest.approx(ra["x"]), "run2: ga optimum": pytest.approx(rb["x"])}


def test_compare_transmissibility_overlays_every_file_of_every_run(transmissibility_runs, tmp_path):
    (one, two), _ = transmissibility_runs
    code, _, err = run(["report", one, two, "--out", tmp_path / "c.html"])
    assert code == 0, err
    ((_, traces),) = embedded_figures((tmp_path / "c.html").read_text())
    assert [t["name"] for t in traces if str(t["name"]).endswith("|H1|")] == [
        "one: seat_a.csv: |H1|",
        "one: seat_b.csv: |H1|",
        "two: seat_b.csv: |H1|",
    ]


def test_compare_identify_runs_overlays_each_runs_model_on_the_measurement(identify_run, tmp_path):
    out, rec_path = identify_run
    prob = rec_path.parent / "tiny.toml"
    code, _, err = run(["identify", prob, "--out", tmp_path / "other", "--quiet", "--seed", 5])
    assert code == 0, err
    code, _, err = run(["report", out, tmp_path / "other", "--out", tmp_path / "c.html"])
    assert code == 0, err
    figs = embedded_figures((tmp_path / "c.html").read_text())
    overlay = next(t for _, t in figs if t[0].get("name") == "measured |H1|")
    assert [t["name"] for t in overlay] == ["measured |H1|", "run: simulated |H1|", "other: simulated |H1|"]
    for trace, folder in zip(overlay[1:], (out, tmp_path / "other")):
        fit = json.loads((folder / "result.json").read_text())["fits"][0]
        assert np.asarray(trace["y"], dtype=float) == pytest.approx(np.asarray(fit["h1_simulated"], dtype=float))


def test_diagnose_page_draws_the_restoring_force_and_compares_ladders(tmp_path):
    a = diagnosis_folder(tmp_path / "a", diagnosis_document(0.02))
    b = diagnosis_folder(tmp_path / "b", diagnosis_document(0.05))
    page = (a / "report.html").read_text()
    assert "main spring: hardening knee" in page and "the main spring hardens beyond +-20 mm" in page
    curve = next(t for _, t in embedded_figures(page) if t[0].get("name") == "fitted (end_stop)")
    x, force = np.asarray(curve[0]["x"]), np.asarray(curve[0]["y"])
    assert force[x == 0.03] == pytest.approx(2e4 * 0.03 + 4e6 * 0.01)  # 600 N spring + 40 kN past the knee
    code, _, err = run(["report", a, b, "--out", tmp_path / "ab.html"])
    assert code == 0, err
    text = (tmp_path / "ab.html").read_text()
    assert "<td>+ end_stop</td><td>0.02</td>" in text and "<td>+ end_stop</td><td>0.05</td>" in text


def test_report_refusals_are_one_message_exit_2(optimize_runs, transmissibility_runs, tmp_path):
    a, _ = optimize_runs
    (one, _), _ = transmissibility_runs
    code, _, err = run(["report", tmp_path / "nothing", "--out", tmp_path / "x.html"])
    assert_refused(code, err, "nothing", "RUN")
    (tmp_path / "empty").mkdir()
    code, _, err = run(["report", tmp_path / "empty", "--out", tmp_path / "x.html"])
    assert_refused(code, err, "empty", "is not a run folder")
    code, _, err = run(["report", a, one, "--out", tmp_path / "x.html"])
    assert_refused(code, err, "mixes kinds", "optimize", "transmissibility")
    odd = tmp_path / "odd"
    odd.mkdir()
    (odd / "result.json").write_text(json.dumps({"kind": "simulate"}))
    code, _, err = run(["report", odd, "--out", tmp_path / "x.html"])
    assert_refused(code, err, "result.json", "'simulate'")
    os.symlink(a, tmp_path / "link")
    code, _, err = run(["report", tmp_path / "link", "--out", tmp_path / "x.html"])
    assert_refused(code, err, "link")
    code, _, err = run(["report", a, "--out", a / "again.html"])  # a run folder holds its run's files
    assert_refused(code, err, "--out", "inside the run folder")
    edited = tmp_path / "edited"
    edited.mkdir()
    doc = json.loads((a / "result.json").read_text())
    del doc["f"]
    (edited / "result.json").write_text(json.dumps(doc))
    code, _, err = run(["report", edited, "--out", tmp_path / "x.html"])
    assert_refused(code, err, "result.json", "key 'f'")
    (tmp_path / "taken.html").write_text("mine")
    code, _, err = run(["report", a, "--out", tmp_path / "taken.html"])
    assert_refused(code, err, "taken.html", "--force")
    assert (tmp_path / "taken.html").read_text() == "mine" and not (tmp_path / "x.html").exists()


@pytest.fixture(scope="module")
def robust_run(tmp_path_factory):
    """A 4 x 4 design grid on 12 draws: 208 simulations of a 6 s record."""
    folder = tmp_path_factory.mktemp("robust")
    prob, _ = make_inputs(folder, OPTIMIZE, tiny_csv_text(6.0))
    code, _, err = run(["robust", prob, "--draws", 12, "--grid", 4, "--out", folder / "r", "--quiet"])
    assert code == 0, err
    return folder / "r"


def test_robust_page_maps_the_worst_decile_and_marks_both_optima(robust_run):
    from tuner.io.load import load_recording
    from tuner.models import seat
    from tuner.models.seat_simulator import simulate_seat
    from tuner.signals.paper import paper_wrms

    doc = json.loads((robust_run / "robust.json").read_text())
    frame = pd.read_csv(robust_run / "robust.csv")
    text = (robust_run / "report.html").read_text()
    import html

    assert text.index(html.escape(doc["sentence"][:60])) < text.index("<section")  # the verdict first
    ((_, traces),) = embedded_figures(text)
    heat = traces[0]
    assert heat["type"] == "heatmap" and doc["criterion"] == "worst_decile"
    # every cell is robust.csv's 90th percentile at that design (a pivot made apart from the page code)
    pivot = frame.pivot(index="C_2_Ns_per_m", columns="C_1_Ns_per_m", values="wrms_p90_m_per_s2")
    assert np.asarray(heat["x"], dtype=float) == pytest.approx(pivot.columns.to_numpy())
    assert np.asarray(heat["y"], dtype=float) == pytest.approx(pivot.index.to_numpy())
    assert np.asarray(heat["z"], dtype=float) == pytest.approx(pivot.to_numpy(), rel=1e-12)
    # the markers: the nominal optimum is the best feasible nominal design, the robust one the best worst
    # decile among the designs feasible on the draws as often as the best
    feasible = frame[frame.nominal_feasible]
    nominal = feasible.loc[feasible["wrms_nominal_m_per_s2"].idxmin()]
    pool = frame[frame.feasible_fraction >= frame.feasible_fraction.max()]
    robust = pool.loc[pool["wrms_p90_m_per_s2"].idxmin()]
    marks = {t["name"].split(" (")[0]: (t["x"][0], t["y"][0]) for t in traces[1:]}
    assert marks["nominal optimum"] == pytest.approx((nominal.C_1_Ns_per_m, nominal.C_2_Ns_per_m))
    assert marks["robust optimum"] == pytest.approx((robust.C_1_Ns_per_m, robust.C_2_Ns_per_m))
    gain = nominal.wrms_p90_m_per_s2 - robust.wrms_p90_m_per_s2
    assert doc["gain"] == pytest.approx(gain, rel=1e-9, abs=1e-15)
    assert f"<td>{doc['gain']:.5g}</td><td>{doc['gain_se']:.5g}</td>" in text
    # the nominal objective in the optima's table is the paper's weighted RMS of a direct simulation
    rec = load_recording(robust_run.parent / "rec.csv")
    params = seat.parameter_matrix({"C_1": nominal.C_1_Ns_per_m, "C_2": nominal.C_2_Ns_per_m, "m": 65.0})
    acc = simulate_seat(params, rec.base_acc, rec.fs_hz, outputs=("seat_acc",))["seat_acc"][0]
    assert nominal.wrms_nominal_m_per_s2 == pytest.approx(paper_wrms(acc, rec.fs_hz), rel=1e-6)
    assert (
        f"<td>nominal optimum</td><td>{nominal.C_1_Ns_per_m:.5g}</td><td>{nominal.C_2_Ns_per_m:.5g}</td>"
        f"<td>{nominal.wrms_nominal_m_per_s2:.5g}</td>"
    ) in text
    assert "C_1 [N s/m]" in text and "worst decile [m/s^2]" in text


def test_robust_page_of_one_design_parameter_draws_the_criterion_against_it(tmp_path):
    one = OPTIMIZE.replace('C_2 = { initial = 429.5, lower = 100, upper = 600, unit = "N s/m" }\n', "")
    prob, _ = make_inputs(tmp_path, one, tiny_csv_text(4.0))
    code, _, err = run(
        ["robust", prob, "--draws", 6, "--grid", 5, "--out", tmp_path / "r", "--quiet", "--criterion", "expected"]
    )
    assert code == 0, err
    frame = pd.read_csv(tmp_path / "r" / "robust.csv").sort_values("C_1_Ns_per_m")
    ((_, traces),) = embedded_figures((tmp_path / "r" / "report.html").read_text())
    line = next(t for t in traces if t.get("name") == "expected value")
    assert np.asarray(line["x"], dtype=float) == pytest.approx(frame.C_1_Ns_per_m.to_numpy())
    assert np.asarray(line["y"], dtype=float) == pytest.approx(frame.wrms_expected_m_per_s2.to_numpy(), rel=1e-12)
    robust = next(t for t in traces if t.get("name") == "robust optimum")
    best = frame.loc[frame.wrms_expected_m_per_s2.idxmin()]  # every design feasible here
    assert frame.feasible_fraction.min() == 1.0
    assert (robust["x"][0], robust["y"][0]) == pytest.approx((best.C_1_Ns_per_m, best.wrms_expected_m_per_s2))


def test_report_renders_a_robust_run_again_and_compares_two(robust_run, tmp_path):
    code, _, err = run(["report", robust_run, "--out", tmp_path / "again.html"])
    assert code == 0, err
    assert (tmp_path / "again.html").read_bytes() == (robust_run / "report.html").read_bytes()
    code, _, err = run(["report", robust_run, robust_run, "--out", tmp_path / "two.html"])
    assert code == 0, err
    doc = json.loads((robust_run / "robust.json").read_text())
    assert (
        f"<td>gain</td><td>m/s^2</td><td>{doc['gain']:.5g}</td><td>{doc['gain']:.5g}</td>"
        in (tmp_path / "two.html").read_text()
    )


DYNO_TESTS = ((1.0, 0.025), (4.0, 0.025), (3.0, 0.01), (8.0, 0.01))  # the fewest a model is chosen on


@pytest.fixture(scope="module")
def damper_run(tmp_path_factory, optimize_runs):
    """A series-stiffness damper (tuner.damper.simulate's solve_ivp truth) on four dyno tests, compared with
    the design (damper.csv) of an optimize run."""
    from tuner.damper import simulate as S

    folder = tmp_path_factory.mktemp("damper")
    sessions = S.simulate_session(S.MaxwellDamper(S.digressive(), 1.2e5), DYNO_TESTS, seed=11, cycles=7)
    paths = [S.write_csv(t, folder / f"dyno_{t.frequency_hz:g}hz_{t.amplitude_m * 1e3:g}mm.csv") for t in sessions]
    design = optimize_runs[0] / "damper.csv"
    code, _, err = run(["damper", *paths, "--json", folder / "d.json", "--out", folder / "dm", "--design", design])
    assert code == 0, err
    return folder / "dm", sessions, design


def test_damper_page_draws_the_loops_the_peak_curve_and_each_models_held_out_fit(damper_run):
    from tuner.report.html import embedded_calls

    out, sessions, design = damper_run
    doc = json.loads((out / "damper.json").read_text())
    assert doc == json.loads((out.parent / "d.json").read_text())  # --json and the folder's copy: one document
    text = (out / "report.html").read_text()
    import html

    assert text.index(html.escape(doc["verdict"][:50])) < text.index("<section")  # the verdict first
    figs = {layout["title"]["text"].split(":")[0]: traces for _, traces, layout in embedded_calls(text)}
    # F-x: each test's loop spans its stroke (the truth's amplitude, mm), and its area is the energy the
    # tests table states (shoelace of the drawn loop against the mean of F v over the period)
    amplitude = {f"{t.frequency_hz:g} Hz, ±{t.amplitude_m * 1e3:.3g} mm": t.amplitude_m * 1e3 for t in sessions}
    rows = {t["source"]: t for t in doc["tests"]}
    for trace in figs["F-x loops"]:
        x, f = np.asarray(trace["x"], dtype=float), np.asarray(trace["y"], dtype=float)
        assert 0.5 * np.ptp(x) == pytest.approx(amplitude[trace["name"]], rel=0.01)
        area_j = 0.5 * abs(np.sum(x[:-1] * f[1:] - x[1:] * f[:-1])) / 1e3
        source = next(t["source"] for t in doc["loops"] if t["label"] == trace["name"])
        assert area_j == pytest.approx(rows[source]["energy_per_cycle_j"], rel=0.01)
    # the peak curve: the measured points are damper.json's curve, the design's line is damper.csv itself
    peak = {t["name"]: t for t in figs["Peak force against peak velocity, per side"]}
    assert np.asarray(peak["rebound: measured"]["y"]) == pytest.approx(doc["curve"]["rebound_n"])
    table = pd.read_csv(design, comment="#")
    assert np.asarray(peak["compression: design (damper.csv)"]["y"], dtype=float) == pytest.approx(
        table["compression_N"].to_numpy()
    )
    # and the deviation table, computed here by linear interpolation of damper.csv at the measured speeds
    v = np.asarray(doc["curve"]["velocity_m_s"])
    inside = (v >= table.velocity_m_s.iloc[0]) & (v <= table.velocity_m_s.iloc[-1])
    designed = np.interp(v[inside], table.velocity_m_s, table.rebound_N)
    measured = np.asarray(doc["curve"]["rebound_n"])[inside]
    for vi, d, dev in zip(v[inside], designed, 100 * (measured - designed) / designed):
        assert f"<td>{vi:.5g}</td><td>{d:.5g}</td><td>{dev:.5g}</td>" in text
    # held out: every model's drawn prediction gives the holdout error its table states (on the fits' every
    # second phase; exactly for the force-velocity laws, to the kernel's step for the others)
    held = [traces for title, traces in figs.items() if title.startswith("Held out")]
    assert len(held) == len(doc["model"]["holdout_tests"]) == 1
    measured = np.asarray(held[0][0]["y"], dtype=float)[::2]
    for trace in held[0][1:]:
        name = trace["name"].split(" ")[0]
        f = np.asarray(trace["y"], dtype=float)[::2]
        error = np.sqrt(np.mean((f - measured) ** 2)) / np.sqrt(np.mean(measured**2))
        rel = 1e-9 if name in ("table", "digressive") else 0.05
        assert error == pytest.approx(doc["model"]["holdout_error"][name], rel=rel), name
        assert f"<td>{name}</td>" in text and f"{100 * doc['model']['holdout_error'][name]:.5g}" in text
    assert "holdout error [% of RMS force]" in text and "series stiffness [kN/m]" in text


def test_report_puts_a_measured_damper_beside_the_optimize_run_that_designed_it(damper_run, optimize_runs, tmp_path):
    out, _, design = damper_run
    code, _, err = run(["report", out, "--out", tmp_path / "again.html"])
    assert code == 0, err
    assert (tmp_path / "again.html").read_bytes() == (out / "report.html").read_bytes()
    code, stdout, err = run(["report", out, optimize_runs[0], "--out", tmp_path / "vs.html"])
    assert code == 0, err
    assert "1 damper run and 1 optimize run side by side" in stdout
    text = (tmp_path / "vs.html").read_text()
    ((_, traces),) = embedded_figures(text)
    by_name = {t["name"]: t for t in traces}
    table = pd.read_csv(design, comment="#")
    assert np.asarray(by_name["rebound: run1 (design)"]["y"], dtype=float) == pytest.approx(table.rebound_N.to_numpy())
    doc = json.loads((out / "damper.json").read_text())
    assert np.asarray(by_name["rebound: dm (measured)"]["y"]) == pytest.approx(doc["curve"]["rebound_n"])
    v = np.asarray(doc["curve"]["velocity_m_s"])
    designed = np.interp(v, table.velocity_m_s, table.compression_N)
    mean_dev = 100 * np.mean((np.asarray(doc["curve"]["compression_n"]) - designed) / designed)
    assert v.max() <= table.velocity_m_s.iloc[-1]
    assert "dm against run1: rebound" in text and f"compression {mean_dev:+.1f} % on average" in text
    # an optimize run that designed no damper cannot stand beside one
    bare = tmp_path / "bare"
    bare.mkdir()
    (bare / "result.json").write_text((optimize_runs[0] / "result.json").read_text())
    code, _, err = run(["report", out, bare, "--out", tmp_path / "x.html"])
    assert_refused(code, err, "bare", "damper.csv")


# ------------------------------------------------------------------ item 6: opened in Chromium
@pytest.fixture(scope="module")
def sobol_run(tmp_path_factory):
    from cli_inputs import ROOT

    folder = tmp_path_factory.mktemp("sobol")
    (folder / "rec.csv").write_text(tiny_csv_text(6.0))
    code, _, err = run(
        [
            "sensitivity",
            ROOT / "problems" / "c1c2_match.toml",
            "--records",
            folder / "rec.csv",
            "--method",
            "sobol",
            "--samples",
            "8",
            "--out",
            folder / "s",
        ]
    )
    assert code == 0, err
    return folder / "s"


def test_a_sobol_page_draws_the_indices_with_their_intervals_and_says_what_is_not_resolved(sobol_run):
    doc = json.loads((sobol_run / "sensitivity.json").read_text())
    html = (sobol_run / "report.html").read_text()
    ((_, bars),) = embedded_figures(html)
    assert [b["name"] for b in bars] == ["S1", "ST"]
    for b in bars:
        assert list(b["x"]) == doc["names"]
        np.testing.assert_allclose(b["y"], doc["indices"][b["name"]], rtol=1e-12)
        np.testing.assert_allclose(b["error_y"]["array"], doc["indices"][b["name"] + "_conf"], rtol=1e-12)
    st, conf = np.asarray(doc["indices"]["ST"]), np.asarray(doc["indices"]["ST_conf"])
    hi, lo = np.argsort(st)[::-1][:2]
    unresolved = st[hi] - conf[hi] <= st[lo] + conf[lo]  # 8 base samples: wide bootstrap intervals
    assert ("Not resolved" in doc["sentence"]) == unresolved
    assert html.index(doc["sentence"].split(":")[0]) < html.index("<section")  # the verdict first


@pytest.fixture(scope="module")
def browser():
    pytest.importorskip("playwright", reason="playwright is in the test extra: pip install -e '.[test]'")
    from tuner.report.browser import Browser

    with Browser() as b:
        yield b


def assert_seen(browser, path, min_plots: int):
    seen = browser.check(path)
    assert seen.network_requests == [], seen.network_requests
    assert seen.console_errors == [], seen.console_errors
    assert seen.n_plots >= min_plots and len(seen.plot_areas) >= min_plots, seen
    assert seen.blank_plots == [], seen.plot_areas
    return seen


@needs_chromium
def test_optimize_report_in_chromium(browser, optimize_runs):
    assert_seen(browser, optimize_runs[0] / "report.html", min_plots=2)  # landscape, convergence


@needs_chromium
def test_identify_report_in_chromium(browser, identify_run):
    out, _ = identify_run
    seen = assert_seen(browser, out / "report.html", min_plots=3)  # time, spectrum (2 axes), convergence
    assert len(seen.plot_areas) >= 4


@needs_chromium
def test_transmissibility_report_in_chromium(browser, transmissibility_runs):
    (one, _), _ = transmissibility_runs
    seen = assert_seen(browser, one / "report.html", min_plots=1)
    assert len(seen.plot_areas) == 3  # |H1|, phase, coherence


@needs_chromium
def test_sensitivity_report_in_chromium(browser, sensitivity_run, sobol_run):
    assert_seen(browser, sensitivity_run / "s" / "report.html", min_plots=1)
    assert_seen(browser, sobol_run / "report.html", min_plots=1)


@needs_chromium
def test_robust_report_in_chromium(browser, robust_run):
    assert_seen(browser, robust_run / "report.html", min_plots=1)  # the heatmap


@needs_chromium
def test_damper_reports_in_chromium(browser, damper_run, optimize_runs, tmp_path):
    out, _, _ = damper_run
    assert_seen(browser, out / "report.html", min_plots=4)  # F-x, F-v, peak curve, held-out fit
    code, _, err = run(["report", out, optimize_runs[0], "--out", tmp_path / "vs.html"])
    assert code == 0, err
    assert_seen(browser, tmp_path / "vs.html", min_plots=1)


@needs_chromium
def test_compare_page_in_chromium(browser, optimize_runs, tmp_path):
    from cli_inputs import run

    code, _, err = run(["report", *optimize_runs, "--out", tmp_path / "ab.html"])
    assert code == 0, err
    assert_seen(browser, tmp_path / "ab.html", min_plots=1)


@needs_chromium
def test_diagnose_report_in_chromium(browser, tmp_path):
    folder = diagnosis_folder(tmp_path / "d", diagnosis_document())
    assert_seen(browser, folder / "report.html", min_plots=2)  # ladder, restoring force


@needs_chromium
def test_the_checks_fail_a_blank_plot_and_a_network_request(browser, tmp_path):
    import plotly.graph_objects as go

    from tuner.report.html import Section, page

    blank = tmp_path / "blank.html"
    blank.write_text(
        page(
            "blank", ["nothing drawn"], [Section("empty", figures=[go.Figure().update_layout(template="plotly_white")])]
        )
    )
    seen = browser.check(blank)
    assert seen.n_plots == 1 and len(seen.blank_plots) == 1 and not seen.console_errors
    fetching = tmp_path / "fetch.html"
    fetching.write_text(
        '<html><body><img src="https://example.invalid/x.png"><script>console.error("boom")</script></body></html>'
    )
    seen = browser.check(fetching)
    assert seen.network_requests == ["https://example.invalid/x.png"]
    assert any("boom" in e for e in seen.console_errors)


def test_a_page_that_cannot_be_made_does_not_lose_the_run(tmp_path, monkeypatch):
    import tuner.report.pages as pages
    from tuner.errors import TunerInputError

    def broken(*a, **k):
        raise TunerInputError("no page today", source="report.html")

    monkeypatch.setattr(pages, "_render", broken)
    prob, _ = make_inputs(tmp_path, TINY_PROBLEM, tiny_csv_text(4.0))
    code, _, err = run(["identify", prob, "--out", tmp_path / "run", "--quiet", "--no-landscape"])
    assert code == 0, err
    assert "report.html not written: report.html: no page today" in err
    assert (tmp_path / "run" / "result.json").is_file() and not (tmp_path / "run" / "report.html").exists()


@needs_chromium
def test_hovering_a_pareto_design_shows_its_parameters_and_objectives(browser, pareto_run):
    """As a person reads it: the hover label of a design on the front names every column with its unit
    suffix and gives that design's numbers from pareto.csv."""
    frame = pd.read_csv(pareto_run / "pareto.csv")
    label = browser.hover_text(pareto_run / "report.html")
    rows = [" ".join(f"{c} {row[c]:.5g}" for c in frame.columns[:-1]) for _, row in frame.iterrows()]
    assert label.replace(" ", "") in [r.replace(" ", "") for r in rows], (label, rows[:3])


def test_an_unexplained_page_does_not_call_the_climbed_ladder_its_verdict():
    """An 'unexplained' verdict keeps the ladder it climbed (verdict.effects); the page's head says
    'unexplained' and names that ladder as climbed, not as the verdict (it read "Verdict:
    'end_stop', read by shape: ..." above "no candidate explains the gap")."""
    from tuner.report.diagnose_page import diagnose_page

    doc = diagnosis_document(0.15)
    doc["verdict"] = dict(
        doc["verdict"], effect="unexplained", confidence=None, summary="No candidate explains the gap"
    )
    page = diagnose_page(doc)
    import html

    assert html.escape("Verdict: 'unexplained' (the ladder climbed, not a finding: end_stop;") in page
    assert html.escape("Verdict: 'end_stop'") not in page
    assert html.escape(
        "Verdict: 'end_stop' (confidence 0.90), read by shape: main spring: hardening knee"
    ) in diagnose_page(diagnosis_document(0.02))
