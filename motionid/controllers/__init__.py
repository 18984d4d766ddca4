"""Feedback controllers (the laws whose parameters are identified)."""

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

__all__ = ["CONTROLLERS", "FPD", "FPDTD", "LSCTD", "NN", "NNTD", "PD", "Controller",
           "LookupTable", "controller_from_dict", "make_controller"]


def make_controller(name: str, **options) -> Controller:
    """Build a controller from its name (``"pd"``, ``"fpd"``) and options."""
    key = str(name).lower()
    if key not in CONTROLLERS:
        raise MotionIdError(f"unknown controller {name!r}; known: {', '.join(CONTROLLERS)}")
    try:
        return CONTROLLERS[key](**options)
    except TypeError as exc:
        raise MotionIdError(f"controller {key!r}: {exc}") from None


def controller_from_dict(data: dict) -> Controller:
    """Rebuild a controller from :meth:`Controller.to_dict` output; a setting it lacks takes
    the value it had before the setting existed (:attr:`Controller.legacy_config`)."""
    key = str(data["controller"]).lower()
    legacy = getattr(CONTROLLERS.get(key), "legacy_config", {})
    options = {**legacy, **{k: v for k, v in data.items() if k != "controller"}}
    return make_controller(key, **options)
