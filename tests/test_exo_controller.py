"""The exoskeleton controller's step: phases, kinematics, IK, limits and every safety case."""

from __future__ import annotations

import json
import math
import tracemalloc

import numpy as np
import pytest
from exo_fixtures import moore_config, moore_sensors

from motionid.controllers.footplacement import inverse_kinematics, leg_forward_kinematics
from motionid.errors import MotionIdError
from motionid.exo import layout as L
from motionid.exo import safety as S
from motionid.exo.config import ExoConfig, load_config, save_config
from motionid.exo.controller import ExoController
from motionid.exo.feedforward import swing_leg_torques
from motionid.exo.ik import newton_ik
from motionid.exo.kinematics import ankle_from_hip, pelvis_state
from motionid.exo.lift_path import fit_lift_path, lift
from motionid.exo.replay import run_controller
from motionid.exo.state_machine import HEEL_STRIKE, NO_EVENT, STANCE, SWING, TOE_OFF, PhaseDetector

R, LEFT = 0, 1


def _col(leg: int, field: str) -> int:
    return L.C_LEG[leg] + L.COMMAND_FIELDS.index(field)


def _sens(leg: int, name: str) -> int:
    return L.S_LEG[leg] + ("hip", "hip_rate", "knee", "knee_rate", "grf").index(name)


def _run(config: ExoConfig, sensors: np.ndarray):
    ctl = ExoController(config)
    cmd, _ = run_controller(ctl, sensors)
    return cmd, ctl


def _driven_swing(cmd: np.ndarray, leg: int, skip: int = 2) -> tuple[int, int]:
    """(first, last) tick of the ``skip``-th driven swing of ``leg``."""
    act = cmd[:, _col(leg, "active")]
    starts = np.flatnonzero(np.diff(act) > 0) + 1
    ends = np.flatnonzero(np.diff(act) < 0)
    a = starts[skip]
    return int(a), int(ends[ends > a][0])


@pytest.fixture(scope="module")
def base():
    cfg, sens = moore_config(), moore_sensors()
    cmd, ctl = _run(cfg, sens)
    return cfg, sens, cmd


# ---- parts ---------------------------------------------------------------------------------
def test_phase_detector_hysteresis_and_minimum_durations():
    d = PhaseDetector(threshold=30.0, hysteresis=20.0, min_stance=0.2, min_swing=0.1)
    assert d.update(0.0, 500.0) == NO_EVENT and d.phase == STANCE
    assert d.update(0.1, 10.0) == NO_EVENT  # below threshold but stance only 0.1 s old
    assert d.update(0.25, 10.0) == TOE_OFF and d.phase == SWING
    assert d.update(0.30, 45.0) == NO_EVENT  # above threshold, below threshold + hysteresis
    assert d.update(0.32, 60.0) == NO_EVENT  # on level but swing only 0.07 s old
    assert d.update(0.40, 60.0) == HEEL_STRIKE and d.phase == STANCE
    assert d.update(0.45, 35.0) == NO_EVENT  # inside the hysteresis band: stays in stance


def test_forward_kinematics_matches_the_walking_model_and_pelvis_velocity_is_its_rate():
    lt, ls = 0.45, 0.44
    for trunk, hip, knee in ((0.0, 0.3, 0.2), (0.1, -0.2, 0.9), (-0.05, 0.5, 0.05)):
        x, y = ankle_from_hip(trunk, hip, knee, lt, ls)
        mx, my = leg_forward_kinematics(trunk + hip, -knee, lt, ls)  # model: knee extension +
        assert (x, y) == pytest.approx((mx, my), abs=1e-15)
    q = np.array([0.05, 0.2, 0.3])  # trunk, hip, knee
    qd = np.array([0.4, -1.5, 2.0])
    h = 1e-6
    _, _, vx, vy = pelvis_state(*q, *qd, lt, ls)
    p1 = pelvis_state(*(q + h * qd), 0, 0, 0, lt, ls)
    p0 = pelvis_state(*(q - h * qd), 0, 0, 0, lt, ls)
    assert (vx, vy) == pytest.approx(((p1[0] - p0[0]) / (2 * h), (p1[1] - p0[1]) / (2 * h)),
                                     abs=1e-8)


