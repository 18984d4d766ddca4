"""Results people use: load_result and its Result (repr, tables, figures), the law's torques in
the result, exports (CSV, OpenSim .sto, MATLAB .mat), and figures that leave the backend alone."""

import importlib.util
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

import motionid
from motionid import cli
from motionid.controllers import make_controller
from motionid.demo import TRUE_PARAMETERS
from motionid.errors import MotionIdError
from motionid.io import read_mot
from motionid.plants import SegmentParameters, StandingPlant
from motionid.standing.law_torques import law_torques
from motionid.standing.simulate import synthetic_recording

PLANT = StandingPlant(SegmentParameters.from_winter(height=1.79, mass=70.56))


@pytest.fixture(scope="module")
def identified():
    """PD identified on 6 s of synthetic data, one start from the truth (a few seconds)."""
    rec = synthetic_recording(PLANT, make_controller("pd"), TRUE_PARAMETERS["pd"], duration=6.0,
                              seed=4, process_noise=0.05, sensor_noise=0.0)
    return motionid.identify(rec, "pd", plant=PLANT, starts=1, workers=1,
                             initial=[TRUE_PARAMETERS["pd"]])


@pytest.fixture(scope="module")
def saved(identified, tmp_path_factory):
    return identified.save(tmp_path_factory.mktemp("res") / "pd.json")


def test_the_result_holds_the_laws_torques_along_the_fit(identified):
    traj = identified.to_dict()["trajectory"]
    x = np.column_stack([traj[n] for n in PLANT.state_names])
    p = identified.parameters
    tau = np.column_stack([traj["torque_ankle"], traj["torque_hip"]])
    # PD: tau_j = kp_j (ref_j - q_j) - kd_j q_j'
    want = np.column_stack([p[f"kp_{j}"] * (p[f"ref_{j}"] - x[:, i]) - p[f"kd_{j}"] * x[:, 2 + i]
                            for i, j in enumerate(("ankle", "hip"))])
    np.testing.assert_allclose(tau, want, rtol=1e-9, atol=1e-9)


def test_law_torques_read_delayed_states_from_earlier_nodes():
    ctrl = make_controller("fpdtd")
    rng = np.random.default_rng(0)
    states = rng.normal(size=(40, 4)) * 0.01
    p = dict(zip(ctrl.parameter_names, rng.uniform(1, 50, ctrl.n_p), strict=True))
    p.update(delay_ankle=0.06, delay_hip=0.06)  # three nodes at h = 20 ms
    tau = law_torques(ctrl, states, 0.02, p)
    # with the present state for "now" and the state 3 nodes earlier for the delayed part,
    # the history function gives the same torque as evaluating the law at node k
    f = ctrl.history_function(0.02, 3, p)
    k = 20
    hist = np.column_stack([states[k - j] for j in range(4)])
    np.testing.assert_allclose(tau[k], np.asarray(f(hist)).ravel(), rtol=1e-12)
    # not the undelayed law: the delay matters
    assert not np.allclose(tau[k], ctrl.evaluate(states[k], p))


def test_load_result_has_a_short_repr_and_parameter_table_with_units(saved, identified):
    r = motionid.load_result(saved)
    text = repr(r)
    assert len(text) < 300 and "standing pd" in text and "RMS" in text and str(saved) in text
    assert len(repr(identified)) < 300 and "pd" in repr(identified)
    df = r.to_dataframe()
    assert list(df.index) == list(identified.parameters)
    assert df.loc["kp_ankle", "unit"] == "N m/rad" and df.loc["kd_hip", "unit"] == "N m s/rad"
    assert df.loc["kp_ankle", "value"] == pytest.approx(identified.parameters["kp_ankle"])
    assert {"spread_std", "lower", "upper"} <= set(df.columns)
    se = dict(zip(identified.uncertainty.names, identified.uncertainty.standard_errors,
                  strict=True))
    assert df["standard_error"].to_dict() == pytest.approx(se)  # the producer's, in the file
    # an in-memory Identification loads the same
    assert motionid.load_result(identified).parameters == r.parameters


