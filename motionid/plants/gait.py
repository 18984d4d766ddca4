r"""Planar 7-link, 9-DOF gait model with heel/toe ground contact on a moving belt (SPEC §8).

The rigid-body part (mass matrix, gravity and velocity terms, point kinematics) is derived once
per process by Kane's method in :mod:`motionid.plants.derive_gait` and turned into CasADi
functions here, once per process as well; parameter values enter as numbers per plant.

Contact (two points per foot, heel and toe, source appendix D.1 and Ackermann & van den Bogert
2010): with ``y`` the point's height above the belt, ``v_x``, ``v_y`` its velocity and
``v_belt`` the belt surface velocity along +x,

.. math::

    d = \tfrac12\left(\sqrt{y^2+\sigma^2} - y\right), \qquad
    F_y = k_c\, d^{\,n}\,(1 + c_c\,\dot d), \qquad
    F_x = -\mu\, F_y \left(\frac{2}{1+e^{-(v_x - v_\mathrm{belt})/v_s}} - 1\right)
        = -\mu\, F_y \tanh\frac{v_x - v_\mathrm{belt}}{2 v_s}.

``d`` is the smooth penetration [m] and :math:`\dot d = \tfrac12 (y/\sqrt{y^2+\sigma^2} - 1)\,v_y`
its rate, which is ``-v_y`` in contact and vanishes in the air: the damping term is gait2d's
``(1 - c_c v_y)`` in contact (SPEC §8 writes the source's "constraint vertical velocity" as
``d'``). The factor ``1 + c_c d'`` is floored smoothly at zero (``pos`` below, smoothing
:data:`DAMPING_SMOOTHING`): a foot leaving the belt faster than ``1/c_c`` (1.2 m/s) would
otherwise be pulled down, and trajectory optimization exploits that (measured: -17.6 kN on a
synthetic walk before the floor). With ``n = 3`` ``k_c`` is in N/m^3 as in the constants file.

Passive joint torques at the six joints (hip, knee, ankle; gait2d's form, smoothed):
``-k_lim (pos(q - q_max)^2 - pos(q_min - q)^2) - b q'`` with
``pos(z) = (z + sqrt(z^2 + eps^2)) / 2``. Both the contact spring and the limit spring have
potentials, so :meth:`GaitPlant.energy` is conserved when torques, contact damping, friction and
joint damping are off.

Sign conventions of coordinates: see :mod:`motionid.plants.derive_gait` (angles positive
counter-clockwise with +x forward; hip flexion, knee extension and ankle dorsiflexion positive).
For a person walking towards +x on a treadmill at speed ``s`` the belt velocity is ``-s``.
"""

from __future__ import annotations

from functools import cached_property, lru_cache
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np
import sympy as sm

from motionid.core.function_cache import cached_functions
from motionid.errors import MotionIdError
from motionid.plants.base import Plant
from motionid.plants.derive_gait import (
    CONTACT_POINTS,
    COORDINATES,
    LANDMARKS,
    PARAMETER_SYMBOLS,
    derive,
)
from motionid.plants.gait_parameters import JOINTS, GaitParameters

NQ = len(COORDINATES)
NP = len(PARAMETER_SYMBOLS)
_CASADI_MODULES = [{"sin": ca.sin, "cos": ca.cos, "sqrt": ca.sqrt}, "math"]


@lru_cache(maxsize=1)
def base_functions() -> dict[str, ca.Function]:
    """CasADi functions of ``(q, [u,] p)`` for the derived rigid-body terms (see
    :func:`_derive_functions`), from the disk cache of derived functions
    (:mod:`motionid.core.function_cache`) where they are there (once per process)."""
    here = Path(__file__).parent
    return cached_functions("gait_plant", _derive_functions,
                            [here / "gait.py", here / "derive_gait.py"])


