"""Failure is data: starts that raise, hang or kill their process are recorded; others go on."""

import os
import time

import numpy as np
import pytest

from motionid.identify import agreement
from motionid.multistart import run_starts, start_parameters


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
        "from motionid.multistart import die_with_parent\n"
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
