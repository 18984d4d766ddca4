"""Which ``transcribe`` function builds the NLP of which kind of problem.

A family registers its problem class once, where the class is defined, by the import path of
its transcribe function (``"package.module:function"``, imported on first use, so that the
problem's module need not import the transcription); the runner and the study workers then
build any problem with :func:`transcribe_any` without importing the families (the engine never
imports a layer above it).
"""

from __future__ import annotations

import importlib
from typing import Any

from motionid.errors import MotionIdError

_TRANSCRIBERS: dict[type, str] = {}


def register_family(problem_type: type, transcribe: str) -> None:
    """Make the function at ``transcribe`` (``"package.module:function"``) the builder of
    problems of ``problem_type``: ``function(problem, options)``."""
    _TRANSCRIBERS[problem_type] = transcribe


def transcribe_any(problem: Any, options: Any = None) -> Any:
    """The :class:`~motionid.core.transcribed.TranscribedNLP` of ``problem``, built by the
    transcribe function registered for its class (or a base class).

    Raises
    ------
    MotionIdError
        For an object of a class no family registered.
    """
    for cls in type(problem).__mro__:
        if cls in _TRANSCRIBERS:
            module, _, name = _TRANSCRIBERS[cls].partition(":")
            return getattr(importlib.import_module(module), name)(problem, options)
    raise MotionIdError(f"no family builds problems of type {type(problem).__name__}; "
                        f"registered: {sorted(c.__name__ for c in _TRANSCRIBERS)}")
