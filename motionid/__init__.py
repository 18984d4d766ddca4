"""motionid: identify human balance and stepping controllers by closed-loop direct collocation.

The one-call entry point is :func:`identify`; the pieces it uses (recording, plant, controller,
problem, transcription, solver options, solution) are importable for reuse.
"""

from motionid.controllers import FPD, PD, Controller, make_controller
from motionid.errors import MotionIdError, MotionIdWarning
from motionid.identify import Identification, identify
from motionid.io import read_recording
from motionid.plants import Plant, SegmentParameters, StandingPlant
from motionid.problem import IdentificationProblem
from motionid.recording import Recording
from motionid.solution import Solution
from motionid.solver import SolverOptions
from motionid.transcription.nlp import transcribe

__version__ = "0.1.0"

__all__ = [
    "FPD", "PD", "Controller", "Identification", "IdentificationProblem", "MotionIdError",
    "MotionIdWarning", "Plant", "Recording", "SegmentParameters", "Solution", "SolverOptions",
    "StandingPlant", "identify", "make_controller", "read_recording", "transcribe",
]
