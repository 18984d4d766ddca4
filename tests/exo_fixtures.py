"""Shared inputs of the exoskeleton tests: the bundled real walk, its sensors and a personalised
controller (computed once per test session)."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
import pandas as pd

from motionid.exo.config import ExoConfig
from motionid.exo.personalise import MARKER_COLUMNS, personalise
from motionid.exo.sensors import sensor_matrix
from motionid.io.walking_csv import read_extra_columns, read_walking_csv
from motionid.lab.gait_events import GaitEvents
from motionid.plants.gait_parameters import GaitParameters

DATA = Path(__file__).parent / "data"
MOORE = DATA / "moore2013_s15_walking.csv"
MOORE_EVENTS = DATA / "moore2013_s15_events.csv"
#: Subject 15 of Moore et al. 2015 (SubjectInfo.csv of the shared data): mass [kg], height [m].
MOORE_MASS, MOORE_HEIGHT = 79.4, 1.832


@lru_cache(maxsize=1)
def moore_body() -> GaitParameters:
    return GaitParameters.from_winter(MOORE_MASS, MOORE_HEIGHT)


@lru_cache(maxsize=1)
def moore_recording():
    return read_walking_csv(MOORE)


@lru_cache(maxsize=1)
def moore_config() -> ExoConfig:
    b = moore_body()
    return personalise(moore_recording(), b["lb"], b["lc"], b.leg_length,
                       markers=read_extra_columns(MOORE, MARKER_COLUMNS), body=b)


@lru_cache(maxsize=1)
def moore_sensors() -> np.ndarray:
    return sensor_matrix(moore_recording(), max_gap=ExoConfig().stale_after)


def moore_events() -> dict[str, GaitEvents]:
    e = pd.read_csv(MOORE_EVENTS)
    return {leg: GaitEvents(np.sort(e[f"{s}hs"].dropna().to_numpy()),
                            np.sort(e[f"{s}to"].dropna().to_numpy()), 0.0, 0.0)
            for leg, s in (("right", "r"), ("left", "l"))}
