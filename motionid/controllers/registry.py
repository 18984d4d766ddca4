"""The standing laws by their command-line name, and building one from its name."""

from __future__ import annotations

from motionid.controllers.base import Controller
from motionid.controllers.delayed import FPDTD, LSCTD
from motionid.controllers.linear import FPD, PD
from motionid.controllers.neural import NN, NNTD
from motionid.controllers.table import LookupTable
from motionid.errors import MotionIdError

#: Controllers by their command-line name.
CONTROLLERS: dict[str, type[Controller]] = {
    "pd": PD, "fpd": FPD, "fpdtd": FPDTD, "lsctd": LSCTD, "nn": NN, "nntd": NNTD,
    "table": LookupTable,
}


def make_controller(name: str, **options) -> Controller:
    """Build a controller from its name (``"pd"``, ``"fpd"``) and options.

    Raises
    ------
    MotionIdError
        For an unknown name or an option the law does not take.
    """
    key = str(name).lower()
    if key not in CONTROLLERS:
        raise MotionIdError(f"unknown controller {name!r}; known: {', '.join(CONTROLLERS)}")
    try:
        return CONTROLLERS[key](**options)
    except TypeError as exc:
        raise MotionIdError(f"controller {key!r}: {exc}") from None
