"""Readers and writers of lab formats: D-Flow mocap/record/meta, Motion, OpenSim, CSV, C3D.

Real files (tests/data/README.md): ``rawdata.txt`` (GaitAnalysisToolKit mocap export, 2-D),
``meta-sample-full.yml``; ``record-events-handmade.txt`` is a D-Flow record-module file with events
written by hand in the documented layout (event comment blocks between rows). No raw
standing-dataset Mocap/Record export, Motion file, .trc, .mot or C3D file is available here: those
tests use small files written by hand (or by ``tests/data/make_dflow_fixture.py``) in exactly the
documented layout.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from motionid.errors import MotionIdError
from motionid.io import (
    SignalTable,
    detect_format,
    read_dflow_meta,
    read_dflow_mocap,
    read_dflow_record,
    read_dflow_trial,
    read_mot,
    read_motion,
    read_table,
    read_table_csv,
    read_trc,
    write_mot,
    write_signal_table,
    write_table_csv,
    write_trc,
)

DATA = Path(__file__).parent / "data"
RAW = DATA / "rawdata.txt"
DFLOW = DATA / "dflow"


def error_of(fn, *args, **kwargs) -> str:
    with pytest.raises(MotionIdError) as exc:
        fn(*args, **kwargs)
    return str(exc.value)


# ---- D-Flow ---------------------------------------------------------------------------------
def test_rawdata_is_read_as_a_sagittal_mocap_table():
    t = read_dflow_mocap(RAW)
    assert t.frame == "sagittal"
    assert t.time.size == 301 and t.time[0] == 7.0 and t.time[-1] == pytest.approx(10.0)
    assert t.rate_hz == pytest.approx(100.0)
    assert t.markers == ["RSHO", "RGTRO", "RLEK", "RLM", "RHEE", "RMT5"]
    assert t.units["FP2.ForY"] == "N" and t.units["FP2.MomZ"] == "N*m"
    assert t.units["RLM.PosX"] == "m"
    # the file's 'NaN' cells are missing marker samples: 5 for RLM, none for RHEE
    assert np.isnan(t.marker("RLM")[:, 0]).sum() == 5
    assert not np.isnan(t.marker("RHEE")).any()
    # first row, as written: 7.00 0.66164 1.3865 ...
    assert t.marker("RSHO")[0].tolist() == [0.66164, 1.3865]
    assert t.channel("FP2.ForY")[1] == pytest.approx(1.13969)
    # vertical force of the body during stance reaches about one body weight (67.2 kg)
    assert 600 < t.channel("FP2.ForY").max() < 800


def test_dflow_mocap_3d_fixture_units_frame_and_zero_gaps():
    t = read_dflow_mocap(DFLOW / "mocap-module-001.txt")
    assert t.frame == "dflow" and len(t.markers) == 17
    assert t.units["FrameNumber"] == "1" and t.units["Channel1.Anlg"] == "V"
    assert t.units["FP1.CopX"] == "m" and t.units["FP1.MomY"] == "N*m"
    # missing marker samples are written as exact zeros and kept as such by the reader
    assert (t.marker("RLM")[50:55] == 0).all()
    # forward = -Z in D-Flow axes: the platform moves 2 cm forward at t - 100 = 0.625 s
    fwd = t.sagittal("T2")[:, 0]
    assert fwd.max() == pytest.approx(0.02, abs=2e-4)


def test_record_file_events_from_a_handmade_record_file():
    t = read_dflow_record(DATA / "record-events-handmade.txt")
    assert t.columns == ["LeftBeltSpeed", "RightBeltSpeed"]
    assert t.units["LeftBeltSpeed"] == "m/s"
    # an event's time is the time of the row after its comment block
    assert t.events == {"A": [100.01], "B": [130.03], "C": [190.05]}


def test_meta_sample_and_trial_with_channel_map_and_event_names():
    meta = read_dflow_meta(DATA / "meta-sample-full.yml")
    assert meta["subject"]["mass"] == 70.1 and meta["subject"]["height"] == 1.82
    assert meta["trial"]["analog-channel-map"]["Channel14.Anlg"] == "Front_Left_AccX"
    mocap, record, _ = read_dflow_trial(DFLOW / "meta-001.yml")
    assert "Front_Left_AccX" in mocap.columns and "Channel4.Anlg" not in mocap.columns
    assert record.events["force plate zeroing begins"] == [pytest.approx(100.100886)]
    table = read_table(DFLOW / "meta-001.yml")
    assert set(table.events) == {"force plate zeroing begins", "walking begins"}


def test_meta_with_bad_mass_names_the_value(tmp_path):
    p = tmp_path / "meta.yml"
    p.write_text("subject:\n    mass: 70100\n")
    assert "mass = 70100" in error_of(read_dflow_meta, p)
    p.write_text("subject: [unclosed\n")
    assert "not valid YAML" in error_of(read_dflow_meta, p)


def test_motion_file_degrees_to_radians(tmp_path):
    # Hand-written in the layout described for the processed Motion*.txt files.
    p = tmp_path / "Motion0003.txt"
    p.write_text("Time\tAnkleAngle\tAnkleVelocity\tAnkleMoment\tAnkleForceY\n"
                 "0.00\t1.0\t10.0\t-50.0\t700\n0.01\t2.0\t20.0\t-51.0\t701\n"
                 "0.02\t3.0\t30.0\t-52.0\t702\n")
    assert detect_format(p) == "motion"
    t = read_motion(p)
    assert t.channel("AnkleAngle")[2] == pytest.approx(np.deg2rad(3.0))
    assert t.units == {"AnkleAngle": "rad", "AnkleVelocity": "rad/s", "AnkleMoment": "N*m",
                       "AnkleForceY": "N"}


# ---- OpenSim --------------------------------------------------------------------------------
TRC = """PathFileType\t4\t(X/Y/Z)\twalk.trc
DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames
100.00\t100.00\t3\t2\tmm\t100.00\t1\t3
Frame#\tTime\tRHEE\t\t\tRMT5\t\t
\t\tX1\tY1\tZ1\tX2\tY2\tZ2

