"""Reading and converting without silent damage (issue "Trustworthy by default"): units per
column in .mot files that OpenSim reads, plausibility checks on recordings, honest messages for
folders, 'nan' cells and UTF-16 text, and a quiet end when the output pipe closes."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from motionid.cli import main
from motionid.errors import MotionIdError, MotionIdWarning
from motionid.io import (
    detect_format,
    read_csv,
    read_dflow_mocap,
    read_mot,
    read_recording,
    read_table,
    write_csv,
    write_recording,
)
from motionid.recording import Recording

DATA = Path(__file__).parent / "data"
RAW = DATA / "rawdata.txt"
ROOT = Path(__file__).parent.parent


def error_of(fn, *args, **kwargs) -> str:
    with pytest.raises(MotionIdError) as info:
        fn(*args, **kwargs)
    return str(info.value)


# ---- a strict reader of the documented OpenSim .mot/.sto layout -------------------------------
def strict_mot(path: Path) -> tuple[dict[str, str], list[str], np.ndarray]:
    """The .mot/.sto layout as OpenSim documents it: a name line, ``key=value`` lines (``nRows``,
    ``nColumns`` whole numbers, ``inDegrees`` yes/no), ``endheader``, a tab-separated header
    whose first label is ``time`` and exactly ``nColumns`` labels, then ``nRows`` rows of
    ``nColumns`` numbers (``NaN`` allowed), time increasing. Anything else fails an assert."""
    lines = path.read_text().split("\n")
    assert lines[-1] == "", "the file ends with a newline"
    lines = lines[:-1]
    end = lines.index("endheader")
    settings = {}
    for line in lines[1:end]:
        if line.startswith("#"):
            continue
        key, value = line.split("=", 1)
        settings[key] = value
    n_rows, n_cols = int(settings["nRows"]), int(settings["nColumns"])
    assert settings["inDegrees"] in ("yes", "no")
    labels = lines[end + 1].split("\t")
    assert labels[0] == "time" and len(labels) == n_cols and len(set(labels)) == n_cols
    rows = [line.split("\t") for line in lines[end + 2:]]
    assert len(rows) == n_rows
    assert all(len(r) == n_cols for r in rows)
    values = np.array([[float(x) for x in r] for r in rows])
    assert np.all(np.diff(values[:, 0]) > 0)
    return settings, labels, values


# ---- convert rawdata.txt --to raw.mot ---------------------------------------------------------
def test_convert_to_mot_keeps_units_per_column_and_reads_back_equal(tmp_path, capsys):
    out = tmp_path / "raw.mot"
    assert main(["convert", str(RAW), "--to", str(out)]) == 0
    table = read_table(RAW)
    settings, labels, values = strict_mot(out)
    assert settings["inDegrees"] == "no"  # markers [m] and forces [N]: nothing in degrees
    col = {c: values[:, j] for j, c in enumerate(labels)}
    np.testing.assert_allclose(col["RSHO.PosX"][0], 0.66164)  # metres, not 37.9
    np.testing.assert_allclose(col["FP2.ForX"][0], -2.55215)  # newtons, not x 57.3
    assert np.isnan(col["RLM.PosX"]).sum() == np.isnan(table.channel("RLM.PosX")).sum() > 0
    back = read_mot(out)
    assert back.units == table.units
    for c in table.columns:
        np.testing.assert_allclose(back.channel(c), table.channel(c), rtol=1e-11, equal_nan=True)
    np.testing.assert_allclose(back.time, table.time)


def test_mot_angles_in_degrees_others_unchanged_round_trip(tmp_path):
    from motionid.io import write_mot

    t = np.linspace(0, 1, 11)
    cols = {"time": t, "knee_angle": 0.3 * t, "knee_velocity": 0.3 + 0 * t,
            "knee_moment": 2 * t, "HEAD.Ang": 20 * t, "T1.PosX": 0.5 + t}
    units = {"knee_angle": "rad", "knee_velocity": "rad/s", "knee_moment": "N*m/kg",
             "HEAD.Ang": "deg", "T1.PosX": "m"}
    p = write_mot(cols, tmp_path / "x.mot", units=units)
    settings, labels, values = strict_mot(p)
    assert settings["inDegrees"] == "yes"
    np.testing.assert_allclose(values[:, 1], np.degrees(0.3 * t))
    np.testing.assert_allclose(values[:, 3], 2 * t)  # a moment is not an angle
    np.testing.assert_allclose(values[:, 5], 0.5 + t)
    back = read_mot(p)
    assert back.units == units
    for c in units:
        np.testing.assert_allclose(back.channel(c), cols[c], rtol=1e-11)


_OPENSIM_READ = """
import json, sys
import opensim
table = opensim.TimeSeriesTable(sys.argv[1])
storage = opensim.Storage(sys.argv[1])
print(json.dumps({"rows": table.getNumRows(), "labels": list(table.getColumnLabels()),
                  "values": [[None if v != v else v for v in row]
                             for row in table.getMatrix().to_numpy().tolist()],
                  "inDegrees": table.getTableMetaDataAsString("inDegrees"),
                  "storage_rows": storage.getSize(), "storage_degrees": storage.isInDegrees()}))