def test_standard_errors_appear_in_the_table_and_the_gains_figure_when_present(saved):
    data = json.loads(saved.read_text())
    data["standard_errors"] = {n: 0.1 * abs(v) + 1.0 for n, v in data["parameters"].items()}
    r = motionid.load_result(data)
    df = r.to_dataframe()
    assert df.loc["kp_hip", "standard_error"] == pytest.approx(data["standard_errors"]["kp_hip"])
    fig = r.plot_gains()
    assert "standard error" in fig.get_suptitle()
    bars = [c for c in fig.axes[0].containers if hasattr(c, "errorbar")][0]
    widths = [seg[1][0] - seg[0][0] for seg in bars.errorbar.lines[2][0].get_segments()]
    assert widths == pytest.approx([2 * data["standard_errors"][n] for n in ("kp_ankle", "kp_hip")])
    assert "standard error" in motionid.load_result(saved).plot_gains().get_suptitle()
    data.pop("standard_errors")  # a result without them: the spread over agreeing starts
    assert "agreeing starts" in motionid.load_result(data).plot_gains().get_suptitle()


def test_gains_figure_puts_stiffness_and_damping_on_separate_panels(saved):
    fig = motionid.load_result(saved).plot_gains(source={"kp_ankle": 880.0, "kd_ankle": 18.0})
    stiff, damp = fig.axes[:2]
    assert [t.get_text() for t in stiff.get_yticklabels()] == ["kp_ankle", "kp_hip"]
    assert [t.get_text() for t in damp.get_yticklabels()] == ["kd_ankle", "kd_hip"]
    assert "N·m/rad" in stiff.get_xlabel() and "N·m·s/rad" in damp.get_xlabel()
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend[0] == "identified" and any(t.startswith("source") for t in legend)


def test_trajectory_table_and_fit_figure(saved, identified):
    r = motionid.load_result(saved)
    df = r.to_dataframe("trajectory")
    assert list(df.columns) == ["time", "ankle_measured", "ankle_model", "ankle_model_rate",
                                "hip_measured", "hip_model", "hip_model_rate", "ankle_torque",
                                "hip_torque", "platform_acceleration"]
    assert df.attrs["units"]["ankle_torque"] == "N m" and df.attrs["units"]["time"] == "s"
    err = df["hip_model"] - df["hip_measured"]
    assert np.degrees(np.sqrt(np.mean(err**2))) == pytest.approx(r.rms_deg["hip"], rel=1e-9)
    fig = r.plot_fit(detail=2.0)
    assert isinstance(fig, Figure)
    t0, t1 = identified.to_dict()["problem"]["window"]
    whole = fig.axes[0].get_xlim()
    assert whole == pytest.approx((t0, t1))  # the whole window, not a part of it
    titles = " ".join(ax.get_title(loc="left") for ax in fig.axes)
    assert "variance explained" in titles and "RMS error" in titles
    with pytest.raises(MotionIdError, match="trajectory"):
        r.to_dataframe("nodes")


