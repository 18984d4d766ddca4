"""Tests of motionid.plants.anthropometry.SegmentParameters."""

from __future__ import annotations

import json
import math
import shutil
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import yaml

from motionid.errors import MotionIdError
from motionid.plants.anthropometry import (
    ANKLE_HEIGHT,
    HIP_HEIGHT,
    SHOULDER_HEIGHT,
    SegmentParameters,
    winter_segment_table,
)

PARA = Path(str(resources.files("motionid").joinpath("data/wang2020_p5_t3/Para_Winter_Subj05.txt")))
PARA_VALUES = (0.8435298, 0.4664720, 0.3290546, 22.69867, 48.42852, 1.716471, 3.291940)
NAMES = ("l_leg", "d_leg", "d_trunk", "m_leg", "m_trunk", "i_leg", "i_trunk")


def error_of(fn, *args, **kwargs) -> str:
    with pytest.raises(MotionIdError) as info:
        fn(*args, **kwargs)
    return str(info.value)


def good_mapping() -> dict[str, float]:
    return dict(zip(NAMES, PARA_VALUES, strict=True))


# ==== from_winter ==============================================================================
def test_winter_segment_table_rows_used():
    table = winter_segment_table()
    assert table["Total leg"] == {"mass": 0.161, "cm_prox": 0.447, "rg_cm": 0.326}
    assert table["HAT"] == {"mass": 0.678, "cm_prox": 0.626, "rg_cm": 0.496}


def test_from_winter_participant_5():
    height, mass = 1.79, 70.56
    p = SegmentParameters.from_winter(height, mass)
    assert p.total_mass == pytest.approx(mass, rel=1e-9)
    assert p.l_leg == pytest.approx(0.491 * height, rel=1e-12)
    assert p.l_leg == pytest.approx((HIP_HEIGHT - ANKLE_HEIGHT) * height, rel=1e-15)
    assert p.d_leg == pytest.approx(0.553 * p.l_leg, rel=1e-12)
    assert p.m_leg == pytest.approx(2 * 0.161 * mass, rel=1e-12)
    assert p.m_trunk == pytest.approx(0.678 * mass, rel=1e-12)
    l_hat = (SHOULDER_HEIGHT - HIP_HEIGHT) * height
    assert l_hat == pytest.approx(0.288 * height, rel=1e-12)
    assert p.d_trunk == pytest.approx(0.626 * l_hat, rel=1e-12)
    assert p.i_leg == pytest.approx(p.m_leg * (0.326 * p.l_leg) ** 2, rel=1e-12)
    assert p.i_trunk == pytest.approx(p.m_trunk * (0.496 * l_hat) ** 2, rel=1e-12)
    # the numbers themselves
    assert p.l_leg == pytest.approx(0.87889, rel=1e-9)
    assert p.m_leg == pytest.approx(22.72032, rel=1e-9)
    assert p.i_leg == pytest.approx(1.87, rel=0.01)
    assert p.d_leg < p.l_leg


def test_from_winter_scales_linearly_in_mass_and_quadratically_in_height():
    a = SegmentParameters.from_winter(1.5, 60.0)
    b = SegmentParameters.from_winter(2.0, 120.0)
    k = 2.0 / 1.5
    assert b.l_leg == pytest.approx(k * a.l_leg, rel=1e-12)
    assert b.m_leg == pytest.approx(2 * a.m_leg, rel=1e-12)
    assert b.i_trunk == pytest.approx(2 * k**2 * a.i_trunk, rel=1e-12)


@pytest.mark.parametrize("height, mass, fragment", [
    (179, 70.56, "metres"),  # centimetres
    (179.0, 70.56, "179"),
    (1.79, 70560, "kilograms"),  # grams
    (1.79, 70560.0, "70560"),
    (0.5, 70.0, "metres"),
    (1.79, 10.0, "kilograms"),
    ("1.79", 70.0, "'1.79'"),
    (float("nan"), 70.0, "metres"),
    (1.79, float("inf"), "kilograms"),
])
def test_from_winter_rejects_wrong_units(height, mass, fragment):
    msg = error_of(SegmentParameters.from_winter, height, mass)
    assert fragment in msg


