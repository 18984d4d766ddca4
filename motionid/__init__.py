"""motionid: identify human balance and stepping controllers by closed-loop direct collocation.

The one-call entry point is :func:`identify` (standing or walking, by the data); the pieces it
uses (recording, plant, law, problem, transcription, solver options, solution, identification)
are importable for reuse: the engine in :mod:`motionid.core`, the families in
:mod:`motionid.standing` and :mod:`motionid.walking`.
"""

from motionid.controllers import FPD, PD, Controller, make_controller
from motionid.core.identification import Identification
from motionid.core.solution import Solution
from motionid.core.solver import SolverOptions
from motionid.errors import MotionIdError, MotionIdWarning
from motionid.identify import identify
from motionid.io import read_recording
from motionid.io.walking_csv import read_walking_csv
from motionid.plants import Plant, SegmentParameters, StandingPlant
from motionid.plants.gait import GaitPlant
from motionid.recording import Recording
from motionid.standing.nlp import transcribe
from motionid.standing.problem import IdentificationProblem
from motionid.walking_recording import WalkingRecording

__version__ = "0.1.0"


def __getattr__(name: str):
    """``load_result`` and ``Result`` are imported on first use (they bring pandas and the
    figures), so ``import motionid`` stays cheap."""
    if name in ("load_result", "Result"):
        import motionid.results

        return getattr(motionid.results, name)
    raise AttributeError(f"module 'motionid' has no attribute {name!r}")


__all__ = [
    "FPD", "PD", "Controller", "GaitPlant", "Identification", "IdentificationProblem",
    "MotionIdError", "MotionIdWarning", "Plant", "Recording", "Result", "SegmentParameters",
    "Solution", "SolverOptions", "StandingPlant", "WalkingRecording", "identify", "load_result",
    "make_controller", "read_recording", "read_walking_csv", "transcribe",
]
