"""The 7-link gait plant: rigid-body terms against an independent kinematics, energy
conservation with contact, static equilibrium on the ground, exact derivatives, bad parameters."""

import pickle

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from motionid.errors import MotionIdError
from motionid.plants import derive_gait
from motionid.plants.anthropometry import winter_segment_table
from motionid.plants.gait import DAMPING_SMOOTHING, GaitPlant
from motionid.plants.gait_parameters import GaitParameters

P = GaitParameters.default()
# a crouched, asymmetric swing-like pose and some speeds
Q_TEST = np.array([0.1, 0.95, 0.05, 0.4, -0.6, 0.1, -0.3, -0.2, 0.15])
U_TEST = np.array([1.1, -0.2, 0.4, -1.5, 2.0, 0.7, 0.9, -1.2, 0.3])
# standing posture (joint angles) for the equilibrium: legs lean slightly forward
STANDING_JOINTS = np.array([0.0, -0.05, 0.1, 0.0, -0.05, 0.1])


@pytest.fixture(scope="module")
def plant():
    return GaitPlant()


# ---- an independent forward kinematics (written from the model description) --------------------
def rot(theta, v):
    c, s = np.cos(theta), np.sin(theta)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def segment_poses(q, p=P):
    """(mass, inertia, COM position, absolute angle) of the 7 segments, and the contact points."""
    hip = q[0:2]
    out = [(p["ma"], p["ia"], hip + rot(q[2], (p["xa"], p["ya"])), q[2])]
    points = []
    for k, (t, s, f) in ((3, "bcd"), (6, "efg")):
        a_t = q[2] + q[k]
        a_s = a_t + q[k + 1]
        a_f = a_s + q[k + 2]
        knee = hip + rot(a_t, (0.0, -p[f"l{t}"]))
        ankle = knee + rot(a_s, (0.0, -p[f"l{s}"]))
        out += [(p[f"m{t}"], p[f"i{t}"], hip + rot(a_t, (p[f"x{t}"], p[f"y{t}"])), a_t),
                (p[f"m{s}"], p[f"i{s}"], knee + rot(a_s, (p[f"x{s}"], p[f"y{s}"])), a_s),
                (p[f"m{f}"], p[f"i{f}"], ankle + rot(a_f, (p[f"x{f}"], p[f"y{f}"])), a_f)]
        points += [ankle + rot(a_f, (p[f"hx{f}"], p[f"fy{f}"])),
                   ankle + rot(a_f, (p[f"tx{f}"], p[f"fy{f}"]))]
    return out, np.array(points).T


def numeric_jacobian(fun, q, h=1e-6):
    return np.column_stack([(fun(q + h * e) - fun(q - h * e)) / (2 * h) for e in np.eye(q.size)])


def independent_mass_matrix(q):
    m = np.zeros((9, 9))
    for i in range(7):
        mass, inertia, _, _ = segment_poses(q)[0][i]
        jv = numeric_jacobian(lambda qq, i=i: segment_poses(qq)[0][i][2], q)
        jw = numeric_jacobian(lambda qq, i=i: np.array([segment_poses(qq)[0][i][3]]), q)
        m += mass * jv.T @ jv + inertia * jw.T @ jw
    return m


def gravity_potential(q):
    return P["g"] * sum(mass * com[1] for mass, _, com, _ in segment_poses(q)[0])


# ---- rigid-body terms ------------------------------------------------------------------------
def test_derivation_is_fast_and_cached():
    d = derive_gait.derive()
    assert derive_gait.derive() is d  # once per process
    assert d["seconds"] < 60.0  # measured 1.4 s on 2 cores
    assert d["mass_matrix"].shape == (9, 9)


def test_mass_matrix_matches_independent_kinematics(plant):
    m = np.asarray(plant.mass_matrix(Q_TEST))
    np.testing.assert_allclose(m, m.T, atol=1e-12)
    np.testing.assert_allclose(m, independent_mass_matrix(Q_TEST), rtol=1e-6, atol=1e-7)
    assert m[0, 0] == pytest.approx(75.0, rel=1e-12) and m[1, 1] == pytest.approx(75.0, rel=1e-12)
    assert np.all(np.linalg.eigvalsh(m) > 0)


