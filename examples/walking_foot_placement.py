"""Walking: identify the foot-placement controller on the bundled synthetic walk.

``motionid/data/synthetic_walking_0.8/`` holds 10 s of perturbed treadmill walking at 0.8 m/s
made by motionid's gait model under a known controller (``truth.json``): where the swing foot
is placed from the stance-leg state (``p1_position``, ``p2_velocity``) and the swing hip and
knee PD gains. :func:`main` identifies the six parameters and prints them beside the truth.

The full run (``python examples/walking_foot_placement.py``: all 10 s, 2 random starts after a
shared open-loop tracking solve) is the 0.8 m/s acceptance run of BENCHMARKS.md ("Walking"):
about 17 min for the open-loop stage and 4-10 min per start on 2 cores. A short look (one
swing, started at the truth, loose tolerances; seconds): ``main(window=(0.9, 1.7), starts=0,
from_truth=True, fast_init=True, solver_options={"tol": 1e-3, "acceptable_tol": 1e-2,
"acceptable_iter": 3})``.
"""

from __future__ import annotations

from typing import Any

import motionid
from motionid.bundled import bundled_walk


def prepare(window: tuple[float, float] | None = None
            ) -> tuple[motionid.WalkingRecording, dict[str, float]]:
    """The bundled walk (cut to ``window`` [s] when given) and its true parameters (SI units)."""
    recording, truth = bundled_walk()
    return (recording if window is None else recording.window(*window)), truth


def identify_foot_placement(recording: motionid.WalkingRecording, *, starts: int, seed: int,
                            initial: list[dict[str, float]], fast_init: bool,
                            solver_options: dict[str, Any]) -> motionid.Identification:
    """The walking identification: :func:`motionid.identify` takes a walking recording to the
    foot-placement law on the gait model, its starts in worker processes like standing ones.

    ``fast_init`` begins every start from the data-derived states in one solve, instead of from
    an open-loop tracking solve and a first stage with the gains held (the default, slower but
    more robust).
    """
    return motionid.identify(recording, "foot-placement", plant=motionid.GaitPlant(),
                             starts=starts, seed=seed, initial=initial,
                             solver_options=solver_options,
                             init="data" if fast_init else "open_loop", two_stage=not fast_init)


def main(window: tuple[float, float] | None = None, starts: int = 2, seed: int = 0,
         from_truth: bool = False, fast_init: bool = False,
         solver_options: dict[str, Any] | None = None) -> Any:
    """Identify the foot-placement law on the bundled walk; print and return the result.

    Parameters
    ----------
    window : (float, float), optional
        Time window [s] (default: all 10 s); it must hold a complete swing.
    starts, seed : int
        Random starts and their seed.
    from_truth : bool
        Also try a start at the true parameters (first, seed -1).
    fast_init : bool
        See :func:`identify_foot_placement`.
    solver_options : dict, optional
        IPOPT settings over the walking defaults (``tol``, ``max_iter`` ...).
    """
    recording, truth = prepare(window)
    result = identify_foot_placement(recording, starts=starts, seed=seed,
                                     initial=[truth] if from_truth else [], fast_init=fast_init,
                                     solver_options=solver_options or {})
    summary = result.to_dict(trajectories=False)
    print(f"foot placement on {recording.time[0]:g}-{recording.time[-1]:g} s: {summary['status']}")
    if summary["parameters"] is not None:
        print(f"  RMS fit {summary['rms_total_deg']:.3f} deg")
        for name, value in summary["parameters"].items():
            print(f"  {name:<12} {value:10.4g}   (true {truth[name]:g})")
    return result


if __name__ == "__main__":
    main()
