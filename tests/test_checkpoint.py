"""Checkpoints: the iterate of a long solve written to a result file, and resumed from it."""

import json

import numpy as np
import pytest

from motionid import identify
from motionid.bundled import bundled_recording
from motionid.cli import main
from motionid.core.checkpoint import checkpoint_path
from motionid.demo import TRUE_PARAMETERS
from motionid.errors import MotionIdError


@pytest.fixture(scope="module")
def rec():
    return bundled_recording().window(160.0, 170.0).filtered(6.0)


@pytest.mark.parametrize("skip", [None, True])  # True: the solver's unknowns end with a probe
def test_a_stopped_start_leaves_its_last_iterate_and_resumes_to_the_same_optimum(rec, tmp_path,
                                                                                 skip):
    cp = tmp_path / "fpd.json"
    whole = identify(rec, "fpd", starts=0, initial=[TRUE_PARAMETERS["fpd"]], workers=1,
                     solver_options={"skip_unperturbed": skip})
    stopped = identify(rec, "fpd", starts=0, initial=[TRUE_PARAMETERS["fpd"]], workers=1,
                       solver_options={"max_iter": 3, "checkpoint": cp, "skip_unperturbed": skip})
    assert stopped.best is None and stopped.starts[0].status == "Maximum_Iterations_Exceeded"
    saved = json.loads(cp.read_text())
    assert saved["status"] == "Maximum_Iterations_Exceeded" and saved["iteration"] == 3
    assert saved["controller"] == "fpd" and saved["seed"] == -1
    assert saved["parameters"] != {k: float(v) for k, v in TRUE_PARAMETERS["fpd"].items()}
    np.testing.assert_allclose(saved["parameters"]["kp_ankle_ankle"],
                               stopped.starts[0].parameters["kp_ankle_ankle"])
    assert len(saved["trajectory"]["ankle"]) == len(saved["trajectory"]["time"]) == 501
    resumed = identify(rec, "fpd", start_from=cp, workers=1)
    assert resumed.best is not None and resumed.best.success
    assert resumed.best.objective == pytest.approx(whole.best.objective, rel=1e-5)
    # resumed from iteration 3, it needs fewer iterations than the whole solve
    assert resumed.best.iterations < whole.best.iterations


def test_a_running_solve_writes_its_iterate_every_so_often(rec, tmp_path):
    cp = tmp_path / "pd.json"
    res = identify(rec, "pd", starts=0, initial=[TRUE_PARAMETERS["pd"]], workers=1,
                   solver_options={"checkpoint": str(cp), "checkpoint_every": 1e-9})
    assert res.best.success
    saved = json.loads(cp.read_text())  # written during the solve, not after (it converged)
    assert saved["status"] == "Checkpoint" and 0 < saved["iteration"] <= res.best.iterations
    assert np.isfinite(saved["constraint_violation"]) and saved["rms_total_deg"] > 0
    assert not list(tmp_path.glob(".*.tmp"))  # written whole, then renamed


def test_each_start_writes_its_own_file_and_one_name_for_several_starts_is_refused(rec, tmp_path):
    template = tmp_path / "cp" / "pd_{seed}.json"
    identify(rec, "pd", starts=2, workers=1,
             solver_options={"max_iter": 2, "checkpoint": str(template)})
    assert sorted(p.name for p in (tmp_path / "cp").iterdir()) == ["pd_0.json", "pd_1.json"]
    with pytest.raises(MotionIdError, match=r"overwritten by each of the 2 starts; put \{seed\}"):
        identify(rec, "pd", starts=2, solver_options={"checkpoint": str(tmp_path / "one.json")})


@pytest.mark.parametrize("options, message", [
    ({"checkpoint": "x_{start}.json"}, r"the only field it may hold is \{seed\}"),
    ({"checkpoint": "x.json", "checkpoint_every": 0}, "checkpoint_every must be a positive"),
    ({"checkpoint": 3}, "checkpoint must be a file name or None, got 3"),
    ({"checkpoint": ""}, "checkpoint must be a file name or None"),
])
def test_bad_checkpoint_settings_are_named(rec, options, message):
    with pytest.raises(MotionIdError, match=message):
        identify(rec, "pd", starts=1, solver_options=options)


def test_a_checkpoint_in_a_file_is_refused_before_solving(rec, tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(MotionIdError, match="cannot create its folder"):
        identify(rec, "pd", starts=1, solver_options={"checkpoint": tmp_path / "file" / "x.json"})


def test_checkpoint_names_and_options():
    assert checkpoint_path("a/nntd_{seed}.json", -1).name == "nntd_-1.json"
    assert checkpoint_path("a/nntd.json", 4).name == "nntd.json"
    from motionid.core.monitors import Monitors

    assert Monitors(checkpoint="x.json").checkpoint_every == 60.0


def test_cli_checkpoint_and_resume(tmp_path, capsys):
    folder = str(bundled_recording().meta["source"])
    cp, out = tmp_path / "cp.json", tmp_path / "fpd.json"
    args = ["identify", folder, "--controller", "fpd", "--window", "160", "170", "--workers", "1"]
    assert main([*args, "--starts", "1", "--max-iter", "4", "--checkpoint", str(cp),
                 "--output", str(tmp_path / "stopped.json")]) == 1
    assert json.loads(cp.read_text())["iteration"] == 4
    assert main([*args, "--start-from", str(cp), "--output", str(out)]) == 0
    assert json.loads(out.read_text())["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    capsys.readouterr()
    with pytest.raises(SystemExit):
        main([*args, "--checkpoint", str(cp), "--checkpoint-every", "-5", "--output", str(out)])
    assert "--checkpoint-every: must be a positive number of seconds, got -5" in \
        capsys.readouterr().err
