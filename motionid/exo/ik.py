"""Inverse kinematics of the swing leg by Newton's method (source eq. 7.3), pure floats.

:func:`newton_ik` iterates at most ``max_iter`` times from a guess (the last reference); when
that does not converge it starts once more from a fixed bent-knee posture pointing at the
target (the fallback: knee flexed 0.5 rad, thigh 0.25 rad ahead of the target direction). A
target out of reach, a knee that would have to hyperextend or a singular Jacobian (straight
knee) ends without convergence, and so does a solution off the leg's branch (knee flexion
outside (0, pi) or hip outside (-pi, pi)): the caller then makes the leg passive. Each Newton
step is capped at ``MAX_STEP`` so that the iteration stays on the branch near its guess.
"""

from __future__ import annotations

import math

#: The fallback's start: knee flexion [rad] and thigh lead over the target direction [rad].
FALLBACK_KNEE = 0.5
FALLBACK_HIP_LEAD = 0.25
#: Largest change of either angle in one Newton iteration [rad].
MAX_STEP = 0.3


def _newton(px: float, py: float, trunk: float, hip: float, knee: float, thigh: float,
            shank: float, max_iter: int, tol: float) -> tuple[float, float, bool, int]:
    for it in range(max_iter + 1):
        phi = trunk + hip
        a = phi - knee
        s1, c1, s2, c2 = math.sin(phi), math.cos(phi), math.sin(a), math.cos(a)
        rx = thigh * s1 + shank * s2 - px
        ry = -thigh * c1 - shank * c2 - py
        if abs(rx) < tol and abs(ry) < tol:
            return hip, knee, 0.0 < knee < math.pi and -math.pi < hip < math.pi, it
        if it == max_iter:
            break
        j11 = thigh * c1 + shank * c2
        j12 = -shank * c2
        j21 = thigh * s1 + shank * s2
        j22 = -shank * s2
        det = j11 * j22 - j12 * j21
        if abs(det) < 1e-9:
            return hip, knee, False, it
        dh = (j22 * rx - j12 * ry) / det
        dk = (-j21 * rx + j11 * ry) / det
        big = abs(dh) if abs(dh) > abs(dk) else abs(dk)
        if big > MAX_STEP:  # damped step: stay on the branch near the guess
            dh *= MAX_STEP / big
            dk *= MAX_STEP / big
        hip -= dh
        knee -= dk
    return hip, knee, False, max_iter


def newton_ik(px: float, py: float, trunk: float, hip_guess: float, knee_guess: float,
              thigh: float, shank: float, max_iter: int = 8, tol: float = 1e-10
              ) -> tuple[float, float, bool, int]:
    """Hip and knee flexion [rad] that put the ankle at ``(px, py)`` relative to the hip [m].

    Parameters
    ----------
    px, py : float
        Target ankle position relative to the hip joint [m].
    trunk : float
        Trunk angle [rad] (counter-clockwise).
    hip_guess, knee_guess : float
        Start of the iteration [rad] (the previous reference).
    thigh, shank : float
        Segment lengths [m].
    max_iter : int
        Newton iterations per attempt (default 8).
    tol : float
        Largest accepted residual per axis [m] (default 1e-10).

    Returns
    -------
    hip, knee : float
        The solution (or the last iterate when not converged) [rad].
    converged : bool
    iterations : int
        Newton iterations used in all, fallback included.
    """
    hip, knee, ok, n = _newton(px, py, trunk, hip_guess, knee_guess, thigh, shank, max_iter, tol)
    if ok:
        return hip, knee, True, n
    h0 = math.atan2(px, -py) - trunk + FALLBACK_HIP_LEAD
    hip, knee, ok, m = _newton(px, py, trunk, h0, FALLBACK_KNEE, thigh, shank, max_iter, tol)
    return hip, knee, ok, n + m
