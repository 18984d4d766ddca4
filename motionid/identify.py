"""The one-call entry point: identify a law from a recording, standing or walking.

The families' modules are imported when a call needs them: a standing identification does not
load the gait model or the walking engine.
"""

from __future__ import annotations

import importlib
import inspect
import sys
from typing import TYPE_CHECKING, Any

from motionid.errors import MotionIdError

if TYPE_CHECKING:
    from motionid.core.identification import Identification

__all__ = ["family_of", "identify"]

#: Each family's identification, as (module, function).
FAMILIES = {"standing": ("motionid.standing.identify", "identify_standing"),
            "walking": ("motionid.walking.identify", "identify_walking")}
#: Walking laws other than the default foot-placement law, by name: their class and their
#: identification, each as (module, name).
WALKING_LAWS = {"impedance": (("motionid.controllers.impedance", "ImpedanceController"),
                              ("motionid.walking.impedance_identify", "identify_impedance"))}
#: The walking classes that decide the family, as (module, name).
_WALKING_CLASSES = {
    "controller": (("motionid.controllers.footplacement", "FootPlacementController"),
                   ("motionid.controllers.impedance", "ImpedanceController")),
    "plant": (("motionid.plants.gait", "GaitPlant"),),
    "recording": (("motionid.walking_recording", "WalkingRecording"),),
}


def _load(where: tuple[str, str]) -> Any:
    return getattr(importlib.import_module(where[0]), where[1])


def _is_a(obj: Any, where: tuple[str, str]) -> bool:
    """``isinstance(obj, module.name)``, False without importing ``module`` where it is not
    imported yet (then no object of its classes exists)."""
    module = sys.modules.get(where[0])
    return module is not None and isinstance(obj, getattr(module, where[1]))


def _walking(obj: Any, role: str) -> bool:
    return any(_is_a(obj, where) for where in _WALKING_CLASSES[role])


def _walking_law(controller: Any) -> bool:
    return controller in ("foot-placement", *WALKING_LAWS) or _walking(controller, "controller")


def family_of(recording: Any, controller: Any, plant: Any) -> str:
    """``"walking"`` for a gait plant, a walking law or a walking recording, else
    ``"standing"`` (``controller`` or ``plant`` None: no say).

    Raises
    ------
    MotionIdError
        Where the recording, the law and the plant belong to different families.
    """
    votes = {"recording": "walking" if _walking(recording, "recording") else "standing"}
    if controller is not None:
        votes["controller"] = "walking" if _walking_law(controller) else "standing"
    if plant is not None:
        votes["plant"] = "walking" if _walking(plant, "plant") else "standing"
    if len(set(votes.values())) > 1:
        said = ", ".join(f"the {k} is {v}" for k, v in votes.items())
        name = controller if isinstance(controller, str) else type(controller).__name__
        raise MotionIdError(f"identify: {said} (controller {name!r}, recording "
                            f"{type(recording).__name__}); walking takes a WalkingRecording, "
                            "a walking law (foot-placement, impedance) and a GaitPlant")
    return next(iter(votes.values()))