def test_newton_ik_agrees_with_the_closed_form_and_fails_out_of_reach():
    lt, ls = 0.45, 0.44
    for px, py in ((0.2, -0.8), (-0.1, -0.7), (0.35, -0.75)):
        h, k, ok, it = newton_ik(px, py, 0.0, 0.2, 0.4, lt, ls)
        phi, knee_model = inverse_kinematics(px, py, lt, ls)
        assert ok and it <= 8
        assert (h, k) == pytest.approx((phi, -knee_model), abs=1e-9)
    # a poor guess (hyperextended knee) is rescued by the fallback start
    h, k, ok, _ = newton_ik(0.2, -0.8, 0.0, 0.0, -1.0, lt, ls)
    assert ok and k > 0
    assert not newton_ik(0.0, -0.95, 0.0, 0.2, 0.4, lt, ls)[2]  # beyond thigh + shank


def test_config_json_round_trip_and_bad_settings(tmp_path):
    cfg = moore_config()
    path = save_config(cfg, tmp_path / "exo.json")
    back = load_config(path)
    assert back == cfg and back.meta["personalisation"]["swings"] == cfg.meta["personalisation"]["swings"]
    with pytest.raises(MotionIdError, match="kp_hip"):
        ExoConfig(kp_hip=-1.0)
    with pytest.raises(MotionIdError, match="step_range"):
        ExoConfig(step_range=(0.5, 0.1))
    with pytest.raises(MotionIdError, match="sum to 1"):
        ExoConfig(path_x=(0.5, 0.2))
    with pytest.raises(MotionIdError, match="reach_soft_fraction = 0.999 must be below reach_fraction"):
        ExoConfig(reach_soft_fraction=0.999)
    with pytest.raises(MotionIdError, match="vertical_path must be 'span' or 'lift', got 'up'"):
        ExoConfig(vertical_path="up")
    with pytest.raises(MotionIdError, match="vertical_path = 'lift' needs lift_right and lift_left"):
        ExoConfig(vertical_path="lift", lift_right=(0.1,))
    with pytest.raises(MotionIdError, match=r"lift_left must be a list .* got \[0.1, nan\]"):
        ExoConfig(lift_left=[0.1, math.nan])
    with pytest.raises(MotionIdError, match=r"landing_height must be a finite number or \[right, left\]"):
        ExoConfig(landing_height=(0.1, 0.2, 0.3))
    with pytest.raises(MotionIdError, match="swing_leg_model must be empty or 8 non-negative"):
        ExoConfig(swing_leg_model=(10.0, 0.2, 0.1, -5.0, 0.2, 0.1, 0.0, 0.0))
    assert ExoConfig(landing_height=0.05).landing_height == (0.05, 0.05)  # older files: one value
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"p1": 1.0, "gain": 2}))
    with pytest.raises(MotionIdError, match=r"bad.json: unknown setting\(s\) \['gain'\]"):
        load_config(bad)


# ---- the step on real walking ----------------------------------------------------------------
def test_step_drives_only_the_swing_leg_and_stance_is_passive(base):
    cfg, sens, cmd = base
    for leg in (R, LEFT):
        stance = cmd[:, _col(leg, "phase")] == 1
        assert np.all(cmd[stance, _col(leg, "hip_torque")] == 0)
        assert np.all(cmd[stance, _col(leg, "knee_torque")] == 0)
        active = cmd[:, _col(leg, "active")] == 1
        assert active.sum() > 0.2 * (~stance).sum()
        assert np.all(~stance[active])
        assert np.all(cmd[active, _col(leg, "ik_iterations")] <= 2 * cfg.ik_max_iter)
    both = (cmd[:, _col(R, "active")] == 1) & (cmd[:, _col(LEFT, "active")] == 1)
    assert not both.any()


def test_step_reuses_its_output_and_allocates_nothing_that_stays(base):
    cfg, sens, _ = base
    ctl = ExoController(cfg)
    rows = sens.tolist()
    first = ctl.step(rows[0])
    for r in rows[1:400]:
        assert ctl.step(r) is first
    tracemalloc.start()
    before = tracemalloc.get_traced_memory()[0]
    for r in rows[400:2400]:
        ctl.step(r)
    grown = tracemalloc.get_traced_memory()[0] - before
    tracemalloc.stop()
    assert grown < 2048  # bytes over 2000 ticks: only the fault log may grow


# ---- limits ----------------------------------------------------------------------------------
def test_torque_limits_hold_and_are_reached(base):
    cfg, sens, _ = base
    cmd, _ = _run(cfg.replace(hip_torque_max=5.0, knee_torque_max=3.0), sens)
    for leg in (R, LEFT):
        h, k = cmd[:, _col(leg, "hip_torque")], cmd[:, _col(leg, "knee_torque")]
        assert np.abs(h).max() == pytest.approx(5.0) and np.abs(k).max() == pytest.approx(3.0)


