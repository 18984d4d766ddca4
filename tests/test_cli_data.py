"""``motionid inspect`` and ``motionid convert`` on real and fixture files."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from motionid.cli import main
from motionid.io import read_csv, read_mot, read_table_csv

DATA = Path(__file__).parent / "data"
sys.path.insert(0, str(DATA))
from make_dflow_fixture import truth  # noqa: E402


def test_inspect_rawdata_lists_channels_and_gap_report(capsys, tmp_path):
    png = tmp_path / "look.png"
    assert main(["inspect", str(DATA / "rawdata.txt"), "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert "dflow-mocap, axes sagittal" in out
    assert "301 samples, 100 Hz" in out and "(3 s)" in out
    assert "markers (6, m): RSHO, RGTRO, RLEK, RLM, RHEE, RMT5" in out
    assert "FP2.ForY [N]" in out and "FP2.MomZ [N*m]" in out
    rlm = next(line for line in out.splitlines() if line.strip().startswith("RLM"))
    assert rlm.split()[1:4] == ["1.66", "4", "2"]  # missing %, longest gap, gaps
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"


def test_inspect_trial_meta_shows_events(capsys):
    assert main(["inspect", str(DATA / "dflow" / "meta-001.yml")]) == 0
    out = capsys.readouterr().out
    assert "event walking begins: 101.101 s" in out
    assert "Front_Left_AccX [V]" in out


def test_convert_inverse_dynamics_of_rawdata(capsys, tmp_path):
    out_csv = tmp_path / "id.csv"
    assert main(["convert", str(DATA / "rawdata.txt"), "--inverse-dynamics", "--mass", "67.2",
                 "--to", str(out_csv)]) == 0
    assert "peak ankle plantarflexion moment 1.805 N*m/kg" in capsys.readouterr().out
    lines = out_csv.read_text().splitlines()
    assert lines[0].startswith("# motionid inverse dynamics")
    assert "plantarflexion are positive" in lines[1]
    header = next(line for line in lines if not line.startswith("#")).split(",")
    assert header == ["time"] + [f"{j}_{q}" for j in ("hip", "knee", "ankle")
                                 for q in ("angle", "velocity", "moment")]
    table = read_table_csv(out_csv)
    assert table.time.size == 301
    assert 1.3 < table.channel("ankle_moment").max() < 1.9
    mot = tmp_path / "id.mot"
    assert main(["convert", str(DATA / "rawdata.txt"), "--inverse-dynamics", "--mass", "67.2",
                 "--to", str(mot)]) == 0
    np.testing.assert_allclose(read_mot(mot).channel("knee_angle"),
                               table.channel("knee_angle"), rtol=1e-6, atol=1e-8)


def test_convert_angles_from_markers_writes_a_recording(capsys, tmp_path):
    out = tmp_path / "recording.csv"
    assert main(["convert", str(DATA / "dflow" / "mocap-module-001.txt"), "--to", str(out),
                 "--angles-from-markers", "--side", "both", "--window", "100.1", "101.9"]) == 0
    assert "platform motion from markers T1, T2, T3, T4, T5" in capsys.readouterr().out
    rec = read_csv(out)
    th_a, th_h, x_p = truth(rec.time - 100.0)
    np.testing.assert_allclose(rec.angles["ankle"], th_a, atol=1e-4)
    np.testing.assert_allclose(rec.angles["hip"], th_h, atol=1e-4)
    w = 2 * np.pi * 0.4
    inner = slice(30, -30)
    np.testing.assert_allclose(rec.platform_acceleration[inner], -w * w * x_p[inner], atol=2e-3)


def test_convert_plain_table_and_trc(tmp_path):
    out = tmp_path / "raw.csv"
    assert main(["convert", str(DATA / "rawdata.txt"), "--to", str(out)]) == 0
    back = read_table_csv(out)
    assert back.frame == "sagittal" and back.markers[0] == "RSHO"
    assert main(["convert", str(DATA / "dflow" / "mocap-module-001.txt"), "--to",
                 str(tmp_path / "m.trc")]) == 0
    assert (tmp_path / "m.trc").read_text().startswith("PathFileType\t4")


@pytest.mark.parametrize("argv, message", [
    (["convert", "RAW", "--inverse-dynamics", "--to", "X.csv"], "needs --mass"),
    (["convert", "RAW", "--to", "X.xlsx"], "must end in .csv, .mot or .trc"),
    (["convert", "RAW", "--angles-from-markers", "--to", "X.csv"], "no platform markers"),
    (["inspect", "MISSING"], "file does not exist"),
])
def test_cli_errors_exit_2_with_a_message(capsys, tmp_path, argv, message):
    argv = [str(DATA / "rawdata.txt") if a == "RAW" else a for a in argv]
    argv = [str(tmp_path / a) if a.startswith(("X.", "MISSING")) else a for a in argv]
    assert main(argv) == 2
    assert message in capsys.readouterr().err
