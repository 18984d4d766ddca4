"""A researcher's own lab files to a recording (and to ``identify``) in one pipeline: C3D from
any lab (Z-up and Y-up frames, Plug-in-Gait labels with a subject prefix, force-plate analogs),
a D-Flow trial whole (record channels, sway as the platform input, the meta file's body), and
angles processed elsewhere (other column names, European CSV, OpenSim IK .mot). Every file is
written here, by hand or through ezc3d, from a stick figure with known angles."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from motionid.cli import main
from motionid.errors import MotionIdError
from motionid.frames import parse_frame
from motionid.io import read_recording, read_table, write_c3d, write_mot
from motionid.lab.marker_maps import load_marker_map
from motionid.lab.standing_recording import LabOptions, standing_recording
from motionid.plants import SegmentParameters

L_LEG, SHANK, L_TRUNK = 0.85, 0.45, 0.55
RATE = 100.0


def error_of(fn, *args, **kwargs) -> str:
    with pytest.raises(MotionIdError) as info:
        fn(*args, **kwargs)
    return str(info.value)


def truth(t):
    """Ankle, hip angle [rad] and platform forward position [m] of the stick figure."""
    return (0.03 * np.sin(2 * np.pi * 0.5 * t), -0.05 * np.sin(2 * np.pi * 0.3 * t),
            0.02 * np.sin(2 * np.pi * 0.4 * t))


def sagittal_points(t) -> dict[str, np.ndarray]:
    """Body points (forward, up) [m] by role, and the platform's."""
    th_a, th_h, x_p = truth(t)
    ank = np.column_stack([x_p, 0.08 + 0 * t])
    up_leg = np.column_stack([-np.sin(th_a), np.cos(th_a)])
    hip = ank + L_LEG * up_leg
    trunk = np.column_stack([-np.sin(th_a + th_h), np.cos(th_a + th_h)])
    flat = np.column_stack([0 * t, 0 * t])
    return {"ankle": ank, "knee": ank + SHANK * up_leg, "hip": hip,
            "shoulder": hip + L_TRUNK * trunk,
            "asis": hip + flat + [0.07, 0.0], "psis": hip + flat + [-0.07, 0.0],
            "heel": np.column_stack([x_p - 0.05, 0.03 + 0 * t]),
            "toe": np.column_stack([x_p + 0.15, 0.03 + 0 * t]),
            "plat1": np.column_stack([x_p + 0.3, 0.0 * t]),
            "plat2": np.column_stack([x_p - 0.3, 0.0 * t])}


def to_lab(frame: str, sag: np.ndarray, lateral: float) -> np.ndarray:
    """Sagittal (forward, up) points and a lateral offset (to the right) in lab coordinates."""
    f = parse_frame(frame)
    right = np.cross(f.forward, f.up)
    return sag[:, :1] * f.forward + sag[:, 1:] * f.up + lateral * right


PIG = {"shoulder": "SHO", "asis": "ASI", "psis": "PSI", "knee": "KNE", "ankle": "ANK",
       "heel": "HEE", "toe": "TOE"}
HBM = {"shoulder": "ACR", "hip": "GTRO", "knee": "LEK", "ankle": "LM", "heel": "HEE",
       "toe": "MT5"}


def lab_markers(t, frame: str, names: dict[str, str]) -> dict[str, np.ndarray]:
    pts = sagittal_points(t)
    out = {}
    for side, lat in (("L", -0.1), ("R", 0.1)):
        for role, suffix in names.items():
            out[f"{side}{suffix}"] = to_lab(frame, pts[role], lat)
    out["PLAT1"] = to_lab(frame, pts["plat1"], 0.0)
    out["PLAT2"] = to_lab(frame, pts["plat2"], 0.0)
    return out


