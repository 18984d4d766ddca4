"""A neural-network controller nested from FPD on the bundled perturbed-standing recording.

Random starts of a network rarely converge; the network contains the FPD law (full 2x2
stiffness and damping matrices: :meth:`motionid.controllers.NN.embed_fpd`), so it is started
at the FPD optimum instead: the FPD parameters embedded in the network and the FPD state
trajectory as the states (:mod:`motionid.standing.nesting`). IPOPT then begins at a feasible
point that already fits as well as FPD, and the network can only fit better.

The full run (``python examples/network_from_fpd.py``: 160-200 s, FPD from 4 random starts,
then the network from its optimum) takes minutes; ``main(window=(160, 168), fpd_starts=1)`` far
less.
"""

from __future__ import annotations

import numpy as np
from standing_pd import prepare  # the sibling example: the bundled recording, windowed

import motionid


def main(window: tuple[float, float] = (160.0, 200.0), fpd_starts: int = 4, hidden: int = 4,
         seed: int = 0, workers: int | None = None, max_iter: int = 500
         ) -> tuple[motionid.Identification, motionid.Identification]:
    """Identify FPD on ``window`` [s], then a network of ``hidden`` units started from it.

    Returns both results (FPD, network); each IPOPT solve stops after ``max_iter`` iterations.
    """
    from motionid.controllers import NN

    recording = prepare(window)  # filtered at 6 Hz
    solver = {"max_iter": max_iter}
    fpd = motionid.identify(recording, "fpd", starts=fpd_starts, seed=seed, workers=workers,
                            solver_options=solver)
    if fpd.best is None:
        raise motionid.MotionIdError(
            f"no FPD start converged ({[s.status for s in fpd.starts]}); nothing to nest from")
    network = motionid.identify(recording, NN(hidden=hidden), start_from=fpd, workers=workers,
                                solver_options=solver)
    for label, result in (("FPD", fpd), (f"NN ({hidden} hidden units)", network)):
        best = result.best
        if best is None:
            print(f"{label}: no start converged ({[s.status for s in result.starts]})")
        else:
            print(f"{label}: {best.status} after {best.iterations} iterations, RMS fit "
                  f"{np.degrees(best.rms_total):.3f} deg, objective {best.objective:.5g}")
    return fpd, network


if __name__ == "__main__":
    main()