1\t0.000\t100.0\t50.0\t200.0\t300.0\t40.0\t210.0
2\t0.010\t101.0\t51.0\t201.0\t\t\t
3\t0.020\t102.0\t52.0\t202.0\t302.0\t42.0\t212.0
"""


def test_trc_hand_written_mm_to_m_and_missing_cells(tmp_path):
    p = tmp_path / "walk.trc"
    p.write_text(TRC)
    t = read_trc(p)
    assert t.frame == "opensim" and t.markers == ["RHEE", "RMT5"]
    np.testing.assert_allclose(t.marker("RHEE")[2], [0.102, 0.052, 0.202])
    assert np.isnan(t.marker("RMT5")[1]).all() and t.marker("RMT5")[2, 0] == pytest.approx(0.302)
    out = write_trc(t, tmp_path / "again.trc")
    back = read_trc(out)
    np.testing.assert_allclose(back.marker("RHEE"), t.marker("RHEE"), atol=1e-8)
    assert np.isnan(back.marker("RMT5")[1]).all()


def test_trc_errors_name_the_line(tmp_path):
    p = tmp_path / "bad.trc"
    p.write_text(TRC.replace("\tmm\t", "\tinches\t"))
    assert "line 3: Units 'inches'" in error_of(read_trc, p)
    p.write_text(TRC.replace("3\t0.020", "3\t0.010"))
    msg = error_of(read_trc, p)
    assert "line 9" in msg and "repeats" in msg


def test_mot_round_trip_degrees(tmp_path):
    t = np.linspace(0, 1, 11)
    cols = {"time": t, "knee_angle": 0.5 * np.sin(t), "knee_moment": 40 * t}
    p = write_mot(cols, tmp_path / "x.mot", comment="test")
    text = p.read_text()
    assert "inDegrees=yes" in text and "nRows=11" in text
    # the angle is written in degrees, as OpenSim expects with inDegrees=yes
    assert f"{np.rad2deg(0.5 * np.sin(1.0)):.8g}" in text.splitlines()[-1]
    back = read_mot(p)
    np.testing.assert_allclose(back.channel("knee_angle"), cols["knee_angle"], rtol=1e-7)
    assert back.units["knee_angle"] == "rad" and back.units["knee_moment"] == "N*m"


def test_mot_truncated_against_nrows(tmp_path):
    p = tmp_path / "x.mot"
    p.write_text("x\nversion=1\nnRows=3\nnColumns=2\ninDegrees=no\nendheader\ntime\ta\n"
                 "0\t1\n0.1\t2\n")
    assert "nRows=3" in error_of(read_mot, p)


# ---- plain CSV ------------------------------------------------------------------------------
def test_csv_table_units_and_round_trip(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("# frame: sagittal\ntime,knee_angle [deg],A.PosX [mm],A.PosY\n"
                 "0,10,1000,0.5\n0.5,20,,0.6\n1.0,30,1200,0.7\n")
    t = read_table_csv(p)
    assert t.frame == "sagittal"
    assert t.channel("knee_angle")[1] == pytest.approx(np.deg2rad(20))
    assert t.channel("A.PosX")[2] == pytest.approx(1.2) and np.isnan(t.channel("A.PosX")[1])
    out = write_signal_table(t, tmp_path / "back.csv")
    back = read_table_csv(out)
    np.testing.assert_allclose(back.channel("knee_angle"), t.channel("knee_angle"))
    assert back.frame == "sagittal"


def test_csv_mixed_units_of_one_quantity(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("time,knee_angle,knee_angle_deg\n0,0.1,5\n1,0.2,6\n")
    msg = error_of(read_table_csv, p)
    assert "'knee_angle'" in msg and "'knee_angle_deg'" in msg and "mixed units" in msg


def test_markers_in_millimetres_among_metres_are_refused(tmp_path):
    p = tmp_path / "mocap.txt"
    p.write_text("TimeStamp\tA.PosX\tA.PosY\tA.PosZ\tB.PosX\tB.PosY\tB.PosZ\n"
                 "1.00\t0.1\t1.0\t0.2\t100.0\t1000.0\t200.0\n"
                 "1.01\t0.1\t1.0\t0.2\t100.0\t1000.0\t200.0\n")
    msg = error_of(read_dflow_mocap, p)
    assert "'B.PosX'" in msg and "100" in msg and "metres" in msg


def test_write_table_csv_writes_units_comment(tmp_path):
    p = write_table_csv({"time": np.arange(3.0), "x": np.ones(3)}, tmp_path / "w.csv",
                        units={"time": "s", "x": "m"}, comment="hello")
    assert p.read_text().splitlines()[:3] == ["# hello", "# units: time [s], x [m]", "time,x"]


# ---- C3D ------------------------------------------------------------------------------------
def test_c3d_round_trip_through_ezc3d(tmp_path):
    pytest.importorskip("ezc3d")
    from motionid.io import read_c3d, write_c3d

    t = np.arange(40) / 100.0
    cols = {"A.PosX": 1 + np.sin(t), "A.PosY": np.cos(t), "A.PosZ": 0.5 + 0 * t}
    table = SignalTable(time=t, data=cols, units={c: "m" for c in cols}, frame="opensim")
    back = read_c3d(write_c3d(table, tmp_path / "a.c3d"), frame="opensim")
    assert back.markers == ["A"] and back.rate_hz == pytest.approx(100.0)
    np.testing.assert_allclose(back.marker("A"), table.marker("A"), atol=1e-6)


def test_c3d_without_ezc3d_names_the_package(tmp_path, monkeypatch):
    from motionid.io import read_c3d

    p = tmp_path / "a.c3d"
    p.write_bytes(b"\x02\x50" + bytes(510))
    monkeypatch.setitem(sys.modules, "ezc3d", None)
    assert "ezc3d" in error_of(read_c3d, p)


def test_c3d_garbage_is_refused(tmp_path):
    pytest.importorskip("ezc3d")
    from motionid.io import read_c3d

    p = tmp_path / "g.c3d"
    p.write_bytes(b"this is not a c3d file at all" * 30)
    assert "not a C3D file" in error_of(read_c3d, p)


# ---- bad input common to the text readers ---------------------------------------------------
HEAD = "TimeStamp\tFrameNumber\tA.PosX\tA.PosY\tA.PosZ\n"
ROWS = ["1.00\t1\t0.1\t1.0\t0.2", "1.01\t2\t0.1\t1.0\t0.2", "1.02\t3\t0.1\t1.0\t0.2"]


def write(tmp_path: Path, text: str | bytes, name: str = "m.txt") -> Path:
    p = tmp_path / name
    (p.write_bytes if isinstance(text, bytes) else p.write_text)(text)
    return p


@pytest.mark.parametrize("text, expected", [
    ("", "file is empty"),
    (HEAD, "no data rows"),
    (HEAD + "\n".join(ROWS[:2]) + "\n1.02\t3\t0.1", "line 4: 3 fields, the header (line 1) has 5"
                                                    " (truncated file?)"),
    (HEAD.replace("\t", "|") + "\n".join(r.replace("\t", "|") for r in ROWS),
     "separated by '|'"),
    (HEAD.replace("A.PosZ", "A.PosY"), "column 'A.PosY' appears twice (columns 4 and 5)"),
    (HEAD + "\n".join([ROWS[0], ROWS[0].replace("\t1\t", "\t2\t"), ROWS[2]]),
     "line 3, column 'TimeStamp': time 1 s repeats 1 s"),
    (HEAD + "\n".join([ROWS[0], ROWS[2], ROWS[1]]), "line 4, column 'TimeStamp': time 1.01 s "
                                                    "goes back from 1.02 s"),
    (HEAD + "\n".join([ROWS[0], ROWS[1].replace("1.0\t", "1,0\t"), ROWS[2]]),
     "line 3, column 'A.PosY': '1,0' is not a number"),
    (HEAD + "\n".join([ROWS[0], ROWS[1].replace("\t1.0\t", "\tinf\t"), ROWS[2]]),
     "line 3, column 'A.PosY': 'inf' is not finite"),
    ("1.0\t2.0\n3.0\t4.0\n", "expected a header of column names"),
    ("Frame\tA.PosX\n1\t0.1\n2\t0.1\n", "no time column"),
])
def test_bad_text_input_names_file_line_column_value(tmp_path, text, expected):
    p = write(tmp_path, text)
    msg = error_of(read_dflow_mocap, p)
    assert str(p) in msg
    assert expected in msg


def test_binary_garbage_passed_as_text(tmp_path):
    rng = np.random.default_rng(0)
    p = write(tmp_path, rng.integers(0, 256, 2000, dtype=np.uint8).tobytes())
    for reader in (read_dflow_mocap, read_dflow_record, read_table_csv, read_mot, read_trc):
        assert "binary" in error_of(reader, p)


def test_missing_force_value_is_an_error_not_a_gap(tmp_path):
    p = write(tmp_path, "TimeStamp\tFP1.ForY\n1.0\t3\n1.01\tNaN\n1.02\t4\n")
    assert "line 3, column 'FP1.ForY': missing value" in error_of(read_dflow_mocap, p)


def test_frame_numbers_must_increase(tmp_path):
    p = write(tmp_path, HEAD + "\n".join([ROWS[0], ROWS[1].replace("\t2\t", "\t1\t"), ROWS[2]]))
    assert "line 3, column 'FrameNumber'" in error_of(read_dflow_mocap, p)


def test_detect_format(tmp_path):
    assert detect_format(RAW) == "dflow-mocap"
    assert detect_format(DATA / "record-events-handmade.txt") == "dflow-record"
    assert detect_format(DATA / "meta-sample-full.yml") == "dflow-meta"
    p = write(tmp_path, "hello world\n")
    assert "cannot tell the format" in error_of(detect_format, p)