def test_gravity_forcing_is_minus_gradient_of_potential(plant):
    forcing = np.asarray(plant.rigid_forcing(Q_TEST, np.zeros(9))).ravel()
    np.testing.assert_allclose(forcing, -numeric_jacobian(
        lambda q: np.array([gravity_potential(q)]), Q_TEST).ravel(), rtol=1e-6, atol=1e-6)
    assert forcing[1] == pytest.approx(-75.0 * 9.81, rel=1e-12)


def test_velocity_terms_match_lagrange_form(plant):
    """forcing(q, u) - forcing(q, 0) = -(M' u - 1/2 d(u'Mu)/dq) with M' from finite differences."""
    q, u = Q_TEST, U_TEST
    h = 1e-6
    dm = [(np.asarray(plant.mass_matrix(q + h * e)) - np.asarray(plant.mass_matrix(q - h * e)))
          / (2 * h) for e in np.eye(9)]
    mdot_u = sum(dm[k] * u[k] for k in range(9)) @ u
    half_grad = np.array([0.5 * u @ dm[k] @ u for k in range(9)])
    c = (np.asarray(plant.rigid_forcing(q, u)) - np.asarray(plant.rigid_forcing(q, 0 * u))).ravel()
    np.testing.assert_allclose(c, -(mdot_u - half_grad), rtol=1e-6, atol=1e-6)


def test_contact_points_and_landmarks_match_independent_kinematics(plant):
    _, points = segment_poses(Q_TEST)
    np.testing.assert_allclose(np.asarray(plant.contact_points(Q_TEST)), points, atol=1e-14)
    marks = np.asarray(plant.landmarks(np.zeros(9)))
    np.testing.assert_allclose(marks[1], [0, -0.441, -0.441 - 0.4428, -0.441, -0.441 - 0.4428],
                               atol=1e-14)
    coms = segment_poses(Q_TEST)[0]
    com = sum(m * c for m, _, c, _ in coms) / 75.0
    np.testing.assert_allclose(np.asarray(plant.center_of_mass(Q_TEST)).ravel(), com, atol=1e-14)


# ---- contact and passive torques ---------------------------------------------------------------
def flat_state(height_of_soles, vx=0.0):
    """Standing straight (all angles 0) with the soles at the given height [m]."""
    q = np.zeros(9)
    q[1] = P.leg_length + height_of_soles
    v = np.zeros(9)
    v[0] = vx
    return np.r_[q, v]


def test_vertical_force_follows_cubic_spring_and_vanishes_in_the_air(plant):
    depth = 0.01
    grf = plant.ground_reaction_forces(flat_state(-depth))
    sigma = P["contact_smoothing"]
    d = 0.5 * (np.hypot(depth, sigma) + depth)
    floor = 0.5 * (1.0 + np.hypot(1.0, DAMPING_SMOOTHING))  # smooth floor of the damping factor
    assert grf["right"]["fy"] == pytest.approx(2 * P["kc"] * d**3 * floor, rel=1e-12)  # heel + toe
    assert grf["right"]["cop_x"] == pytest.approx(0.5 * (P["hxd"] + P["txd"]), abs=1e-12)
    air = plant.ground_reaction_forces(flat_state(0.05))
    assert air["right"]["fy"] < 1e-6 and air["left"]["fy"] < 1e-6


def test_ground_never_pulls_a_foot_that_leaves_it_fast(plant):
    x = flat_state(-0.01)
    x[10] = 3.0  # pelvis (and both feet) moving up at 3 m/s while 1 cm in the belt
    fy = plant.ground_reaction_forces(x)["right"]["fy"]
    assert 0.0 <= fy < 1e-2 * 2 * P["kc"] * 0.01**3
    x[10] = -0.5  # moving down: the damping adds to the spring
    assert plant.ground_reaction_forces(x)["right"]["fy"] > 2 * P["kc"] * 0.01**3


