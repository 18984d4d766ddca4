"""The disk cache of derived CasADi functions (:mod:`motionid.core.function_cache`): what it
reads back is what a fresh derivation builds, and a damaged file is rebuilt, never trusted."""

import os
import subprocess
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from motionid.core import function_cache
from motionid.core.function_cache import cache_key, cached_functions
from motionid.plants import standing

SOURCES = [Path(standing.__file__), Path(standing.__file__).with_name("derive_standing.py")]


def _values(functions: dict[str, ca.Function], seed: int = 0) -> dict[str, np.ndarray]:
    """Each function at random inputs of its shapes."""
    rng = np.random.default_rng(seed)
    out = {}
    for name, f in functions.items():
        args = [rng.uniform(-1.0, 1.0, f.size_in(i)) + (i == f.n_in() - 1) * 2.0
                for i in range(f.n_in())]  # the last input, p, away from zero
        out[name] = np.concatenate([np.array(y).ravel() for y in np.atleast_1d(f(*args))])
    return out


class _Counting:
    """A ``build`` that counts its calls."""

    def __init__(self):
        self.calls = 0

    def __call__(self):
        self.calls += 1
        return standing._derive_functions()


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.setenv("MOTIONID_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


@pytest.fixture(scope="module")
def fresh():
    return _values(standing._derive_functions())


def test_a_cached_function_equals_a_freshly_built_one(folder, fresh):
    build = _Counting()
    first = cached_functions("standing_plant", build, SOURCES)
    assert build.calls == 1 and len(list(folder.glob("standing_plant-*.casadi"))) == 1
    second = cached_functions("standing_plant", build, SOURCES)
    assert build.calls == 1  # read from the file
    for got in (_values(first), _values(second)):
        assert got.keys() == fresh.keys()
        for name in fresh:
            np.testing.assert_array_equal(got[name], fresh[name])


@pytest.mark.parametrize("damage", ["flip", "truncate", "header", "empty", "binary"])
def test_a_damaged_file_is_rebuilt_not_trusted(folder, fresh, damage):
    cached_functions("standing_plant", _Counting(), SOURCES)
    (path,) = folder.glob("standing_plant-*.casadi")
    text = path.read_text()
    header, body = text.split("\n", 1)
    i = len(body) // 2
    path.write_bytes({
        "flip": (header + "\n" + body[:i] + ("a" if body[i] != "a" else "b") + body[i + 1:]).encode(),
        "truncate": text[: len(text) - 100].encode(),
        "header": ("x" + text).encode(),
        "empty": b"",
        "binary": b"\xff\xfe\x00garbage",
    }[damage])
    build = _Counting()
    got = cached_functions("standing_plant", build, SOURCES)
    assert build.calls == 1
    assert path.read_text() == text  # rewritten intact
    for name in fresh:
        np.testing.assert_array_equal(_values(got)[name], fresh[name])


def test_an_unwritable_folder_builds_each_time(tmp_path, monkeypatch):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("MOTIONID_CACHE_DIR", str(blocker / "cache"))
    build = _Counting()
    for _ in range(2):
        assert set(cached_functions("standing_plant", build, SOURCES)) == {"mass", "bias", "energy"}
    assert build.calls == 2


def test_the_cache_can_be_turned_off(tmp_path, monkeypatch):
    monkeypatch.setenv("MOTIONID_CACHE_DIR", "off")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert function_cache.cache_dir() is None
    build = _Counting()
    cached_functions("standing_plant", build, SOURCES)
    cached_functions("standing_plant", build, SOURCES)
    assert build.calls == 2 and not any(tmp_path.iterdir())


def test_the_default_folder_is_under_the_user_cache(monkeypatch, tmp_path):
    monkeypatch.delenv("MOTIONID_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert function_cache.cache_dir() == tmp_path / "motionid"


def test_the_key_follows_the_source_text(tmp_path):
    src = tmp_path / "derive.py"
    src.write_text("x = 1\n")
    before = cache_key([src])
    assert cache_key([src]) == before
    src.write_text("x = 2\n")
    assert cache_key([src]) != before


def test_a_plant_from_a_warm_cache_imports_no_sympy(tmp_path):
    code = ("import sys\nfrom motionid.plants import SegmentParameters, StandingPlant\n"
            "pl = StandingPlant(SegmentParameters.from_winter(1.79, 70.56))\n"
            "print(float(pl.energy([0.1, 0.2, 0.3, 0.4])), 'sympy' in sys.modules)")
    env = {**os.environ, "MOTIONID_CACHE_DIR": str(tmp_path)}
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env=env, timeout=300, check=True).stdout.split() for _ in range(2)]
    assert runs[0][1] == "True" and runs[1][1] == "False"  # derived once, then read
    assert runs[0][0] == runs[1][0]
