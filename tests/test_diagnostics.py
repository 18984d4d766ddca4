"""Every identification says how far to trust it: explained variance per joint, parameters at a
bound, the agreement of the starts and the closed-loop verdict, in the JSON and the summary."""

import json
from dataclasses import replace
from types import SimpleNamespace

import numpy as np

from motionid.bundled import bundled_recording
from motionid.cli import main
from motionid.core.diagnostics import (
    eigenvalue_verdict,
    format_diagnostics,
    parameters_at_bounds,
    start_spread,
    variance_explained,
)
from motionid.io import write_csv


def test_variance_explained_is_one_minus_sse_over_sst_per_angle():
    t = np.linspace(0, 1, 101)
    measured = np.column_stack([np.sin(6 * t), np.cos(6 * t)])
    model = measured + np.column_stack([0.1 * np.ones_like(t), np.zeros_like(t)])
    problem = SimpleNamespace(tracked=("ankle", "hip"), measured=measured,
                              tracking_errors=lambda states: states - measured[None])
    got = variance_explained(problem, SimpleNamespace(states=model[None]))
    sst = np.sum((measured[:, 0] - measured[:, 0].mean()) ** 2)
    assert np.isclose(got["ankle"], 1 - 101 * 0.01 / sst) and got["hip"] == 1.0
    mean_only = np.broadcast_to(measured.mean(axis=0), measured.shape)
    assert np.allclose(list(variance_explained(problem, SimpleNamespace(
        states=mean_only[None])).values()), 0.0)
    flat = SimpleNamespace(tracked=("trunk",), measured=np.zeros((101, 1)),
                           tracking_errors=lambda states: states)
    assert variance_explained(flat, SimpleNamespace(states=np.ones((1, 101, 1)))) == {"trunk": None}
    assert "trunk (constant in the data)" in format_diagnostics(
        {"variance_explained": {"trunk": None}})[0]


def test_parameters_at_bounds_verdicts_and_spread():
    at = parameters_at_bounds(("a", "b", "c"), np.array([0.0, 0.0, 1.0]),
                              np.array([10.0, 10.0, 1.0]), {"a": 1e-9, "b": 5.0, "c": 1.0})
    assert at == [{"parameter": "a", "bound": "lower", "value": 1e-9, "limit": 0.0}]
    assert eigenvalue_verdict([[-0.5, 1.0], [-2.0, 0.0]]) == "stable"
    assert eigenvalue_verdict([[-0.5, 1.0], [0.01, 0.0]]) == "unstable"
    assert eigenvalue_verdict(None) is None
    s = start_spread({"a": {"percent": 1.0}, "b": {"percent": 7.0}}, 3, 4, 5)
    assert (s["parameter"], s["largest_percent"], s["agreeing"]) == ("b", 7.0, 3)


def identify(args, capsys):
    code = main([str(a) for a in args])
    return code, capsys.readouterr()


def test_the_summary_and_json_say_how_far_to_trust_a_fit_and_flag_a_flipped_platform(
        tmp_path, capsys):
    """A fit with the platform's sign flipped exited 0 with nothing in the summary to tell it
    from a good one; now its explained variance and a warning give it away."""
    rec = bundled_recording().window(170, 180)
    flipped = tmp_path / "flipped.csv"
    write_csv(replace(rec, platform_acceleration=-rec.platform_acceleration,
                      platform_velocity=None if rec.platform_velocity is None
                      else -rec.platform_velocity), flipped)
    good = tmp_path / "good.csv"
    write_csv(rec, good)
    out = {}
    for name, path in (("good", good), ("flipped", flipped)):
        code, cap = identify(["identify", path, "--starts", "2", "--workers", "1",
                              "--mass", "70.56", "--height", "1.79", "--progress-every", "0",
                              "--output", tmp_path / f"{name}.json"], capsys)
        assert code == 0, cap.err
        out[name] = (json.loads((tmp_path / f"{name}.json").read_text())["diagnostics"],
                     cap.out)
    good_d, good_text = out["good"]
    bad_d, bad_text = out["flipped"]
    assert good_d["variance_explained"]["ankle"] > 0.4 and good_d["variance_explained"]["hip"] > 0.7
    assert bad_d["variance_explained"]["ankle"] < 0.2
    assert "variance explained: ankle" in good_text and "closed loop at upright: " in good_text
    assert good_d["closed_loop"] in ("stable", "unstable")
    assert "warning: the model explains" in bad_text and "ankle angle's variance" in bad_text
    assert "the model explains" not in good_text
    assert {"agreeing", "successful", "largest_percent"} <= set(good_d["starts"])


