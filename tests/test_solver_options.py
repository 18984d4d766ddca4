"""IPOPT settings: validation, the warm-start preset, and starts from a nested optimum."""

import numpy as np
import pytest

from motionid.controllers import FPD, NN
from motionid.demo import bundled_recording
from motionid.errors import MotionIdError
from motionid.plants import SegmentParameters, StandingPlant
from motionid.problem import IdentificationProblem
from motionid.solver import WARM_START, SolverOptions
from motionid.transcription.nlp import transcribe


def test_warm_start_sets_barrier_and_bound_push_and_extra_still_wins():
    cold = SolverOptions().ipopt()
    assert not set(WARM_START) & set(cold)
    warm = SolverOptions(warm_start=True).ipopt()
    assert {k: warm[k] for k in WARM_START} == WARM_START
    assert SolverOptions(warm_start=True, extra={"mu_init": 1e-3}).ipopt()["mu_init"] == 1e-3
    assert SolverOptions.from_mapping({"warm_start": True}).warm_start is True


@pytest.mark.parametrize("kwargs, message", [
    ({"warm_start": "yes"}, "warm_start must be True or False, got 'yes'"),
    ({"hessian": "newton"}, "hessian must be 'exact' or 'limited-memory', got 'newton'"),
    ({"max_iter": 0}, "max_iter must be a positive integer, got 0"),
])
def test_bad_solver_options_name_the_setting(kwargs, message):
    with pytest.raises(MotionIdError, match=message):
        SolverOptions(**kwargs)


def test_nn_started_from_the_fpd_optimum_fits_at_least_as_well_with_either_setting():
    """The network that equals the FPD optimum, started with that optimum's states, must end at
    a fit no worse than FPD's (it contains the FPD law), with and without the warm-start
    settings (210 and 96 iterations when measured)."""
    full = bundled_recording().filtered(6.0)
    rec = full.window(160.0, 170.0)
    plant = StandingPlant(SegmentParameters(**full.meta["segments"]))
    pf = IdentificationProblem.from_recording(rec, plant, FPD(), nodes_per_second=50)
    sf = transcribe(pf).solve(np.array([800, 40, 20, 5, 60, 200, 3, 8, 0, 0], float))
    assert sf.success
    net = NN()
    pn = IdentificationProblem.from_recording(rec, plant, net, nodes_per_second=50)
    start = net.embed_fpd(sf.parameters)
    for warm in (False, True):
        s = transcribe(pn, SolverOptions(warm_start=warm)).solve(start, states=sf.states)
        assert s.success and s.objective <= sf.objective, (warm, s.status, s.objective)
