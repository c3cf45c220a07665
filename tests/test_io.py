"""tuner.io: loading judged at the door, exact CSV round trip, atomic writes."""

from __future__ import annotations

import os
import stat
import warnings

import numpy as np
import pytest
import scipy.io

from tuner.errors import RecordingError, TunerInputError
from tuner.io import (
    Recording,
    atomic_path,
    atomic_write_bytes,
    atomic_write_text,
    load_recording,
    load_recordings,
    save_recording_csv,
)
from tuner.io.load import TIME_JITTER_TOL

FS = 200.0
N = 400


def signals(n=N, fs=FS, seed=0):
    rng = np.random.default_rng(seed)
    return {
        "time": np.arange(n) / fs,
        "base_acc": rng.normal(0.0, 0.8, n),
        "seat_acc": rng.normal(0.0, 0.5, n),
        "travel": rng.normal(0.0, 0.01, n),
    }


def csv_text(sig, names=None, comments=()):
    names = names or list(sig)
    rows = [",".join(repr(float(sig[n][k])) for n in names) for k in range(len(sig["time"]))]
    return "".join(f"# {c}\n" for c in comments) + ",".join(names) + "\n" + "\n".join(rows) + "\n"


def write(tmp_path, text, name="rec.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def refused(path, *fragments, **kw) -> str:
    """Loading fails with one RecordingError naming the file, every fragment and a fix."""
    with pytest.raises(RecordingError) as info:
        load_recording(path, **kw)
    message = str(info.value)
    assert str(path) in message
    assert "Fix:" in message
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"
    assert isinstance(info.value, TunerInputError) and info.value.exit_status == 2
    return message


# ---------------------------------------------------------------- good files


def test_csv_round_trip_is_exact(tmp_path):
    sig = signals()
    sig["base_acc"][3] = 0.1 + 0.2  # digits that %.6g would lose
    sig["seat_acc"][4] = -1.2345678901234567e-7
    rec = Recording(sig["time"], sig["base_acc"], sig["seat_acc"], sig["travel"], source="test 12\nrig")
    path = save_recording_csv(rec, tmp_path / "out.csv")
    back = load_recording(path, require=("seat_acc", "travel"))
    for name in ("time", "base_acc", "seat_acc", "travel"):
        assert np.array_equal(getattr(back, name), getattr(rec, name)), name
    assert back.source == str(path)
    assert back.fs_hz == pytest.approx(FS)
    assert any("source: test 12 rig" in c for c in back.meta["comments"])
    assert [p.name for p in tmp_path.iterdir()] == ["out.csv"]  # no temp file left


def test_csv_saves_only_signals_present(tmp_path):
    rec = Recording.from_base_acc(signals()["base_acc"], FS)
    path = save_recording_csv(rec, tmp_path / "base.csv")
    assert path.read_text().splitlines()[2] == "time,base_acc"
    back = load_recording(path)
    assert back.seat_acc is None and back.travel is None


def test_csv_tolerates_comments_extra_columns_order_bom_crlf_quotes(tmp_path):
    sig = signals()
    sig["temperature"] = np.full(N, 21.5)
    text = csv_text(sig, ["seat_acc", "temperature", "time", "base_acc"], comments=["rig 3", "µ sensor"])
    text = "\ufeff\n" + text.replace("\n", "\r\n").replace("temperature", '"temperature"')
    rec = load_recording(write(tmp_path, text), require="seat_acc")
    assert np.array_equal(rec.seat_acc, sig["seat_acc"]) and np.array_equal(rec.time, sig["time"])
    assert rec.meta["comments"] == ["rig 3", "µ sensor"]
    assert rec.meta["ignored_columns"] == ["temperature"]


def test_csv_latin1_comment_is_read(tmp_path):
    path = tmp_path / "latin.csv"
    path.write_bytes(csv_text(signals(), comments=["Temperatur 21 °C"]).encode("latin-1"))
    assert load_recording(path).meta["encoding"] == "latin-1"


@pytest.mark.parametrize("oned_as", ["row", "column"])
def test_mat_vectors(tmp_path, oned_as):
    sig = signals()
    path = tmp_path / "rec.mat"
    scipy.io.savemat(path, {**sig, "comment": "rig 3"}, oned_as=oned_as)
    rec = load_recording(path, require=("seat_acc", "travel"))
    assert np.array_equal(rec.base_acc, sig["base_acc"]) and rec.meta["format"] == "mat"
    assert rec.meta["ignored_variables"] == ["comment"]


def test_npz(tmp_path):
    sig = signals()
    path = tmp_path / "rec.npz"
    np.savez(path, **sig, extra=np.zeros(3))
    rec = load_recording(path, require=("seat_acc",))
    assert np.array_equal(rec.seat_acc, sig["seat_acc"]) and rec.meta["format"] == "npz"


def test_small_jitter_within_tolerance_is_accepted(tmp_path):
    sig = signals()
    sig["time"] = sig["time"] + np.r_[0.0, np.full(N - 1, 0.4 * TIME_JITTER_TOL / FS)] * (np.arange(N) % 2)
    load_recording(write(tmp_path, csv_text(sig)))


def test_plausible_si_signals_pass_unit_checks(tmp_path):
    sig = signals()
    sig["base_acc"] = 0.05 * sig["base_acc"]  # small RMS alone is not taken as g
    sig["seat_acc"] = sig["seat_acc"] + 0.3  # a modest offset is fine
    load_recording(write(tmp_path, csv_text(sig)))


# ---------------------------------------------------------------- the door: files


def test_file_not_found(tmp_path):
    refused(tmp_path / "missing.csv", "file not found")


def test_directory(tmp_path):
    refused(tmp_path, "is a directory")


def test_unknown_extension(tmp_path):
    message = refused(write(tmp_path, "x", "rec.xlsx"), "unknown extension '.xlsx'", ".csv, .mat, .npz")
    assert "time [s]" in message


@pytest.mark.parametrize("name", ["rec.csv", "rec.mat", "rec.npz"])
def test_empty_file(tmp_path, name):
    refused(write(tmp_path, "", name), "empty")


def test_only_comments(tmp_path):
    refused(write(tmp_path, "# nothing here\n\n"), "only comment lines, no header row")


def test_excel_file_renamed_csv(tmp_path):
    path = tmp_path / "rec.csv"
    path.write_bytes(b"PK\x03\x04\x00\x00" + bytes(100))
    refused(path, "zip archive", "save it as CSV")


# ---------------------------------------------------------------- the door: header


def test_missing_required_column(tmp_path):
    sig = signals()
    del sig["seat_acc"]
    refused(
        write(tmp_path, csv_text(sig)),
        "(line 1)",
        "required column 'seat_acc' missing",
        "add a column 'seat_acc' [m/s²]",
        require=("seat_acc",),
    )


def test_misspelt_column_suggests_the_known_name(tmp_path):
    text = csv_text(signals(), comments=["rig 3"]).replace("base_acc", "base_accel")
    message = refused(
        write(tmp_path, text),
        "(line 2)",
        "Column 'base_accel' is not a known name",
        "did you mean 'base_acc'?",
        "rename 'base_accel' to 'base_acc'",
    )
    assert message.count("Fix:") == 1


def test_two_missing_columns_are_never_told_to_rename_the_same_one(tmp_path):
    """'Floor accel' and 'Seat accel' (a field export): 'Seat accel' is the nearer spelling of both
    base_acc and seat_acc, and the fix for base_acc told the user to rename the seat's channel; each
    file column is now suggested for one missing name at most, the closest pair first."""
    text = csv_text(signals()).replace("base_acc", "Floor accel", 1).replace("seat_acc", "Seat accel", 1)
    path = write(tmp_path, text)
    both = refused(
        path,
        "did you mean 'seat_acc'?",
        "rename 'Seat accel' to 'seat_acc'",
        "add a column 'base_acc' [m/s²]",
        require=("base_acc", "seat_acc"),
    )
    # where only base_acc is required, 'Seat accel' is still seat_acc's, not offered for base_acc
    alone = refused(path, "add a column 'base_acc' [m/s²]", require=("base_acc",))
    for message in (both, alone):
        assert "did you mean 'base_acc'" not in message and "base_acc = 'Seat accel'" not in message


def test_header_names_are_matched_without_case_and_unit(tmp_path):
    """``Time [s]`` and ``SEAT_ACC`` as DAQ exports write them are tuner's time and seat_acc, read with the
    header's unit; the values are the file's own."""
    sig = signals()
    text = csv_text(sig).replace("time,", "Time [s],", 1).replace("seat_acc", "SEAT_ACC", 1)
    rec = load_recording(write(tmp_path, text))
    np.testing.assert_allclose(rec.time, sig["time"], rtol=1e-12)
    np.testing.assert_allclose(rec.seat_acc, sig["seat_acc"], rtol=1e-12)
    assert rec.read_as["units"]["time"] == "s"


def test_two_headers_one_name_but_case_are_refused_as_ambiguous(tmp_path):
    sig = signals()
    sig["BASE_ACC"] = sig["base_acc"]
    text = csv_text(sig).replace("base_acc", "Base_Acc", 1)
    refused(write(tmp_path, text), "could be 'base_acc'", "[columns] base_acc = 'Base_Acc'")


def test_misspelt_optional_column_warns(tmp_path):
    text = csv_text(signals()).replace("seat_acc", "seat_accel")
    with pytest.warns(UserWarning, match="'seat_accel' is not a known name and is ignored - did you mean 'seat_acc'"):
        rec = load_recording(write(tmp_path, text))
    assert rec.seat_acc is None


def test_duplicate_column(tmp_path):
    text = csv_text(signals(), ["time", "base_acc", "time"])
    refused(write(tmp_path, text), "(line 1)", "column 'time' appears 2 times (fields 1, 3)")


def test_semicolon_separated_is_read(tmp_path):
    # issue 11: was refused ("separated by semicolons"); DAQ exports write ';', so it is detected
    sig = signals()
    rec = load_recording(write(tmp_path, csv_text(sig).replace(",", ";")), require=("seat_acc", "travel"))
    for name in ("time", "base_acc", "seat_acc", "travel"):
        assert np.array_equal(getattr(rec, name), sig[name]), name
    assert rec.meta["delimiter"] == "';'" and rec.meta["decimal"] == "."


def test_units_in_header_are_honoured(tmp_path):
    # issue 11: 'time [ms]', 'base_acc [g]', 'travel [mm]' were refused; the units are now applied
    sig = signals()
    text = csv_text(
        {
            "time": sig["time"] * 1e3,
            "base_acc": sig["base_acc"] / 9.80665,
            "seat_acc": sig["seat_acc"],
            "travel": sig["travel"] * 1e3,
        }
    )
    text = text.replace("time,base_acc,seat_acc,travel", "time [ms],base_acc [g],seat_acc (m/s^2),travel [mm]", 1)
    rec = load_recording(write(tmp_path, text), require=("seat_acc", "travel"))
    assert rec.fs_hz == pytest.approx(FS, rel=1e-12)
    assert np.allclose(rec.base_acc, sig["base_acc"], rtol=1e-15, atol=0)
    assert np.array_equal(rec.seat_acc, sig["seat_acc"])  # declared SI: not touched
    assert np.allclose(rec.travel, sig["travel"], rtol=1e-15, atol=0)
    assert rec.read_as["units"] == {"time": "ms", "base_acc": "g", "seat_acc": "m/s^2", "travel": "mm"}
    assert rec.read_as["unit_from"]["base_acc"] == "file header"
    assert "base_acc<-'base_acc [g]' [g]" in rec.describe()


def test_si_assumed_is_said(tmp_path):
    rec = load_recording(write(tmp_path, csv_text(signals())))
    assert rec.read_as["unit_from"]["base_acc"].startswith("SI assumed: no units in file or map")
    assert "SI assumed" in rec.describe() and str(tmp_path / "rec.csv") in rec.describe()


def test_time_in_milliseconds_is_refused_without_a_rate_limit(tmp_path):
    sig = signals()
    sig["time"] = sig["time"] * 1000.0  # steps of 5: 0.2 Hz in s, 200 Hz in ms
    message = refused(
        write(tmp_path, csv_text(sig)),
        "(column 'time')",
        "looks like milliseconds",
        "0.2 Hz",
        '[units] time = "ms"',
        "'time [ms]'",
    )
    assert "200 Hz" in message


def test_acceleration_quiet_without_unit_is_read_as_si_and_warned(tmp_path):
    # 0.01 g and 0.05 g, or a quiet ride of 0.01 and 0.05 m/s²: both plausible, so read as m/s² and
    # said loudly with the fix (issue 32: a quiet record is never refused for being quiet)
    sig = signals()
    sig["base_acc"] = sig["base_acc"] / 9.80665 / 8  # 0.01 g
    sig["seat_acc"] = sig["seat_acc"] / 9.80665  # 0.05 g
    path = write(tmp_path, csv_text(sig))
    with pytest.warns(UserWarning, match=r"READ AS m/s²") as caught:
        rec = load_recording(path)
    message = str(caught[0].message)
    for fragment in (str(path), "(column 'base_acc')", 'base_acc = "g"', 'seat_acc = "g"'):
        assert fragment in message
    assert rec.read_as["warnings"] == [message]
    np.testing.assert_array_equal(rec.base_acc, sig["base_acc"])
    text = csv_text(sig).replace("base_acc,seat_acc", "base_acc [m/s^2],seat_acc [m/s^2]", 1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_recording(write(tmp_path, text, "declared.csv"))  # declared SI: believed, no warning


def test_constant_acceleration_is_refused(tmp_path):
    sig = signals()
    sig["seat_acc"] = np.zeros(N)
    refused(write(tmp_path, csv_text(sig)), "(column 'seat_acc')", "RMS is 0")


def test_header_row_missing(tmp_path):
    text = csv_text(signals()).split("\n", 1)[1]
    refused(write(tmp_path, text), "(line 1)", "header row is missing")


# ---------------------------------------------------------------- the door: cells


def test_non_numeric_cell_names_line_and_column(tmp_path):
    lines = csv_text(signals(), comments=["c"]).splitlines()
    lines[10] = lines[10].rsplit(",", 2)[0] + ",oops," + lines[10].rsplit(",", 1)[1]
    refused(
        write(tmp_path, "\n".join(lines)),
        "(line 11, column 'seat_acc')",
        "'oops' is not a number",
        "with '.' as the decimal point (e.g. 0.25 or -1.5e-3)",
    )


def test_non_numeric_cell_in_a_decimal_comma_file_gives_examples_with_commas(tmp_path):
    """The fix's examples are written the way the file writes its numbers (the German rig export)."""
    lines = ["time;base_acc;seat_acc;travel"] + [
        f"{i * 0.005:.3f};0,1;0,2;0,003".replace(".", ",", 1) for i in range(400)
    ]
    lines[11] = lines[11].rsplit(";", 2)[0] + ";oops;" + lines[11].rsplit(";", 1)[1]
    refused(
        write(tmp_path, "\n".join(lines)),
        "(line 12, column 'seat_acc')",
        "'oops' is not a number",
        "with ',' as the decimal point (e.g. 0,25 or -1,5e-3)",
    )


def test_empty_cell(tmp_path):
    lines = csv_text(signals()).splitlines()
    lines[5] = lines[5].split(",", 1)[0] + ",," + lines[5].split(",", 2)[2]
    refused(write(tmp_path, "\n".join(lines)), "(line 6, column 'base_acc')", "the cell is empty")


def test_wrong_number_of_fields_hints_decimal_comma(tmp_path):
    lines = csv_text(signals()).splitlines()
    lines[7] = lines[7] + ",5"
    refused(write(tmp_path, "\n".join(lines)), "(line 8)", "5 fields but the header (line 1) has 4", "decimal comma")


def test_comment_after_header(tmp_path):
    lines = csv_text(signals()).splitlines()
    lines.insert(20, "# pause")
    refused(write(tmp_path, "\n".join(lines)), "(line 21)", "only above the header")


@pytest.mark.parametrize("bad", ["nan", "inf", "-inf"])
def test_non_finite_csv_names_line_and_column(tmp_path, bad):
    lines = csv_text(signals()).splitlines()
    parts = lines[30].split(",")
    parts[3] = bad
    lines[30] = ",".join(parts)
    refused(write(tmp_path, "\n".join(lines)), "(line 31, column 'travel')", f"the value is {float(bad)!r}")


def test_non_finite_npz_names_field_and_index(tmp_path):
    sig = signals()
    sig["seat_acc"][[17, 40]] = np.nan
    path = tmp_path / "rec.npz"
    np.savez(path, **sig)
    refused(path, "(field 'seat_acc', index 17 (0-based))", "2 non-finite values")


# ---------------------------------------------------------------- the door: samples and time


@pytest.mark.parametrize("rows, said", [(0, "no data rows"), (1, "only 1 sample")])
def test_fewer_than_two_samples(tmp_path, rows, said):
    text = "\n".join(csv_text(signals()).splitlines()[: 1 + rows])
    refused(write(tmp_path, text), said, "at least 2")


def test_time_not_increasing_names_line(tmp_path):
    sig = signals()
    sig["time"][50:] -= 1.0  # two files joined
    refused(
        write(tmp_path, csv_text(sig)),
        "(line 52, column 'time')",
        "-0.75 s follows 0.245 s (line 51)",
        "must increase strictly",
    )


def test_time_repeated(tmp_path):
    sig = signals()
    sig["time"][9] = sig["time"][8]
    refused(write(tmp_path, csv_text(sig)), "(line 11, column 'time')", "0.04 s follows 0.04 s (line 10)")


def test_time_not_uniform_names_worst_line_and_tolerance(tmp_path):
    sig = signals()
    sig["time"][100:] += 0.3 / FS  # the worst step: 1.3 dt into sample 100
    sig["time"][200:] += 0.1 / FS
    refused(
        write(tmp_path, csv_text(sig)),
        "(line 102, column 'time')",
        "not uniformly sampled",
        "tolerance 0.001",
        "relative deviation of 0.3",
        "2 steps exceed it",
    )


def test_dropped_samples_are_counted(tmp_path):
    sig = {k: np.delete(v, [60, 61, 62]) for k, v in signals().items()}
    refused(write(tmp_path, csv_text(sig)), "(line 62, column 'time')", "about 3 samples missing")


def test_too_short_for_a_metric(tmp_path):
    refused(
        write(tmp_path, csv_text(signals())), "lasts 2 s (400 samples at 200 Hz)", "at least 60 s", min_duration_s=60
    )


def test_sampling_rate_too_low(tmp_path):
    message = refused(
        write(tmp_path, csv_text(signals())),
        "(column 'time')",
        "sampling rate is 200 Hz",
        "at least 320 Hz is needed",
        min_fs_hz=320,
    )
    assert "milliseconds" not in message


def test_time_in_milliseconds_hint(tmp_path):
    sig = signals()
    sig["time"] = sig["time"] * 1000.0
    refused(write(tmp_path, csv_text(sig)), "0.2 Hz", "milliseconds", min_fs_hz=160)


# ---------------------------------------------------------------- the door: units


@pytest.mark.parametrize("offset, sign", [(1.0, "- 1"), (-1.0, "+ 1")])
def test_acceleration_in_g_with_gravity(tmp_path, offset, sign):
    sig = signals()
    sig["seat_acc"] = offset + 0.05 * sig["seat_acc"]
    refused(
        write(tmp_path, csv_text(sig)),
        "(column 'seat_acc')",
        "looks like g with gravity",
        f"(seat_acc {sign}) * 9.80665",
        "check_units=False",
    )


def test_acceleration_with_gravity_in_m_s2(tmp_path):
    sig = signals()
    sig["base_acc"] = 9.81 + sig["base_acc"]
    refused(write(tmp_path, csv_text(sig)), "(column 'base_acc')", "gravity is included", "base_acc - 9.80665")


def test_travel_in_mm(tmp_path):
    sig = signals()
    sig["travel"] = 1000.0 * sig["travel"]
    refused(write(tmp_path, csv_text(sig)), "(column 'travel')", "looks like mm", "divide travel by 1000")


def test_unit_checks_can_be_switched_off(tmp_path):
    sig = signals()
    sig["base_acc"] = 1.0 + 0.01 * sig["base_acc"]
    rec = load_recording(write(tmp_path, csv_text(sig)), check_units=False)
    assert rec.base_acc.mean() == pytest.approx(1.0, abs=0.01)


def test_unit_check_on_mat_names_field(tmp_path):
    sig = signals()
    sig["base_acc"] = 9.81 + sig["base_acc"]
    path = tmp_path / "rec.mat"
    scipy.io.savemat(path, sig)
    refused(path, "(field 'base_acc')", "gravity is included")


# ---------------------------------------------------------------- the door: MAT and NPZ


def test_mat_misspelt_variable(tmp_path):
    sig = signals()
    sig["base_accel"] = sig.pop("base_acc")
    path = tmp_path / "rec.mat"
    scipy.io.savemat(path, sig)
    refused(path, "required variable 'base_acc' missing", "did you mean 'base_acc'?")


def test_mat_matrix_refused(tmp_path):
    sig = signals()
    sig["seat_acc"] = np.column_stack([sig["seat_acc"]] * 3)
    path = tmp_path / "rec.mat"
    scipy.io.savemat(path, sig)
    refused(path, "(field 'seat_acc')", "has shape 400x3")


def test_mat_text_variable_refused(tmp_path):
    path = tmp_path / "rec.mat"
    scipy.io.savemat(path, {**signals(), "travel": "n/a"})
    refused(path, "(field 'travel')", "is text")


def test_mat_length_mismatch(tmp_path):
    sig = signals()
    sig["seat_acc"] = sig["seat_acc"][:-1]
    path = tmp_path / "rec.mat"
    scipy.io.savemat(path, sig)
    refused(path, "(field 'seat_acc')", "399 samples but 'time' has 400")


def test_mat_struct(tmp_path):
    path = tmp_path / "rec.mat"
    scipy.io.savemat(path, {"data": signals()})
    refused(path, "(field 'data')", "fields of the struct 'data'", "'-struct', 'data'")


def test_mat_v73(tmp_path):
    path = tmp_path / "rec.mat"
    path.write_bytes(b"MATLAB 7.3 MAT-file".ljust(116, b" ") + bytes(8) + b"\x00\x02IM" + bytes(400))
    refused(path, "v7.3", "'-v7'")


def test_mat_damaged(tmp_path):
    path = tmp_path / "rec.mat"
    path.write_bytes(bytes(range(256)) * 2)
    refused(path, "not a readable MAT file")


def test_npz_object_array(tmp_path):
    path = tmp_path / "rec.npz"
    sig = signals()
    np.savez(path, **{**sig, "seat_acc": np.array([None] * N, dtype=object)})
    refused(path, "(field 'seat_acc')", "cannot be read", require="seat_acc")


def test_npy_named_npz(tmp_path):
    path = tmp_path / "rec.npz"
    with open(path, "wb") as f:
        np.save(f, np.zeros(10))
    refused(path, "single array", "np.savez")


def test_npz_damaged(tmp_path):
    refused(write(tmp_path, "not a zip", "rec.npz"), "not an .npz archive (it is not a zip file)")
    path = tmp_path / "cut.npz"
    np.savez(path, **signals())
    path.write_bytes(path.read_bytes()[:200])  # truncated download
    refused(path, "not a readable .npz archive")


# ---------------------------------------------------------------- several files, arguments


def test_load_recordings_reports_every_bad_file(tmp_path):
    good = write(tmp_path, csv_text(signals()), "good.csv")
    recs = load_recordings([good, good])
    assert len(recs) == 2
    missing = tmp_path / "missing.csv"
    short = write(tmp_path, "\n".join(csv_text(signals()).splitlines()[:2]), "short.csv")
    with pytest.raises(RecordingError) as info:
        load_recordings([good, missing, short])
    message = str(info.value)
    assert "2 of 3 recordings" in message and str(missing) in message and str(short) in message
    with pytest.raises(RecordingError, match="file not found"):
        load_recordings([good, missing])
    with pytest.raises(RecordingError, match="no recording files"):
        load_recordings([])
    with pytest.raises(TypeError, match="list of paths"):
        load_recordings(str(good))


def test_bad_arguments(tmp_path):
    path = write(tmp_path, csv_text(signals()))
    with pytest.raises(ValueError, match="Did you mean 'seat_acc'"):
        load_recording(path, require=("seat_accel",))
    with pytest.raises(ValueError, match="min_fs_hz must be a positive"):
        load_recording(path, min_fs_hz=-1)
    with pytest.raises(TypeError, match="path must be"):
        load_recording(3)


def test_save_refuses_what_cannot_load_back(tmp_path):
    rec = Recording.from_base_acc(np.r_[0.0, np.nan, 1.0], FS)
    with pytest.raises(RecordingError, match="field 'base_acc'.*nan at index 1"):
        save_recording_csv(rec, tmp_path / "x.csv")
    with pytest.raises(RecordingError, match="must end in .csv"):
        save_recording_csv(Recording.from_base_acc(np.zeros(3), FS), tmp_path / "x.txt")
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- atomic writes


def test_atomic_write_text_and_bytes(tmp_path):
    target = tmp_path / "r.txt"
    atomic_write_text(target, "one\n")
    atomic_write_text(target, "two\nλ\n")
    assert target.read_text(encoding="utf-8") == "two\nλ\n"
    atomic_write_bytes(tmp_path / "b.bin", b"\x00\x01")
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.bin", "r.txt"]
    with pytest.raises(TypeError):
        atomic_write_text(target, b"bytes")
    with pytest.raises(TypeError):
        atomic_write_bytes(target, "text")


@pytest.mark.parametrize("error", [RuntimeError, KeyboardInterrupt])
def test_atomic_path_failure_leaves_target_and_no_temp(tmp_path, error):
    target = tmp_path / "fit.npz"
    target.write_bytes(b"old")
    with pytest.raises(error):
        with atomic_path(target) as tmp:
            tmp.write_bytes(b"half")
            raise error("writer crashed")
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["fit.npz"]


def test_atomic_path_with_np_savez_keeps_suffix(tmp_path):
    target = tmp_path / "fit.npz"
    with atomic_path(target) as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".npz" and not tmp.exists()
        np.savez(tmp, x=np.arange(3))
    assert np.array_equal(np.load(target)["x"], np.arange(3))
    assert [p.name for p in tmp_path.iterdir()] == ["fit.npz"]


def test_atomic_path_nothing_written(tmp_path):
    target = tmp_path / "a.txt"
    target.write_text("old")
    with pytest.raises(FileNotFoundError, match="nothing was written"):
        with atomic_path(target):
            pass
    assert target.read_text() == "old"


def test_atomic_missing_directory(tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        atomic_write_text(tmp_path / "no" / "a.txt", "x")


@pytest.mark.skipif(os.name != "posix", reason="POSIX permission bits")
def test_atomic_keeps_permissions_of_replaced_file(tmp_path):
    target = tmp_path / "a.txt"
    target.write_text("old")
    os.chmod(target, 0o640)
    atomic_write_text(target, "new")
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o640


def test_atomic_write_replaces_a_link_and_never_writes_its_target(tmp_path):
    """A link at the target is replaced by the new file; what it pointed to is untouched (issue 28:
    a link named like an output made tuner overwrite an input recording with a PNG)."""
    victim = tmp_path / "recording.csv"
    victim.write_text("time,base_acc\n0,1\n")
    link = tmp_path / "fit.png"
    link.symlink_to(victim)
    atomic_write_text(link, "new")
    assert victim.read_text() == "time,base_acc\n0,1\n"
    assert not link.is_symlink() and link.read_text() == "new"
    with pytest.raises(FileExistsError, match="not a plain file"):
        with atomic_path(tmp_path / "plot.png") as tmp:
            tmp.symlink_to(victim)  # something put a link at the temporary's name
    assert victim.read_text() == "time,base_acc\n0,1\n" and not (tmp_path / "plot.png").exists()
