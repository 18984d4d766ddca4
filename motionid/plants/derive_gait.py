"""Symbolic derivation of the planar 7-link, 9-DOF gait model (Kane's method).

This is the single symbolic source of the gait plant: :mod:`motionid.plants.gait` turns its
expressions into CasADi functions once per process. The model is the torque-driven gait model
of Ackermann & van den Bogert (2010, "gait2d") used in the source's chapter VI and appendix D.1.

Segments and parameter symbols (names as in ``gait2d_example_constants.yml``): ``a`` trunk
(head-arms-trunk, hinged at the hip), ``b``/``e`` right/left thigh, ``c``/``f`` right/left shank,
``d``/``g`` right/left foot. Per segment ``m*`` mass [kg], ``i*`` central moment of inertia
[kg m^2], ``x*``, ``y*`` centre of mass in the segment frame from its proximal joint [m],
``l*`` joint-to-joint length of thighs and shanks [m]; per foot ``hx*``, ``tx*`` heel and toe
x and ``fy*`` their common y in the foot frame from the ankle [m]; ``g`` gravity [m/s^2].

Coordinates ``q`` (all angles positive counter-clockwise with +x forward and +y up):

=====  ===========  ==========================================================================
index  name         meaning
=====  ===========  ==========================================================================
0, 1   pelvis_x/_y  hip joint position in the ground frame [m]
2      trunk        trunk angle from vertical [rad] (positive: leaning backwards)
3-5    right_*      hip (thigh vs trunk, flexion +), knee (shank vs thigh, extension +),
                    ankle (foot vs shank, dorsiflexion +) [rad]
6-8    left_*       the same for the left leg
=====  ===========  ==========================================================================

Every segment's frame has its long axis along its local -y; with all angles zero the body
stands upright with the feet flat (foot frame x axis horizontal, forward).

Joint torques, contact forces and passive joint torques are *not* part of the symbolic
forcing: they are added in CasADi as ``B tau`` (a joint torque enters the equation of its own
relative angle only) and ``J_p(q)^T F_p`` for every contact point ``p``, with the point
Jacobians derived here. This keeps the symbolic expressions small.
"""

from __future__ import annotations

import time
from functools import lru_cache

import sympy as sm
import sympy.physics.mechanics as me

#: Segment labels in derivation order, with their descriptions.
SEGMENTS = {
    "a": "trunk", "b": "right thigh", "c": "right shank", "d": "right foot",
    "e": "left thigh", "f": "left shank", "g": "left foot",
}

#: Order of the symbolic parameters; :class:`motionid.plants.gait_parameters.GaitParameters`
#: provides values in this order.
PARAMETER_SYMBOLS: tuple[str, ...] = (
    "ma", "ia", "xa", "ya",
    "mb", "ib", "xb", "yb", "lb",
    "mc", "ic", "xc", "yc", "lc",
    "md", "id", "xd", "yd", "hxd", "txd", "fyd",
    "me", "ie", "xe", "ye", "le",
    "mf", "if", "xf", "yf", "lf",
    "mg", "ig", "xg", "yg", "hxg", "txg", "fyg",
    "g",
)

COORDINATES: tuple[str, ...] = (
    "pelvis_x", "pelvis_y", "trunk",
    "right_hip", "right_knee", "right_ankle",
    "left_hip", "left_knee", "left_ankle",
)

#: Contact points in output order.
CONTACT_POINTS: tuple[str, ...] = ("right_heel", "right_toe", "left_heel", "left_toe")

#: Named landmark points whose positions are returned (for kinematics and controllers).
LANDMARKS: tuple[str, ...] = ("hip", "right_knee", "right_ankle", "left_knee", "left_ankle")

#: Wall-clock seconds of the last derivation in this process (None before the first).
last_derivation_seconds: float | None = None