"""


def opensim_read(path: Path) -> dict:
    """What OpenSim's own readers (TimeSeriesTable, the legacy Storage) make of ``path``, in a
    process of their own: the opensim package brings its own CasADi libraries and sets
    LD_LIBRARY_PATH, so it cannot share a process (or an environment) with motionid's."""
    import json

    probe = subprocess.run([sys.executable, "-c", "import opensim"], capture_output=True,
                           cwd=path.parent, timeout=120)
    if probe.returncode != 0:
        pytest.skip("the opensim package is not installed or does not import")
    proc = subprocess.run([sys.executable, "-c", _OPENSIM_READ, str(path)], capture_output=True,
                          cwd=path.parent, timeout=120, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_opensim_reads_the_converted_file(tmp_path):
    out = tmp_path / "raw.mot"
    assert main(["convert", str(RAW), "--to", str(out)]) == 0
    got = opensim_read(out)
    assert got["rows"] == 301 and got["inDegrees"] == "no"
    labels = got["labels"]
    assert labels[0] == "RSHO.PosX"
    values = np.array(got["values"], dtype=float)
    raw = read_table(RAW)
    np.testing.assert_allclose(values[:, labels.index("RSHO.PosY")], raw.channel("RSHO.PosY"))
    np.testing.assert_allclose(values[:, labels.index("FP2.ForY")], raw.channel("FP2.ForY"))
    np.testing.assert_array_equal(np.isnan(values[:, labels.index("RLM.PosX")]),
                                  np.isnan(raw.channel("RLM.PosX")))


def test_simulate_writes_a_mot_that_reads_back_equal_to_its_csv(tmp_path):
    mot, csv = tmp_path / "sim.mot", tmp_path / "sim.csv"
    for p in (mot, csv):
        assert main(["simulate", "--duration", "2", "--output", str(p)]) == 0
    assert not mot.read_text().startswith("#")  # a .mot header, not CSV text
    settings, labels, _ = strict_mot(mot)
    assert settings["inDegrees"] == "yes" and labels[:3] == ["time", "ankle_angle", "hip_angle"]
    a, b = read_recording(mot), read_recording(csv)
    np.testing.assert_allclose(a.time, b.time)
    for j in ("ankle", "hip"):
        np.testing.assert_allclose(a.angles[j], b.angles[j], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(a.rates[j], b.rates[j], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a.platform_acceleration, b.platform_acceleration, rtol=1e-9)
    np.testing.assert_allclose(a.platform_velocity, b.platform_velocity, rtol=1e-9, atol=1e-12)


def test_simulate_refuses_an_unknown_extension_before_simulating(tmp_path, capsys):
    assert main(["simulate", "--duration", "200", "--output", str(tmp_path / "sim.txt")]) == 2
    assert "a recording is written as .csv, .mot, .sto" in capsys.readouterr().err
    assert not (tmp_path / "sim.txt").exists()


def test_opensim_reads_a_written_recording(tmp_path):
    rec = _recording(np.linspace(0, 2, 201))
    p = write_recording(rec, tmp_path / "r.sto")
    got = opensim_read(p)
    values = np.array(got["values"], dtype=float)
    assert got["labels"][:2] == ["ankle_angle", "hip_angle"] and got["inDegrees"] == "yes"
    np.testing.assert_allclose(values[:, 0], np.degrees(rec.angles["ankle"]), rtol=1e-10)
    assert got["storage_rows"] == 201 and got["storage_degrees"]  # the legacy reader too


# ---- plausibility on reading -------------------------------------------------------------------
def _recording(t, ankle=None, hip=None, acc=None, vel=None, rates=None) -> Recording:
    ankle = 0.02 * np.sin(2 * t) if ankle is None else ankle
    hip = -0.03 * np.sin(3 * t) if hip is None else hip
    acc = 0.5 * np.sin(5 * t) if acc is None else acc
    vel = -0.1 * np.cos(5 * t) if vel is None else vel
    return Recording(time=t, angles={"ankle": ankle, "hip": hip}, platform_acceleration=acc,
                     platform_velocity=vel, rates=rates)


def _read(tmp_path, rec) -> Recording:
    return read_recording(write_csv(rec, tmp_path / "r.csv"))


def test_degrees_in_a_radian_column_are_refused(tmp_path):
    t = np.linspace(0, 10, 1001)
    rec = _recording(t, ankle=3.0 * np.sin(t))  # +-3 "rad": degrees
    msg = error_of(_read, tmp_path, rec)
    assert "column 'ankle_angle': 3 rad (171.9 deg)" in msg
    assert "degrees in a radian column" in msg


def test_joint_rates_in_degrees_per_second_are_refused(tmp_path):
    t = np.linspace(0, 10, 1001)
    rec = _recording(t)
    rates = {"ankle": np.degrees(np.gradient(rec.angles["ankle"], t)),
             "hip": np.gradient(rec.angles["hip"], t)}
    msg = error_of(_read, tmp_path, _recording(t, rates=rates))
    assert "column 'ankle_rate'" in msg and "57.3 times the derivative" in msg


def test_a_gap_of_seconds_in_the_time_stamps_is_warned_about(tmp_path):
    t = np.concatenate([np.arange(0, 5, 0.01), np.arange(7.5, 10, 0.01)])
    with pytest.warns(MotionIdWarning, match=r"column 'time': 1 gap\(s\).* the longest 2\.51 s "
                                             r"from t = 4\.99 s to 7\.5 s"):
        _read(tmp_path, _recording(t))


def test_a_constant_velocity_column_is_refused_a_still_platform_warned(tmp_path):
    t = np.linspace(0, 10, 1001)
    msg = error_of(_read, tmp_path, _recording(t, vel=np.zeros_like(t)))
    assert "column 'platform_velocity': constant (0 m/s) while 'platform_acceleration' " \
           "varies" in msg
    with pytest.warns(MotionIdWarning, match="the platform does not move"):
        _read(tmp_path, _recording(t, acc=np.zeros_like(t), vel=np.zeros_like(t)))


def test_constant_angle_or_rate_columns_are_warned_about(tmp_path):
    t = np.linspace(0, 10, 1001)
    with pytest.warns(MotionIdWarning, match=r"column 'hip_angle': constant \(0\.02 rad\)"):
        _read(tmp_path, _recording(t, hip=0.02 + 0 * t))
    rates = {"ankle": np.zeros_like(t), "hip": np.gradient(-0.03 * np.sin(3 * t), t)}
    with pytest.warns(MotionIdWarning, match=r"column 'ankle_rate': constant \(0 rad/s\)"):
        _read(tmp_path, _recording(t, rates=rates))


def test_a_velocity_of_the_wrong_sign_is_warned_about(tmp_path):
    t = np.linspace(0, 10, 1001)
    with pytest.warns(MotionIdWarning, match="one of them has the wrong sign"):
        _read(tmp_path, _recording(t, vel=0.1 * np.cos(5 * t)))


def test_a_plausible_recording_reads_without_warnings(tmp_path):
    t = np.linspace(0, 10, 1001)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rec = _read(tmp_path, _recording(t))
    assert rec.time.size == 1001


def _excerpt(folder: Path, joints: str, sway: str) -> Path:
    folder.mkdir()
    t = np.arange(0, 2, 0.01)
    j = np.column_stack([t, np.sin(t), np.cos(t), np.cos(t), -np.sin(t)])
    s = np.column_stack([t, 0.01 * np.sin(5 * t), 0.05 * np.cos(5 * t), -0.25 * np.sin(5 * t)])
    np.savetxt(folder / joints, j)
    np.savetxt(folder / sway, s)
    return folder


def test_joints_and_sway_of_different_trials_are_refused(tmp_path):
    folder = _excerpt(tmp_path / "mixed", "JointsGF0003.txt", "Sway0004.txt")
    msg = error_of(read_recording, folder)
    assert "JointsGF0003.txt is trial 0003 but Sway0004.txt is trial 0004" in msg
    ok = _excerpt(tmp_path / "same", "JointsGF0003.txt", "Sway0003.txt")
    assert read_recording(ok).time.size == 200


def test_identify_refuses_a_bad_recording_in_one_line(tmp_path, capsys):
    t = np.linspace(0, 10, 1001)
    p = write_csv(_recording(t, hip=4.0 * np.sin(t)), tmp_path / "deg.csv")
    assert main(["identify", str(p), "--output", str(tmp_path / "r.json")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "column 'hip_angle'" in err and "Traceback" not in err


# ---- honest messages ------------------------------------------------------------------------
def test_inspect_on_an_excerpt_folder_shows_the_recording(tmp_path, capsys):
    folder = _excerpt(tmp_path / "ex", "JointsGF0003.txt", "Sway0003.txt")
    assert main(["inspect", str(folder)]) == 0
    out = capsys.readouterr().out
    assert "excerpt folder, JointsGF0003.txt + Sway0003.txt" in out
    assert "200 samples, 100 Hz" in out and "ankle_angle [rad]" in out


def test_inspect_on_another_folder_says_it_is_a_folder(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("x")
    assert main(["inspect", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "is a folder" in err and "does not exist" not in err and "notes.txt" in err
    assert "is a folder" in error_of(detect_format, tmp_path)


def test_a_nan_cell_is_called_nan_and_an_empty_one_empty(tmp_path):
    head = "time,ankle_angle,hip_angle,platform_acceleration\n0,0.01,0.02,0\n"
    for cell, shown in (("nan", "'nan' is not a number (a missing value"),
                        ("", "an empty cell is not a number")):
        p = tmp_path / "c.csv"
        p.write_text(head + f"0.01,{cell},0.02,0\n0.02,0.01,0.02,0\n")
        msg = error_of(read_csv, p)
        assert f"data row 2, column 'ankle_angle': {shown}" in msg


@pytest.mark.parametrize("encoding", ["utf-16", "utf-16-le", "utf-16-be", "utf-8-sig"])
def test_utf16_and_bom_text_is_read_not_called_binary(tmp_path, encoding):
    t = np.linspace(0, 2, 201)
    plain = write_csv(_recording(t), tmp_path / "plain.csv")
    wide = tmp_path / "wide.csv"
    wide.write_bytes(plain.read_text().encode(encoding))
    a, b = read_recording(plain), read_recording(wide)
    np.testing.assert_array_equal(a.angles["ankle"], b.angles["ankle"])
    mocap = tmp_path / "mocap.txt"
    mocap.write_bytes("TimeStamp\tA.PosX\tA.PosY\n1.00\t0.1\t1.0\n1.01\t0.2\t1.1\n"
                      .encode(encoding))
    assert detect_format(mocap) == "dflow-mocap"
    np.testing.assert_allclose(read_dflow_mocap(mocap).channel("A.PosY"), [1.0, 1.1])


def test_inspect_into_a_closed_pipe_ends_quietly(tmp_path):
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader (| head) has gone
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, "-m", "motionid.cli", "inspect", str(RAW)],
                          stdout=write_end, stderr=subprocess.PIPE, env=env, cwd=ROOT,
                          timeout=120)
    os.close(write_end)
    assert proc.returncode == 141
    assert b"Traceback" not in proc.stderr and b"BrokenPipeError" not in proc.stderr