def test_demo_bundle_and_errors(saved, tmp_path):
    bundle = tmp_path / "results.json"
    bundle.write_text(json.dumps({"a": json.loads(saved.read_text())}))
    assert motionid.load_result(bundle, name="a").controller == "pd"
    with pytest.raises(MotionIdError, match="choose one with name="):
        motionid.load_result(bundle)
    with pytest.raises(MotionIdError, match="no such result file"):
        motionid.load_result(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text("[1, 2]")
    with pytest.raises(MotionIdError, match="not a result"):
        motionid.load_result(tmp_path / "bad.json")


def test_a_study_start_record_loads_with_its_plans_units(tmp_path):
    from motionid.study.store import ResultStore

    st = ResultStore(tmp_path)
    names = ["kp_ankle", "kd_ankle", "kp_hip", "kd_hip", "ref_ankle", "ref_hip"]
    units = ["N m/rad", "N m s/rad", "N m/rad", "N m s/rad", "rad", "rad"]
    st.write_json("study.json", {"format": "motionid-study/1", "name": "s", "seed": 0,
                                 "problems": [{"id": "p", "key": "k", "starts": 1,
                                               "description": {}, "labels": {
                                                   "controller": "PD", "parameter_names": names,
                                                   "parameter_units": units}}]})
    p = dict(zip(names, [900.0, 20.0, 200.0, 10.0, 0.0, 0.0], strict=True))
    path = st.write({"problem_id": "p", "problem_key": "k", "start": 0, "seed": 0,
                     "status": "Solve_Succeeded", "success": True, "message": "",
                     "objective": 1e-4, "iterations": 3, "seconds": 1.0, "parameters": p,
                     "initial_parameters": p, "rms": {"ankle": 0.01, "hip": 0.02},
                     "rms_total_deg": 0.9})
    r = motionid.load_result(path)
    assert "study start PD" in repr(r)
    assert r.to_dataframe().loc["kd_hip", "unit"] == "N m s/rad"
    with pytest.raises(MotionIdError, match="study start record"):
        r.plot_fit()


def test_exports_round_trip(saved, tmp_path):
    r = motionid.load_result(saved)
    df = r.to_dataframe("trajectory")
    csv = pd.read_csv(r.export(tmp_path / "fit.csv"))
    assert csv.columns[0] == "time [s]" and "ankle_torque [N m]" in csv.columns
    np.testing.assert_allclose(csv["hip_model [rad]"], df["hip_model"], rtol=1e-9)
    back = read_mot(r.export(tmp_path / "fit.sto"))
    np.testing.assert_allclose(back.time, df["time"], rtol=1e-8)
    np.testing.assert_allclose(back.data["hip_model"], df["hip_model"], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(back.data["ankle_model_speed"], df["ankle_model_rate"],
                               rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(back.data["ankle_moment"], df["ankle_torque"], rtol=1e-6)
    np.testing.assert_allclose(back.data["platform_acceleration"], df["platform_acceleration"],
                               rtol=1e-6, atol=1e-9)
    from scipy.io import loadmat

    m = loadmat(r.export(tmp_path / "fit.mat"), simplify_cells=True)
    np.testing.assert_allclose(m["ankle_torque"], df["ankle_torque"])
    assert m["units"]["ankle_model_rate"] == "rad/s" and m["parameters"]["kp_ankle"] > 0
    with pytest.raises(MotionIdError, match="format '.xlsx' unknown"):
        r.export(tmp_path / "fit.xlsx")


@pytest.mark.skipif(importlib.util.find_spec("opensim") is None,
                    reason="the opensim package is not installed here")
def test_the_sto_export_reads_in_opensim(saved, tmp_path):
    """In a process of its own: importing opensim changes LD_LIBRARY_PATH and loads a casadi
    build of its own, which would break casadi in this process and its children."""
    r = motionid.load_result(saved)
    sto = r.export(tmp_path / "fit.sto")
    hip = np.degrees(r.to_dataframe("trajectory")["hip_model"].to_numpy())
    code = f"""
import opensim, numpy as np
t = opensim.TimeSeriesTable({str(sto)!r})
s = opensim.Storage({str(sto)!r})
print(t.getNumRows(), t.getTableMetaDataAsString("inDegrees"), s.isInDegrees())
np.save({str(tmp_path / "hip.npy")!r}, t.getDependentColumn("hip_model").to_numpy())
"""
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert run.stdout.splitlines()[-1].split() == [str(hip.size), "yes", "True"]
    np.testing.assert_allclose(np.load(tmp_path / "hip.npy"), hip, rtol=1e-6, atol=1e-7)


def test_identify_export_flag_writes_the_fit_and_checks_the_suffix_first(tmp_path, capsys):
    rec = synthetic_recording(PLANT, make_controller("pd"), TRUE_PARAMETERS["pd"], duration=4.0,
                              seed=5, process_noise=0.05, sensor_noise=0.0)
    from motionid.io.csv import write_csv

    csv = write_csv(rec, tmp_path / "rec.csv")
    body = ["identify", str(csv), "--mass", "70.56", "--height", "1.79", "--output",
            str(tmp_path / "r.json"), "--starts", "1", "--workers", "1"]
    assert cli.main([*body, "--export", str(tmp_path / "fit.txt")]) == 2
    assert not (tmp_path / "r.json").exists()  # refused before identifying
    assert "format '.txt' unknown" in capsys.readouterr().err
    assert cli.main([*body, "--export", str(tmp_path / "fit.sto")]) == 0
    assert read_mot(tmp_path / "fit.sto").time.size == len(
        motionid.load_result(tmp_path / "r.json").to_dataframe("trajectory"))


def test_importing_and_plotting_leaves_the_backend_and_pyplot_alone(saved):
    code = f"""
import matplotlib, sys
matplotlib.use("svg")
import motionid
import motionid.report, motionid.report.quicklook, motionid.report.stability_plots
import motionid.report.study_figures, motionid.report.validation_plots
import motionid.report.walking_figures
r = motionid.load_result({str(saved)!r})
r.plot_fit(); r.plot_gains()
assert matplotlib.get_backend() == "svg", matplotlib.get_backend()
assert "matplotlib.pyplot" not in sys.modules
"""
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr


def test_the_readme_notebook_example_runs_as_written(saved, tmp_path, monkeypatch):
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    block = next(b for b in re.findall(r"```python\n(.*?)```", readme, re.S)
                 if "load_result" in b)
    assert len(block.strip().splitlines()) == 6
    (tmp_path / "fpd.json").write_text(saved.read_text())
    monkeypatch.chdir(tmp_path)
    namespace = {"motionid": motionid}
    exec(block.replace("load_result(fpd)", "load_result(res)"), namespace)  # noqa: S102
    assert isinstance(namespace["res"], motionid.Result)


def test_a_walking_fit_has_its_angles_torques_and_belt_speed(tmp_path):
    from motionid.bundled import bundled_walk
    from motionid.core.fit_table import fit_columns, fit_statistics
    from motionid.report.fit_figure import fit_figure
    from motionid.walking.problem import walking_problem
    from motionid.walking_recording import ANGLE_NAMES

    walk, _truth = bundled_walk()
    pb = walking_problem(walk, window=(0.0, 3.0))
    nodes = np.zeros((1, pb.n_nodes, len(pb.node_names)))
    nodes[0, :, 2:2 + len(ANGLE_NAMES)] = pb.measured + 0.01  # every angle 0.01 rad off
    nodes[0, :, 18 + 1] = 5.0  # the right knee's torque
    result = {"family": "walking", "controller": "foot-placement",
              "problem": {"tracked": list(ANGLE_NAMES), "window": [0.0, 3.0]},
              "trajectory": pb.trajectory_record(nodes)}
    cols = fit_columns(result)
    assert {f"{a}_{s}" for a in ANGLE_NAMES for s in ("measured", "model")} <= set(cols)
    assert cols["right_knee_torque"][1] == "N m" and np.all(cols["right_knee_torque"][0] == 5.0)
    assert cols["belt_velocity"][1] == "m/s"
    stats = fit_statistics(result)
    assert all(s["rms_deg"] == pytest.approx(np.degrees(0.01)) for s in stats.values())
    back = read_mot(motionid.load_result(result).export(tmp_path / "walk.sto"))
    np.testing.assert_allclose(back.data["belt_linear_velocity"], cols["belt_velocity"][0],
                               rtol=1e-6, atol=1e-9)  # a speed in m/s, not turned into radians
    np.testing.assert_allclose(back.data["right_knee_moment"], 5.0)
    fig = fit_figure(result, detail=None)
    assert len(fig.axes) == 1 + len(ANGLE_NAMES)  # the belt, then each angle