def _linkage(qs, us, p: dict) -> tuple:
    """The seven segments on a floating hip: ground frame and origin, rigid bodies, gravity
    loads and the named points (hip, knees, ankles, heels, toes)."""
    g = p["g"]
    ground = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(ground, 0)
    hip = origin.locatenew("hip", qs[0] * ground.x + qs[1] * ground.y)
    hip.set_vel(ground, us[0] * ground.x + us[1] * ground.y)

    trunk = ground.orientnew("A", "Axis", (qs[2], ground.z))
    trunk.set_ang_vel(ground, us[2] * ground.z)

    bodies = []
    loads = []
    points: dict[str, me.Point] = {"hip": hip}

    def body(label: str, frame: me.ReferenceFrame, proximal: me.Point) -> None:
        com = proximal.locatenew(f"{label}_com", p[f"x{label}"] * frame.x + p[f"y{label}"] * frame.y)
        com.v2pt_theory(proximal, ground, frame)
        rb = me.RigidBody(SEGMENTS[label], com, frame, p[f"m{label}"],
                          (me.inertia(frame, 0, 0, p[f"i{label}"]), com))
        bodies.append(rb)
        loads.append((com, -p[f"m{label}"] * g * ground.y))

    body("a", trunk, hip)
    for side, (lt, ls, lf), k in (("right", "bcd", 3), ("left", "efg", 6)):
        thigh = trunk.orientnew(lt.upper(), "Axis", (qs[k], trunk.z))
        thigh.set_ang_vel(trunk, us[k] * trunk.z)
        shank = thigh.orientnew(ls.upper(), "Axis", (qs[k + 1], thigh.z))
        shank.set_ang_vel(thigh, us[k + 1] * thigh.z)
        foot = shank.orientnew(lf.upper(), "Axis", (qs[k + 2], shank.z))
        foot.set_ang_vel(shank, us[k + 2] * shank.z)
        knee = hip.locatenew(f"{side}_knee", -p[f"l{lt}"] * thigh.y)
        knee.v2pt_theory(hip, ground, thigh)
        ankle = knee.locatenew(f"{side}_ankle", -p[f"l{ls}"] * shank.y)
        ankle.v2pt_theory(knee, ground, shank)
        heel = ankle.locatenew(f"{side}_heel", p[f"hx{lf}"] * foot.x + p[f"fy{lf}"] * foot.y)
        toe = ankle.locatenew(f"{side}_toe", p[f"tx{lf}"] * foot.x + p[f"fy{lf}"] * foot.y)
        heel.v2pt_theory(ankle, ground, foot)
        toe.v2pt_theory(ankle, ground, foot)
        body(lt, thigh, hip)
        body(ls, shank, knee)
        body(lf, foot, ankle)
        points.update({f"{side}_knee": knee, f"{side}_ankle": ankle,
                       f"{side}_heel": heel, f"{side}_toe": toe})
    return ground, origin, bodies, loads, points


@lru_cache(maxsize=1)
def derive() -> dict:
    """Derive the gait model's mass matrix, forcing, energies and point kinematics.

    Returns
    -------
    dict
        ``q``, ``u``: plain symbols of coordinates and speeds (9 each); ``params``: symbols in
        :data:`PARAMETER_SYMBOLS` order; ``mass_matrix`` (9x9) and ``forcing`` (9x1) with
        ``M(q) u' = forcing(q, u) + B tau + sum_p J_p^T F_p`` (forcing holds gravity and the
        velocity-product terms); ``contact_positions`` (list of 2x1 [x, y] of
        :data:`CONTACT_POINTS`) and ``contact_jacobians`` (2x9 each, velocity = J u);
        ``landmarks``: dict of 2x1 positions of :data:`LANDMARKS`; ``com``: 2x1 whole-body
        centre of mass; ``total_mass``; ``kinetic`` and ``gravity_potential`` energy [J]
        (potential zero at y = 0); ``seconds``: derivation time.
    """
    global last_derivation_seconds
    start = time.perf_counter()
    t = me.dynamicsymbols._t
    qs = me.dynamicsymbols(" ".join(f"q_{n}" for n in COORDINATES))
    us = me.dynamicsymbols(" ".join(f"u_{n}" for n in COORDINATES))
    p = dict(zip(PARAMETER_SYMBOLS, sm.symbols(" ".join(PARAMETER_SYMBOLS), real=True),
                 strict=True))
    g = p["g"]

    ground, origin, bodies, loads, points = _linkage(qs, us, p)
    kane = me.KanesMethod(ground, q_ind=list(qs), u_ind=list(us),
                          kd_eqs=[qi.diff(t) - ui for qi, ui in zip(qs, us, strict=True)])
    kane.kanes_equations(bodies, loads)

    sym_q = sm.symbols(" ".join(COORDINATES), real=True)
    sym_u = sm.symbols(" ".join(f"{n}_rate" for n in COORDINATES), real=True)
    plain = dict(zip([*qs, *us], [*sym_q, *sym_u], strict=True))

    def _plain(expr):
        return expr.xreplace(plain)

    def position(pt: me.Point) -> sm.Matrix:
        r = pt.pos_from(origin)
        return sm.Matrix([r.dot(ground.x), r.dot(ground.y)])

    contact_positions = [_plain(position(points[n])) for n in CONTACT_POINTS]
    contact_jacobians = [pos.jacobian(sym_q) for pos in contact_positions]
    total_mass = sum(b.mass for b in bodies)
    com = sum((b.mass * position(b.masscenter) for b in bodies), sm.zeros(2, 1)) / total_mass
    kinetic = sum(b.kinetic_energy(ground) for b in bodies)
    potential = sum(b.mass * g * position(b.masscenter)[1] for b in bodies)

    out = {
        "q": sym_q,
        "u": sym_u,
        "params": tuple(p[n] for n in PARAMETER_SYMBOLS),
        "mass_matrix": _plain(kane.mass_matrix),
        "forcing": _plain(kane.forcing),
        "contact_positions": contact_positions,
        "contact_jacobians": contact_jacobians,
        "landmarks": {n: _plain(position(points[n])) for n in LANDMARKS},
        "com": _plain(com),
        "total_mass": total_mass,
        "kinetic": _plain(kinetic),
        "gravity_potential": _plain(potential),
    }
    last_derivation_seconds = time.perf_counter() - start
    out["seconds"] = last_derivation_seconds
    return out