def _derive_functions() -> dict[str, ca.Function]:
    """CasADi functions of ``(q, [u,] p)`` for the derived rigid-body terms.

    ``p`` holds the values of :data:`~motionid.plants.derive_gait.PARAMETER_SYMBOLS`. Outputs:
    ``mass`` (9x9), ``forcing`` (9), ``contact`` positions (2x4, rows x and y) and Jacobians
    (8x9, rows ``x_0, y_0, x_1, ...``), ``landmarks`` (2x5), ``com`` (2), ``energy``
    (kinetic, gravitational potential).
    """
    d = derive()
    q = ca.SX.sym("q", NQ)
    u = ca.SX.sym("u", NQ)
    p = ca.SX.sym("p", NP)
    args = [*d["q"], *d["u"], *d["params"]]
    vals = [q[i] for i in range(NQ)] + [u[i] for i in range(NQ)] + [p[i] for i in range(NP)]

    def convert(exprs: list[sm.Expr]) -> ca.SX:
        f = sm.lambdify(args, list(exprs), modules=_CASADI_MODULES, cse=True)
        return ca.vertcat(*[ca.SX(0) + e for e in f(*vals)])

    mass = ca.reshape(convert(list(d["mass_matrix"].T)), NQ, NQ)  # column-major fill
    forcing = convert(list(d["forcing"]))
    pos = ca.reshape(convert([e for m in d["contact_positions"] for e in m]), 2, len(CONTACT_POINTS))
    jac = convert([e for m in d["contact_jacobians"] for e in m])  # row-major per 2x9 block
    jac = ca.vertcat(*[ca.reshape(jac[i * 9 * 2:(i + 1) * 9 * 2], NQ, 2).T
                       for i in range(len(CONTACT_POINTS))])
    marks = ca.reshape(convert([e for n in LANDMARKS for e in d["landmarks"][n]]), 2, len(LANDMARKS))
    com = convert(list(d["com"]))
    energy = convert([d["kinetic"], d["gravity_potential"]])
    return {
        "mass": ca.Function("gait_mass", [q, p], [mass]),
        "forcing": ca.Function("gait_forcing", [q, u, p], [forcing]),
        "contact": ca.Function("gait_contact", [q, p], [pos, jac]),
        "landmarks": ca.Function("gait_landmarks", [q, p], [marks]),
        "com": ca.Function("gait_com", [q, p], [com]),
        "energy": ca.Function("gait_energy", [q, u, p], [energy]),
    }


#: Smoothing of the contact damping factor's floor at zero (dimensionless).
DAMPING_SMOOTHING = 1e-2


def _smooth_positive(z: Any, eps: float) -> Any:
    return 0.5 * (z + ca.sqrt(z * z + eps * eps))


def _smooth_positive_squared_integral(z: Any, eps: float) -> Any:
    """Antiderivative of ``pos(z)^2`` that vanishes as z -> -inf."""
    r = ca.sqrt(z * z + eps * eps)
    return z**3 / 6.0 + eps * eps * z / 4.0 + r**3 / 6.0


