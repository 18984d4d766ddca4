"""A controller that breaks on purpose, for testing that a study survives broken starts.

Use it in a study file as ``class = "motionid.study.faults:FaultyPD"`` with
``options = {fault = "raise"}`` (the law raises while the NLP is built: the start is recorded
as ``Exception``) or ``{fault = "exit"}`` (the worker process dies: ``WorkerDied``).
"""

from __future__ import annotations

import os
from typing import Any

from motionid.controllers.linear import PD
from motionid.errors import MotionIdError

FAULTS = ("none", "raise", "exit")


class FaultyPD(PD):
    """The PD law, except that building it raises or kills the process.

    Parameters
    ----------
    fault : {"none", "raise", "exit"}
        What happens when the law is evaluated symbolically (in the worker, while building).
    """

    name = "faulty_pd"

    def __init__(self, fault: str = "raise") -> None:
        if fault not in FAULTS:
            raise MotionIdError(f"FaultyPD fault must be one of {FAULTS}, got {fault!r}")
        self.fault = fault

    def torque(self, x: Any, p: Any, delayed: Any = None) -> Any:
        """PD torques [N m], or the fault."""
        if self.fault == "raise":
            raise RuntimeError("FaultyPD: this controller raises on purpose")
        if self.fault == "exit":
            os._exit(13)
        return super().torque(x, p, delayed)

    def to_dict(self) -> dict:
        """Configuration (not rebuildable through the registry)."""
        return {"controller": self.name, "fault": self.fault}