def test_angle_rate_and_step_limits_hold(base):
    cfg, sens, _ = base
    c2 = cfg.replace(hip_ref_range=(0.0, 0.3), knee_ref_range=(0.2, 0.9), ref_rate_max=0.5,
                     step_range=(0.1, 0.35), kp_hip=0.0, kp_knee=0.0, hip_torque_max=1e4,
                     swing_leg_model=[])
    cmd, _ = _run(c2, sens)
    for leg in (R, LEFT):
        a = cmd[:, _col(leg, "active")] == 1
        hr, kr = cmd[a, _col(leg, "hip_ref")], cmd[a, _col(leg, "knee_ref")]
        assert hr.min() >= 0.0 and hr.max() <= 0.3 and kr.min() >= 0.2 and kr.max() <= 0.9
        assert hr.max() == 0.3  # the limit is reached, not just respected by luck
        tx = cmd[a, _col(leg, "target_x")]
        assert tx.min() >= 0.1 and tx.max() <= 0.35
        # with Kp = 0 the torque is Kd (rate_ref - rate): the commanded rate is within +-0.5
        rate_ref = cmd[a, _col(leg, "hip_torque")] / c2.kd_hip + sens[a, _sens(leg, "hip_rate")]
        assert np.abs(rate_ref).max() <= 0.5 + 1e-9


def test_feedforward_is_the_legs_inverse_dynamics_along_the_references(base):
    """The step's torque is the PD plus swing_leg_torques at the commanded angles, the
    reference rates and the clamped backward difference of those rates."""
    cfg, sens, cmd = base
    pd_only, _ = _run(cfg.replace(swing_leg_model=[]), sens)
    assert np.array_equal(cmd[:, _col(R, "hip_ref")], pd_only[:, _col(R, "hip_ref")],
                          equal_nan=True)  # the feedforward changes torques, not references
    a, b = _driven_swing(cmd, R)
    t = sens[:, 0]
    h, k = cmd[a:b + 1, _col(R, "hip_ref")], cmd[a:b + 1, _col(R, "knee_ref")]
    hd, kd = np.diff(h) / np.diff(t[a:b + 1]), np.diff(k) / np.diff(t[a:b + 1])
    assert np.abs(hd).max() < cfg.ref_rate_max  # no rate clamp in this swing: plain differences
    for j in range(3, b - a):
        tk = a + j
        hdd = (hd[j - 1] - hd[j - 2]) / (t[tk] - t[tk - 1])
        kdd = (kd[j - 1] - kd[j - 2]) / (t[tk] - t[tk - 1])
        w1 = sens[tk, L.S_TRUNK_RATE] + hd[j - 1]
        trunk = sens[tk, L.S_TRUNK]
        fh, fk = swing_leg_torques(cfg.swing_leg_model, cfg.thigh, cfg.gravity, trunk + h[j],
                                   trunk + h[j] - k[j], w1, w1 - kd[j - 1], hdd, hdd - kdd)
        for col, ff, lim in (("hip_torque", fh, cfg.hip_torque_max),
                             ("knee_torque", fk, cfg.knee_torque_max)):
            want = np.clip(pd_only_unclamped(cfg, sens, tk, R, col, h[j], k[j], hd[j - 1],
                                             kd[j - 1]) + ff, -lim, lim)
            assert cmd[tk, _col(R, col)] == pytest.approx(want, rel=1e-9, abs=1e-9)
    # the reference accelerations are clamped: a tiny clamp leaves gravity and velocity terms
    small, _ = _run(cfg.replace(ref_accel_max=1e-6, hip_torque_max=1e4, knee_torque_max=1e4), sens)
    big, _ = _run(cfg.replace(hip_torque_max=1e4, knee_torque_max=1e4), sens)
    assert not np.allclose(small[a:b, _col(R, "hip_torque")], big[a:b, _col(R, "hip_torque")])


def pd_only_unclamped(cfg, sens, tk, leg, col, h, k, hd, kd):
    """The PD part of a command [N m] (no clamp)."""
    if col == "hip_torque":
        return cfg.kp_hip * (h - sens[tk, _sens(leg, "hip")]) + cfg.kd_hip * (
            hd - sens[tk, _sens(leg, "hip_rate")])
    return cfg.kp_knee * (k - sens[tk, _sens(leg, "knee")]) + cfg.kd_knee * (
        kd - sens[tk, _sens(leg, "knee_rate")])


