"""The recordings that ship with motionid, for the demo, the examples and the tests.

* :func:`bundled_recording`: participant 5, trial 3 of Wang & van den Bogert's perturbed
  standing experiment (50 Hz, 0-310 s; attribution in ``motionid/data/README.md``).
* :func:`bundled_walk`: 10 s of perturbed treadmill walking at 0.8 m/s made by motionid's gait
  model under a known foot-placement controller, with that controller.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

from motionid.io.excerpt import read_excerpt
from motionid.io.walking_csv import read_walking_csv
from motionid.recording import Recording
from motionid.walking_recording import WalkingRecording


def bundled_recording() -> Recording:
    """The bundled participant-5, trial-3 standing recording (50 Hz), 0-310 s, with the
    participant's segment parameters in ``meta["segments"]``."""
    folder = resources.files("motionid").joinpath("data/wang2020_p5_t3")
    with resources.as_file(folder) as path:
        return read_excerpt(Path(path))


def bundled_walk() -> tuple[WalkingRecording, dict[str, float]]:
    """The bundled synthetic walk (10 s, 0.8 m/s, 0.5 deg angle noise) and the true
    foot-placement parameters it was made with (SI units)."""
    folder = resources.files("motionid").joinpath("data/synthetic_walking_0.8")
    with resources.as_file(folder) as path:
        rec = read_walking_csv(Path(path) / "walking.csv")
        truth = json.loads((Path(path) / "truth.json").read_text())
    return rec, dict(truth["true"])
