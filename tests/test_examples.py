"""The scripts of examples/ run, on short windows, and reach what they claim."""

from __future__ import annotations

import ast
import importlib
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
DATA = Path(__file__).parent / "data"
SCRIPTS = sorted(EXAMPLES.glob("*.py"))


@pytest.fixture(scope="module")
def example():
    """Import an example by name (examples/ on the path, as when run as a script)."""
    sys.path.insert(0, str(EXAMPLES))
    try:
        yield importlib.import_module
    finally:
        sys.path.remove(str(EXAMPLES))


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.stem)
def test_every_example_has_main_and_runs_it_as_a_script(script):
    tree = ast.parse(script.read_text())
    assert ast.get_docstring(tree), f"{script.name}: no module docstring"
    mains = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "main"]
    assert mains and ast.get_docstring(mains[0]), f"{script.name}: no documented main()"
    assert "if __name__ == \"__main__\":" in script.read_text()


def test_standing_pd_converges_and_fits_within_a_degree_and_a_half(example):
    result = example("standing_pd").main(window=(160.0, 170.0), starts=2, workers=1)
    best = result.best
    assert best is not None and best.status == "Solve_Succeeded"
    assert result.agreeing_starts >= 1
    assert np.degrees(best.rms_total) < 1.5
    p = best.parameters
    assert 300.0 < p["kp_ankle"] < 2000.0 and 50.0 < p["kp_hip"] < 1000.0  # N m/rad
    assert result.problem.time[0] == pytest.approx(160.0) and result.problem.time[-1] == 170.0


def test_network_nested_from_fpd_fits_at_least_as_well_as_fpd(example):
    fpd, nn = example("network_from_fpd").main(window=(160.0, 168.0), fpd_starts=1, workers=1,
                                               max_iter=300)
    assert fpd.best is not None and nn.best is not None
    assert [s.seed for s in nn.starts] == [-1]  # only the start nested from the FPD optimum
    assert nn.best.objective <= fpd.best.objective * (1 + 1e-9)
    assert nn.best.rms_total <= fpd.best.rms_total * (1 + 1e-6)
    assert np.degrees(fpd.best.rms_total) < 1.5


def test_walking_foot_placement_returns_six_finite_parameters(example):
    walking = example("walking_foot_placement")
    recording, truth = walking.prepare()
    assert recording.duration == pytest.approx(10.0) and set(truth) == {
        "p1_position", "p2_velocity", "kp_hip", "kd_hip", "kp_knee", "kd_knee"}
    result = walking.main(window=(0.9, 1.7), starts=0, from_truth=True, fast_init=True,
                          solver_options={"tol": 1e-3, "acceptable_tol": 1e-2,
                                          "acceptable_iter": 3, "max_iter": 400})
    summary = result.to_dict(trajectories=False)
    assert summary["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    params = summary["parameters"]
    assert set(params) == set(truth) and all(np.isfinite(v) for v in params.values())


def test_lab_file_becomes_a_windowed_filtered_recording(example, tmp_path):
    sys.path.insert(0, str(DATA))
    try:
        from make_dflow_fixture import truth
    finally:
        sys.path.remove(str(DATA))
    import motionid

    out = tmp_path / "recording.csv"
    rec = example("lab_to_recording").main(window=(100.2, 101.8), output=out)
    assert isinstance(rec, motionid.Recording) and rec.joints == ("ankle", "hip")
    assert rec.duration == pytest.approx(1.6, abs=1e-9) and rec.rate_hz == pytest.approx(100.0)
    assert rec.time.size == 161 and rec.meta["window"] == [100.2, 101.8]
    assert rec.meta["filter"]["cutoff_hz"] == 6.0
    th_a, th_h, _ = truth(rec.time - 100.0)
    np.testing.assert_allclose(rec.angles["ankle"], th_a, atol=1e-3)
    np.testing.assert_allclose(rec.angles["hip"], th_h, atol=1e-3)
    assert rec.platform_velocity is not None and np.all(np.isfinite(rec.platform_acceleration))
    back = motionid.read_recording(out)
    np.testing.assert_allclose(back.angles["hip"], rec.angles["hip"], atol=1e-9)
