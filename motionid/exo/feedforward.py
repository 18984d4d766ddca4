r"""Computed-torque feedforward of the swing leg: the torques that move the leg along its references.

The swing leg is the two-link pendulum of :mod:`motionid.exo.swing_sim` hanging from a hip that
the controller takes as fixed: thigh (absolute angle :math:`\phi_1`, mass :math:`m_1`, centre of
mass :math:`c_1` from the hip, inertia :math:`I_1` about it, length :math:`l_1`) and shank with the
foot (:math:`\phi_2`, :math:`m_2`, :math:`c_2` from the knee, :math:`I_2`), plus the motors'
reflected inertias :math:`J_h, J_k` on the hip and knee angles. Its inverse dynamics

.. math::

    Q_1 = M_{11} a_1 + M_{12} a_2 + h \omega_2^2 + (m_1 c_1 + m_2 l_1) g \sin\phi_1, \qquad
    Q_2 = M_{12} a_1 + M_{22} a_2 - h \omega_1^2 + m_2 c_2 g \sin\phi_2,

with :math:`M_{11} = I_1 + m_1 c_1^2 + m_2 l_1^2 + J_h + J_k`,
:math:`M_{12} = m_2 l_1 c_2 \cos(\phi_1 - \phi_2) - J_k`, :math:`M_{22} = I_2 + m_2 c_2^2 + J_k`,
:math:`h = m_2 l_1 c_2 \sin(\phi_1 - \phi_2)`, give the knee torque :math:`\tau_k = -Q_2` and the
hip torque :math:`\tau_h = Q_1 + Q_2` (the generalized forces of the joint torques are
:math:`(\tau_h + \tau_k, -\tau_k)`). Added to the PD, they remove the tracking error that the
references' accelerations, gravity and the coupling of the links would otherwise need
(BENCHMARKS.md, "Exoskeleton foot-placement controller on real walking").
"""

from __future__ import annotations

import math

#: Order of :attr:`motionid.exo.config.ExoConfig.swing_leg_model`.
MODEL_FIELDS = ("thigh_mass", "thigh_com", "thigh_inertia", "shank_mass", "shank_com",
                "shank_inertia", "motor_hip", "motor_knee")


def swing_leg_torques(model: tuple[float, ...], thigh: float, gravity: float, phi1: float,
                      phi2: float, w1: float, w2: float, a1: float, a2: float
                      ) -> tuple[float, float]:
    """Hip and knee torques [N m] that give the swing leg the accelerations ``a1, a2``.

    Parameters
    ----------
    model : tuple of 8 floats
        :data:`MODEL_FIELDS`: masses [kg], centre-of-mass distances from the hip and the knee
        [m], inertias about the centres of mass and reflected motor inertias [kg m^2].
    thigh : float
        Thigh length [m].
    gravity : float
        [m/s^2].
    phi1, phi2 : float
        Absolute thigh and shank angles [rad] (counter-clockwise from straight down).
    w1, w2 : float
        Their rates [rad/s].
    a1, a2 : float
        Their accelerations [rad/s^2].

    Returns
    -------
    (float, float)
        Hip flexion torque on the thigh against the trunk and knee flexion torque [N m].
    """
    m1, c1, i1, m2, c2, i2, jh, jk = model
    d = phi1 - phi2
    m12 = m2 * thigh * c2 * math.cos(d) - jk
    m11 = i1 + m1 * c1 * c1 + m2 * thigh * thigh + jh + jk
    m22 = i2 + m2 * c2 * c2 + jk
    h = m2 * thigh * c2 * math.sin(d)
    q1 = m11 * a1 + m12 * a2 + h * w2 * w2 + (m1 * c1 + m2 * thigh) * gravity * math.sin(phi1)
    q2 = m12 * a1 + m22 * a2 - h * w1 * w1 + m2 * c2 * gravity * math.sin(phi2)
    return q1 + q2, -q2
