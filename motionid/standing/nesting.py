"""Starts at the optimum of a simpler law that the identified one contains.

Each richer standing law contains a simpler one: FPD contains PD (zero cross-joint gains), the
lookup table contains PD (:meth:`LookupTable.embed_pd`), FPDTD contains FPD (no passive
stiffness, zero delays), LSCTD contains FPD (its present-state gain matrix, zero delayed gains),
the networks contain FPD (:meth:`NN.embed_fpd`) and the NNTD contains the NN
(:meth:`NN.embed_network`). Started at the simpler law's optimum, its parameters embedded
and its state trajectory as the states, IPOPT begins at a point that is (nearly) feasible and
already fits as well as the simpler law. (The networks' random starts are drawn around the
network pre-trained on the recording's torques instead, :mod:`motionid.standing.pretrain`.)

A law can also start from its own result, e.g. identified with fewer episodes: the same seed
gives the first episodes the same noise, so the fewer-episode optimum is feasible for them (the
last episode's states are repeated for the new ones).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from motionid.controllers import FPD, Controller, controller_from_dict
from motionid.core.result_file import read_result, trajectory_on
from motionid.errors import MotionIdError

#: Which simpler laws each controller can start from.
NESTS_IN: dict[str, tuple[str, ...]] = {"fpd": ("pd",), "table": ("pd",), "fpdtd": ("fpd",),
                                        "lsctd": ("fpd",), "nn": ("fpd",),
                                        "nntd": ("fpd", "nn")}
#: Laws whose start at a simpler law's optimum begins from the *measured* states, not the
#: optimum's state trajectory (the others: the networks need the optimum's states to be
#: feasible). LSCTD from the FPD optimum's embedded gains and the measured states converged
#: on 100 s in 174 iterations; from the FPD optimum's states it did not in 1000, scaled or
#: not (docs/notes/benchmarks-chronicle.md, "MUMPS stalls").
MEASURED_STATES = frozenset({"lsctd"})


def nested_start_name(controller: Controller) -> str:
    """The upper-case name of the first simpler law ``controller`` can start from
    (:data:`NESTS_IN`, e.g. ``"FPD"`` for the networks), or ``"SIMPLER"`` for a law that
    nests none; for messages that name a result file to start from."""
    inner = NESTS_IN.get(controller.name, ())
    return inner[0].upper() if inner else "SIMPLER"


def embed(controller: Controller, inner: str, parameters: Mapping[str, float],
          inner_config: Mapping[str, Any] | None = None) -> np.ndarray:
    """Parameters of ``controller`` whose law equals the ``inner`` law's (SI units).

    ``inner_config`` holds the inner law's options (a result's ``controller_config``, i.e.
    :meth:`Controller.to_dict`), e.g. an NN's hidden units and delays for the NNTD.

    Raises
    ------
    MotionIdError
        If ``controller`` does not contain ``inner`` (see :data:`NESTS_IN`) or a parameter of
        the inner law is missing.
    """
    name = controller.name
    can = NESTS_IN.get(name, ())
    if inner == name:
        if inner_config is None:
            return controller.check_parameters(dict(parameters))
        saved = controller_from_dict({**inner_config, "controller": name})
        p = controller.parameters_from(saved, dict(parameters))
        if p is not None:
            return p
        want = {k: v for k, v in controller.to_dict().items() if k != "controller"}
        got = {k: v for k, v in saved.to_dict().items() if k != "controller"}
        raise MotionIdError(f"the {name!r} result has configuration {got}, this "
                            f"controller {want}")
    if inner not in can:
        raise MotionIdError(
            f"controller {name!r} cannot start from a {inner!r} result"
            + (f"; it contains {' or '.join(map(repr, can))}" if can
               else "; it contains no simpler law"))
    inner_law = controller_from_dict({**(inner_config or {}), "controller": inner})
    missing = [k for k in inner_law.parameter_names if k not in parameters]
    if missing:
        raise MotionIdError(f"the {inner!r} result lacks parameter(s) {', '.join(missing)}")
    p = {k: float(v) for k, v in parameters.items()}
    if inner == "nn":
        return controller.check_parameters(controller.embed_network(inner_law, p))
    if name == "fpd":
        return controller.check_parameters(FPD.embed_pd(p))
    if name == "table":
        return controller.check_parameters(controller.embed_pd(p))
    if name in ("nn", "nntd"):
        return controller.check_parameters(controller.embed_fpd(p))
    gains = {k: p[k] for k in FPD.parameter_names[:8]}
    if name == "fpdtd":
        return controller.check_parameters({"kpass_ankle": 0.0, "kpass_hip": 0.0, **gains,
                                            "delay_ankle": 0.0, "delay_hip": 0.0,
                                            "ref_ankle": p["ref_ankle"], "ref_hip": p["ref_hip"]})
    if controller.delays[0] != 0.0:  # lsctd
        raise MotionIdError(f"lsctd: starting from FPD needs a first delay of 0 s, got "
                            f"delays {list(controller.delays)}")
    out = np.zeros(controller.n_p)
    out[:8] = [gains[k] for k in FPD.parameter_names[:8]]
    out[-2:] = p["ref_ankle"], p["ref_hip"]
    return controller.check_parameters(out)


def load_result(source: str | Path | Mapping[str, Any]) -> tuple[dict[str, Any], str]:
    """A result dictionary (``motionid identify --output`` layout, any version) and a label for
    messages (:func:`motionid.core.result_file.read_result`)."""
    result, label = read_result(source)
    return result, ("the start-from result" if label == "the given result" else label)


def start_from(source: str | Path | Mapping[str, Any], controller: Controller, time: np.ndarray,
               state_names: tuple[str, ...], episodes: int = 1
               ) -> tuple[np.ndarray, np.ndarray | None]:
    """Parameters and states [SI] of a start at a nested law's identified optimum.

    The states are the result's trajectory, or ``None`` (start from the measured states) where
    the law to identify is another one and does not take a simpler law's states
    (:data:`MEASURED_STATES`).

    Parameters
    ----------
    source : path, dict or Identification
        The simpler law's result (``motionid identify --output`` JSON, its dictionary, or the
        :class:`~motionid.identify.Identification` itself).
    controller : Controller
        The law to identify; must contain the result's law (:data:`NESTS_IN`).
    time : ndarray, shape (N,)
        Node times of the window to identify [s].
    state_names : tuple of str
        The plant's state names.
    episodes : int
        Episodes of the problem to identify (see :func:`motionid.core.result_file.trajectory_on`).
    """
    result, label = load_result(source)
    inner = result.get("controller")
    if result.get("parameters") is None:
        raise MotionIdError(f"{label} has no parameters (status {result.get('status')!r})")
    parameters = embed(controller, str(inner), result["parameters"],
                       result.get("controller_config"))
    if inner != controller.name and controller.name in MEASURED_STATES:
        return parameters, None
    return parameters, trajectory_on(result, label, np.asarray(time, dtype=float), state_names,
                                     episodes, advice="identify the simpler law on (at least) "
                                     "this window")
