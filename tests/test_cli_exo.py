"""``motionid exo personalise|replay|codegen`` and ``motionid emg compare`` end to end."""

from __future__ import annotations

import json

import numpy as np
import pytest
from exo_fixtures import MOORE, MOORE_EVENTS

from motionid.cli import main
from motionid.exo.codegen import find_compiler


def run(args, capsys):
    code = main(args)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_exo_personalise_replay_codegen(tmp_path, capsys):
    exo = tmp_path / "EXO.json"
    code, out, _ = run(["exo", "personalise", str(MOORE), "--mass", "79.4", "--height", "1.832",
                        "--output", str(exo)], capsys)
    assert code == 0 and "P1" in out
    cfg = json.loads(exo.read_text())
    assert cfg["meta"]["personalisation"]["body"] == {"mass_kg": 79.4, "height_m": 1.832}
    res = tmp_path / "R.json"
    code, out, _ = run(["exo", "replay", str(MOORE), "--controller", str(exo), "--events",
                        str(MOORE_EVENTS), "--output", str(res), "--plot", str(tmp_path / "R.png")],
                       capsys)
    assert code == 0
    r = json.loads(res.read_text())
    for key in ("stance_timing_median_error_s", "foot_landing_error_m", "placement_r2",
                "step_seconds_python"):
        assert key in r
    assert r["stance_timing_median_error_s"] <= 0.02
    assert len(r["foot_landing_error_m"]) >= 25
    assert (tmp_path / "R.png").stat().st_size > 10_000
    # pooled over both legs the placement R^2 is high; within a leg it is not (the law follows
    # the left/right difference in step length, not the step-to-step variation)
    assert all(v < r["placement_r2"] for v in r["placement_r2_per_leg"].values())
    args = ["exo", "codegen", str(exo), "--output", str(tmp_path / "c")]
    if find_compiler():
        args.append("--compile")
    code, out, _ = run(args, capsys)
    assert code == 0 and "exo_config.c" in out
    assert "p1 = " + repr(cfg["p1"]) in (tmp_path / "c" / "exo_config.c").read_text().replace(".p1", "p1")


def _emg_csv(path, rng, bump, cycles=20):
    rate = 1000.0
    hs = np.cumsum(np.r_[0.3, rng.uniform(1.0, 1.2, cycles)])
    t = np.arange(0.0, hs[-1] + 0.3, 1.0 / rate)
    ph = np.interp(t, hs, np.arange(hs.size))
    f = ph - np.floor(ph)
    act = 0.1 + (1 + bump) * np.exp(-0.5 * ((f - 0.6) / 0.05) ** 2)
    emg = np.column_stack([t, act * rng.standard_normal(t.size),
                           (0.1 + np.exp(-0.5 * ((f - 0.2) / 0.05) ** 2)) * rng.standard_normal(t.size)])
    np.savetxt(path, emg, delimiter=",", header="time,rf,bf", comments="", fmt="%.6g")
    ev = path.with_name(path.stem + "_events.csv")
    np.savetxt(ev, hs, header="heel_strike", comments="", fmt="%.6f")
    return path, ev


def test_emg_compare_marks_the_changed_muscle_only(tmp_path, capsys):
    rng = np.random.default_rng(3)
    a, ea = _emg_csv(tmp_path / "passive.csv", rng, 0.0)
    b, eb = _emg_csv(tmp_path / "controlled.csv", rng, 0.8)
    out_json = tmp_path / "E.json"
    code, out, _ = run(["emg", "compare", str(a), str(b), "--events", str(ea), str(eb),
                        "--output", str(out_json), "--plot", str(tmp_path / "E.png")], capsys)
    assert code == 0
    e = json.loads(out_json.read_text())["muscles"]
    rf = [c for c in e["rf"]["spm"]["clusters"] if c["significant"]]
    assert rf and all(40 <= c["start_percent"] and c["end_percent"] <= 80 for c in rf)
    assert any(c["start_percent"] <= 60 <= c["end_percent"] for c in rf)
    assert not [c for c in e["bf"]["spm"]["clusters"] if c["significant"]]
    assert (tmp_path / "E.png").stat().st_size > 10_000


