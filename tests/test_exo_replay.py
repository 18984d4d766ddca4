"""The controller against real walking (Moore et al. 2015, subject 15, 20 s): replay, swing-leg
simulation, personalisation, and the C step equal to the Python step."""

from __future__ import annotations

import json

import numpy as np
import pytest
from exo_fixtures import DATA, MOORE, moore_body, moore_config, moore_events, moore_recording, moore_sensors

from motionid.exo import layout as L
from motionid.exo import safety as S
from motionid.exo.codegen import CStep, compile_shared, find_compiler, write_c
from motionid.exo.controller import ExoController
from motionid.exo.landing_report import stride_report
from motionid.exo.personalise import filtered_velocity, personalise, swing_data
from motionid.exo.replay import replay, run_controller
from motionid.exo.strides import ankles
from motionid.exo.swing_sim import simulate_swings
from motionid.io.walking_csv import read_walking_csv
from motionid.plants.gait_parameters import GaitParameters


@pytest.fixture(scope="module")
def rep():
    return replay(moore_recording(), moore_config(), moore_events())


def test_stance_swing_timing_matches_the_file_events(rep):
    s = rep.summary()
    assert s["matched_events"] >= 55  # 15 heel strikes and 15 toe offs per leg in 20 s, less edges
    assert s["stance_timing_median_error_s"] <= 0.020
    assert s["stance_timing_max_error_s"] <= 0.030


def test_predicted_foot_placement_against_the_measured_landing(rep):
    p = rep.placement
    assert len(p["measured"]) >= 25
    assert p["r2"] >= 0.7
    assert abs(p["bias_m"]) <= 0.015 and p["rms_m"] <= 0.04


def test_the_recordings_motion_capture_holes_are_lost_data_and_both_legs_recover(rep):
    # at 8.72 s and 12.76 s the recording has no sample for 40 ms (a motion-capture hole): the
    # replay gives the controller NaN sensors there (8 ticks), both legs turn passive with the
    # NaN bit (the swinging right leg also with the stance-leg bit) and come back after a full
    # stance; nothing else faults
    faults = [(round(t, 3), leg, bits) for t, leg, bits in rep.log]
    nan, lost = S.SENSOR_NAN, S.SENSOR_NAN | S.STANCE_LEG_SENSOR
    for t0 in (8.72, 12.76):
        assert {(t0, "right", nan), (t0, "left", nan), (t0, "right", lost)} <= set(faults)
    assert all(b in (0, nan, lost) for _, _, b in faults) and len(faults) == 10
    cleared = sorted(t for t, _, b in faults if b == 0)  # at the toe offs after a full stance
    assert cleared == pytest.approx([9.835, 10.49, 13.755, 14.42], abs=0.006)
    lost = ~np.isfinite(rep.sensors[:, 1:]).all(axis=1)
    assert lost.sum() == 16 and np.all(np.isnan(rep.commands[lost][:, L.C_LEG[0] + L.C_TARGET_X]))
    # no rate spike next to a hole (filtered on a uniform grid, not sample by sample)
    rates = rep.sensors[:, [L.S_LEG[i] + j for i in (0, 1) for j in (L.S_HIP_RATE, L.S_KNEE_RATE)]]
    assert np.nanmax(np.abs(rates)) < 7.0


def test_the_reference_approaches_the_legs_reach_smoothly(rep):
    cfg = moore_config()
    reach = cfg.thigh + cfg.shank
    for i in (0, 1):
        o = L.C_LEG[i]
        act = rep.commands[:, o + L.C_ACTIVE] == 1.0
        ref = rep.sensors[act].copy()
        ref[:, L.S_LEG[i] + L.S_HIP] = rep.commands[act, o + L.C_HIP_REF]
        ref[:, L.S_LEG[i] + L.S_KNEE] = rep.commands[act, o + L.C_KNEE_REF]
        x, y, _, _ = ankles(ref, i, cfg.thigh, cfg.shank)
        d = np.hypot(x, y) / reach
        assert d.max() < cfg.reach_fraction  # never at the reach itself
        assert d.max() > cfg.reach_soft_fraction + 0.01  # the long steps use the soft zone
        assert np.all(rep.commands[act, o + L.C_KNEE_REF] > 0.08)


def test_python_step_is_well_inside_the_200_hz_budget(rep):
    assert rep.summary()["step_seconds_python"] <= 0.5e-3


