"""Shared fixtures: the bundled recording, the participant's plant, a small PD problem."""

import pytest

from motionid.bundled import bundled_recording
from motionid.controllers import PD
from motionid.plants import SegmentParameters, StandingPlant
from motionid.standing.nlp import transcribe
from motionid.standing.problem import IdentificationProblem


@pytest.fixture(scope="session")
def recording():
    """Participant 5, trial 3 (50 Hz), the whole 310 s."""
    return bundled_recording()


@pytest.fixture(scope="session")
def plant(recording):
    """Two-link plant with the participant's measured segment parameters."""
    return StandingPlant(SegmentParameters(**recording.meta["segments"]))


@pytest.fixture(scope="module")
def small(recording, plant):
    """PD on 5 s (170-175 s), and its transcription: a start solves in well under a second."""
    pb = IdentificationProblem.from_recording(recording.window(170.0, 175.0).filtered(6.0),
                                              plant, PD())
    return pb, transcribe(pb)
