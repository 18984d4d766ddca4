"""The statuses motionid gives a start or a result itself (IPOPT's own are plain strings)."""

from __future__ import annotations

from enum import StrEnum


class Status(StrEnum):
    """Why a start or a whole identification produced no IPOPT result.

    A member is a ``str`` equal to its value, so records written as JSON read ``"Timeout"``
    and compare equal to the member when read back.
    """

    #: the solve (or building its NLP) raised; the message has the exception
    EXCEPTION = "Exception"
    #: the start's process ended without sending a result
    WORKER_DIED = "WorkerDied"
    #: the start's process overran its hard time limit and was killed
    TIMEOUT = "Timeout"
    #: the stall watchdog stopped the start and it was not (or no longer) resumed
    STALLED = "Stalled"
    #: no start of an identification succeeded
    ALL_STARTS_FAILED = "AllStartsFailed"


#: Statuses of starts that produced nothing and are worth running again.
CRASHED = frozenset({Status.EXCEPTION, Status.WORKER_DIED, Status.TIMEOUT})