def test_friction_follows_belt_and_saturates(plant):
    x = flat_state(-0.01)
    fy = plant.ground_reaction_forces(x)["left"]["fy"]
    # belt moves backwards under a foot at rest: the foot is dragged backwards with mu F_y
    back = plant.ground_reaction_forces(x, v_belt=-1.0)["left"]
    assert back["fx"] == pytest.approx(-P["mu"] * fy, rel=1e-9)
    # foot moving with the belt: no friction
    assert plant.ground_reaction_forces(flat_state(-0.01, vx=-1.0), v_belt=-1.0)["left"]["fx"] \
        == pytest.approx(0.0, abs=1e-9)
    # logistic form at a slip of exactly vs: 2 / (1 + e^-1) - 1
    slip = plant.ground_reaction_forces(flat_state(-0.01, vx=P["vs"]))["left"]
    assert slip["fx"] == pytest.approx(-P["mu"] * fy * (2 / (1 + np.exp(-1.0)) - 1), rel=1e-12)


def test_contact_damping_acts_against_penetration_rate(plant):
    x_down = flat_state(-0.01)
    x_down[10] = -0.2  # pelvis moving down: penetrating
    x_up = flat_state(-0.01)
    x_up[10] = 0.2
    static = plant.ground_reaction_forces(flat_state(-0.01))["right"]["fy"]
    down = plant.ground_reaction_forces(x_down)["right"]["fy"]
    up = plant.ground_reaction_forces(x_up)["right"]["fy"]
    assert down > static > up
    assert down / static - 1 == pytest.approx(P["cc"] * 0.2, rel=0.02)  # 1 + cc d' with d' ~ -v_y


def test_passive_limit_torques(plant):
    q = np.zeros(9)
    q[4] = 0.1  # right knee hyperextended 0.1 rad beyond qmax = 0
    q[8] = -2.9  # left ankle 1.4 rad below qmin = -1.5
    tp = np.asarray(plant.passive_torques(q, np.zeros(9))).ravel()
    assert tp[1] == pytest.approx(-5000.0 * 0.1**2, rel=0.01)
    assert tp[5] == pytest.approx(5000.0 * 1.4**2, rel=0.01)
    assert abs(tp[0]) < 1e-4 and abs(tp[3]) < 1e-4  # hips well inside their range


# ---- energy --------------------------------------------------------------------------------
def simulate(plant, x0, duration, tau=None):
    f = plant.forward_function
    tau = np.zeros(6) if tau is None else tau
    sol = solve_ivp(lambda t, y: np.asarray(f(y, tau, 0.0)).ravel(), (0, duration), x0,
                    method="DOP853", rtol=1e-10, atol=1e-10, dense_output=True)
    assert sol.success
    return sol


DROP_Q = np.array([0.0, 1.0, 0.05, 0.3, -0.4, 0.1, -0.2, -0.1, 0.2])
DROP_U = np.array([0.5, -0.5, 0.3, -1.0, 0.5, 1.0, 1.0, -0.5, 0.3])


def test_energy_is_conserved_through_ground_contact():
    """Drop onto the ground with torques, contact damping, friction and joint damping off."""
    plant = GaitPlant(P.replace(cc=0.0, mu=0.0))
    sol = simulate(plant, np.r_[DROP_Q, DROP_U], 0.6)
    ts = np.linspace(0, 0.6, 241)
    energy = np.array([plant.energy(sol.sol(t)) for t in ts])
    kinetic = np.array([0.5 * sol.sol(t)[9:] @ np.asarray(plant.mass_matrix(sol.sol(t)[:9]))
                        @ sol.sol(t)[9:] for t in ts])
    grf = np.array([sum(v["fy"] for v in plant.ground_reaction_forces(sol.sol(t)).values())
                    for t in ts])
    # it really hit the ground hard and exchanged energy
    assert grf.max() > 5 * plant.body_weight
    assert np.ptp(kinetic) > 100.0
    # measured drift 2e-6 J over an exchange of several hundred J
    assert np.ptp(energy) < 1e-7 * np.ptp(kinetic)


