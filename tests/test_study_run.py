"""Running studies: resumable after SIGKILL, failures recorded, corrupt records redone,
the same answers whatever the number of workers."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from motionid import cli
from motionid.errors import MotionIdError
from motionid.study import load_study, run_study, study_status
from motionid.study.plan import plan_study
from motionid.study.runner import expected_starts
from motionid.study.store import ResultStore

DATA = Path(__file__).resolve().parents[1] / "motionid" / "data" / "wang2020_p5_t3"


def write_study(folder: Path, windows, starts=2, controllers=('name = "pd"',), name="s.toml"):
    """A study file on 10 s windows of the bundled recording (solves of a fraction of a second)."""
    wins = ", ".join(f"[{a}, {b}]" for a, b in windows)
    ctrl = "\n".join(f"[[controllers]]\n{c}\n" for c in controllers)
    (folder / name).write_text(
        f'name = "test"\noutput = "out"\nstarts = {starts}\nseed = 3\n'
        '[solver]\nmax_iter = 200\nmax_wall_time = 60.0\n'
        f'[[recordings]]\nid = "p5"\npath = "{DATA}"\nmass = 70.56\nheight = 1.79\n'
        f'participant = "5"\ntrial = "3"\nwindows = [{wins}]\n{ctrl}')
    return folder / name


def records(out: Path) -> dict[tuple[str, int], dict]:
    plan = json.loads((out / "study.json").read_text())
    scan = ResultStore(out).scan(expected_starts(plan))
    assert not scan.corrupt
    return scan.records


def running(pid: int) -> bool:
    """Whether a process exists and is not a zombie (left unreaped by a container's init)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    except OSError:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        return True
    return state not in ("Z", "X")


def params(recs):
    return {k: [r["parameters"][n] for n in sorted(r["parameters"])] for k, r in recs.items()}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted 1-worker run of 3 problems x 4 starts."""
    folder = tmp_path_factory.mktemp("ref")
    spec = load_study(write_study(folder, [(170, 180), (180, 190), (190, 200)], starts=4))
    run = run_study(spec, workers=1, progress=False)
    return spec, run, records(spec.output)


def test_a_study_runs_to_completion_and_a_rerun_does_nothing(reference, tmp_path):
    spec, run, recs = reference
    assert (run.total, run.ran, run.done, run.failed) == (12, 12, 12, 0)
    assert len(recs) == 12 and all(r["status"] == "Solve_Succeeded" for r in recs.values())
    # every start's record carries its standard errors, and the gains table the best one's
    # (NaN for a gain held at its bound: PD's ankle damping goes to 0 on some 10 s windows)
    assert all(set(r["standard_errors"]) == set(r["parameters"]) for r in recs.values())
    from motionid.study.summary import gains_table, load

    gains = gains_table(*load(spec.output))
    held = {(r["parameters"][n], n) for r in recs.values()
            for n in r["uncertainty"]["held_at_bounds"]}
    se = gains["standard_error"]
    assert se.dropna().gt(0).all() and se.isna().sum() <= len(held)
    again = run_study(spec, workers=2, progress=False)
    assert (again.skipped, again.ran) == (12, 0)
    assert records(spec.output) == recs  # untouched
    st = study_status(spec.output)
    assert (st["total"], st["done"], st["failed"], st["missing"], st["alive"]) == (12, 12, 0, 0, False)


def test_two_workers_give_the_same_results_as_one(reference, tmp_path):
    spec, _run, recs = reference
    other = load_study(write_study(tmp_path, [(170, 180), (180, 190), (190, 200)], starts=4))
    run_study(other, workers=2, progress=False)
    two = records(other.output)
    assert two.keys() == recs.keys()
    for k in recs:
        assert two[k]["initial_parameters"] == recs[k]["initial_parameters"]
        np.testing.assert_allclose(params(two)[k], params(recs)[k], rtol=1e-9)
        assert two[k]["iterations"] == recs[k]["iterations"]
    # the two workers really shared the work
    assert len({r["worker"] for r in two.values()}) == 2


def test_sigkill_mid_run_then_resume_keeps_every_finished_start_once(reference, tmp_path):
    spec_ref, _run, ref = reference
    path = write_study(tmp_path, [(170, 180), (180, 190), (190, 200)], starts=4)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "motionid.cli", "study", "run", str(path),
                             "--workers", "2", "--quiet"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            n = len(list(out.glob("starts/*/start-*.json")))
            if n >= 3:
                break
            assert proc.poll() is None, "the study ended before it could be killed"
            time.sleep(0.02)
        live = study_status(out)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert live["alive"] and live["done"] >= 3 and live["pid"] == proc.pid
    before = {p: p.read_bytes() for p in out.glob("starts/*/start-*.json")}
    assert 3 <= len(before) < 12, "kill came too late to test resuming"
    dead = study_status(out)
    assert not dead["alive"] and dead["done"] == len(before) and dead["missing"] == 12 - len(before)
    # the killed study's workers went with it
    time.sleep(1.0)
    for rec in (json.loads(b) for b in before.values()):
        assert not running(int(rec["worker"].split(":")[1]))

    run = run_study(load_study(path), workers=2, progress=False)
    assert (run.skipped, run.ran, run.done) == (len(before), 12 - len(before), 12)
    files = sorted(out.glob("starts/*/start-*.json"))
    assert len(files) == 12 and not list(out.glob("**/*.tmp"))
    for p, content in before.items():
        assert p.read_bytes() == content  # finished starts were not redone
    resumed = records(out)
    assert resumed.keys() == ref.keys()
    for k in ref:
        np.testing.assert_allclose(params(resumed)[k], params(ref)[k], rtol=1e-9)


def test_raising_and_dying_controllers_are_recorded_and_the_others_finish(tmp_path):
    path = write_study(tmp_path, [(170, 180)], starts=2, controllers=(
        'name = "pd"',
        'class = "motionid.study.faults:FaultyPD"\nlabel = "raises"\noptions = {fault = "raise"}',
        'class = "motionid.study.faults:FaultyPD"\nlabel = "dies"\noptions = {fault = "exit"}'))
    spec = load_study(path)
    run = run_study(spec, workers=2, progress=False)
    assert (run.total, run.done, run.failed) == (6, 2, 4)
    recs = records(spec.output)
    by = {pid.split("__")[1]: [] for pid, _ in recs}
    for (pid, _), r in recs.items():
        by[pid.split("__")[1]].append(r)
    assert all(r["status"] == "Solve_Succeeded" for r in by["pd"])
    assert {r["status"] for r in by["raises"]} == {"Exception"}
    assert all("raises on purpose" in r["message"] for r in by["raises"])
    assert {r["status"] for r in by["dies"]} == {"WorkerDied"}
    assert all("exit code 13" in r["message"] for r in by["dies"])
    # a re-run redoes only the crashed starts (or none with --keep-crashed)
    assert run_study(spec, workers=2, progress=False, retry_crashed=False).ran == 0
    again = run_study(spec, workers=2, progress=False)
    assert (again.skipped, again.ran) == (2, 4)


def test_corrupt_partial_and_foreign_records_are_detected_and_redone(reference, tmp_path):
    spec_ref, _run, ref = reference
    path = write_study(tmp_path, [(170, 180)], starts=4)
    spec = load_study(path)
    run_study(spec, workers=1, progress=False)
    good = records(spec.output)
    store = ResultStore(spec.output)
    pid = next(iter(good))[0]
    f = [store.path(pid, i) for i in range(4)]
    f[0].write_bytes(f[0].read_bytes()[:100])  # partial write
    rec = json.loads(f[1].read_text())
    rec["parameters"]["kp_ankle"] *= 2  # edited: checksum no longer matches
    f[1].write_text(json.dumps(rec))
    f[2].write_bytes(b"\x00\xff garbage")
    f[3].unlink()
    (f[3].parent / ".start-0003.json.999.tmp").write_text("{")  # left by a killed writer
    run = run_study(spec, workers=1, progress=False)
    assert (run.ran, run.redone_corrupt, run.done) == (4, 3, 4)
    assert sorted(p.name for p in f[0].parent.glob("*.corrupt")) == [
        "start-0000.json.corrupt", "start-0001.json.corrupt", "start-0002.json.corrupt"]
    assert not list(f[0].parent.glob(".*.tmp"))
    again = records(spec.output)
    for k in good:
        np.testing.assert_allclose(params(again)[k], params(good)[k], rtol=1e-9)
    # the same window and options as the reference study give the same numbers there too
    np.testing.assert_allclose(params(again)[(pid, 0)], params(ref)[("p5__w170-180__pd__e1", 0)],
                               rtol=1e-9)


def test_an_edited_study_is_refused_in_the_same_output_and_redone_with_replace(tmp_path):
    """Re-running an edited study into its output silently replaced the earlier records."""
    path = write_study(tmp_path, [(170, 180)], starts=2)
    run_study(load_study(path), workers=1, progress=False)
    before = records(tmp_path / "out")
    text = path.read_text().replace("max_iter = 200", "max_iter = 150")
    path.write_text(text)
    with pytest.raises(MotionIdError, match="another version of this study.*--replace"):
        run_study(load_study(path), workers=1, progress=False)
    assert records(tmp_path / "out") == before  # nothing replaced, study.json kept
    assert run_study(load_study(path), workers=1, progress=False, replace=True).ran == 2


def test_a_study_that_only_grows_reuses_its_records(tmp_path):
    path = write_study(tmp_path, [(170, 180)], starts=1)
    run_study(load_study(path), workers=1, progress=False)
    path = write_study(tmp_path, [(170, 180)], starts=1,
                       controllers=('name = "pd"', 'name = "pd"\nlabel = "pd2"'))
    run = run_study(load_study(path), workers=1, progress=False)
    assert (run.skipped, run.ran) == (1, 1)


def test_cli_study_output_flag_typo_in_solver_and_all_failed_problems(tmp_path, capsys):
    """--output used to fail with "unknown key 'output'" for a study file that has one; a typo
    in [solver] passed, every start failed, and the run exited 0."""
    path = write_study(tmp_path, [(170, 180)], starts=1)
    assert cli.main(["study", "run", str(path), "--output", str(tmp_path / "elsewhere"),
                     "--workers", "1", "-v"]) == 0
    assert (tmp_path / "elsewhere" / "study.json").is_file()
    assert "p5__pd__e1 start 0: Solve_Succeeded, objective" in capsys.readouterr().out
    plan = json.loads((tmp_path / "elsewhere" / "study.json").read_text())
    assert plan["seed"] == 3 and plan["problems"][0]["description"]["solver"]["max_iter"] == 200
    assert plan["software"]["ipopt"].count(".") == 2 and plan["software"]["casadi"]
    path.write_text(path.read_text().replace("max_iter = 200", "max_itr = 200"))
    assert cli.main(["study", "run", str(path), "-q"]) == 2
    err = capsys.readouterr().err
    assert "solver" in err and "max_itr" in err and err.count("\n") == 1
    path.write_text(path.read_text().replace("max_itr = 200", "max_iter = 1"))
    assert cli.main(["study", "run", str(path), "--output", str(tmp_path / "o2"),
                     "--workers", "1", "-q"]) == 1
    assert "every start failed in 1 problem(s): p5__pd__e1" in capsys.readouterr().err


def test_cli_run_status_report_and_errors(tmp_path, capsys):
    path = write_study(tmp_path, [(170, 180)], starts=2)
    assert cli.main(["study", "run", str(path), "--workers", "1", "--quiet"]) == 0
    assert "2 run now (2 succeeded" in capsys.readouterr().out
    assert cli.main(["study", "status", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "complete" in out and "2 total, 2 done, 0 failed" in out
    assert cli.main(["study", "report", str(tmp_path / "out")]) == 0
    assert (tmp_path / "out" / "report" / "report.html").is_file()
    # each record keeps its start's fit: the report draws the best start's traces from it
    recs = records(tmp_path / "out")
    fit = next(iter(recs.values()))["fit"]
    assert fit["time"][0] == 170.0 and set(fit["model"]) == {"ankle", "hip"}
    assert len(fit["measured"]["hip"]) == len(fit["time"]) == 501  # 10 s at 50 nodes/s
    assert (tmp_path / "out" / "report" / "fits_pd_1.png").is_file()
    assert "software" in json.loads((tmp_path / "out" / "study.json").read_text())
    capsys.readouterr()
    assert cli.main(["study", "status", str(tmp_path)]) == 2
    assert "no study here" in capsys.readouterr().err
    (tmp_path / "bad.toml").write_text('output = "o"\nstart = 3\n')
    assert cli.main(["study", "run", str(tmp_path / "bad.toml")]) == 2
    assert "missing required key 'recordings'" in capsys.readouterr().err


def test_one_study_per_output_folder_at_a_time(tmp_path):
    from motionid.errors import MotionIdError

    spec = load_study(write_study(tmp_path, [(170, 180)], starts=1))
    plan_study(spec)
    with ResultStore(spec.output).lock(), pytest.raises(MotionIdError, match="already running"):
        run_study(spec, workers=1, progress=False)
