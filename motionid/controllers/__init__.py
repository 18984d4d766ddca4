"""Feedback controllers (the laws whose parameters are identified)."""

from motionid.controllers.base import Controller, Law
from motionid.controllers.delayed import FPDTD, LSCTD
from motionid.controllers.linear import FPD, PD
from motionid.controllers.neural import NN, NNTD
from motionid.controllers.registry import CONTROLLERS, make_controller
from motionid.controllers.saved import controller_from_dict
from motionid.controllers.table import LookupTable

__all__ = ["CONTROLLERS", "FPD", "FPDTD", "LSCTD", "NN", "NNTD", "PD", "Controller", "Law",
           "LookupTable", "controller_from_dict", "make_controller"]