def test_energy_is_dissipated_by_contact_damping_and_friction():
    """Sanity of the test above: with the dissipative terms on, the energy falls by joules."""
    plant = GaitPlant(P)
    sol = simulate(plant, np.r_[DROP_Q, DROP_U], 0.3)
    assert plant.energy(sol.y[:, 0]) - plant.energy(sol.y[:, -1]) > 10.0


# ---- static equilibrium ----------------------------------------------------------------------
def solve_standing(plant):
    """Pelvis height, trunk angle and joint torques that hold STANDING_JOINTS still (IPOPT)."""
    z = ca.SX.sym("z", 8)
    x = ca.vertcat(0.0, z[0], z[1], ca.DM(STANDING_JOINTS), ca.DM.zeros(9))
    res = plant.residual(x, ca.DM.zeros(18), z[2:], ca.DM([0.0]))
    q_guess = np.r_[0.0, 1.0, -0.05, STANDING_JOINTS]
    y0 = 1.0 - np.asarray(plant.contact_points(q_guess))[1].min() - 0.015
    # the pelvis-x row is identically zero at rest (friction vanishes at zero slip)
    nlp = ca.nlpsol("standing", "ipopt", {"x": z, "f": 0, "g": res[10:]},
                    {"ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-10,
                     "ipopt.sb": "yes"})
    out = nlp(x0=np.r_[y0, -0.05, np.zeros(6)], lbg=0, ubg=0)
    assert nlp.stats()["success"]
    sol = np.asarray(out["x"]).ravel()
    xs = np.r_[0.0, sol[0], sol[1], STANDING_JOINTS, np.zeros(9)]
    full = np.asarray(ca.Function("r", [z], [res])(sol)).ravel()
    return xs, sol[2:], full


def test_static_equilibrium_on_the_ground(plant):
    xs, tau, residual = solve_standing(plant)
    assert np.abs(residual).max() < 1e-8
    grf = plant.ground_reaction_forces(xs)
    total = grf["right"]["fy"] + grf["left"]["fy"]
    assert total == pytest.approx(plant.body_weight, rel=1e-6)
    assert grf["right"]["fy"] == pytest.approx(grf["left"]["fy"], rel=1e-6)  # symmetric pose
    assert abs(grf["right"]["fx"]) < 1e-6
    # centre of pressure under the centre of mass, inside the foot
    com_x = float(plant.center_of_mass(xs[:9])[0])
    pts = np.asarray(plant.contact_points(xs[:9]))
    assert grf["right"]["cop_x"] == pytest.approx(com_x, abs=1e-6)
    assert pts[0, 0] < com_x < pts[0, 1]
    # realistic: soles 0.5 to 3 cm deep, ankle plantarflexor torque 0.2-1 N m/kg per leg
    assert 0.005 < -pts[1].min() < 0.03
    assert -75.0 < tau[2] < -15.0


def test_released_above_the_ground_settles_to_body_weight(plant):
    """Dynamic check: dropped 1 cm with the joints held by PD, the GRF settles to m g."""
    xs, tau, _ = solve_standing(plant)
    f = plant.forward_function
    qe = xs[:9]

    def rhs(t, y):
        held = tau + 2000.0 * (qe[3:] - y[3:9]) - 100.0 * y[12:]
        return np.asarray(f(y, held, 0.0)).ravel()

    x0 = xs.copy()
    x0[1] += 0.01
    sol = solve_ivp(rhs, (0, 1.5), x0, method="LSODA", rtol=1e-8, atol=1e-8, dense_output=True)
    assert sol.success
    late = [sum(v["fy"] for v in plant.ground_reaction_forces(sol.sol(t)).values())
            for t in np.linspace(1.2, 1.5, 7)]
    np.testing.assert_allclose(late, plant.body_weight, rtol=0.03)
    assert np.abs(sol.sol(1.5)[9:]).max() < 0.02