def test_feedforward_inverts_the_swing_leg_simulations_dynamics():
    """Independent check of the inverse dynamics: the simulator's forward dynamics (its own
    mass matrix, solved by Cramer's rule) under the feedforward torques give back the asked
    accelerations, in random states of a hip held fixed."""
    from motionid.exo.leg_inertia import LegInertia
    from motionid.exo.swing_sim import _rhs
    from motionid.plants.gait_parameters import GaitParameters

    gp = GaitParameters.from_winter(79.4, 1.832)
    leg = LegInertia.from_parameters(gp, gp["lb"], gp["lc"])
    rng = np.random.default_rng(0)
    for _ in range(50):
        p1, w1, w2, a1, a2 = rng.uniform(-1, 1, 5) * (1.0, 5.0, 5.0, 50.0, 50.0)
        p2 = p1 - rng.uniform(0.05, 1.5)  # knee flexed, off the simulator's extension stop
        th, tk = swing_leg_torques(leg.model(), leg.l1, gp["g"], p1, p2, w1, w2, a1, a2)
        d = _rhs(np.array([p1, p2, w1, w2]), th, tk, 0.0, 0.0, gp["g"], leg)
        assert d[2:] == pytest.approx([a1, a2], rel=1e-10, abs=1e-9)


def test_lift_path_recovers_its_coefficients_and_keeps_both_ends():
    rng = np.random.default_rng(1)
    true = (0.4, -0.9, 0.5)
    paths = []
    for _ in range(8):
        t = np.linspace(0.0, rng.uniform(0.4, 0.5), 40)
        s = t / t[-1]
        y0, y1 = rng.uniform(0.0, 0.1, 2)
        paths.append((t, y0 + (y1 - y0) * s + np.array([lift(true, v) for v in s])))
    coef, rms = fit_lift_path(paths, order=4)
    assert coef == pytest.approx(true, abs=1e-12) and rms < 1e-12
    assert lift(coef, 0.0) == 0.0 and lift(coef, 1.0) == pytest.approx(0.0, abs=1e-15)
    with pytest.raises(MotionIdError, match="order must be an integer from 2 to 10"):
        fit_lift_path(paths, order=1)
    with pytest.raises(MotionIdError, match="lift path 0"):
        fit_lift_path([(np.zeros(5), np.zeros(5))])


def test_vertical_lift_path_follows_the_recording_closer_than_the_span_path(base):
    """Replayed on the bundled walk, the per-leg lift path puts the references nearer the
    wearer's own swing than the source's span-scaled path with one landing height: the right
    leg's span path lifted the foot late (its start is below the shared landing height)."""
    from exo_fixtures import MOORE, moore_body, moore_recording

    from motionid.exo.personalise import MARKER_COLUMNS, personalise
    from motionid.io.walking_csv import read_extra_columns

    cfg, sens, cmd = base
    b = moore_body()
    source = personalise(moore_recording(), b["lb"], b["lc"], b.leg_length, body=b,
                         markers=read_extra_columns(MOORE, MARKER_COLUMNS), lift_order=None)
    assert source.vertical_path == "span" and source.landing_height[0] == source.landing_height[1]
    span, _ = _run(source, sens)

    def rms(c, leg):
        a = c[:, _col(leg, "active")] == 1
        return float(np.sqrt(np.mean((c[a, _col(leg, "knee_ref")] - sens[a, _sens(leg, "knee")]) ** 2)))
    assert rms(cmd, R) < 0.6 * rms(span, R)
    assert rms(cmd, LEFT) < rms(span, LEFT)


# ---- safety cases: each one drives the controller into it -----------------------------------
def _assert_passive_until_full_stance(cmd, sens, leg, tick, bit):
    """From ``tick`` on, ``leg`` holds ``bit`` and zero torque until the toe off that ends its
    next complete stance; there the fault clears and the leg is driven again."""
    f = cmd[:, _col(leg, "fault")].astype(int)
    ph = cmd[:, _col(leg, "phase")]
    assert f[tick] & bit
    hs = np.flatnonzero(np.diff(ph) > 0) + 1
    to = np.flatnonzero(np.diff(ph) < 0) + 1
    first_hs = hs[hs > tick][0]
    clear = to[to > first_hs][0]
    assert np.all(f[tick:clear] & bit)
    assert np.all(cmd[tick:clear, _col(leg, "hip_torque")] == 0)
    assert np.all(cmd[tick:clear, _col(leg, "active")] == 0)
    assert f[clear] == 0 and cmd[clear, _col(leg, "active")] == 1


@pytest.mark.parametrize("name, value, bit", [
    ("hip", math.nan, S.SENSOR_NAN), ("knee_rate", math.inf, S.SENSOR_NAN),
    ("knee", 3.0, S.SENSOR_RANGE), ("hip_rate", 40.0, S.SENSOR_RANGE),
    ("grf", 1e5, S.SENSOR_RANGE)])
