"""Shared fixtures: the bundled recording and the participant's plant."""

import pytest

from motionid.demo import bundled_recording
from motionid.plants import SegmentParameters, StandingPlant


@pytest.fixture(scope="session")
def recording():
    """Participant 5, trial 3 (50 Hz), the whole 310 s."""
    return bundled_recording()


@pytest.fixture(scope="session")
def plant(recording):
    """Two-link plant with the participant's measured segment parameters."""
    return StandingPlant(SegmentParameters(**recording.meta["segments"]))