def write_c3d_file(path: Path, markers: dict[str, np.ndarray], prefix: str = "",
                   screen: tuple[str, str] | None = None) -> Path:
    """A C3D file through ezc3d: markers [m] written in mm, six force-plate analog channels at
    ten times the point rate."""
    ezc3d = pytest.importorskip("ezc3d")
    c = ezc3d.c3d()
    names = list(markers)
    n = next(iter(markers.values())).shape[0]
    c["parameters"]["POINT"]["RATE"]["value"] = [RATE]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(prefix + m for m in names)
    c["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    pts = np.ones((4, len(names), n))
    for k, m in enumerate(names):
        pts[:3, k, :] = markers[m].T * 1000.0
    c["data"]["points"] = pts
    analog = ("Fx1", "Fy1", "Fz1", "Mx1", "My1", "Mz1")
    c["parameters"]["ANALOG"]["LABELS"]["value"] = analog
    c["parameters"]["ANALOG"]["UNITS"]["value"] = ["N"] * 3 + ["Nmm"] * 3
    c["parameters"]["ANALOG"]["RATE"]["value"] = [10 * RATE]
    values = np.zeros((1, len(analog), 10 * n))
    values[0, 2] = 700.0
    c["data"]["analogs"] = values
    if screen:
        c.add_parameter("POINT", "X_SCREEN", [screen[0]])
        c.add_parameter("POINT", "Y_SCREEN", [screen[1]])
    c.write(str(path))
    return path


T = np.arange(0, 4.0, 1 / RATE)


def check_truth(rec, atol=2e-4):
    th_a, th_h, x_p = truth(rec.time)
    np.testing.assert_allclose(rec.angles["ankle"], th_a, atol=atol)
    np.testing.assert_allclose(rec.angles["hip"], th_h, atol=atol)
    w = 2 * np.pi * 0.4
    inner = slice(40, -40)
    np.testing.assert_allclose(rec.platform_acceleration[inner], -w * w * x_p[inner], atol=3e-3)


# ---- C3D ---------------------------------------------------------------------------------
def test_vicon_zup_c3d_with_plug_in_gait_labels_and_a_subject_prefix(tmp_path, capsys):
    frame = "zup"  # X forwards, Z up
    p = write_c3d_file(tmp_path / "trial.c3d", lab_markers(T, frame, PIG), prefix="P01:",
                       screen=("+X", "+Z"))
    out = tmp_path / "rec.csv"
    argv = ["convert", str(p), "--angles-from-markers", "--platform-markers", "PLAT1,PLAT2",
            "--to", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "the lab frame is not known (the file shows X_SCREEN +X, Y_SCREEN +Z: Z is " \
           "probably up); give --frame" in err
    assert main([*argv, "--frame", frame]) == 0
    printed = capsys.readouterr().out
    assert "marker map plug-in-gait: shoulder RSHO, hip RASI+RPSI, knee RKNE, ankle RANK" in printed
    assert "platform motion from markers PLAT1, PLAT2: acceleration = +d2/dt2 of their mean " \
           "forward coordinate (frame zup: forward = lab +X, up = lab +Z)" in printed
    check_truth(read_recording(out))


def test_inspect_c3d_names_prefix_and_force_plate_channels(tmp_path, capsys):
    p = write_c3d_file(tmp_path / "trial.c3d", lab_markers(T, "zup", PIG), prefix="P01:",
                       screen=("+X", "+Z"))
    assert main(["inspect", str(p)]) == 0
    assert "c3d, axes unknown\n  the file shows X_SCREEN +X, Y_SCREEN +Z (Z probably up): " \
           "give --frame" in capsys.readouterr().out
    assert main(["inspect", str(p), "--frame", "vicon"]) == 0
    out = capsys.readouterr().out
    assert "c3d, axes zup" in out and "subject prefix 'P01:' removed" in out
    assert "markers (16, m): LSHO, LASI" in out
    assert "force plates (6): Fx1 [N], Fy1 [N], Fz1 [N], Mx1 [Nmm]" in out
    assert "other" not in out


def test_yup_c3d_with_hbm_labels_and_both_sides(tmp_path):
    p = write_c3d_file(tmp_path / "yup.c3d", lab_markers(T, "opensim", HBM))
    table = read_table(p, frame="opensim")
    made = standing_recording(table, LabOptions(side="both", platform_markers=("PLAT1", "PLAT2")))
    check_truth(made.recording)
    assert made.recording.meta["markers"]["map"] == "hbm"
    assert "frame opensim: forward = lab +X, up = lab +Y" in made.notes[0]


def test_a_c3d_motionid_wrote_itself_keeps_its_frame(tmp_path, capsys):
    pytest.importorskip("ezc3d")
    table = read_table(write_c3d_file(tmp_path / "a.c3d", lab_markers(T, "x forward, z up", PIG)),
                       frame="x forward, z up")
    again = write_c3d(table, tmp_path / "mine.c3d")
    assert read_table(again).frame == "x forward, z up"
    out = tmp_path / "rec.mot"
    assert main(["convert", str(again), "--angles-from-markers", "--platform-markers",
                 "PLAT1,PLAT2", "--to", str(out)]) == 0
    check_truth(read_recording(out))


def test_frame_decides_the_platform_sign(tmp_path):
    """The same lab data read in a frame facing the other way: angles and platform flip."""
    table = read_table(write_c3d_file(tmp_path / "z.c3d", lab_markers(T, "zup", PIG)))
    opts = LabOptions(platform_markers=("PLAT1", "PLAT2"))
    good = standing_recording(table, LabOptions(frame="x forward, z up",
                                                platform_markers=opts.platform_markers))
    back = standing_recording(table, LabOptions(frame="-x forward, z up",
                                                platform_markers=opts.platform_markers))
    np.testing.assert_allclose(back.recording.platform_acceleration,
                               -good.recording.platform_acceleration, atol=1e-9)
    np.testing.assert_allclose(back.recording.angles["ankle"], -good.recording.angles["ankle"],
                               atol=1e-9)


def test_marker_map_file_and_a_missing_role_named_with_the_files_labels(tmp_path):
    markers = lab_markers(T, "zup", PIG)
    markers = {("SUBJ_" + k): v for k, v in markers.items()}  # a lab's own naming
    p = write_c3d_file(tmp_path / "own.c3d", markers)
    table = read_table(p, frame="zup")
    m = tmp_path / "lab.yml"
    m.write_text('prefix: "SUBJ_"\nshoulder: "{s}SHO"\nhip: ["{s}ASI", "{s}PSI"]\n'
                 'knee: "{s}KNE"\nankle: "{s}ANK"\n')
    made = standing_recording(table, LabOptions(markers=str(m),
                                                platform_markers=("SUBJ_PLAT1", "SUBJ_PLAT2")))
    check_truth(made.recording)
    msg = error_of(standing_recording, table, LabOptions(markers="hbm", static_platform=True))
    assert "marker map hbm: role 'shoulder' needs RACR or RSHO (side R), not in the file; its " \
           "markers are ['SUBJ_LSHO', 'SUBJ_LASI'" in msg
    assert "unknown role 'elbow'" in error_of(load_marker_map, {"elbow": "X", "hip": "Y"})


# ---- D-Flow whole ----------------------------------------------------------------------------
def write_dflow_trial(folder: Path) -> Path:
    """A standing trial on the D-Flow treadmill, the person facing lab -X (sideways, as in the
    standing dataset), the platform moved by the sway axis (lab X): mocap at ~100 Hz with
    jittered 8-12 ms steps, record at 300 Hz with belt speeds and SwayPosition, a meta file."""
    folder.mkdir()
    rng = np.random.default_rng(1)
    n = 400
    steps = rng.uniform(0.008, 0.012, n - 1)
    t = 50.0 + np.concatenate([[0.0], np.cumsum(steps)])
    frame = "-x forward, y up"
    cols = {"TimeStamp": t, "FrameNumber": np.arange(n) + 1.0}
    for name, xyz in lab_markers(t - 50.0, frame, HBM).items():
        for a, axis in enumerate("XYZ"):
            cols[f"{name}.Pos{axis}"] = xyz[:, a]
    cols["RLM.PosX"][100:104] = cols["RLM.PosY"][100:104] = cols["RLM.PosZ"][100:104] = 0.0
    with (folder / "mocap-module-001.txt").open("w") as fh:
        fh.write("\t".join(cols) + "\n")
        for i in range(n):
            fh.write("\t".join(f"{cols[c][i]:.7f}" for c in cols) + "\n")
    tr = np.arange(t[0] - 0.01, t[-1] + 0.01, 1 / 300.0)
    sway = -truth(tr - 50.0)[2]  # lab +X = backwards for this person
    with (folder / "record-module-001.txt").open("w") as fh:
        fh.write("Time\tLeftBeltSpeed\tRightBeltSpeed\tSwayPosition\n")
        for i, ti in enumerate(tr):
            if i == 150:
                fh.write("# EVENT A - COUNT 1\n")
            fh.write(f"{ti:.6f}\t0.0\t0.0\t{sway[i]:.8f}\n")
    (folder / "meta-001.yml").write_text(
        "subject:\n    id: 7\n    age: 31\n    mass: 64.5\n    height: 1.71\n    gender: female\n"
        "trial:\n    id: 1\n    event:\n        A: perturbations begin\n    files:\n"
        "        mocap: mocap-module-001.txt\n        record: record-module-001.txt\n")
    return folder / "meta-001.yml"


def test_dflow_trial_keeps_record_channels_on_a_uniform_grid(tmp_path, capsys):
    meta = write_dflow_trial(tmp_path / "T001")
    table = read_table(meta)
    steps = np.diff(table.time)
    np.testing.assert_allclose(steps, 0.01, atol=1e-9)
    assert {"LeftBeltSpeed", "RightBeltSpeed", "SwayPosition"} <= set(table.columns)
    assert table.units["SwayPosition"] == "m" and table.units["LeftBeltSpeed"] == "m/s"
    assert table.events["perturbations begin"]
    assert "linear interpolation onto a uniform grid" in table.meta["resampled"]["method"]
    assert main(["inspect", str(meta)]) == 0
    out = capsys.readouterr().out
    assert "resampled to 100 Hz (steps were 8" in out
    assert "subject: id 7, age 31, mass 64.5, height 1.71, gender female" in out
    assert "record module (3): LeftBeltSpeed [m/s], RightBeltSpeed [m/s], SwayPosition [m]" in out


def test_dflow_sway_channel_is_the_platform_input_with_the_frames_sign(tmp_path, capsys):
    meta = write_dflow_trial(tmp_path / "T001")
    out = tmp_path / "rec.csv"
    argv = ["convert", str(meta), "--angles-from-markers", "--platform-channel", "SwayPosition",
            "--to", str(out)]
    assert main(argv) == 2  # the D-Flow walking frame: sway is sideways to the person
    assert "moves along lab X, which is not the forward direction in frame dflow" in \
        capsys.readouterr().err
    assert main([*argv, "--frame", "-x forward, y up"]) == 0
    printed = capsys.readouterr().out
    assert "platform acceleration = -d2/dt2 of channel 'SwayPosition' (position, lab X" in printed
    assert "body: 64.5 kg, 1.71 m from the trial's meta file" in printed
    check_truth(read_recording(out), atol=5e-4)


def test_identify_takes_the_dflow_trial_and_its_body(tmp_path, capsys):
    meta = write_dflow_trial(tmp_path / "T001")
    result = tmp_path / "r.json"
    assert main(["identify", str(meta), "--frame", "-x forward, y up", "--platform-channel",
                 "SwayPosition", "--starts", "1", "--max-iter", "3", "--workers", "1",
                 "--output", str(result)]) in (0, 1)
    r = json.loads(result.read_text())
    expected = SegmentParameters.from_winter(1.71, 64.5).to_dict()
    assert r["plant"]["segments"] == pytest.approx(expected)
    rec = r["recording"]
    assert rec["frame"] == "-x forward, y up" and rec["subject"]["mass"] == 64.5
    assert rec["platform"].startswith("platform acceleration = -d2/dt2 of channel 'SwayPosition'")


def test_identify_on_a_lab_file_names_the_missing_option_and_convert(tmp_path, capsys):
    p = write_c3d_file(tmp_path / "trial.c3d", lab_markers(T, "zup", PIG))
    assert main(["identify", str(p), "--output", str(tmp_path / "r.json")]) == 2
    err = capsys.readouterr().err
    assert "give --frame" in err and f"'motionid convert {p} --angles-from-markers" in err
    assert err.count("\n") == 1


# ---- angles processed elsewhere ------------------------------------------------------------
def test_other_column_names_are_matched_and_mapped(tmp_path):
    th_a, th_h, x_p = truth(T)
    acc = -(2 * np.pi * 0.4) ** 2 * x_p
    p = tmp_path / "lab.csv"
    rows = "\n".join(f"{a},{b},{c},{d}" for a, b, c, d in zip(T, th_a, th_h, acc, strict=True))
    p.write_text("Time,AnkleAngle,HipAngle,PlatformAcceleration\n" + rows + "\n")
    rec = read_recording(p)  # names that differ only in case and underscores
    np.testing.assert_allclose(rec.angles["hip"], th_h)
    q = tmp_path / "other.csv"
    q.write_text("t_s,leg,trunk_rel,plat\n" + rows.replace(",", ";").replace(";", ",") + "\n")
    msg = error_of(read_recording, q)
    assert "no time column" in msg and "--columns time=COLUMN" in msg
    rec = read_recording(q, columns={"time": "t_s", "ankle_angle": "leg", "hip_angle": "-trunk_rel",
                                     "platform_acceleration": "plat"})
    np.testing.assert_allclose(rec.angles["hip"], -th_h)
    assert rec.meta["columns"]["hip_angle"] == "-trunk_rel"


def test_european_semicolon_csv_with_decimal_commas_in_degrees(tmp_path, capsys):
    th_a, th_h, x_p = truth(T)
    acc = -(2 * np.pi * 0.4) ** 2 * x_p

    def eu(v):
        return f"{v:.10f}".replace(".", ",")

    p = tmp_path / "export.csv"
    p.write_text("Zeit;Knoechel;Huefte;Plattform\n" + "\n".join(
        ";".join(eu(v) for v in row) for row in
        zip(T, np.degrees(th_a), np.degrees(th_h), acc, strict=True)) + "\n")
    out = tmp_path / "rec.csv"
    assert main(["convert", str(p), "--columns",
                 "time=Zeit,ankle_angle=Knoechel,hip_angle=Huefte,platform_acceleration=Plattform",
                 "--angle-units", "deg", "--to", str(out)]) == 0
    rec = read_recording(out)
    np.testing.assert_allclose(rec.angles["ankle"], th_a, atol=1e-9)
    np.testing.assert_allclose(rec.platform_acceleration, acc, atol=1e-9)
    msg = error_of(read_recording, p, columns={"time": "Zeit"})
    assert "no column for ['ankle_angle', 'hip_angle', 'platform_acceleration']" in msg
    bad = tmp_path / "bad.csv"
    bad.write_text("Zeit;Knoechel\n0,0;1,0\n0,1;x\n")
    assert "'x' is not a number (cells separated by semicolons)" in error_of(
        read_recording, bad, columns={"time": "Zeit"})


def test_degrees_without_a_unit_are_refused_with_the_option_to_give(tmp_path):
    th_a, th_h, x_p = truth(T)
    p = tmp_path / "deg.csv"
    p.write_text("Time;Ankle;Hip;Acc\n" + "\n".join(
        f"{a};{b};{c};0" for a, b, c in zip(T, 60 * th_a, 60 * th_h, strict=True)))
    cols = {"ankle_angle": "Ankle", "hip_angle": "Hip", "platform_acceleration": "Acc"}
    msg = error_of(read_recording, p, columns=cols)
    assert "column 'ankle_angle': 1.8 rad (103.1 deg)" in msg and "--angle-units deg" in msg


def test_opensim_ik_mot_is_read_as_angles(tmp_path, capsys):
    th_a, th_h, _ = truth(T)
    p = tmp_path / "ik.mot"
    head = (f"Coordinates\nversion=1\nnRows={T.size}\nnColumns=5\ninDegrees=yes\n\n"
            "Units are S.I. units (second, meters, Newtons, ...)\nIf the header above contains "
            "a line with 'inDegrees', this indicates whether rotational values are in degrees "
            "(yes) or radians (no).\n\nendheader\n"
            "time\tpelvis_tilt\thip_flexion_r\tknee_angle_r\tankle_angle_r\n")
    rows = "\n".join(f"      {t:.3f}\t{0.0:.8f}\t{-np.degrees(h):.8f}\t{0.0:.8f}\t"
                     f"{-np.degrees(a):.8f}" for t, a, h in zip(T, th_a, th_h, strict=True))
    p.write_text(head + rows + "\n")
    msg = error_of(read_recording, p)
    assert "no column for ['ankle_angle', 'hip_angle', 'platform_acceleration']" in msg
    assert "'hip_flexion_r'" in msg and "--columns" in msg and "--static-platform" in msg
    rec = read_recording(p, columns={"ankle_angle": "-ankle_angle_r",
                                     "hip_angle": "-hip_flexion_r"}, static_platform=True)
    np.testing.assert_allclose(rec.angles["ankle"], th_a, atol=1e-9)
    np.testing.assert_allclose(rec.angles["hip"], th_h, atol=1e-9)


def test_identify_on_an_inverse_dynamics_mot_names_its_columns(tmp_path, capsys):
    t = T
    p = write_mot({"time": t, "hip_angle": 0.01 * np.sin(t), "hip_moment": 0 * t},
                  tmp_path / "id.mot", name="inverse_dynamics",
                  units={"hip_angle": "rad", "hip_moment": "N*m/kg"})
    assert main(["identify", str(p), "--output", str(tmp_path / "r.json")]) == 2
    err = capsys.readouterr().err
    assert "inverse_dynamics" not in err.split(":", 1)[1].split("the columns")[0]
    assert "the columns are ['hip_angle', 'hip_moment']" in err and "--columns" in err


# ---- frames ----------------------------------------------------------------------------------
@pytest.mark.parametrize("text, forward, up", [
    ("dflow", [0, 0, -1], [0, 1, 0]), ("vicon", [1, 0, 0], [0, 0, 1]),
    ("y forward, z up", [0, 1, 0], [0, 0, 1]), ("-x forward, y up", [-1, 0, 0], [0, 1, 0]),
    ("z backward, y up", [0, 0, -1], [0, 1, 0]), ("0,1,0; 0,0,1; 1,0,0", [0, 1, 0], [0, 0, 1]),
])
def test_frames(text, forward, up):
    f = parse_frame(text)
    np.testing.assert_allclose(f.forward, forward)
    np.testing.assert_allclose(f.up, up)


@pytest.mark.parametrize("text, message", [
    ("x forward, x up", "perpendicular"), ("x forward", "give both"),
    ("north", "unknown frame 'north'"), ("1,0,0; 0,1,0; 0,1,0", "perpendicular unit vectors"),
    ("unknown", "give the lab frame"),
])
def test_bad_frames(text, message):
    assert message in error_of(parse_frame, text)