class GaitPlant(Plant):
    """Torque-driven planar gait model (trunk, thighs, shanks, feet) on a treadmill belt.

    Conventions
    -----------
    * ``x = [q, q']`` with ``q`` = :data:`~motionid.plants.derive_gait.COORDINATES`
      (pelvis x, y [m]; trunk, right hip/knee/ankle, left hip/knee/ankle [rad]).
    * ``tau`` = the six joint torques [N m] in the order of ``torque_names``; each acts on the
      distal segment and, reversed, on the proximal one, so it enters only the equation of its
      own joint angle.
    * Input ``u = [v_belt]``: belt surface velocity along +x [m/s]; it enters only the friction.
    * Dynamic rows are :math:`M(q)\\ddot q + \\text{bias}(q, \\dot q, v_\\text{belt}) - B\\tau`,
      where ``bias`` collects gravity, velocity products, contact and passive joint torques
      (with a minus sign) and ``B = [0_{3x6}; I_6]``. The rows of pelvis x and y are forces [N],
      the others moments [N m].

    Parameters
    ----------
    parameters : GaitParameters, optional
        Defaults to :meth:`GaitParameters.default` (Winter, 75 kg, 1.8 m).
    """

    name = "gait"
    coordinate_names = COORDINATES
    torque_names = tuple(JOINTS.values())
    input_names = ("belt_velocity",)

    def __init__(self, parameters: GaitParameters | None = None) -> None:
        if parameters is None:
            parameters = GaitParameters.default()
        if not isinstance(parameters, GaitParameters):
            raise TypeError(f"parameters must be GaitParameters, got {type(parameters).__name__}")
        self.parameters = parameters
        self._p = ca.DM(parameters.symbol_values())

    def __repr__(self) -> str:
        return f"GaitPlant({self.parameters!r})"

    def __reduce__(self):
        # rebuilt from the parameters; the CasADi functions are recreated on demand
        return (GaitPlant, (self.parameters,))

    @property
    def total_mass(self) -> float:
        """Body mass [kg]."""
        return self.parameters.total_mass

    @property
    def body_weight(self) -> float:
        """Body weight m g [N]."""
        return self.parameters.total_mass * self.parameters["g"]

    # ---- rigid-body terms --------------------------------------------------------------------
    def mass_matrix(self, q: Any) -> Any:
        """Mass matrix M(q) (9x9; kg, kg m, kg m^2)."""
        return base_functions()["mass"](q, self._p)

    def rigid_forcing(self, q: Any, v: Any) -> Any:
        """Gravity and velocity-product generalized forces: ``M q'' = rigid_forcing + ...``."""
        return base_functions()["forcing"](q, v, self._p)

    # ---- contact and passive torques ---------------------------------------------------------
    def contact_points(self, q: Any) -> Any:
        """Heel and toe positions (2x4: rows x, y; columns :data:`CONTACT_POINTS`) [m]."""
        return base_functions()["contact"](q, self._p)[0]

    def landmarks(self, q: Any) -> Any:
        """Positions (2x5) of :data:`~motionid.plants.derive_gait.LANDMARKS` [m]."""
        return base_functions()["landmarks"](q, self._p)

    def center_of_mass(self, q: Any) -> Any:
        """Whole-body centre of mass (x, y) [m]."""
        return base_functions()["com"](q, self._p)

    def _contact(self, q: Any, v: Any, v_belt: Any) -> tuple[Any, Any, Any]:
        """Contact forces ``F`` (8: Fx, Fy per point), penetrations (4) and Jacobian (8x9)."""
        pp = self.parameters
        pos, jac = base_functions()["contact"](q, self._p)
        vel = jac @ v
        sigma, n = pp["contact_smoothing"], pp["contact_exponent"]
        forces, depth = [], []
        for i in range(len(CONTACT_POINTS)):
            y, vx, vy = pos[1, i], vel[2 * i], vel[2 * i + 1]
            r = ca.sqrt(y * y + sigma * sigma)
            d = 0.5 * (r - y)
            d_rate = 0.5 * (y / r - 1.0) * vy
            damping = 1.0 + pp["cc"] * d_rate
            if pp["cc"] != 0.0:  # the ground pushes, never pulls (a foot leaving it fast)
                damping = _smooth_positive(damping, DAMPING_SMOOTHING)
            fy = pp["kc"] * d**n * damping
            fx = -pp["mu"] * fy * ca.tanh((vx - v_belt) / (2.0 * pp["vs"]))
            forces += [fx, fy]
            depth.append(d)
        return ca.vertcat(*forces), ca.vertcat(*depth), jac

    def contact_forces(self, x: Any, u: Any) -> Any:
        """Ground forces on the four contact points, ``[Fx, Fy]`` per point (8) [N]."""
        f, _, _ = self._contact(x[0:NQ], x[NQ:2 * NQ], u[0])
        return f

    def passive_torques(self, q: Any, v: Any) -> Any:
        """Passive joint-limit and damping torques at the six joints [N m]."""
        pp = self.parameters
        eps, k, b = pp["limit_smoothing"], pp["limit_stiffness"], pp["joint_damping"]
        out = []
        for j, s in enumerate(JOINTS):
            qj, vj = q[3 + j], v[3 + j]
            over = _smooth_positive(qj - pp[f"qmax{s}"], eps)
            under = _smooth_positive(pp[f"qmin{s}"] - qj, eps)
            out.append(-k * (over**2 - under**2) - b * vj)
        return ca.vertcat(*out)

    def generalized_forces(self, x: Any, tau: Any, u: Any) -> Any:
        """All generalized forces except inertia: ``M q'' = generalized_forces`` (9)."""
        q, v = x[0:NQ], x[NQ:2 * NQ]
        f, _, jac = self._contact(q, v, u[0])
        joint = tau + self.passive_torques(q, v)
        return self.rigid_forcing(q, v) + jac.T @ f + ca.vertcat(0, 0, 0, joint)

    # ---- the Plant contract ------------------------------------------------------------------
    def residual(self, x: Any, xdot: Any, tau: Any, u: Any) -> Any:
        """Implicit dynamics ``[q' - v ... ; M v' - generalized forces]`` (18 rows).

        Kinematic rows are ``v - q'`` [m/s, rad/s]; dynamic rows [N, N m].
        """
        q, v = x[0:NQ], x[NQ:2 * NQ]
        return ca.vertcat(v - xdot[0:NQ],
                          self.mass_matrix(q) @ xdot[NQ:2 * NQ]
                          - self.generalized_forces(x, tau, u))

    def dynamics_residual(self, q: Any, qd: Any, qdd: Any, tau: Any, v_belt: Any) -> Any:
        """Second-order form ``f(q, q', q'', tau, v_belt) = 0`` (9 rows, [N] and [N m])."""
        x = ca.vertcat(q, qd)
        return self.mass_matrix(q) @ qdd - self.generalized_forces(x, tau, ca.vertcat(v_belt))

    def forward(self, x: Any, tau: Any, u: Any) -> Any:
        """Explicit ``x' = [v; M^-1 (generalized forces)]``."""
        q, v = x[0:NQ], x[NQ:2 * NQ]
        return ca.vertcat(v, ca.solve(self.mass_matrix(q), self.generalized_forces(x, tau, u)))

    @cached_property
    def forward_function(self) -> ca.Function:
        """``x' = f(x, tau, u)`` as one CasADi function, for simulation with numeric inputs."""
        x, tau, u = ca.SX.sym("x", 2 * NQ), ca.SX.sym("tau", 6), ca.SX.sym("u", 1)
        return ca.Function("gait_forward", [x, tau, u], [self.forward(x, tau, u)])

    # ---- energy and ground reaction forces -----------------------------------------------------
    def energy_expression(self, x: Any) -> Any:
        """Kinetic + gravitational + contact-spring + limit-spring energy [J] (belt at rest)."""
        pp = self.parameters
        q, v = x[0:NQ], x[NQ:2 * NQ]
        e = base_functions()["energy"](q, v, self._p)
        _, depth, _ = self._contact(q, v, 0.0)
        sigma, n, k = pp["contact_smoothing"], pp["contact_exponent"], pp["kc"]
        # F = k d^n and dy = -(sigma^2 / (4 d^2) + 1) dd  =>  V(d) = k (sigma^2/4 d^(n-1)/(n-1)
        # + d^(n+1)/(n+1)), zero far above the ground.
        spring = ca.sum1(k * (sigma**2 / 4.0 * depth ** (n - 1) / (n - 1) + depth ** (n + 1) / (n + 1)))
        eps, kl = pp["limit_smoothing"], pp["limit_stiffness"]
        limits = 0
        for j, s in enumerate(JOINTS):
            qj = q[3 + j]
            limits += kl * (_smooth_positive_squared_integral(qj - pp[f"qmax{s}"], eps)
                            + _smooth_positive_squared_integral(pp[f"qmin{s}"] - qj, eps))
        return e[0] + e[1] + spring + limits

    @cached_property
    def _numeric(self) -> dict[str, ca.Function]:
        x, u = ca.SX.sym("x", 2 * NQ), ca.SX.sym("u", 1)
        f = self.contact_forces(x, u)
        return {
            "energy": ca.Function("energy", [x], [self.energy_expression(x)]),
            "forces": ca.Function("forces", [x, u], [f, self.contact_points(x[0:NQ])]),
        }

    def energy(self, x: np.ndarray) -> float:
        """Total mechanical energy [J] of a state (see :meth:`energy_expression`)."""
        return float(self._numeric["energy"](np.asarray(x, dtype=float)))

    def ground_reaction_forces(self, x: np.ndarray, v_belt: float = 0.0) -> dict[str, dict[str, float]]:
        """Ground reaction force per foot: ``{"right"|"left": {"fx", "fy", "cop_x"}}`` [N, m].

        ``cop_x`` is the centre of pressure (vertical-force-weighted x of heel and toe); NaN
        when the foot carries no vertical force.
        """
        x = np.asarray(x, dtype=float)
        if x.shape != (2 * NQ,):
            raise MotionIdError(f"state must have {2 * NQ} entries, got shape {x.shape}")
        f, pos = self._numeric["forces"](x, float(v_belt))
        f = np.asarray(f).ravel().reshape(4, 2)
        px = np.asarray(pos)[0]
        out = {}
        for side, idx in (("right", [0, 1]), ("left", [2, 3])):
            fy = float(f[idx, 1].sum())
            cop = float(np.dot(px[idx], f[idx, 1]) / fy) if fy > 1e-3 else float("nan")
            out[side] = {"fx": float(f[idx, 0].sum()), "fy": fy, "cop_x": cop}
        return out

    # ---- rebuild -----------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """``{"plant": "gait", "parameters": {...}}``."""
        return {"plant": self.name, "parameters": self.parameters.to_dict()}

    @classmethod
    def from_dict(cls, data: dict) -> GaitPlant:
        """Inverse of :meth:`to_dict`."""
        if data.get("plant") != cls.name:
            raise MotionIdError(f"not a gait plant description: plant = {data.get('plant')!r}")
        return cls(GaitParameters(data["parameters"]))