def test_bad_sensor_of_the_swing_leg_makes_it_passive_until_a_full_stance(base, name, value, bit):
    cfg, sens, cmd0 = base
    a, b = _driven_swing(cmd0, R)
    tick = (a + b) // 2
    bad = sens.copy()
    bad[tick, _sens(R, name)] = value
    cmd, ctl = _run(cfg, bad)
    assert np.array_equal(cmd[:tick], cmd0[:tick], equal_nan=True)
    _assert_passive_until_full_stance(cmd, bad, R, tick, bit)
    assert ctl.log[0][1] == "right" and ctl.log[0][2] & bit
    assert S.describe(bit)[0] in {"sensor NaN", "sensor out of range"}


def test_bad_stance_leg_sensor_stops_the_swing_it_was_estimating(base):
    cfg, sens, cmd0 = base
    a, b = _driven_swing(cmd0, R)
    tick = (a + b) // 2
    bad = sens.copy()
    bad[tick, _sens(LEFT, "hip")] = math.nan  # the left leg stands while the right swings
    cmd, _ = _run(cfg, bad)
    assert int(cmd[tick, _col(LEFT, "fault")]) & S.SENSOR_NAN
    _assert_passive_until_full_stance(cmd, bad, R, tick, S.STANCE_LEG_SENSOR)


@pytest.mark.parametrize("kind", ["repeated", "gap", "nan"])
def test_stale_or_bad_packet_time_makes_both_legs_passive(base, kind):
    cfg, sens, cmd0 = base
    a, b = _driven_swing(cmd0, R)
    tick = (a + b) // 2
    bad = sens.copy()
    if kind == "repeated":
        bad[tick, 0] = bad[tick - 1, 0]
        bit = S.SENSOR_STALE
    elif kind == "gap":
        bad[tick:, 0] += 0.05  # 50 ms without a packet (stale_after 20 ms)
        bit = S.SENSOR_STALE
    else:
        bad[tick, 0] = math.nan
        bit = S.SENSOR_NAN
    cmd, _ = _run(cfg, bad)
    for leg in (R, LEFT):
        assert int(cmd[tick, _col(leg, "fault")]) & bit
    _assert_passive_until_full_stance(cmd, bad, R, tick, bit)


def test_ik_that_does_not_converge_makes_the_leg_passive(base):
    cfg, sens, _ = base
    cmd, ctl = _run(cfg.replace(ik_max_iter=1), sens)  # one Newton step cannot reach 1e-10 m
    f = cmd[:, _col(R, "fault")].astype(int)
    first = int(np.flatnonzero(f & S.IK_FAILED)[0])
    assert cmd[first, _col(R, "phase")] == SWING
    _assert_passive_until_full_stance(cmd, sens, R, first, S.IK_FAILED)
    assert any(bits & S.IK_FAILED for _, leg, bits in ctl.log if leg == "right")


def test_swing_that_lasts_too_long_is_a_fault(base):
    cfg, sens, cmd0 = base
    a, _ = _driven_swing(cmd0, R)
    bad = sens.copy()
    n = int(1.5 / cfg.period)
    bad[a:a + n, _sens(R, "grf")] = 0.0  # the right foot never lands for 1.5 s
    cmd, _ = _run(cfg, bad)
    f = cmd[:, _col(R, "fault")].astype(int)
    tick = int(np.flatnonzero(f & S.SWING_TOO_LONG)[0])
    assert sens[tick, 0] - sens[a, 0] == pytest.approx(cfg.max_swing, abs=2 * cfg.period)
    _assert_passive_until_full_stance(cmd, bad, R, tick, S.SWING_TOO_LONG)


def test_stance_that_lasts_too_long_is_a_fault_and_needs_another_stance(base):
    cfg, sens, cmd0 = base
    ph = cmd0[:, _col(R, "phase")]
    hs = int((np.flatnonzero(np.diff(ph) > 0) + 1)[3])
    bad = sens.copy()
    n = int(3.5 / cfg.period)
    bad[hs:hs + n, _sens(R, "grf")] = 600.0  # the right foot stays loaded for 3.5 s
    cmd, _ = _run(cfg, bad)
    f = cmd[:, _col(R, "fault")].astype(int)
    tick = int(np.flatnonzero(f & S.STANCE_TOO_LONG)[0])
    assert cmd[tick, _col(R, "phase")] == STANCE
    assert sens[tick, 0] - sens[hs, 0] == pytest.approx(cfg.max_stance, abs=2 * cfg.period)
    _assert_passive_until_full_stance(cmd, bad, R, tick, S.STANCE_TOO_LONG)
