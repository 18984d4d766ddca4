"""Lookup-table controller: each joint torque a cubic B-spline surface over chosen states.

The source proposes (future work, §9.1) control laws stored as tables of values with smooth
interpolation: as general as a network, as readable as a gain schedule. Here joint ``o``'s
torque is

    tau_o = T_o(u_1, u_2) = sum_ij c_o,ij B_i(u_1) B_j(u_2)

a tensor-product uniform cubic B-spline (C^2) over two states ``u_1, u_2`` (default: the joint's
own angle and angular velocity), with ``n x n`` coefficients ``c`` [N m] identified. Beyond the
grid's range the surface continues with its boundary value and slope (C^1). A smoothness penalty
(sum of squared second differences of the coefficients, weighted by ``smoothness``) is added to
the objective so that cells the data do not visit stay well-determined.

The table reads as a gain map: :meth:`LookupTable.gain_map` returns ``-dT/du`` (the local
stiffness and damping) on any grid.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property
from typing import Any

import casadi as ca
import numpy as np

from motionid.controllers.base import Controller
from motionid.controllers.linear import JOINTS
from motionid.errors import MotionIdError

STATES = ("ankle", "hip", "ankle_rate", "hip_rate")
#: Default inputs per output joint: its own angle and angular velocity.
DEFAULT_INPUTS = (("ankle", "ankle_rate"), ("hip", "hip_rate"))
#: Default range per state [rad, rad/s] (covers the source's data range, SPEC §5, with margin).
DEFAULT_RANGES = {"ankle": (-0.1, 0.1), "hip": (-0.25, 0.25),
                  "ankle_rate": (-0.4, 0.4), "hip_rate": (-1.2, 1.2)}
TORQUE_BOUND = 500.0


def bspline_basis(u: Any, lo: float, hi: float, n: int) -> list[Any]:
    """The ``n`` uniform cubic B-spline basis functions on ``[lo, hi]`` at ``u``.

    Knots are spaced ``(hi - lo) / (n - 3)`` and extend three cells beyond ``lo``; the basis is
    a partition of unity on ``[lo, hi]``. ``u`` is clamped to the range (the caller adds the
    slope term for extrapolation).
    """
    h = (hi - lo) / (n - 3)
    out = []
    for i in range(n):
        s = (u - lo) / h - (i - 3)  # position in basis i's support [0, 4)
        out.append(_cubic_bspline(s))
    return out


def _cubic_bspline(s: Any) -> Any:
    """Cardinal cubic B-spline supported on [0, 4] (CasADi expression)."""
    p1 = s ** 3 / 6
    p2 = (-3 * s ** 3 + 12 * s ** 2 - 12 * s + 4) / 6
    p3 = (3 * s ** 3 - 24 * s ** 2 + 60 * s - 44) / 6
    p4 = (4 - s) ** 3 / 6
    return ca.if_else(s < 0, 0, ca.if_else(s < 1, p1, ca.if_else(
        s < 2, p2, ca.if_else(s < 3, p3, ca.if_else(s < 4, p4, 0)))))


class LookupTable(Controller):
    """Torque tables on a grid of two states per joint (``2 n^2`` parameters).

    Parameters
    ----------
    points : int
        Coefficients per input dimension (default 6; at least 4 for a cubic spline; a grid of
        fewer than 2 points cannot form a table and is rejected).
    inputs : pair of pairs of str
        For ankle and hip, the two states the table reads (from ``ankle, hip, ankle_rate,
        hip_rate``); default each joint's own angle and rate.
    ranges : dict, optional
        ``{state: (low, high)}`` [rad or rad/s] spanned by the grid (defaults cover quiet
        stance, SPEC §5's data range with margin).
    smoothness : float
        Weight of the second-difference penalty [deg^2 per (N m)^2] (default 1e-4).
    """

    #: the two-link standing plant: ankle and hip angles and rates, ankle and hip torques
    n_x = 4
    n_tau = 2

    name = "table"

    def __init__(self, points: int = 6, inputs: Sequence[Sequence[str]] = DEFAULT_INPUTS,
                 ranges: dict[str, Sequence[float]] | None = None, smoothness: float = 1e-4) -> None:
        if not isinstance(points, int | np.integer) or isinstance(points, bool) or points < 2:
            raise MotionIdError(f"table: points must be an integer >= 2, got {points!r}")
        if points < 4:
            raise MotionIdError(f"table: points={points} is too few for a cubic spline; use >= 4")
        inputs = tuple(tuple(pair) for pair in inputs)
        if len(inputs) != 2 or any(len(pair) != 2 for pair in inputs):
            raise MotionIdError(f"table: inputs must be two pairs of state names, got {inputs!r}")
        for pair in inputs:
            for s in pair:
                if s not in STATES:
                    raise MotionIdError(f"table: unknown input state {s!r}; known: {', '.join(STATES)}")
        rng = dict(DEFAULT_RANGES)
        for k, v in (ranges or {}).items():
            if k not in STATES:
                raise MotionIdError(f"table: ranges has unknown state {k!r}")
            lo, hi = (float(a) for a in v)
            if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
                raise MotionIdError(f"table: range of {k} must be (low, high) with low < high, "
                                    f"got {tuple(v)!r}")
            rng[k] = (lo, hi)
        if not (np.isfinite(smoothness) and smoothness >= 0):
            raise MotionIdError(f"table: smoothness must be >= 0, got {smoothness!r}")
        self.points = int(points)
        self.inputs = inputs
        self.ranges = {k: tuple(v) for k, v in rng.items()}
        self.smoothness = float(smoothness)
        n = self.points
        self._names = tuple(f"c_{o}_{i}_{j}" for o in JOINTS for i in range(n) for j in range(n))

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Coefficients ``c_<joint>_<i>_<j>`` [N m] (i along the first input, j the second)."""
        return self._names

    @property
    def parameter_units(self) -> tuple[str, ...]:
        """All N m."""
        return ("N m",) * len(self._names)

    def default_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Every coefficient within +-500 N m."""
        n = len(self._names)
        return np.full(n, -TORQUE_BOUND), np.full(n, TORQUE_BOUND)

    def scale(self) -> np.ndarray:
        """Coefficients of order 50 N m."""
        return np.full(len(self._names), 50.0)

    @classmethod
    def for_data(cls, recording, margin: float = 0.2, **options: Any) -> LookupTable:
        """A table whose grid spans the recording's angles and rates, widened by ``margin``
        (a fraction of each range) on both sides. A grid much wider than the data leaves the
        visited cells weakly determined and the fit prone to poor local optima.

        Parameters
        ----------
        recording : Recording
            The data to be fitted (its angles and rates, [rad] and [rad/s]).
        margin : float
            Widening on each side as a fraction of the data's range (default 0.2).
        """
        from motionid.recording import Recording

        if not isinstance(recording, Recording):
            raise MotionIdError(f"table.for_data needs a Recording, got {type(recording).__name__}")
        ranges = {}
        for joint in JOINTS:
            for name, values in ((joint, recording.angles[joint]),
                                 (f"{joint}_rate", recording.rates_at(recording.time, (joint,))[:, 0])):
                lo, hi = float(np.min(values)), float(np.max(values))
                pad = margin * max(hi - lo, 1e-6)
                ranges[name] = (lo - pad, hi + pad)
        return cls(ranges={**ranges, **options.pop("ranges", {})}, **options)

    @cached_property
    def _surfaces(self) -> list[ca.Function]:
        """Per joint: ``(T, dT/du1, dT/du2) = f(u1, u2, c)`` on the clamped range."""
        n = self.points
        out = []
        for o in range(2):
            u = ca.SX.sym("u", 2)
            c = ca.SX.sym("c", n * n)
            b = [bspline_basis(u[k], *self.ranges[self.inputs[o][k]], n) for k in range(2)]
            T = sum(c[i * n + j] * b[0][i] * b[1][j] for i in range(n) for j in range(n))
            out.append(ca.Function(f"table_{JOINTS[o]}", [u, c], [T, ca.jacobian(T, u)]))
        return out

    def _surface(self, o: int, x: Any, p: Any) -> Any:
        n = self.points
        u, uc = [], []
        for s in self.inputs[o]:
            lo, hi = self.ranges[s]
            v = x[STATES.index(s)]
            u.append(v)
            uc.append(ca.fmin(ca.fmax(v, lo), hi))
        T, dT = self._surfaces[o](ca.vertcat(*uc), p[o * n * n:(o + 1) * n * n])
        # C^1 continuation beyond the range: boundary value plus boundary slope times excess
        return T + dT[0] * (u[0] - uc[0]) + dT[1] * (u[1] - uc[1])

    def torque(self, x: Any, p: Any, delayed: Any = None) -> Any:
        """Joint torques [N m]."""
        return ca.vertcat(self._surface(0, x, p), self._surface(1, x, p))

    def penalty(self, p: Any) -> Any:
        """``smoothness`` times the sum of squared second differences of each table [deg^2]."""
        if self.smoothness == 0:
            return 0.0
        n = self.points
        total = 0
        for o in range(2):
            c = [[p[o * n * n + i * n + j] for j in range(n)] for i in range(n)]
            for i in range(n):
                for j in range(n):
                    if 0 < i < n - 1:
                        total = total + (c[i - 1][j] - 2 * c[i][j] + c[i + 1][j]) ** 2
                    if 0 < j < n - 1:
                        total = total + (c[i][j - 1] - 2 * c[i][j] + c[i][j + 1]) ** 2
        return self.smoothness * total

    def embed_pd(self, pd_parameters: dict[str, float]) -> np.ndarray:
        """Coefficients whose table equals a PD law ``kp (ref - theta) - kd theta'`` (tables
        with the default inputs reproduce linear functions exactly: coefficients sampled at the
        B-spline's Greville abscissae). A PD optimum is thus a start that already fits."""
        p = pd_parameters
        out = []
        for o, joint in enumerate(JOINTS):
            if self.inputs[o] != DEFAULT_INPUTS[o]:
                raise MotionIdError("table.embed_pd needs the default inputs (own angle and rate)")
            g = [self._greville(s) for s in self.inputs[o]]
            kp, kd, ref = p[f"kp_{joint}"], p[f"kd_{joint}"], p[f"ref_{joint}"]
            out.append((kp * (ref - g[0][:, None]) - kd * g[1][None, :]).ravel())
        return np.concatenate(out)

    def random_parameters(self, rng: np.random.Generator, lower: np.ndarray,
                          upper: np.ndarray) -> np.ndarray:
        """A random *smooth* start: each table an affine map ``b - g1 u1 - g2 u2`` of its two
        inputs, sampled at the Greville abscissae like :meth:`embed_pd`.

        Independent uniform grid values make a rough surface with torques that jump by
        hundreds of N m between neighbouring cells; from such starts IPOPT's dual
        infeasibility reaches 1e9-1e13 and the solve takes minutes (bundled recording, 100 s).
        Here the slope on a joint's own angle or rate is positive (a stabilizing gain), on
        another joint's state of random sign; ``|b| <= 0.1 B`` and each slope term reaches at
        most ``0.45 B`` on the grid, ``B`` the smallest bound magnitude, so the start lies
        within the bounds. With bounds that exclude zero the draw is uniform.
        """
        lower = np.asarray(lower, dtype=float)
        upper = np.asarray(upper, dtype=float)
        bound = float(np.min(np.minimum(-lower, upper)))
        if not bound > 0:
            return rng.uniform(lower, upper)
        out = []
        for o, joint in enumerate(JOINTS):
            g = [self._greville(s) for s in self.inputs[o]]
            slopes = []
            for s, grid in zip(self.inputs[o], g, strict=True):
                own = s in (joint, f"{joint}_rate")
                sign = 1.0 if own else rng.choice((-1.0, 1.0))
                slopes.append(sign * rng.uniform(0.0, 0.45 * bound / np.max(np.abs(grid))))
            b = rng.uniform(-0.1 * bound, 0.1 * bound)
            out.append((b - slopes[0] * g[0][:, None] - slopes[1] * g[1][None, :]).ravel())
        return np.clip(np.concatenate(out), lower, upper)

    def _greville(self, state: str) -> np.ndarray:
        lo, hi = self.ranges[state]
        h = (hi - lo) / (self.points - 3)
        return lo + h * (np.arange(self.points) - 1)

    def table(self, p: Any, joint: str, resolution: int = 41) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Torque [N m] of ``joint`` on a ``resolution x resolution`` grid over its two inputs,
        other states zero: ``(u1, u2, T)`` with ``T[i, j] = T(u1[i], u2[j])``."""
        o = JOINTS.index(joint)
        pv = self.check_parameters(p)
        (s1, s2) = self.inputs[o]
        u1 = np.linspace(*self.ranges[s1], resolution)
        u2 = np.linspace(*self.ranges[s2], resolution)
        X = np.zeros((resolution * resolution, 4))
        g1, g2 = np.meshgrid(u1, u2, indexing="ij")
        X[:, STATES.index(s1)] = g1.ravel()
        X[:, STATES.index(s2)] = g2.ravel()
        T = self.evaluate(X, pv)[:, o].reshape(resolution, resolution)
        return u1, u2, T

    def gain_map(self, p: Any, joint: str, resolution: int = 41) -> dict[str, np.ndarray]:
        """Local gains ``-dT/du`` of ``joint`` over its two inputs (stiffness [N m/rad] for an
        angle input, damping [N m s/rad] for a rate input), by central differences."""
        u1, u2, T = self.table(p, joint, resolution)
        g1 = -np.gradient(T, u1, axis=0)
        g2 = -np.gradient(T, u2, axis=1)
        s1, s2 = self.inputs[JOINTS.index(joint)]
        return {"u1": u1, "u2": u2, "torque": T, f"gain_{s1}": g1, f"gain_{s2}": g2}

    def summary(self, p: Any) -> dict[str, float]:
        """Local gains at zero state (``stiffness_<joint>``, ``damping_<joint>`` for the default
        inputs), the torques at zero, and the coefficient count."""
        pv = self.check_parameters(p)
        out: dict[str, float] = {"coefficients": float(len(self._names))}
        x0 = np.zeros(4)
        out["torque_ankle_at_zero"], out["torque_hip_at_zero"] = map(float, self.evaluate(x0, pv))
        for o, joint in enumerate(JOINTS):
            for s in self.inputs[o]:
                k = STATES.index(s)
                lo, hi = self.ranges[s]
                eps = 1e-4 * (hi - lo)
                xp, xm = x0.copy(), x0.copy()
                xp[k], xm[k] = eps, -eps
                g = -(self.evaluate(xp, pv)[o] - self.evaluate(xm, pv)[o]) / (2 * eps)
                kind = "damping" if s.endswith("_rate") else "stiffness"
                out[f"{kind}_{joint}_from_{s}"] = float(g)
        return out

    def to_dict(self) -> dict:
        """Configuration: points, inputs, ranges, smoothness."""
        return {"controller": self.name, "points": self.points,
                "inputs": [list(pair) for pair in self.inputs],
                "ranges": {k: list(v) for k, v in self.ranges.items()},
                "smoothness": self.smoothness}