# ---- derivatives and the contract ------------------------------------------------------------
def test_residual_jacobian_matches_central_differences(plant):
    rng = np.random.default_rng(3)
    xs, tau, _ = solve_standing(plant)
    x = xs + np.r_[rng.normal(0, 0.01, 9), rng.normal(0, 0.05, 9)]  # in contact, slipping
    xdot = rng.normal(0, 1.0, 18)
    point = np.r_[x, xdot, tau + rng.normal(0, 5, 6), -0.02]
    z = ca.SX.sym("z", point.size)
    res = plant.residual(z[0:18], z[18:36], z[36:42], z[42:43])
    f = ca.Function("f", [z], [res])
    jac = np.asarray(ca.Function("j", [z], [ca.jacobian(res, z)])(point))
    h = 1e-6
    fd = np.column_stack([(np.asarray(f(point + h * e)) - np.asarray(f(point - h * e))).ravel()
                          / (2 * h) for e in np.eye(point.size)])
    scale = np.abs(jac).max()
    np.testing.assert_allclose(jac, fd, rtol=1e-5, atol=1e-7 * scale)
    assert np.abs(jac[9:, 42]).max() > 1.0  # the belt speed enters through friction


def test_residual_and_forward_agree_and_accept_mx(plant):
    x = np.r_[Q_TEST, U_TEST]
    tau = np.linspace(-20, 20, 6)
    u = np.array([-1.2])
    xdot = np.asarray(plant.forward_function(x, tau, u)).ravel()
    xm, xdm = ca.MX.sym("x", 18), ca.MX.sym("xd", 18)
    rf = ca.Function("r", [xm, xdm], [plant.residual(xm, xdm, ca.DM(tau), ca.DM(u))])
    assert np.abs(np.asarray(rf(x, xdot))).max() < 1e-9
    q2 = plant.dynamics_residual(Q_TEST, U_TEST, xdot[9:], tau, u[0])
    assert np.abs(np.asarray(q2)).max() < 1e-9


def test_plant_contract_names_and_round_trip(plant):
    assert plant.n_q == 9 and plant.n_x == 18 and plant.n_tau == 6
    assert plant.coordinate_names[:3] == ("pelvis_x", "pelvis_y", "trunk")
    assert plant.input_names == ("belt_velocity",)
    other = GaitPlant(P.scaled(mass=60.0, height=1.65))
    again = GaitPlant.from_dict(other.to_dict())
    x = np.r_[Q_TEST, U_TEST]
    assert again.energy(x) == other.energy(x) and again.total_mass == pytest.approx(60.0)
    with pytest.raises(MotionIdError, match="not a gait plant"):
        GaitPlant.from_dict({"plant": "standing"})
    unpickled = pickle.loads(pickle.dumps(other))  # worker processes receive plants pickled
    assert unpickled.parameters == other.parameters and unpickled.energy(x) == other.energy(x)


# ---- parameters ------------------------------------------------------------------------------
def test_winter_scaling_reproduces_the_constants_and_the_table():
    assert GaitParameters.from_winter(75.0, 1.8) == P
    s = GaitParameters.from_winter(60.0, 1.6)
    w = winter_segment_table()
    assert s.total_mass == pytest.approx(60.0, rel=1e-12)
    assert s["mb"] == pytest.approx(w["Thigh"]["mass"] * 60.0, rel=1e-12)
    assert s["mc"] == pytest.approx(w["Leg"]["mass"] * 60.0, rel=1e-12)
    assert s["ma"] == pytest.approx(w["HAT"]["mass"] * 60.0, rel=1e-12)
    assert s["lb"] == pytest.approx(0.245 * 1.6, rel=1e-3)  # Winter: thigh 0.245 H
    assert s["lc"] == pytest.approx(0.246 * 1.6, rel=1e-3)  # shank 0.246 H
    assert s["yb"] / s["lb"] == pytest.approx(-w["Thigh"]["cm_prox"], rel=1e-3)
    assert s["ib"] == pytest.approx(s["mb"] * (w["Thigh"]["rg_cm"] * s["lb"]) ** 2, rel=2e-3)