# ==== constructor ==============================================================================
def test_constructor_and_accessors():
    p = SegmentParameters(*PARA_VALUES)
    assert SegmentParameters.names() == NAMES
    np.testing.assert_array_equal(p.as_array(), PARA_VALUES)
    assert p.to_dict() == good_mapping()
    assert p.total_mass == pytest.approx(22.69867 + 48.42852, rel=1e-15)


@pytest.mark.parametrize("name, value", [("m_trunk", -48.4), ("i_leg", 0.0),
                                         ("l_leg", float("nan")), ("d_trunk", math.inf),
                                         ("m_leg", "22.7")])
def test_constructor_rejects_bad_values(name, value):
    kwargs = good_mapping()
    kwargs[name] = value
    msg = error_of(SegmentParameters, **kwargs)
    assert name in msg and "positive finite" in msg


@pytest.mark.parametrize("d_leg", [0.8435298, 0.9])
def test_constructor_rejects_leg_com_beyond_hip(d_leg):
    kwargs = good_mapping()
    kwargs["d_leg"] = d_leg
    msg = error_of(SegmentParameters, **kwargs)
    assert "d_leg" in msg and "l_leg" in msg and str(d_leg) in msg


# ==== from_file: 7-number file =================================================================
def test_from_file_bundled():
    p = SegmentParameters.from_file(PARA)
    np.testing.assert_allclose(p.as_array(), PARA_VALUES, rtol=1e-15)


def test_from_file_seven_numbers_over_lines_and_tabs(tmp_path):
    path = tmp_path / "p.txt"
    path.write_text("0.8435298\t0.4664720 0.3290546\n22.69867 48.42852\n1.716471 3.291940\n")
    np.testing.assert_allclose(SegmentParameters.from_file(path).as_array(), PARA_VALUES)


def test_from_file_round_trip_of_winter(tmp_path):
    p = SegmentParameters.from_winter(1.62, 55.0)
    path = tmp_path / "w.txt"
    path.write_text(" ".join(repr(float(v)) for v in p.as_array()) + "\n")
    assert SegmentParameters.from_file(path) == p


def _file(tmp_path, text: str, name: str = "p.txt") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_from_file_six_numbers(tmp_path):
    path = _file(tmp_path, "0.84 0.47 0.33 22.7 48.4 1.7\n")
    msg = error_of(SegmentParameters.from_file, path)
    assert str(path) in msg and "expected one row of 7 numbers" in msg and "found 6" in msg


def test_from_file_eight_numbers(tmp_path):
    path = _file(tmp_path, "0.84 0.47 0.33 22.7 48.4 1.7 3.3 9\n")
    assert "found 8" in error_of(SegmentParameters.from_file, path)


def test_from_file_negative_mass(tmp_path):
    path = _file(tmp_path, "0.84 0.47 0.33 -22.7 48.4 1.7 3.3\n")
    msg = error_of(SegmentParameters.from_file, path)
    assert str(path) in msg and "m_leg" in msg and "-22.7" in msg


def test_from_file_leg_com_beyond_leg_length(tmp_path):
    path = _file(tmp_path, "0.84 0.95 0.33 22.7 48.4 1.7 3.3\n")
    msg = error_of(SegmentParameters.from_file, path)
    assert str(path) in msg and "d_leg = 0.95" in msg and "l_leg = 0.84" in msg


def test_from_file_non_numeric(tmp_path):
    path = _file(tmp_path, "0.84 0.47 0.33 22.7 48.4 1,7 3.3\n")
    msg = error_of(SegmentParameters.from_file, path)
    assert str(path) in msg and "'1,7' is not a number" in msg


def test_from_file_missing(tmp_path):
    path = tmp_path / "absent.txt"
    msg = error_of(SegmentParameters.from_file, path)
    assert str(path) in msg and "does not exist" in msg


def test_from_file_empty(tmp_path):
    assert "found 0" in error_of(SegmentParameters.from_file, _file(tmp_path, ""))


