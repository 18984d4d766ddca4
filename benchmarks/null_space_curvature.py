"""Curvature of a network identification's NLP on the constraints' null space, at a saved iterate.

Why does IPOPT regularize the NNTD's Hessian in every iteration, and how far does its quadratic
model hold? At the iterate of a result or checkpoint file (``motionid identify --output`` or
``--checkpoint``), this script

1. projects onto the null space of the constraint Jacobian ``J`` with one sparse LU of
   ``[[I, J'], [J, 0]]`` (an orthogonal projection, so the unstable closed loop's growing
   modes do not dominate as they would in a basis of initial states and parameters),
2. takes least-squares multipliers from the same system and the Hessian of the Lagrangian,
3. finds its most negative eigenvalues on the null space (Lanczos, ``scipy eigsh``), and
4. steps along the two most negative directions, restores feasibility by minimum-norm
   Gauss-Newton corrections (the saved iterate itself is restored first), and prints the
   objective's change and its finite-difference curvature against the quadratic model's.

Everything is in the NLP's scaled unknowns (IPOPT's view). The window, nodes and scheme are the
file's; the recording is the bundled one.

Usage::

    python benchmarks/null_space_curvature.py RESULT.json [--steps 0.003 0.01 0.03 0.1]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from motionid.bundled import bundled_recording
from motionid.controllers import controller_from_dict
from motionid.plants import SegmentParameters, StandingPlant
from motionid.standing.nesting import start_from
from motionid.standing.nlp import transcribe
from motionid.standing.problem import IdentificationProblem


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("result")
    ap.add_argument("--steps", type=float, nargs="+", default=[0.003, 0.01, 0.03, 0.1])
    ap.add_argument("--eigenvalues", type=int, default=8)
    args = ap.parse_args()
    saved = json.loads(open(args.result).read())
    t0, t1 = saved["problem"]["window"]
    full = bundled_recording().filtered(6.0)
    rec = full.window(t0, t1)
    plant = StandingPlant(SegmentParameters(**full.meta["segments"]))
    ctrl = controller_from_dict(saved["controller_config"])
    nodes_per_second = (saved["problem"]["nodes"] - 1) / (t1 - t0)
    pb = IdentificationProblem.from_recording(rec, plant, ctrl, nodes_per_second=nodes_per_second,
                                              scheme=saved["problem"]["scheme"])
    p0, x0 = start_from(saved, ctrl, pb.time, plant.state_names)
    tp = transcribe(pb)
    F = tp.functions
    z = tp.initial_guess(p0, x0)
    n = z.size

    def sparse(M):
        return sps.csc_matrix(M.sparse())

    def augmented(z):
        J = sparse(F["jacobian"](z))
        A = sps.bmat([[sps.identity(n), J.T], [J, None]], format="csc")
        return J.shape[0], spla.splu(A)

    def restore(z, steps=8):
        g = np.asarray(F["constraints"](z)).ravel()
        for _ in range(steps):
            if np.max(np.abs(g)) < 1e-9:
                break
            m, lu = augmented(z)
            z = z - lu.solve(np.r_[np.zeros(n), g])[:n]  # -J' (J J')^-1 g
            g = np.asarray(F["constraints"](z)).ravel()
        return z, float(np.max(np.abs(g)))

    viol0 = float(np.max(np.abs(np.asarray(F["constraints"](z)))))
    z, _ = restore(z)  # a feasible base point, so that differences measure curvature alone
    t = time.perf_counter()
    m, lu = augmented(z)
    print(f"saved iterate's constraint violation {viol0:.1e}, restored before the analysis")
    print(f"{ctrl.name}, {t0:g}-{t1:g} s, {n} unknowns, {m} constraints; augmented LU "
          f"{time.perf_counter() - t:.1f} s")
    gf = np.asarray(F["gradient"](z)).ravel()
    y = lu.solve(np.r_[gf, np.zeros(m)])
    pg, lam = y[:n], -y[n:]  # projected gradient; multipliers with grad f + J' lam ~ 0
    f0 = float(F["objective"](z))
    print(f"objective {f0:.6g} deg^2, |projected gradient| {np.linalg.norm(pg):.3e}, "
          f"constraint violation {np.max(np.abs(np.asarray(F['constraints'](z)))):.1e}")
    Hu = sparse(F["hessian"](z, 1.0, lam))
    H = Hu + sps.triu(Hu, 1).T

    def project(v):
        return lu.solve(np.r_[v, np.zeros(m)])[:n]

    op = spla.LinearOperator((n, n), matvec=lambda v: project(H @ project(v)), dtype=float)
    t = time.perf_counter()
    w, V = spla.eigsh(op, k=args.eigenvalues, which="SA", tol=1e-6, maxiter=3000)
    top = spla.eigsh(op, k=3, which="LA", tol=1e-4, return_eigenvectors=False)
    print(f"null-space eigenvalues, lowest: {np.array2string(w, precision=4)}; highest: "
          f"{np.array2string(np.sort(top), precision=4)} ({time.perf_counter() - t:.0f} s)")
    ns = tp.layout.n_states_total
    for i in range(len(w)):
        print(f"  {w[i]: .3e}: gradient along it {pg @ V[:, i]: .2e}, "
              f"parameter share {np.linalg.norm(V[ns:, i]):.2f}")
    for i in range(2):
        v = V[:, i] * (np.sign(-(pg @ V[:, i])) or 1.0)
        for s in args.steps:
            fp = float(F["objective"](restore(z + s * v)[0]))
            fm = float(F["objective"](restore(z - s * v)[0]))
            print(f"  direction {i}, step {s:g}: objective {fp - f0:+.3e} (model "
                  f"{0.5 * w[i] * s * s + s * (pg @ v):+.3e}), curvature by differences "
                  f"{(fp + fm - 2 * f0) / s**2:+.3e} (model {w[i]:+.3e})")


if __name__ == "__main__":
    main()
