"""The synthetic validation study: recovery of the known FPDTD, resumability, the table."""

import json

import numpy as np
import pytest

from motionid.bundled import bundled_recording
from motionid.cli import main
from motionid.standing.validation import TRUE_FPDTD, markdown_table, run_standing_validation, true_bounds


def test_bounds_are_zero_to_twice_the_truth_either_sign():
    b = true_bounds(TRUE_FPDTD)
    assert b["kp_hip_ankle"] == (-60.0, 0.0) and b["kpass_ankle"] == (0.0, 760.0)


@pytest.fixture(scope="module")
def study(tmp_path_factory, plant):
    out = tmp_path_factory.mktemp("validation")
    calls = []

    def progress(label):
        return lambda done, total, sol: calls.append((label, done, total, sol.success))

    summary = run_standing_validation(out, plant, realizations=2, lengths=(6.0,), starts=1,
                                      workers=1, sensor_noise=0.0, log=lambda s: None,
                                      progress=progress)
    summary["progress_calls"] = calls
    return out, summary


def test_noise_free_data_give_the_true_controller(study):
    _, summary = study
    assert summary["failed_problems"] == [0]
    # one progress call per start, labelled by its problem
    assert summary["progress_calls"] == [("r0 6 s", 1, 1, True), ("r1 6 s", 1, 1, True)]
    for name, bias in summary["bias_percent"].items():
        # 6 s of data: the passive stiffness and the small cross gain (-30 N m/rad) are the
        # least determined, as in the source
        limit = 10.0 if name.startswith(("kpass", "kp_hip_ankle")) else 2.5
        assert abs(bias[0]) < limit, (name, bias)


def test_finished_problems_are_kept_and_reused(study, plant):
    out, summary = study
    files = sorted(p.name for p in (out / "problems").glob("*.json"))
    assert [f.rsplit("_", 1)[0] for f in files] == ["r0_L6", "r1_L6"]
    stamp = [(out / "problems" / f).stat().st_mtime_ns for f in files]
    again = run_standing_validation(out, plant, realizations=2, lengths=(6.0,), starts=1,
                                    workers=1, sensor_noise=0.0, log=lambda s: None)
    assert again["identified"] == summary["identified"]
    assert [(out / "problems" / f).stat().st_mtime_ns for f in files] == stamp
    table = markdown_table(again)
    assert table.count("\n| ") == len(TRUE_FPDTD) and "6 s bias / spread %" in table
    # the reused problems still count: their agreement and wall time are in the summary
    assert again["agreeing_random_starts"] == {"6": [1, 1]}
    assert again["problem_seconds"] == pytest.approx(summary["problem_seconds"])
    assert summary["problem_seconds"] > 0 and "at least 1 of 1 in every problem" in table
    stored = json.loads((out / "validation.json").read_text())
    assert np.isclose(stored["bias_percent"]["delay_ankle"][0], summary["bias_percent"]["delay_ankle"][0])


def test_cli_rejects_lengths_beyond_the_simulated_record(tmp_path, capsys):
    assert main(["validate", "standing", "--output", str(tmp_path), "--lengths", "99"]) == 2
    assert "lengths must be within" in capsys.readouterr().err


class _FakeResult:
    def __init__(self, kwargs):
        self.kwargs = kwargs

    def to_dict(self, trajectories=False):
        return {"status": "Solve_Succeeded", "parameters": dict(TRUE_FPDTD),
                "agreeing_random_starts": self.kwargs["starts"]}


def test_the_cache_is_keyed_by_every_setting_and_a_truncated_file_is_redone(
        tmp_path, plant, monkeypatch):
    """Problem files made with other --starts, --nodes-per-second, noise or seed were reused
    and labelled with the new settings; a truncated one ended in a JSONDecodeError."""
    import motionid.standing.identify as family
    import motionid.standing.validation as validation

    solved = []

    def fake_identify(rec, ctrl, **kwargs):
        solved.append(kwargs)
        return _FakeResult(kwargs)

    monkeypatch.setattr(family, "identify_standing", fake_identify)
    monkeypatch.setattr(validation, "validation_recording",
                        lambda plant, r, **k: bundled_recording())
    base = dict(realizations=1, lengths=(6.0,), starts=1, nodes_per_second=50.0,
                sensor_noise=0.0, seed=0, log=lambda s: None)

    def run(**changes):
        before = len(solved)
        summary = run_standing_validation(tmp_path, plant, **{**base, **changes})
        return len(solved) - before, summary

    assert run()[0] == 1
    assert run()[0] == 0  # same settings: reused
    n, summary = run(starts=3)
    assert n == 1 and summary["agreeing_random_starts"] == {"6": [3]}
    for change in ({"nodes_per_second": 60.0}, {"sensor_noise": 1e-4}, {"seed": 1},
                   {"solver_options": {"max_iter": 20}}):
        assert run(**change)[0] == 1, change
    assert run(starts=3)[0] == 0  # every earlier result is kept
    key = validation.settings_key(validation.problem_settings(
        plant, 0, 6.0, starts=1, seed=0, nodes_per_second=50.0, sensor_noise=0.0,
        solver_options=None))
    cached = tmp_path / "problems" / f"r0_L6_{key}.json"
    cached.write_text(cached.read_text()[:40])  # a run killed mid-write
    assert run()[0] == 1
    assert (tmp_path / "problems" / f"r0_L6_{key}.json.corrupt").is_file()
    assert run()[0] == 0
