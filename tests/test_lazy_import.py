"""``import motionid`` and the command's parser load only what they need; the public names are
imported on first use and are the objects their modules define."""

import importlib
import json
import subprocess
import sys

import pytest

import motionid

HEAVY = ("casadi", "scipy", "sympy", "pandas", "matplotlib", "dask")


def _loaded_after(code: str) -> dict[str, bool]:
    """Which of the heavy libraries a fresh interpreter has imported after running ``code``."""
    probe = f"{code}\nimport json, sys\nprint(json.dumps({{m: m in sys.modules for m in {HEAVY!r}}}))"
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          timeout=120, check=True)
    return json.loads(done.stdout.splitlines()[-1])


def test_import_motionid_loads_no_heavy_library():
    assert _loaded_after("import motionid") == dict.fromkeys(HEAVY, False)


def test_the_parser_and_help_load_no_heavy_library_nor_numpy():
    loaded = _loaded_after("from motionid.cli.parser import build_parser\nbuild_parser()\n"
                           "import sys\nassert 'numpy' not in sys.modules, 'numpy'")
    assert loaded == dict.fromkeys(HEAVY, False)


def test_a_public_name_loads_its_module_on_first_use():
    loaded = _loaded_after("import motionid\nmotionid.PD")
    assert loaded["casadi"] and not loaded["pandas"] and not loaded["matplotlib"]


@pytest.mark.parametrize("name", sorted(set(motionid.__all__) - {"MotionIdError", "MotionIdWarning"}))
def test_every_public_name_is_the_object_its_module_defines(name):
    source = importlib.import_module(motionid._LAZY[name])
    assert getattr(motionid, name) is getattr(source, name)
    assert name in dir(motionid)


def test_identify_stays_the_function_after_its_module_is_imported():
    """The submodule ``motionid.identify`` shares the function's name; importing it (as
    ``motionid.demo`` does) must not replace the function on the package."""
    code = ("import motionid.identify as m\nfrom motionid.demo import run_demo\nimport motionid\n"
            "assert callable(motionid.identify) and motionid.identify.__name__ == 'identify'\n"
            "assert motionid.identify is sys.modules['motionid.identify'].identify")
    _loaded_after("import sys\n" + code)


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        motionid.no_such_name  # noqa: B018


def test_the_command_lines_law_names_are_the_registry_keys():
    from motionid.cli.options import STANDING_LAWS
    from motionid.controllers import CONTROLLERS

    assert sorted(STANDING_LAWS) == sorted(CONTROLLERS)