def test_measured_segment_lengths_scale_their_segments():
    s = P.scaled(mass=80.0, height=1.8, thigh=0.47, shank=0.42)
    assert s["lb"] == s["le"] == 0.47 and s["lc"] == s["lf"] == 0.42
    assert s["ib"] == pytest.approx(P["ib"] * (80 / 75) * (0.47 / 0.441) ** 2, rel=1e-12)
    closed = P.scaled(mass=80.0, height=1.8, leg_length=1.0)
    assert closed.leg_length == pytest.approx(1.0, abs=1e-12)


def test_segment_lengths_that_do_not_close_the_leg_are_rejected():
    with pytest.raises(MotionIdError, match=r"do not close the leg: thigh 0.5 m \+ shank 0.45 m"):
        P.scaled(mass=70.0, height=1.8, thigh=0.5, shank=0.45, leg_length=0.9)
    with pytest.raises(MotionIdError, match="leg_length = 0.05 m"):
        P.scaled(mass=70.0, height=1.8, leg_length=0.05)
    with pytest.raises(MotionIdError, match="thigh must be a positive length"):
        P.scaled(mass=70.0, height=1.8, thigh=-0.4)
    with pytest.raises(MotionIdError, match="mass must be in kilograms"):
        P.scaled(mass=7000.0, height=1.8)


@pytest.mark.parametrize("change, message", [
    ({"mb": -7.5}, r"mb \(right thigh mass \[kg\]\) must be positive, got -7.5"),
    ({"ic": 0.0}, r"ic \(right shank moment of inertia \[kg m\^2\]\) must be positive, got 0.0"),
    ({"lf": -0.44}, r"lf \(left shank length \[m\]\) must be positive, got -0.44"),
    ({"yb": -0.6}, r"yb .* = -0.6 must lie between -lb = -0.441 and 0"),
    ({"hxd": 0.2}, r"hxd \(heel x\) = 0.2 must be behind txd \(toe x\) = 0.15"),
    ({"fyg": 0.07}, r"fyg .* must be negative"),
    ({"qminc": 0.5}, r"qminc = 0.5 must be below qmaxc = 0.0"),
    ({"kc": -1.0}, r"kc \(contact stiffness \[N/m\^3\]\) must be positive, got -1.0"),
    ({"mu": -0.1}, r"mu .* must not be negative, got -0.1"),
    ({"g": float("nan")}, r"g \(gravity \[m/s\^2\]\) must be finite"),
    ({"ma": "heavy"}, r"ma \(trunk mass \[kg\]\) must be a number, got 'heavy'"),
])
def test_bad_parameters_are_rejected_with_name_and_value(change, message):
    with pytest.raises(MotionIdError, match=message):
        GaitParameters({**P.to_dict(), **change})


def test_missing_and_unknown_parameters_in_a_file(tmp_path):
    src = P.to_dict()
    good = tmp_path / "person.yml"
    good.write_text("\n".join(f"{k}: {v}" for k, v in src.items()) + "\nF_M_max_gast_l: 1639.0\n")
    assert GaitParameters.from_yaml(good) == P
    missing = tmp_path / "missing.yml"
    missing.write_text("\n".join(f"{k}: {v}" for k, v in src.items() if k != "lc"))
    with pytest.raises(MotionIdError, match=r"missing.yml: gait parameter lc \(right shank length"):
        GaitParameters.from_yaml(missing)
    typo = tmp_path / "typo.yml"
    typo.write_text("\n".join(f"{k}: {v}" for k, v in src.items()) + "\nkcc: 1.0\n")
    with pytest.raises(MotionIdError, match="unknown gait parameter.*'kcc'"):
        GaitParameters.from_yaml(typo)
    with pytest.raises(MotionIdError, match="does not exist"):
        GaitParameters.from_yaml(tmp_path / "nothing.yml")
    with pytest.raises(AttributeError):
        P.mass = 3  # immutable