def identify(recording: Any, controller: Any = None, *, plant: Any = None,
             **options: Any) -> Identification:
    """Identify a law from a recording by multi-start direct collocation.

    The family follows the data: a :class:`~motionid.recording.Recording` of standing on a
    moving platform identifies a standing-balance law
    (:func:`~motionid.standing.identify.identify_standing`), a
    :class:`~motionid.walking_recording.WalkingRecording` the foot-placement law
    (:func:`~motionid.walking.identify.identify_walking`). Every start runs on the engine's
    multistart runner (:func:`~motionid.core.multistart.run_starts`): overrunning starts
    killed, stalled ones resumed, failed ones kept as data.

    Parameters
    ----------
    recording : Recording or WalkingRecording
        Measured data (windowed and filtered as wanted).
    controller : str or law, optional
        Standing: ``"pd"`` (default), ``"fpd"``, ``"fpdtd"``, ``"lsctd"``, ``"nn"``,
        ``"nntd"``, ``"table"`` or a :class:`~motionid.controllers.base.Controller`;
        walking: ``"foot-placement"`` (default) or a
        :class:`~motionid.controllers.footplacement.FootPlacementController`, or ``"impedance"``
        or an :class:`~motionid.controllers.impedance.ImpedanceController`
        (:func:`~motionid.walking.impedance_identify.identify_impedance`).
    plant : Plant, optional
        Body model; standing default a :class:`~motionid.plants.StandingPlant` from
        ``recording.meta["segments"]``, walking default ``GaitPlant()``.

    Other Parameters
    ----------------
    starts : int
        Random starts (default 10, or 0 with ``start_from``), drawn by the law
        (``Law.random_parameters``): uniform within the bounds for most standing laws; for
        the networks around the law pre-trained on the recording's torques (``pretrain``).
    seed : int
        Seed of the starts (default 0); start ``i`` uses ``numpy.random.default_rng([seed, i])``.
    workers : int, optional
        Starts solved at a time (default: one per core), each in its own forked process
        (:func:`~motionid.core.multistart.run_starts`; one PD start of one episode runs in
        this process unless ``Monitors.own_process``).
    bounds : dict, optional
        ``{parameter: (lower, upper)}`` overriding the law's default bounds (SI units).
    solver_options : SolverOptions or dict, optional
        IPOPT settings (:class:`~motionid.core.solver.SolverOptions`); a dict may also hold
        the run's monitors (progress lines, checkpoint, stall watchdog:
        :class:`~motionid.core.monitors.Monitors` fields).
    monitors : Monitors, optional
        The run's monitors, when not among ``solver_options``.
    initial : list of array or dict, optional
        Parameter guesses tried before the random starts (seeds -1, -2, ...).
    progress : callable, optional
        ``progress(done, total, solution)`` after each start.
    start_from : path, dict or Identification, optional
        A result or checkpoint (standing: also of a simpler law this one contains,
        :mod:`motionid.standing.nesting`): its parameters are the first guess and its
        trajectory the states every start begins from. BENCHMARKS.md, "Every standing
        controller on the bundled recording".
    pretrain : bool, optional
        Standing: draw the random starts around the law fitted to the torques the recording
        implies (:func:`motionid.standing.pretrain.around_pretrained`), uniform +-1 per weight
        with bounds +-5 around it; default (None) for the laws whose solver hints say so (NN,
        NNTD). See BENCHMARKS.md, "NN from starts around the pre-trained network".
    source_compatible : bool
        Standing: the source's own formulation, each interval's platform acceleration the mean
        of the recorded acceleration at its two nodes (default False: the change of platform
        velocity over the interval, which keeps a pulse edge's impulse). With the bundled
        recording unfiltered it reproduces the source's Tables XIII-XIV (BENCHMARKS.md,
        "Source-compatible formulation").
    nodes_per_second, scheme, episodes, process_noise, noise_seed, initial_states
        Standing only: collocation node rate (default 50 /s), ``"midpoint"`` (default) or
        ``"backward-euler"``, episodes of stochastic identification (default 1), their torque
        noise [N m] (default 0.25) and its seed (default 0), and states every start begins
        from, shape ``(N, 4)`` or ``(episodes, N, 4)`` [rad, rad/s].
    window, effort, smoothness, init, two_stage
        Walking only, see :func:`~motionid.walking.identify.identify_walking`.

    Returns
    -------
    Identification

    Raises
    ------
    MotionIdError
        For an option the family does not take (named, with the ones it takes), and for bad
        data or settings.
    """
    family = family_of(recording, controller, plant)
    fn = _family_function(family, controller, options)
    if controller is None:
        controller = "pd" if family == "standing" else "foot-placement"
    return fn(recording, controller, plant=plant, **options)


def _family_function(family: str, controller: Any, options: dict[str, Any]):
    """The identification function of ``family`` (a walking law's own where ``controller``
    names one), after checking that it takes every option."""
    where = FAMILIES[family]
    for name, (cls, law_fn) in WALKING_LAWS.items():
        if controller == name or _is_a(controller, cls):
            where = law_fn
    fn = _load(where)
    known = [n for n, p in inspect.signature(fn).parameters.items()
             if p.kind is inspect.Parameter.KEYWORD_ONLY and n != "plant"]
    unknown = sorted(set(options) - set(known))
    if unknown:
        raise MotionIdError(f"identify ({family}): unknown option(s) "
                            f"{', '.join(map(repr, unknown))}; known: {', '.join(sorted(known))}")
    return fn
