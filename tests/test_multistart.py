"""Failure is data: starts that raise, hang or kill their process are recorded; others go on."""

import os
import time

import numpy as np
import pytest

from motionid.core.identification import agreement
from motionid.core.monitors import Monitors
from motionid.core.multistart import run_starts, start_parameters


def sabotage(tp, behaviour):
    """Make the start with seed 1 misbehave (in the forked child) and the others solve."""
    real = tp.solve

    def solve(p0, seed=0, states=None):
        if seed == 1:
            if behaviour == "raise":
                raise RuntimeError("controller blew up")
            if behaviour == "hang":
                time.sleep(60)
            if behaviour == "die":
                os._exit(9)
        return real(p0, seed=seed, states=states)

    tp.solve = solve
    return real


@pytest.mark.parametrize("workers", [1, 2])  # one worker too: a hung start must not hold the batch
@pytest.mark.parametrize("behaviour, status", [("raise", "Exception"), ("hang", "Timeout"),
                                               ("die", "WorkerDied")])
def test_a_failing_start_is_recorded_and_the_others_finish(small, behaviour, status, workers):
    pb, tp = small
    real = sabotage(tp, behaviour)
    try:
        guesses = [(i, start_parameters(pb, 0, i)) for i in range(3)]
        done = []
        sols = run_starts(pb, guesses, workers=workers, transcribed=tp, timeout=5.0,
                          progress=lambda d, n, s: done.append(s.seed))
    finally:
        tp.solve = real
    assert [s.seed for s in sols] == [0, 1, 2]  # input order, whatever the finishing order
    assert sorted(done) == [0, 1, 2]
    assert sols[1].status == status and not sols[1].success
    assert np.isinf(sols[1].objective)
    assert all(s.success for s in (sols[0], sols[2]))
    best, n, _ = agreement(sols, pb.controller.parameter_names)
    assert best is not None and n == 2


def _solving_pid(tp, tmp_path):
    """Patch ``tp.solve`` to write the id of the process that runs it; returns the undo."""
    real = tp.solve

    def solve(p0, seed=0, states=None):
        (tmp_path / "pid").write_text(str(os.getpid()))
        return real(p0, seed=seed, states=states)

    tp.solve = solve
    return lambda: setattr(tp, "solve", real)


@pytest.mark.parametrize("own, forked", [(None, False), (True, True), (False, False)])
def test_one_pd_start_runs_in_this_process_unless_asked(small, tmp_path, own, forked):
    """PD's hints keep a single start here (the fork costs about 0.1 s and buys a watchdog
    its starts never needed); ``own_process=True`` asks for the fork."""
    pb, tp = small
    undo = _solving_pid(tp, tmp_path)
    try:
        sol = run_starts(pb, [(0, start_parameters(pb, 0, 0))], workers=1, transcribed=tp,
                         monitors=Monitors(own_process=own))[0]
    finally:
        undo()
    assert sol.success
    assert (int((tmp_path / "pid").read_text()) != os.getpid()) is forked


def test_several_starts_and_other_laws_still_fork():
    from types import SimpleNamespace

    from motionid.core.multistart import own_process

    pd, lsctd = (SimpleNamespace(controller=SimpleNamespace(name=n), episodes=1)
                 for n in ("pd", "lsctd"))
    assert not own_process(pd, 1, Monitors())
    assert own_process(pd, 2, Monitors())
    assert own_process(lsctd, 1, Monitors())
    assert own_process(SimpleNamespace(controller=pd.controller, episodes=3), 1, Monitors())


def test_same_seed_same_starts_whatever_the_worker_count(small):
    pb, tp = small
    guesses = [(i, start_parameters(pb, 3, i)) for i in range(2)]
    one = run_starts(pb, guesses, workers=1, transcribed=tp)
    two = run_starts(pb, guesses, workers=2, transcribed=tp)
    for a, b in zip(one, two, strict=True):
        assert a.initial_parameters == b.initial_parameters
        np.testing.assert_allclose(list(a.parameters.values()), list(b.parameters.values()),
                                   rtol=1e-10)