def test_every_result_json_records_seed_command_versions_and_solver_options(tmp_path, capsys):
    rec = bundled_recording().window(170, 172)
    csv = tmp_path / "r.csv"
    write_csv(rec, csv)
    out = tmp_path / "r.json"
    args = ["identify", csv, "--starts", "1", "--workers", "1", "--seed", "7", "--mass", "70",
            "--height", "1.8", "--progress-every", "0", "--solver-option", "tol=1e-7",
            "--output", out]
    code, cap = identify(args, capsys)
    assert code == 0, cap.err
    prov = json.loads(out.read_text())["provenance"]
    assert prov["seed"] == 7 and prov["command"] == ["motionid", *map(str, args)]
    assert prov["solver_options"]["tol"] == 1e-7
    assert prov["solver_options"]["max_iter"] == 1000
    soft = prov["software"]
    import casadi

    assert soft["casadi"] == casadi.__version__ and soft["numpy"] == np.__version__
    assert soft["ipopt"].count(".") == 2 and soft["motionid"]


def test_diagnose_reads_only_the_laws_own_bounds_and_reports_a_failed_run():
    """The impedance problem's bounds go on past its gains (the baseline torques)."""
    from motionid.core.diagnostics import diagnose

    measured = np.linspace(0, 1, 11)[:, None]
    problem = SimpleNamespace(controller=SimpleNamespace(parameter_names=("a",)),
                              lower=np.zeros(3), upper=np.ones(3), tracked=("knee",),
                              measured=measured,
                              tracking_errors=lambda states: states - measured[None])
    best = SimpleNamespace(parameters={"a": 1.0}, states=measured[None], success=True)
    ident = SimpleNamespace(problem=problem, starts=[best, best], best=best, agreeing_starts=2,
                            spread={"a": {"percent": 0.0}}, family_fields={})
    d = diagnose(ident)
    assert d["variance_explained"] == {"knee": 1.0} and d["closed_loop"] is None
    assert d["warnings"] == ["a = 1 is at its upper bound 1: the optimum may lie beyond it"]
    failed = diagnose(SimpleNamespace(**{**vars(ident), "best": None, "agreeing_starts": 0,
                                         "spread": {}}))
    assert failed["warnings"] == ["every start failed: there is no result"]


def test_modes_faster_than_the_collocation_resolves_are_reported_and_warned_about():
    """The source's deterministic NN fits 0.38 deg through modes up to +101 /s at 50 nodes/s
    (BENCHMARKS, "The source's published networks in motionid") and falls 1.3 s into a forward
    simulation: a fit through modes beyond 1/h must not read like a good one."""
    from motionid.controllers import make_controller
    from motionid.core.diagnostics import diagnose
    from motionid.standing.identify import standing_plant
    from motionid.standing.stability import fitted_modes

    rec = bundled_recording().window(160, 170)
    plant = standing_plant(rec, None)
    t = rec.node_times(50.0)
    x = np.column_stack([rec.angles_at(t, plant.coordinate_names),
                         rec.rates_at(t, plant.coordinate_names)])
    pd = make_controller("pd")
    good = {"kp_ankle": 884.2, "kd_ankle": 18.7, "kp_hip": 222.2, "kd_hip": 9.06,
            "ref_ankle": 0.0014, "ref_hip": -0.0005}
    m = fitted_modes(plant, pd, good, x, 0.02)
    assert m["resolved_rate"] == 50.0 and m["beyond_resolution_fraction"] == 0.0
    assert 0.5 < m["max_real"] < 1.0  # the PD optimum's slow fall (+0.71 /s at upright)
    fast = fitted_modes(plant, pd, {**good, "kd_ankle": -3000.0}, x, 0.02)
    assert fast["beyond_resolution_fraction"] == 1.0 and fast["max_real"] > 100.0

    measured = x[:, :2]
    problem = SimpleNamespace(controller=pd, lower=np.full(6, -1e4), upper=np.full(6, 1e4),
                              tracked=("ankle", "hip"), measured=measured,
                              tracking_errors=lambda states: states[..., :2] - measured[None])
    best = SimpleNamespace(parameters=good, states=x[None], success=True)
    ident = SimpleNamespace(problem=problem, starts=[best], best=best, agreeing_starts=1,
                            spread={}, family_fields={"fitted_modes": fast})
    d = diagnose(ident)
    assert d["fitted_modes"] == fast
    assert any("faster than the collocation resolves" in w for w in d["warnings"])
    lines = format_diagnostics(d)
    assert any(line.startswith("closed loop along the fitted states: unstable at 100 %")
               for line in lines)
    calm = diagnose(SimpleNamespace(**{**vars(ident), "family_fields": {"fitted_modes": m}}))
    assert not any("collocation resolves" in w for w in calm["warnings"])