@pytest.mark.parametrize("args, needle", [
    (["exo", "personalise", "missing.csv", "--output", "x.json"], "does not exist"),
    (["exo", "replay", str(MOORE), "--controller", "nope.json", "--output", "r.json"],
     "exo controller file nope.json does not exist"),
    (["exo", "personalise", str(MOORE), "--mass", "70", "--output", "x.json"],
     "give both --mass KG and --height M"),
    (["exo", "personalise", str(MOORE), "--velocity-filter", "-1", "--output", "x.json"],
     "velocity_filter must be a time constant of 0 s or more, got -1.0"),
    (["exo", "personalise", str(MOORE), "--lift-order", "1", "--output", "x.json"],
     "lift-path order must be an integer from 2 to 10, got 1"),
])
def test_exo_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args, needle):
    code, _, err = run(args, capsys)
    assert code == 2 and needle in err and "Traceback" not in err


def test_emg_and_event_readers_name_the_bad_file_and_column(tmp_path):
    from motionid.errors import MotionIdError
    from motionid.io.emg_csv import read_emg_csv, read_gait_events, read_heel_strikes

    f = tmp_path / "emg.csv"
    f.write_text("time,rf\n0,1\n0.001,x\n")
    with pytest.raises(MotionIdError, match="emg.csv: line 3 holds a non-numeric value"):
        read_emg_csv(f)
    f.write_text("t,rf\n0,1\n0.001,2\n")
    with pytest.raises(MotionIdError, match="emg.csv: no time column"):
        read_emg_csv(f)
    ev = tmp_path / "ev.csv"
    ev.write_text("rhs\n1.0\n2.1\n")
    with pytest.raises(MotionIdError, match="ev.csv: column rhs holds 2 heel strikes"):
        read_heel_strikes(ev)
    with pytest.raises(MotionIdError, match="ev.csv: no rto column"):
        read_gait_events(ev)
    assert read_gait_events(MOORE_EVENTS)["left"].heel_strikes.size == 15


def test_personalise_and_replay_refuse_walks_they_cannot_use(tmp_path):
    from motionid.errors import MotionIdError
    from motionid.exo.personalise import personalise
    from motionid.exo.sensors import sensor_matrix
    from motionid.io.walking_csv import read_walking_csv

    rec = read_walking_csv(MOORE)
    with pytest.raises(MotionIdError, match="complete swing"):
        personalise(rec.window(6.0, 7.0), 0.45, 0.45, 0.97)
    lines = MOORE.read_text().splitlines()
    header = lines[1].split(",")
    keep = [i for i, h in enumerate(header) if not h.endswith("_grf_y")]
    no_grf = tmp_path / "no_grf.csv"
    no_grf.write_text("\n".join(",".join(ln.split(",")[i] for i in keep) for ln in lines[1:]))
    with pytest.raises(MotionIdError, match="no vertical ground reaction force"):
        sensor_matrix(read_walking_csv(no_grf))


def test_exo_personalise_reads_a_moore_data_file_beside_its_events(tmp_path, capsys):
    from exo_fixtures import DATA

    exo = tmp_path / "EXO.json"
    code, out, _ = run(["exo", "personalise", str(DATA / "moore2013_s15_UnpertPre_4-8s_data.csv"),
                        "--mass", "79.4", "--height", "1.832", "--tied", "--output", str(exo)],
                       capsys)
    assert code == 0
    cfg = json.loads(exo.read_text())
    assert cfg["p1"] == cfg["p2"] and cfg["meta"]["personalisation"]["gains_tied"]
    assert cfg["meta"]["personalisation"]["peer_regression"]["state"] == "centre of mass (markers)"


def test_exo_figures_leave_the_backend_and_pyplot_alone():
    import subprocess
    import sys

    code = """
import matplotlib, sys
matplotlib.use("svg")
import motionid.report.exo_figures, motionid.exo.replay, motionid.lab.emg
assert matplotlib.get_backend() == "svg", matplotlib.get_backend()
assert "matplotlib.pyplot" not in sys.modules
"""
    run_ = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run_.returncode == 0, run_.stderr