@pytest.mark.parametrize("workers", [0, -2, 1.5, True])
def test_a_worker_count_that_cannot_work_is_refused_by_name(small, workers):
    """``workers=0`` used to wait forever for a free worker slot."""
    from motionid.errors import MotionIdError

    pb, tp = small
    with pytest.raises(MotionIdError, match=f"workers must be a positive integer or None, got {workers!r}"):
        run_starts(pb, [(0, start_parameters(pb, 0, 0))], workers=workers, transcribed=tp)


def test_a_forked_start_ends_when_its_parent_is_killed(tmp_path):
    """SIGKILL of `motionid identify` used to leave its start solving on (an orphan)."""
    import os
    import signal
    import subprocess
    import sys
    import time

    script = tmp_path / "parent.py"
    script.write_text(
        "import multiprocessing as mp, os, time\n"
        "from motionid.core.multistart import die_with_parent\n"
        "def child(parent):\n"
        "    die_with_parent(parent)\n"
        "    time.sleep(120)\n"
        "p = mp.get_context('fork').Process(target=child, args=(os.getpid(),))\n"
        "p.start()\n"
        "print(p.pid, flush=True)\n"
        "time.sleep(120)\n")
    parent = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    child = int(parent.stdout.readline())
    time.sleep(0.5)
    os.kill(child, 0)  # alive
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    for _ in range(50):
        try:
            os.kill(child, 0)
        except ProcessLookupError:
            break
        time.sleep(0.1)
    else:
        os.kill(child, signal.SIGKILL)
        raise AssertionError("the child outlived its killed parent")


def stall_at(tmp_path, iteration, seconds, times=1, seed=None):
    """Patch the iteration callback (inherited by forked starts) so that the first ``times``
    solves (of start ``seed``, or any) sit ``seconds`` in iteration ``iteration``, as a MUMPS
    factorization that delays pivots does; returns the patch's undo."""
    from motionid.core.iteration_report import IterationReporter

    real = IterationReporter.eval
    marks = tmp_path / "stalls"
    marks.mkdir()

    def eval(self, arg):
        if (self.iteration - self.first_iteration == iteration and seed in (None, self.seed)
                and len(list(marks.iterdir())) < times):
            (marks / f"{os.getpid()}").touch()
            time.sleep(seconds)
        return real(self, arg)

    IterationReporter.eval = eval
    return lambda: setattr(IterationReporter, "eval", real)


def test_a_stalled_start_is_resumed_from_its_last_iterate_with_mumps_scaled(small, tmp_path, capsys):

    pb, tp = small
    p0 = start_parameters(pb, 0, 0)
    plain = run_starts(pb, [(0, p0)], workers=1, transcribed=tp)[0]
    assert plain.success and plain.iterations > 6
    undo = stall_at(tmp_path, 5, 30.0)  # in the callback of iteration 5: 4 are recorded
    try:
        opts = Monitors(stall_seconds=1.0, stall_factor=5.0, own_process=True)
        t = time.monotonic()
        sol = run_starts(pb, [(0, p0)], monitors=opts, workers=1, transcribed=tp)[0]
        took = time.monotonic() - t
    finally:
        undo()
    assert took < 15.0  # not the 30 s of the stalled iteration
    assert sol.success, sol.message
    assert "resumed at iteration 4 with mumps_scaling 8 after iteration 5 ran" in sol.message
    assert "MUMPS stall" in capsys.readouterr().err
    assert sol.iterations > 4 and sol.initial_parameters == plain.initial_parameters
    # the same optimum as the start that did not stall (one gain sits at its bound, 0)
    np.testing.assert_allclose(list(sol.parameters.values()), list(plain.parameters.values()),
                               rtol=1e-4, atol=1e-6)


