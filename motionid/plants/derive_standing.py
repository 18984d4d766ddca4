"""Symbolic derivation of the standing-balance equations of motion (Kane's method).

The two-link planar pendulum stands on a platform that translates along the ground's x axis.
This module is the single symbolic source of the model: :mod:`motionid.plants.standing` turns its
expressions into CasADi functions once per process, and the tests compare them against the
printed mass matrix, gravity and base terms of the source (Appendix A) and against energy
conservation.

Conventions (also stated in :class:`motionid.plants.standing.StandingPlant`):

* ``theta_a`` is the leg angle from vertical, ``theta_h`` the trunk angle relative to the leg;
  both positive counter-clockwise when the person faces +x... i.e. a positive ankle angle leans the
  body towards -x.
* The platform position is ``x_b(t)``; its acceleration ``a = x_b''`` is positive along +x.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sm
import sympy.physics.mechanics as me

#: Order of the symbolic segment parameters, shared with :class:`SegmentParameters`.
PARAMETER_SYMBOLS = ("l_leg", "d_leg", "d_trunk", "m_leg", "m_trunk", "i_leg", "i_trunk", "g")


@lru_cache(maxsize=1)
def derive() -> dict:
    """Derive M(q), the remaining forcing terms and the energies of the standing plant.

    Returns
    -------
    dict
        ``q`` (coordinates), ``u`` (speeds), ``a`` (base acceleration symbol), ``params``
        (symbols in :data:`PARAMETER_SYMBOLS` order), ``mass_matrix`` (2x2), ``bias`` (2x1 vector
        ``c + g - b a`` so that ``M u' + bias = tau``), ``kinetic`` and ``potential`` energy
        (with a fixed base).
    """
    qa, qh = me.dynamicsymbols("theta_a theta_h")
    ua, uh = me.dynamicsymbols("omega_a omega_h")
    xb = me.dynamicsymbols("x_b")
    a = sm.Symbol("a")
    l_l, d_l, d_t, m_l, m_t, i_l, i_t, g = sm.symbols(" ".join(PARAMETER_SYMBOLS))
    t = me.dynamicsymbols._t

    N = me.ReferenceFrame("N")
    leg = N.orientnew("leg", "Axis", (qa, N.z))
    trunk = leg.orientnew("trunk", "Axis", (qh, leg.z))
    leg.set_ang_vel(N, ua * N.z)
    trunk.set_ang_vel(N, (ua + uh) * N.z)

    origin = me.Point("O")
    origin.set_vel(N, 0)
    ankle = origin.locatenew("ankle", xb * N.x)
    ankle.set_vel(N, xb.diff(t) * N.x)
    leg_com = ankle.locatenew("leg_com", d_l * leg.y)
    hip = ankle.locatenew("hip", l_l * leg.y)
    trunk_com = hip.locatenew("trunk_com", d_t * trunk.y)
    for p_ in (leg_com, hip, trunk_com):
        p_.v2pt_theory(ankle, N, leg if p_ is not trunk_com else trunk)
    trunk_com.set_vel(N, hip.vel(N) + (trunk.ang_vel_in(N) ^ (d_t * trunk.y)))

    leg_body = me.RigidBody("leg", leg_com, leg, m_l, (me.inertia(leg, 0, 0, i_l), leg_com))
    trunk_body = me.RigidBody(
        "trunk", trunk_com, trunk, m_t, (me.inertia(trunk, 0, 0, i_t), trunk_com)
    )
    loads = [(leg_com, -m_l * g * N.y), (trunk_com, -m_t * g * N.y)]

    kane = me.KanesMethod(
        N, q_ind=[qa, qh], u_ind=[ua, uh], kd_eqs=[qa.diff(t) - ua, qh.diff(t) - uh]
    )
    kane.kanes_equations([leg_body, trunk_body], loads)
    mass = kane.mass_matrix
    # forcing holds -(c + g - b a) in the form  M u' = forcing ; replace x_b'' by a, x_b' by 0
    # (the base velocity does not enter the dynamics of a translating frame).
    forcing = kane.forcing.subs({xb.diff(t, 2): a}).subs({xb.diff(t): 0})
    bias = -forcing

    # energies with a fixed base, for the conservation test
    fixed = {xb.diff(t): 0, xb: 0}
    kinetic = (leg_body.kinetic_energy(N) + trunk_body.kinetic_energy(N)).subs(fixed)
    potential = g * (m_l * leg_com.pos_from(origin).dot(N.y) + m_t * trunk_com.pos_from(origin).dot(N.y))

    sym_q = sm.symbols("theta_a theta_h")
    sym_u = sm.symbols("omega_a omega_h")
    plain = dict(zip([qa, qh, ua, uh], list(sym_q) + list(sym_u), strict=True))

    def _plain(expr):
        return me.msubs(expr, plain)

    return {
        "q": sym_q,
        "u": sym_u,
        "a": a,
        "params": (l_l, d_l, d_t, m_l, m_t, i_l, i_t, g),
        "mass_matrix": _plain(mass),
        "bias": _plain(bias),
        "kinetic": _plain(kinetic),
        "potential": _plain(potential),
    }
