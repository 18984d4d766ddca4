"""How the solver treats each law's NLP: settings measured per law, by the law's name.

These are facts about IPOPT and MUMPS on a law's problems, not about the law, so they live next
to the solver (not in the law contract, :mod:`motionid.controllers.base`). A law that is not in
:data:`HINTS` gets :data:`DEFAULT`; add an entry (``HINTS["mylaw"] = SolverHints(...)``) for a
law of your own once measured. The measurements are in BENCHMARKS.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from motionid.core.solver import AUTOMATIC_ORDER, QAMD


@dataclass(frozen=True)
class SolverHints:
    """Per-law solver settings.

    Attributes
    ----------
    indefinite_hessian : bool
        IPOPT must regularize the law's Hessian of the Lagrangian in most iterations, so each
        iteration's factorization begins from the last regularization
        (:class:`~motionid.core.solver.SolverOptions` ``skip_unperturbed``).
    mumps_scaling : int
        MUMPS's scaling of the KKT matrix (ICNTL(8)) for one episode: 0 (off) unless the
        law's starts drive the matrix over so many orders of magnitude that MUMPS delays most
        pivots; ``SolverOptions.mumps_scaling`` overrides it.
    random_start_mumps_scaling : int or None
        The same for the law's random starts (None: ``mumps_scaling``).
    multi_episode_mumps_scaling : int or None
        The MUMPS scaling of every start with several episodes (stochastic identification);
        None: :data:`~motionid.core.solver.MULTI_EPISODE`'s.
    random_starts_converge : bool
        False where the law's random starts within its bounds (not around a pre-trained law)
        were measured not to converge:
        :func:`motionid.identify` and a study file that lists the law then warn, naming the
        simpler law to start from (:func:`motionid.standing.nesting.nested_start_name`).
    pretrained_spread : float or None
        With a value, the law's random starts are drawn around the law pre-trained on the
        torques the recording implies (:mod:`motionid.standing.pretrain`), uniform within
        ``+-pretrained_spread`` times the parameter scale, instead of within the bounds; None:
        within the bounds.
    pretrained_band : float or None
        With pre-trained starts, the bounds become ``+-pretrained_band`` times the parameter
        scale around the pre-trained parameters (None: the law's bounds).
    mumps_pivot_order : int
        MUMPS's ordering (IPOPT's ``mumps_pivot_order``) unless
        ``SolverOptions.mumps_pivot_order`` is set: 6, QAMD, unless measured worse.
    single_start_in_process : bool
        A run of one start of a one-episode problem solves it in the calling process, not in
        a forked one (:attr:`~motionid.core.monitors.Monitors.own_process`): for laws whose
        starts take seconds and were not seen to stall there, where the fork's hard limit and
        stall watchdog buy nothing and the fork costs about 0.1 s.
    """

    indefinite_hessian: bool = False
    mumps_scaling: int = 0
    random_start_mumps_scaling: int | None = None
    multi_episode_mumps_scaling: int | None = None
    random_starts_converge: bool = True
    pretrained_spread: float | None = None
    pretrained_band: float | None = None
    single_start_in_process: bool = False
    mumps_pivot_order: int = QAMD


DEFAULT = SolverHints()

#: The networks: output weights times hidden units are bilinear, so the unregularized KKT
#: matrix has the wrong inertia from the first iteration on. From the measured states, 0 of 5
#: uniform and 0 of 3 small-weight random NN starts converged on 30 s. Around the network
#: pre-trained on the implied torques (+-1 per weight, bounds +-5 around it, as the source)
#: 2 of 4 converged on 20 s unscaled, the other two stalling MUMPS; scaled (8), 4 of 4
#: (docs/notes/benchmarks-chronicle.md, "NN formulation and episodes, 2026-12-22"). With 10
#: episodes on 100 s,
#: MULTI_EPISODE's scaling 77 took 25-250 s per iteration at a constraint violation of 17;
#: scaling 8 brought it to 0.05 in 6 iterations (the same chronicle section).
_NETWORK = SolverHints(indefinite_hessian=True, random_start_mumps_scaling=8,
                       multi_episode_mumps_scaling=8,
                       random_starts_converge=False, pretrained_spread=1.0,
                       pretrained_band=5.0)

HINTS: dict[str, SolverHints] = {
    # a PD start with one episode on 100 s takes seconds and none stalled in the measurements
    # (the demo's 20, BENCHMARKS.md "Start-up and memory")
    "pd": SolverHints(single_start_in_process=True),
    # FPD's random starts on 100 s, unscaled: 2 of the demo's 10 sat minutes in one
    # factorization at 0.9 GB each (delayed pivots); scaled (8), those 2 and the 3 next
    # largest in memory converged (4 at the optimum, 1 at a local one) in at most 180 MB each
    # (docs/notes/benchmarks-chronicle.md, "Demo memory, 2026-12-22"). The nested start (the PD
    # optimum) stays unscaled.
    "fpd": SolverHints(random_start_mumps_scaling=8),
    "nn": _NETWORK,
    "nntd": _NETWORK,
    # delayed gains times delayed states are bilinear over four times and 34 parameters:
    # skipping the unregularized factorization made a start on 100 s 3.7x faster (benchmarks chronicle,
    # "One factorization fewer per iteration"). From uniform random starts the dual
    # infeasibility reaches 1e10 within ten iterations and, unscaled, MUMPS delays so many
    # pivots that one factorization takes minutes; scaled (8), 10 random starts on 100 s
    # stalled none, against 2 of 8 unscaled. The start at the FPD optimum converges only
    # unscaled (docs/notes/benchmarks-chronicle.md, "MUMPS stalls").
    "lsctd": SolverHints(indefinite_hessian=True, random_start_mumps_scaling=8),
    # the gait NLP is regularized in most iterations too, but on the 10 s acceptance problem
    # skipping saved 3 % of the time and ended 9 % higher (benchmarks chronicle, "One factorization
    # fewer per iteration"), so it is off. Unscaled, single iterations of the 10 s problem
    # took up to 145 s (delayed pivots); scaled (8), the identification start from the same
    # initialization took 0.58 s per iteration and found the same optimum (BENCHMARKS.md,
    # "Walking on the block assembly"). The solves with the parameters held (open-loop
    # initialization, synthetic generation) stay unscaled: scaled, the initialization ended
    # elsewhere and the start from it found a 37 % higher objective.
    "foot-placement": SolverHints(indefinite_hessian=False, mumps_scaling=8),
    # with QAMD the 10 s generation's solve took 50-95 s per iteration in MUMPS (22 iterations
    # in 355 s, stopped); with the automatic ordering 254 iterations in 155 s (BENCHMARKS.md,
    # "Growth with data length")
    "impedance": SolverHints(mumps_pivot_order=AUTOMATIC_ORDER),
}


def hints_for(law: Any) -> SolverHints:
    """The :class:`SolverHints` of ``law`` (by its ``name``), else :data:`DEFAULT`."""
    return HINTS.get(str(getattr(law, "name", "")), DEFAULT)
