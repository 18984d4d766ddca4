"""motionid: identify human balance and stepping controllers by closed-loop direct collocation.

The one-call entry point is :func:`identify` (standing or walking, by the data); the pieces it
uses (recording, plant, law, problem, transcription, solver options, solution, identification)
are importable for reuse: the engine in :mod:`motionid.core`, the families in
:mod:`motionid.standing` and :mod:`motionid.walking`.

The public names are imported on first use (module ``__getattr__``), so ``import motionid`` and
``motionid --help`` do not load CasADi, SciPy, sympy, pandas or matplotlib.
"""

from __future__ import annotations

import importlib
import sys
import types

from motionid.errors import MotionIdError, MotionIdWarning

__version__ = "0.1.0"

#: Each public name and the module that defines it (imported when the name is first used).
_LAZY = {
    "FPD": "motionid.controllers", "PD": "motionid.controllers",
    "Controller": "motionid.controllers", "make_controller": "motionid.controllers",
    "Identification": "motionid.core.identification", "Solution": "motionid.core.solution",
    "SolverOptions": "motionid.core.solver", "identify": "motionid.identify",
    "read_recording": "motionid.io", "read_walking_csv": "motionid.io.walking_csv",
    "Plant": "motionid.plants", "SegmentParameters": "motionid.plants",
    "StandingPlant": "motionid.plants", "GaitPlant": "motionid.plants.gait",
    "Recording": "motionid.recording", "transcribe": "motionid.standing.nlp",
    "IdentificationProblem": "motionid.standing.problem",
    "WalkingRecording": "motionid.walking_recording",
    "load_result": "motionid.results", "Result": "motionid.results",
}


def __getattr__(name: str):
    """A public name, imported from its module on first use and kept."""
    source = _LAZY.get(name)
    if source is None:
        raise AttributeError(f"module 'motionid' has no attribute {name!r}")
    value = getattr(importlib.import_module(source), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


class _Package(types.ModuleType):
    """The package's module type: importing the submodule :mod:`motionid.identify` (which the
    import system records as the attribute ``motionid.identify``) leaves ``motionid.identify``
    the function, as an eager ``from motionid.identify import identify`` here used to."""

    def __setattr__(self, name: str, value) -> None:
        if name == "identify" and isinstance(value, types.ModuleType):
            value = value.identify
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package

__all__ = [
    "FPD", "PD", "Controller", "GaitPlant", "Identification", "IdentificationProblem",
    "MotionIdError", "MotionIdWarning", "Plant", "Recording", "Result", "SegmentParameters",
    "Solution", "SolverOptions", "StandingPlant", "WalkingRecording", "identify", "load_result",
    "make_controller", "read_recording", "read_walking_csv", "transcribe",
]
