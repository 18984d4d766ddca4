"""Recovery of known controllers from synthetic recordings with noise."""

import numpy as np
import pytest

from motionid import identify
from motionid.controllers import make_controller
from motionid.demo import SYNTHETIC_NOISE, TRUE_PARAMETERS
from motionid.standing.simulate import synthetic_recording

# Torque noise 0.05 N m held for 10 ms and 0.05 deg white measurement noise on the angles.
# (With the source's 0.25 N m the deterministic fit biases the weakly identifiable ankle damping
# by about 5 %: see the issue notes; that is what stochastic identification addresses.)
PROCESS_NOISE = SYNTHETIC_NOISE["process_noise"]
MEASUREMENT_NOISE = SYNTHETIC_NOISE["measurement_noise"]


@pytest.mark.parametrize("name, seed", [("pd", 10), ("fpd", 11)])
def test_gains_recovered_within_2_5_percent(plant, name, seed):
    ctrl = make_controller(name)
    true = TRUE_PARAMETERS[name]
    rec = synthetic_recording(plant, ctrl, true, duration=30.0, seed=seed,
                              process_noise=PROCESS_NOISE, sensor_noise=0.0,
                              measurement_noise=MEASUREMENT_NOISE)
    res = identify(rec, ctrl, plant=plant, starts=10, seed=0, workers=2,
                   solver_options={"max_iter": 300})
    best = res.best
    assert best is not None
    for n, v in true.items():
        if n.startswith("k"):
            assert abs(best.parameters[n] - v) <= 0.025 * abs(v), (n, best.parameters[n], v)
        else:  # reference angles [rad]
            assert abs(best.parameters[n] - v) < 2e-3
    # the fit explains the data down to the measurement noise
    assert np.degrees(best.rms_total) < 0.1
    assert res.agreeing_starts >= 2


def test_noise_free_data_is_fitted_to_discretization_error(plant):
    """With the true controller fixed, midpoint collocation at 50 nodes/s reproduces a 1 kHz
    simulation to a few thousandths of a degree (consistency of simulation and NLP inputs)."""
    true = TRUE_PARAMETERS["pd"]
    rec = synthetic_recording(plant, make_controller("pd"), true, duration=20.0, seed=3,
                              process_noise=0.0, sensor_noise=0.0)
    res = identify(rec, "pd", plant=plant, starts=0, workers=1,
                   initial=[true], bounds={k: (v, v) for k, v in true.items()})
    assert np.degrees(res.best.rms_total) < 0.01


def test_initial_states_start_every_start_and_bad_shapes_are_named(recording, plant):
    """A start from a solution's own states and parameters is already optimal (few iterations)."""
    from motionid import identify
    from motionid.errors import MotionIdError

    w = recording.window(160.0, 166.0).filtered(6.0)
    first = identify(w, "pd", plant=plant, starts=1, workers=1)
    again = identify(w, "pd", plant=plant, starts=0, initial=[first.best.parameters],
                     initial_states=first.best.states[0], workers=1)
    print("iterations", first.best.iterations, "->", again.best.iterations)
    assert again.best.iterations <= 10 and again.best.iterations < first.best.iterations / 2
    assert again.best.objective == pytest.approx(first.best.objective, rel=1e-6)
    with pytest.raises(MotionIdError, match="initial_states must be finite with shape"):
        identify(w, "pd", plant=plant, starts=1, initial_states=np.zeros((3, 4)), workers=1)


@pytest.mark.parametrize("kwargs, message", [
    ({"process_noise": -1.0}, "process noise must be a number >= 0, got -1.0"),
    ({"sensor_noise": -0.001}, "sensor noise must be a number >= 0, got -0.001"),
    ({"measurement_noise": -1.0}, "measurement noise must be a number >= 0, got -1.0"),
    ({"sensor_noise": float("nan")}, "sensor noise must be a number >= 0, got nan"),
    ({"duration": 1e9}, "duration must be at most 3600 s .* got 1e\\+09 s"),
])
def test_bad_simulation_settings_are_refused_by_name(plant, kwargs, message):
    """A negative process or sensor noise used to run (its sign flipped the draws), a negative
    measurement noise ended in NumPy's 'scale < 0', and 1e9 s in a 7 TiB allocation."""
    from motionid.errors import MotionIdError

    with pytest.raises(MotionIdError, match=message):
        synthetic_recording(plant, make_controller("pd"), TRUE_PARAMETERS["pd"],
                            **{"duration": 2.0, **kwargs})
