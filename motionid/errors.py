"""Exceptions and warnings of motionid.

Every error raised for bad user input is a :class:`MotionIdError` whose message names the
offending file, column, parameter or setting together with its value. The command-line tool
prints that message and exits non-zero without a traceback.
"""

from __future__ import annotations


class MotionIdError(ValueError):
    """Bad input or an impossible request; the message says what and where."""


class MotionIdWarning(UserWarning):
    """Something suspicious that did not stop the computation."""


def check_unknown_keywords(where: str, given: dict, allowed: set[str] | frozenset[str]) -> None:
    """Raise :class:`MotionIdError` for keyword arguments that ``where`` does not know.

    Parameters
    ----------
    where : str
        Name of the function or object, used in the message.
    given : dict
        The keyword arguments received.
    allowed : set of str
        The names that are accepted.
    """
    unknown = sorted(set(given) - set(allowed))
    if unknown:
        raise MotionIdError(
            f"{where}: unknown option(s) {', '.join(map(repr, unknown))}; "
            f"known: {', '.join(sorted(allowed))}"
        )
