"""The impedance validation's bookkeeping: weight presets, and a run that resumes from its
store (the generation and each finished identification saved at once, reused by a rerun with
the same settings, redone when truncated or when a setting changes)."""

from types import SimpleNamespace

import numpy as np
import pytest

from motionid.bundled import bundled_walk
from motionid.controllers.impedance import ImpedanceController
from motionid.errors import MotionIdError
from motionid.walking import impedance_validation as iv
from motionid.walking.impedance_problem import (
    DEFAULT_WEIGHTS,
    GENERATION_WEIGHTS,
    SOURCE_WEIGHTS,
    check_weights,
)
from motionid.walking.impedance_synthetic import winter_reference_cycle


def test_presets_name_the_three_weight_sets_and_tracking_alone_is_the_default():
    assert check_weights(None) == DEFAULT_WEIGHTS
    assert DEFAULT_WEIGHTS["motion"] == DEFAULT_WEIGHTS["impedance"] == 0.0
    assert check_weights("source") == SOURCE_WEIGHTS and SOURCE_WEIGHTS["torque"] == 1e-5
    assert check_weights({"torque": 1e-3}, GENERATION_WEIGHTS)["impedance"] == 1e-4
    with pytest.raises(MotionIdError, match="impedance weights 'table8' are unknown; known: "
                                            "tracking, source, generation"):
        check_weights("table8")


@pytest.fixture()
def fake_runs(monkeypatch):
    """Generation and identification replaced by stand-ins that count their calls (the real
    ones are the slow tests' and the benchmark's)."""
    law = ImpedanceController()
    rng = np.random.default_rng(0)
    upper = law.default_bounds()[1]  # gains 10-90 % of their bounds, baseline 1-50 N m
    true = dict(zip(law.parameter_names, np.where(
        np.arange(law.n_p) < len(law.gain_names), rng.uniform(0.1, 0.9, law.n_p) * upper,
        rng.uniform(1.0, 50.0, law.n_p)), strict=True))
    calls = {"generation": 0, "identification": []}

    def generate(speed, duration, seed, starts, **kw):
        calls["generation"] += 1
        rec = bundled_walk()[0]
        rec.meta["reference_cycle"] = winter_reference_cycle().to_dict()
        gen = SimpleNamespace(problem=SimpleNamespace(n_nodes=rec.time.size, weights=kw["weights"]),
                              starts=[SimpleNamespace(seconds=1.0, iterations=5)],
                              best=SimpleNamespace(objective=0.5))
        return rec, {"identification": gen, "true": true}

    def identify(rec, plant, condition, instance, true_, settings, workers, progress):
        calls["identification"].append((condition, instance))
        got = {g: true_[g] * (1.01 + 0.01 * instance) for g in law.gain_names}
        ab, rel = iv.errors(got, true_, law.gain_names)
        return {"instance": instance, "status": "Solve_Succeeded", "identified": got,
                "abs_error": ab, "rel_error": rel,
                "baseline_rms_error_percent": {"knee": 1.0, "ankle": 2.0}}

    monkeypatch.setattr(iv, "generate_impedance_walking", generate)
    monkeypatch.setattr(iv, "identify_instance", identify)
    return calls, true


def test_a_rerun_reuses_the_store_and_redoes_only_what_is_missing_or_truncated(fake_runs, tmp_path):
    calls, true = fake_runs

    def run(**kw):
        return iv.run_impedance_validation(duration=3.0, starts=1, generation_starts=1,
                                           conditions=(1, 2), instances=3, store=tmp_path,
                                           log=lambda _: None, **kw)

    out = run()
    assert calls["generation"] == 1 and len(calls["identification"]) == 4
    c2 = out["conditions"]["2"]
    assert c2["instances"] == c2["converged"] == 3
    np.testing.assert_allclose(c2["rel_error"]["kp_ankle_1"], 2.0)  # mean of 1, 2, 3 %
    np.testing.assert_allclose(c2["rel_error_sd"]["kp_ankle_1"], 1.0)
    assert out["true"]["kp_ankle_1"] == true["kp_ankle_1"]
    assert (tmp_path / next(p.name for p in tmp_path.glob("generation_*.csv"))).stat().st_size > 0

    again = run()
    assert calls["generation"] == 1 and len(calls["identification"]) == 4  # all reused
    for c in ("1", "2"):
        for key in ("identified", "rel_error", "rel_error_sd", "baseline_rms_error_percent"):
            assert again["conditions"][c][key] == out["conditions"][c][key]

    part = next(tmp_path.glob("c2_i1_*.json"))
    part.write_text(part.read_text()[:50])  # a run killed mid-write
    run()
    assert calls["identification"][-1] == (2, 1) and len(calls["identification"]) == 5
    assert part.with_name(part.name + ".corrupt").is_file()

    run(noise_deg=1.0)  # another noise level: condition 2 redone, condition 1 kept
    assert len(calls["identification"]) == 8 and calls["generation"] == 1
    run(solver_options={"progress_every": 5.0})  # monitors change no number: all reused
    assert len(calls["identification"]) == 8
    run(weights={"impedance": 1e-3})  # another generation: everything redone
    assert calls["generation"] == 2 and len(calls["identification"]) == 12