def test_motionids_controller_lands_more_strides_than_the_source_built():
    """The source's form (span-scaled vertical path, one landing height, PD alone, the raw
    pelvis velocity) against motionid's (per-leg lift path, feedforward, filtered velocity with
    gains fitted to it), both personalised on the bundled walk."""
    from motionid.exo.personalise import MARKER_COLUMNS, personalise
    from motionid.io.walking_csv import read_extra_columns

    b = moore_body()
    cfg = moore_config()
    assert cfg.vertical_path == "lift" and len(cfg.swing_leg_model) == 8
    assert cfg.velocity_filter == 0.1
    assert cfg.landing_height[1] - cfg.landing_height[0] > 0.03  # the legs' frames differ
    source = personalise(moore_recording(), b["lb"], b["lc"], b.leg_length, lift_order=None,
                         velocity_filter=0.0, markers=read_extra_columns(MOORE, MARKER_COLUMNS))
    assert source.vertical_path == "span" and not source.swing_leg_model
    within, travel = {}, {}
    for name, c in (("source", source), ("motionid", cfg)):
        sim = simulate_swings(moore_sensors(), c, b)
        within[name] = int((sim.landing_error <= 0.02).sum())
        travel[name] = np.median([r["target_travel_m"] for r in stride_report(sim, c)
                                  if not r["passive"]])
    assert within == {"source": 21, "motionid": 25}
    assert travel["source"] > 0.15 and travel["motionid"] < 0.08


def test_swing_leg_simulation_lands_the_foot_where_it_was_sent():
    cfg = moore_config()
    sim = simulate_swings(moore_sensors(), cfg, moore_body())
    e = sim.landing_error
    # the two swings over the motion-capture holes (stance-leg data lost: NaN and stance-leg
    # sensor bits) and the two swings of the legs that stood during them (no full clean stance
    # yet) are passive and reported, not counted; every other swing is driven throughout
    assert np.round(sim.passive_landings, 2).tolist() == [8.95, 9.62, 12.87, 13.55]
    assert e.size == 25 and np.all(sim.driven_fraction == 1.0)
    # the landing figure on the bundled walk (BENCHMARKS.md): every driven stride within 2 cm
    # (the requirement), the worst 1.0 cm
    assert np.median(e) <= 0.006
    assert (e <= 0.02).all() and e.max() <= 0.012
    rows = [r for r in stride_report(sim, cfg) if not r["passive"]]
    assert len(rows) == 25 and all(r["swing_s"] > cfg.swing_duration for r in rows)
    assert [r["landing_error_m"] for r in rows] == pytest.approx(e.tolist())
    assert np.median([r["target_speed_m_s"] for r in rows]) > 1.0  # a moving target is met
    # with the pelvis velocity filtered the target travels a few cm in the second half of the
    # swing (13-32 cm unfiltered, test below)
    assert np.median([r["target_travel_m"] for r in rows]) < 0.08
    # the smooth reach limit keeps every knee off its extension stop (a hard clip of the target
    # at the reach sent 9 of the 13 long left steps onto it)
    assert all(r["knee_min_late_rad"] > 0.0 for r in rows)
    passive = [r for r in stride_report(sim, cfg) if r["passive"]]
    assert [r["lost_data"] for r in passive] == [True, False, True, False]
    assert all(r["fault_bits"] == S.SENSOR_NAN | S.STANCE_LEG_SENSOR for r in passive[::2])


def test_personalised_gains_paths_and_the_peer_regression():
    cfg = moore_config()
    m = cfg.meta["personalisation"]
    assert m["swings"] >= 25 and m["path_orders"] == [3, 5]
    assert max(m["path_rms_m"]) <= 0.025
    assert cfg.swing_duration == pytest.approx(min(m["swing_durations_s"]))
    # the fitted law predicts the heel-strike placement better than the peer regression on the
    # centre of mass at mid-swing (which has an intercept the law does not have)
    assert m["placement_r2_heel_strike"] >= 0.7
    assert m["peer_regression"]["r2"] < m["placement_r2_heel_strike"]
    assert 0.8 < cfg.p1 < 2.0 and 0.8 < cfg.p2 < 2.0  # the source's two wearers: 1.4 and 1.2
    # the gains are the least-squares optimum on the velocity filtered as the controller filters
    # it (from each toe off): moving either one worsens the heel-strike fit
    b = moore_body()
    _, swings = swing_data(moore_recording(), b["lb"], b["lc"])
    assert len(swings) == m["swings"]
    tc = cfg.velocity_filter

    def rms(p1, p2):
        w0 = cfg.omega0
        e = [(p1 * s.x_p[-1] + p2 * filtered_velocity(s.tau, s.xd_p, tc)[-1] / w0)
             * np.exp(w0 * max(cfg.swing_duration - s.tau[-1], 0)) - s.x[-1] for s in swings]
        return float(np.sqrt(np.mean(np.square(e))))

    best = rms(cfg.p1, cfg.p2)
    assert best == pytest.approx(m["gain_fit_rms_m"], rel=1e-9)
    assert all(rms(cfg.p1 + d1, cfg.p2 + d2) > best for d1, d2 in
               ((0.05, 0), (-0.05, 0), (0, 0.05), (0, -0.05)))
    # the filter: exact for a held input, and the identity at time constant 0
    tau = np.linspace(0.0, 0.4, 81)
    step = np.r_[0.0, np.ones(80)]
    assert filtered_velocity(tau, step, 0.1)[-1] == pytest.approx(1 - np.exp(-4.0), rel=1e-12)
    assert np.array_equal(filtered_velocity(tau, step, 0.0), step)