def test_a_start_that_stalls_again_is_recorded_and_its_iterate_checkpointed(recording, plant,
                                                                           tmp_path):
    import json

    from motionid.controllers import PD
    from motionid.standing.nlp import transcribe
    from motionid.standing.problem import IdentificationProblem

    pb = IdentificationProblem.from_recording(recording.window(170.0, 175.0).filtered(6.0),
                                              plant, PD())
    opts = Monitors(stall_seconds=1.0, stall_factor=5.0,
                    checkpoint=tmp_path / "cp_{seed}.json", checkpoint_every=1e6)
    tp = transcribe(pb)
    undo = stall_at(tmp_path, 4, 30.0, times=2, seed=1)
    try:
        guesses = [(0, start_parameters(pb, 0, 0)), (1, start_parameters(pb, 0, 1))]
        sols = run_starts(pb, guesses, monitors=opts, workers=2, transcribed=tp)
    finally:
        undo()
    assert sols[0].success and "resumed" not in sols[0].message  # the other start finished
    stalled = [s for s in sols if not s.success]
    assert len(stalled) == 1 and stalled[0].status == "Stalled" and stalled[0].seed == 1
    assert "again after resuming (resumed at iteration 3 with mumps_scaling 8" in stalled[0].message
    record = json.loads((tmp_path / f"cp_{stalled[0].seed}.json").read_text())
    assert record["status"] == "Stalled" and record["iteration"] == 6  # 3 + 3 after resuming
    assert np.isfinite(record["rms_total_deg"])


def test_stall_resumes_sets_how_often_a_start_is_resumed_alternating_the_scaling(small,
                                                                                 tmp_path):
    """Allowed two resumes, a start that stalls twice is resumed with scaling 8 and then 77
    and reaches the unstalled optimum, its iterations counted across the three runs; allowed
    none, its first stall ends it."""

    pb, tp = small
    p0 = start_parameters(pb, 0, 0)
    plain = run_starts(pb, [(0, p0)], workers=1, transcribed=tp)[0]
    undo = stall_at(tmp_path, 4, 30.0, times=2)
    try:
        opts = Monitors(stall_seconds=1.0, stall_factor=5.0, stall_resumes=2, own_process=True)
        sol = run_starts(pb, [(0, p0)], monitors=opts, workers=1, transcribed=tp)[0]
    finally:
        undo()
    assert sol.success, sol.message
    first, second = sol.message.split("; resumed at")[1:]
    assert first.startswith(" iteration 3 with mumps_scaling 8 after iteration 4 ran")
    assert second.startswith(" iteration 6 with mumps_scaling 77 after iteration 7 ran")
    assert sol.iterations > 6
    np.testing.assert_allclose(list(sol.parameters.values()), list(plain.parameters.values()),
                               rtol=1e-4, atol=1e-6)
    (tmp_path / "none").mkdir()
    undo = stall_at(tmp_path / "none", 4, 30.0)
    try:
        opts = Monitors(stall_seconds=1.0, stall_factor=5.0, stall_resumes=0, own_process=True)
        sol = run_starts(pb, [(0, p0)], monitors=opts, workers=1, transcribed=tp)[0]
    finally:
        undo()
    assert sol.status == "Stalled" and "not resumed (stall_resumes 0)" in sol.message


@pytest.mark.parametrize("name, value, message", [
    ("stall_seconds", 0, "stall_seconds must be a positive number of seconds or None, got 0"),
    ("stall_seconds", "1m", "stall_seconds must be a positive number of seconds or None, got '1m'"),
    ("stall_factor", 0.5, "stall_factor must be a number >= 1, got 0.5"),
    ("stall_resumes", -1, "stall_resumes must be an integer >= 0, got -1"),
    ("stall_resumes", 1.5, "stall_resumes must be an integer >= 0, got 1.5"),
    ("stall_resumes", True, "stall_resumes must be an integer >= 0, got True"),
    ("own_process", "yes", "own_process must be true, false or None, got 'yes'")])
def test_a_stall_setting_that_cannot_work_is_refused_by_name(name, value, message):
    from motionid.errors import MotionIdError

    with pytest.raises(MotionIdError, match=message):
        Monitors(**{name: value})


def test_the_stall_rule_waits_for_three_iterations_and_compares_with_their_mean():

    o = Monitors(stall_seconds=60.0, stall_factor=20.0)
    assert not o.is_stalled(2, 1000.0, 990.0)  # too early to know the pace
    assert not o.is_stalled(10, 150.0, 100.0)  # 100 s < 60 s and 20 x 5 s? 100 is not > 100
    assert o.is_stalled(10, 151.0, 101.0)
    assert not o.is_stalled(100, 1050.0, 90.0)  # 90 s against 20 x 9.6 s: slow, not stalled
    assert o.is_stalled(100, 100.0 + 61.0, 61.0)  # 61 s against 1 s iterations
    assert not Monitors(stall_seconds=None).is_stalled(100, 1e6, 1e5)
