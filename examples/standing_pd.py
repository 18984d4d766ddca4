"""Standing PD: identify a PD balance controller on the bundled perturbed-standing recording.

The recording is participant 5, trial 3 of Wang and van den Bogert's perturbed-standing
experiment (``motionid/data/README.md``): ankle and hip angles of a person standing on a
platform that moves in random pulses. :func:`prepare` reads it with the public reader, cuts a
window and low-passes the angles; :func:`main` identifies the PD law (ankle and hip stiffness
and damping, reference angles) by multi-start direct collocation and prints the fit.

The full run (``python examples/standing_pd.py``: 160-260 s, 10 random starts) is the PD row of
``motionid demo`` (an RMS fit near 1.06 deg); ``main(window=(160, 170), starts=2)`` takes seconds.
"""

from __future__ import annotations

from importlib import resources

import numpy as np

import motionid


def prepare(window: tuple[float, float] = (160.0, 260.0), cutoff_hz: float = 6.0
            ) -> motionid.Recording:
    """The bundled recording, cut to ``window`` [s], angles low-passed at ``cutoff_hz`` [Hz]."""
    folder = resources.files("motionid") / "data" / "wang2020_p5_t3"
    with resources.as_file(folder) as path:
        recording = motionid.read_recording(path)
    return recording.window(*window).filtered(cutoff_hz)


def main(window: tuple[float, float] = (160.0, 260.0), starts: int = 10, seed: int = 0,
         workers: int | None = None, max_iter: int = 300, output: str | None = None
         ) -> motionid.Identification:
    """Identify PD on ``window`` [s] from ``starts`` random starts; print and return the result.

    ``workers`` starts run at a time (default one per core); each IPOPT solve stops after
    ``max_iter`` iterations. With ``output`` the result is also written as JSON (the layout of
    ``motionid identify --output``).
    """
    recording = prepare(window)
    result = motionid.identify(recording, "pd", starts=starts, seed=seed, workers=workers,
                               solver_options={"max_iter": max_iter})
    best = result.best
    print(f"PD on {window[0]:g}-{window[1]:g} s: {len(result.starts)} starts, "
          f"{result.agreeing_starts} agree on the best")
    if best is None:
        print("no start converged:", [s.status for s in result.starts])
        return result
    fit = ", ".join(f"{j} {np.degrees(v):.3f}" for j, v in best.rms.items())
    print(f"  {best.status}, RMS fit {np.degrees(best.rms_total):.3f} deg ({fit} deg)")
    for name, value in best.parameters.items():
        print(f"  {name:<10} {value:10.4g}")
    if output:
        print(f"wrote {result.save(output)}")
    return result


if __name__ == "__main__":
    main()