def test_personalise_on_the_synthetic_walk_runs_and_reports_the_comparison():
    rec = read_walking_csv(DATA / "synthetic_walking_0.8.csv")
    truth = json.loads((DATA / "synthetic_walking_0.8_truth.json").read_text())["true"]
    gp = GaitParameters.default()
    cfg = personalise(rec, gp["lb"], gp["lc"], gp.leg_length)
    m = cfg.meta["personalisation"]
    assert m["swings"] >= 10
    assert m["peer_regression"]["state"] == "pelvis (kinematics)"
    # the fit lands the synthetic steps to 3 cm RMS, but its gains are not the model's: the
    # heel-strike placement of 13 swings hardly separates P1 from P2 (see BENCHMARKS.md), and
    # the true gains fit the same heel strikes worse than the fitted ones do
    assert m["gain_fit_rms_m"] <= 0.03
    w0 = cfg.omega0
    _, swings = swing_data(rec, gp["lb"], gp["lc"])
    e_true = [(truth["p1_position"] * s.x_p[-1] + truth["p2_velocity"] * s.xd_p[-1] / w0)
              * np.exp(w0 * max(cfg.swing_duration - s.tau[-1], 0)) - s.x[-1] for s in swings]
    assert float(np.sqrt(np.mean(np.square(e_true)))) > m["gain_fit_rms_m"]


def _faulty_sensors() -> np.ndarray:
    s = moore_sensors().copy()
    s[900, L.S_LEG[0] + L.S_HIP] = np.nan      # a NaN
    s[1500, 0] = s[1499, 0]                     # a repeated packet
    s[2200:2500, L.S_LEG[1] + L.S_GRF] = 0.0    # a long swing
    return s


@pytest.mark.skipif(find_compiler() is None, reason="no C compiler (cc or gcc) on PATH")
@pytest.mark.parametrize("stream", ["recorded", "faults", "source form"])
def test_c_step_equals_the_python_step_over_the_replay(tmp_path, stream):
    cfg = moore_config()
    if stream == "source form":  # span-scaled vertical path, one landing height, PD, raw velocity
        cfg = cfg.replace(vertical_path="span", swing_leg_model=[], velocity_filter=0.0,
                          landing_height=0.06)
    sens = _faulty_sensors() if stream == "faults" else moore_sensors()
    files = write_c(cfg, tmp_path)
    assert {f.name for f in files} == {"exo_step.c", "exo_step.h", "exo_config.c"}
    c = CStep(compile_shared(tmp_path)).run(sens)
    py, _ = run_controller(ExoController(cfg), sens)
    assert np.array_equal(np.isnan(c), np.isnan(py))
    assert np.nanmax(np.abs(c - py)) <= 1e-9
    assert (py[:, L.C_ACTIVE] == 1).sum() > 500
    if stream == "faults":
        assert np.any(py[:, L.C_LEG[0] + L.C_FAULT] != 0) and np.any(py[:, L.C_LEG[1] + L.C_FAULT] != 0)


def test_steady_swing_filter_and_the_tied_gain():
    from dataclasses import replace

    from motionid.exo.personalise import fit_gains, regular_swings

    b = moore_body()
    _, swings = swing_data(moore_recording(), b["lb"], b["lc"])
    assert len(regular_swings(swings)) == len(swings)  # 20 s of steady walking
    bad = list(swings)
    xd = bad[5].xd_p.copy()
    xd[-1] = 5.0  # a motion-capture gap at heel strike
    bad[5] = replace(bad[5], xd_p=xd)
    short = replace(bad[9], tau=bad[9].tau * 0.5)  # a step while the belt starts
    bad[9] = short
    kept = regular_swings(bad)
    assert len(kept) == len(swings) - 2 and bad[5] not in kept and short not in kept
    cfg = moore_config()
    swings = [replace(s, xd_p=filtered_velocity(s.tau, s.xd_p, cfg.velocity_filter)) for s in swings]
    p1, p2, rms_free = fit_gains(swings, cfg.omega0, cfg.swing_duration)
    g1, g2, rms_tied = fit_gains(swings, cfg.omega0, cfg.swing_duration, tied=True)
    assert (p1, p2) == pytest.approx((cfg.p1, cfg.p2))
    assert g1 == g2 and rms_tied >= rms_free