# ==== from_file: YAML / JSON mappings ==========================================================
@pytest.mark.parametrize("suffix", [".yaml", ".yml", ".json", ".YAML"])
def test_from_file_mapping(tmp_path, suffix):
    data = good_mapping()
    text = json.dumps(data) if suffix == ".json" else yaml.safe_dump(data)
    p = SegmentParameters.from_file(_file(tmp_path, text, "seg" + suffix))
    np.testing.assert_allclose(p.as_array(), PARA_VALUES, rtol=1e-15)


def test_from_file_yaml_integers_and_order(tmp_path):
    text = "i_trunk: 3\ni_leg: 2\nm_trunk: 50\nm_leg: 20\nd_trunk: 0.3\nd_leg: 0.4\nl_leg: 0.9\n"
    p = SegmentParameters.from_file(_file(tmp_path, text, "s.yaml"))
    np.testing.assert_array_equal(p.as_array(), [0.9, 0.4, 0.3, 20, 50, 2, 3])


def test_from_file_unknown_key(tmp_path):
    data = {**good_mapping(), "height": 1.79}
    path = _file(tmp_path, yaml.safe_dump(data), "s.yaml")
    msg = error_of(SegmentParameters.from_file, path)
    assert str(path) in msg and "unknown keys ['height']" in msg and "missing keys []" in msg


def test_from_file_missing_key(tmp_path):
    data = good_mapping()
    del data["i_trunk"]
    path = _file(tmp_path, json.dumps(data), "s.json")
    msg = error_of(SegmentParameters.from_file, path)
    assert str(path) in msg and "missing keys ['i_trunk']" in msg


@pytest.mark.parametrize("value", ["heavy", None, [1, 2]])
def test_from_file_mapping_non_numeric(tmp_path, value):
    data = {**good_mapping(), "m_trunk": value}
    path = _file(tmp_path, json.dumps(data), "s.json")
    msg = error_of(SegmentParameters.from_file, path)
    assert str(path) in msg and "is not a number" in msg and "m_trunk" in msg




def test_from_file_mapping_negative_mass_is_an_error(tmp_path):
    data = {**good_mapping(), "m_trunk": -48.4}
    path = _file(tmp_path, yaml.safe_dump(data), "s.yaml")
    msg = error_of(SegmentParameters.from_file, path)
    assert str(path) in msg and "m_trunk" in msg and "-48.4" in msg


def test_from_file_mapping_negative_mass_message(tmp_path):
    data = {**good_mapping(), "m_trunk": -48.4}
    path = _file(tmp_path, yaml.safe_dump(data), "s.yaml")
    msg = error_of(SegmentParameters.from_file, path)
    assert "m_trunk must be a positive finite number, got -48.4" in msg
    assert "non-numeric" not in msg


def test_from_file_mapping_d_leg_too_large_is_an_error(tmp_path):
    data = {**good_mapping(), "d_leg": 1.0}
    path = _file(tmp_path, yaml.safe_dump(data), "s.yaml")
    msg = error_of(SegmentParameters.from_file, path)
    assert str(path) in msg and "d_leg" in msg


def test_from_file_mapping_d_leg_too_large_message(tmp_path):
    data = {**good_mapping(), "d_leg": 1.0}
    path = _file(tmp_path, json.dumps(data), "s.json")
    msg = error_of(SegmentParameters.from_file, path)
    assert "d_leg = 1.0 m must be smaller than l_leg = 0.8435298 m" in msg


@pytest.mark.parametrize("name, text", [("s.json", "{not json"), ("s.yaml", "a: [1, 2\n"),
                                        ("s.yaml", "- 1\n- 2\n"), ("s.json", "[1, 2, 3]")])
def test_from_file_mapping_unparsable_or_not_mapping(tmp_path, name, text):
    path = _file(tmp_path, text, name)
    msg = error_of(SegmentParameters.from_file, path)
    assert str(path) in msg


def test_from_file_binary(tmp_path):
    path = tmp_path / "b.yaml"
    path.write_bytes(bytes(range(256)))
    msg = error_of(SegmentParameters.from_file, path)
    assert str(path) in msg


def test_from_file_copy_of_bundled_in_tmp(tmp_path):
    dst = tmp_path / "Para_Winter_SubjXX.txt"
    shutil.copy(PARA, dst)
    assert SegmentParameters.from_file(dst) == SegmentParameters.from_file(PARA)