def test_a_true_gain_of_zero_has_no_relative_error_unless_it_is_missed():
    ab, rel = iv.errors({"a": 0.0, "b": 2.0}, {"a": 0.0, "b": 0.0}, ("a", "b"))
    assert rel == {"a": 0.0, "b": float("inf")} and ab["b"] == 2.0
    # with the bounds, a truth below 5 % of its bound is judged against the bound
    ab, rel = iv.errors({"a": 4.0, "b": 110.0}, {"a": 2.0, "b": 100.0}, ("a", "b"),
                        upper={"a": 450.0, "b": 600.0})
    assert rel == {"a": None, "b": 10.0}
    assert iv.bound_errors(ab, {"a": 450.0, "b": 600.0})["a"] == pytest.approx(100 * 2 / 450)
    summary = iv.condition_summary(1, [{"identified": {"a": 4.0, "b": 110.0},
                                        "baseline_rms_error_percent": {"ankle": 1.0}}], ("a", "b"),
                                   {"a": 2.0, "b": 100.0}, {"a": 450.0, "b": 600.0})
    assert summary["rel_error"] == {"a": None, "b": 10.0} and summary["bound_error"]["b"] == 10 / 6


def test_validate_impedance_writes_the_record_its_tables_and_figure_and_resumes(
        fake_runs, tmp_path, capsys):
    import json

    from motionid.cli import main

    calls, true = fake_runs
    args = ["validate", "impedance", "--duration", "3", "--starts", "1",
            "--generation-starts", "1", "--conditions", "1", "3", "--instances", "2",
            "--output", str(tmp_path / "V.json"), "--plot", str(tmp_path / "V.png"), "-q"]
    assert main(args) == 0
    v = json.loads((tmp_path / "V.json").read_text())
    assert set(v) >= {"true", "conditions", "generation", "provenance"}
    assert v["conditions"]["3"]["instances"] == 2
    assert v["true"]["kd_knee_4"] == true["kd_knee_4"]
    table = (tmp_path / "V.md").read_text()
    assert "### Condition 3: body-segment parameters scaled 90-110 %" in table
    c3 = table.split("### Condition 3")[1]
    row = next(line for line in c3.splitlines() if line.startswith("| ankle | early stance | KP"))
    assert f"{true['kp_ankle_1']:.2f}" in row and "1.5 ± 0.7" in row  # 1 % and 2 %
    assert (tmp_path / "V.png").stat().st_size > 10_000
    assert len(list((tmp_path / "V.parts").glob("c3_i*.json"))) == 2
    assert main(args) == 0 and len(calls["identification"]) == 3  # all reused


def test_validate_impedance_takes_solver_options_for_generation_and_identifications(
        fake_runs, tmp_path, monkeypatch, capsys):
    """``--solver-option tol=1e-10`` (an exact-data check needs it) reaches the generation and
    every identification; a setting with its own flag is refused by name."""
    from motionid.cli import main

    seen = []
    generate, identify = iv.generate_impedance_walking, iv.identify_instance
    monkeypatch.setattr(iv, "generate_impedance_walking",
                        lambda *a, **kw: seen.append(kw["solver_options"]) or generate(*a, **kw))
    monkeypatch.setattr(iv, "identify_instance",
                        lambda *a: seen.append(a[5]["solver_options"]) or identify(*a))
    args = ["validate", "impedance", "--duration", "3", "--starts", "1", "--generation-starts",
            "1", "--output", str(tmp_path / "V.json"), "-q"]
    assert main([*args, "--solver-option", "tol=1e-10"]) == 0
    assert len(seen) == 2 and all(s["tol"] == 1e-10 for s in seen)
    capsys.readouterr()
    assert main([*args, "--solver-option", "max_iter=5"]) != 0
    assert "--solver-option max_iter: use --max-iter" in capsys.readouterr().err
