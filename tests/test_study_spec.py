"""The study file: globs, labels, problems; every mistake is a clear MotionIdError."""

from pathlib import Path

import pytest

from motionid.bundled import bundled_recording
from motionid.errors import MotionIdError
from motionid.io import write_csv
from motionid.study import load_study, parse_study
from motionid.study.plan import plan_study, start_tasks

DATA = Path(__file__).resolve().parents[1] / "motionid" / "data" / "wang2020_p5_t3"


@pytest.fixture(scope="module")
def csv_folder(tmp_path_factory):
    """Two 12 s CSV recordings named like P5T1.csv, P5T2.csv."""
    folder = tmp_path_factory.mktemp("recs")
    rec = bundled_recording()
    for trial, t0 in ((1, 170.0), (2, 190.0)):
        write_csv(rec.window(t0, t0 + 12.0), folder / f"P5T{trial}.csv")
    return folder


def study(**over):
    data = {"output": "out", "starts": 2,
            "recordings": [{"path": str(DATA), "mass": 70.56, "height": 1.79, "window": [170, 180]}],
            "controllers": [{"name": "pd"}]}
    data.update(over)
    return data


def test_globs_and_pattern_give_one_labelled_recording_per_file(csv_folder):
    spec = parse_study(study(recordings=[{
        "path": "P*T*.csv", "pattern": r"P(?P<participant>\d+)T(?P<trial>\d+)", "id": "s",
        "mass": 70.56, "height": 1.79}], controllers=[{"name": "pd"}, {"name": "fpd", "episodes": [1, 2]}]),
        base=csv_folder)
    assert [(r.id, r.participant, r.trial) for r in spec.recordings] == [
        ("s-P5T1", "5", "1"), ("s-P5T2", "5", "2")]
    problems = plan_study(spec)
    # 2 recordings x (pd e1, fpd e1, fpd e2) = 6 problems; ids readable and unique
    assert [p.id for p in problems[:3]] == ["s-P5T1__pd__e1", "s-P5T1__fpd__e1", "s-P5T1__fpd__e2"]
    assert len({p.key for p in problems}) == 6
    tasks = start_tasks(spec, problems[0])
    assert [t.start for t in tasks] == [0, 1] and all(t.seed == 0 for t in tasks)


def test_toml_and_yaml_files_describe_the_same_study(tmp_path):
    (tmp_path / "s.toml").write_text(
        f'output = "o"\nstarts = 3\nseed = 7\n[solver]\nmax_iter = 50\n'
        f'[[recordings]]\npath = "{DATA}"\nmass = 70.56\nheight = 1.79\nwindow = [170, 180]\n'
        '[[controllers]]\nname = "pd"\nbounds = {kp_ankle = [0, 3000]}\n')
    (tmp_path / "s.yml").write_text(
        f"output: o\nstarts: 3\nseed: 7\nsolver: {{max_iter: 50}}\nrecordings:\n"
        f"  - {{path: '{DATA}', mass: 70.56, height: 1.79, window: [170, 180]}}\n"
        "controllers:\n  - {name: pd, bounds: {kp_ankle: [0, 3000]}}\n")
    a, b = (plan_study(load_study(tmp_path / f)) for f in ("s.toml", "s.yml"))
    assert [p.key for p in a] == [p.key for p in b]
    assert a[0].problem.upper[0] == 3000.0 and a[0].starts == 3
    assert load_study(tmp_path / "s.toml").output == tmp_path / "o"


def test_changing_what_determines_the_answer_changes_the_problem_key(tmp_path):
    key = plan_study(parse_study(study(), tmp_path))[0].key
    assert plan_study(parse_study(study(solver={"max_iter": 10}), tmp_path))[0].key != key
    assert plan_study(parse_study(study(nodes_per_second=40), tmp_path))[0].key != key
    assert plan_study(parse_study(study(starts=5), tmp_path))[0].key == key  # more starts: same problem


@pytest.mark.parametrize("change, message", [
    ({"recordings": [{"path": "nowhere/*.csv", "mass": 70, "height": 1.7}]}, "matches no file"),
    ({"recordings": [{"path": str(DATA), "windw": [1, 2]}]}, "unknown key(s) 'windw'"),
    ({"recordings": [{"path": str(DATA), "window": [180, 170]}]}, "must be before its end"),
    ({"recordings": [{"path": str(DATA), "mass": 70}]}, "give both `mass`"),
    ({"controllers": [{"name": "pid"}]}, "unknown controller 'pid'"),
    ({"controllers": [{"name": "pd", "bounds": {"kp": [0, 1]}}]}, "has no parameter 'kp'"),
    ({"controllers": [{"class": "motionid.nothing:X"}]}, "cannot be imported"),
    ({"starts": 0}, "starts: expected int>=1, got 0"),
    ({"executor": {"kind": "dask"}}, "needs scheduler"),
    ({"solver": {"max_iter": -1}}, "max_iter must be a positive integer"),
])
def test_mistakes_in_the_study_file_name_the_entry_and_value(tmp_path, change, message):
    with pytest.raises(MotionIdError, match=None) as err:
        parse_study(study(**change), tmp_path, where="study file s.toml")
    assert message in str(err.value)
    assert "study file s.toml" in str(err.value)


def test_a_window_outside_the_recording_is_reported_when_planning(tmp_path):
    spec = parse_study(study(recordings=[{"path": str(DATA), "id": "p5", "mass": 70.56,
                                          "height": 1.79, "window": [300, 400]}]), tmp_path)
    with pytest.raises(MotionIdError, match="recording 'p5'.*outside the recording"):
        plan_study(spec)


def test_bad_files_are_reported(tmp_path):
    with pytest.raises(MotionIdError, match="does not exist"):
        load_study(tmp_path / "missing.toml")
    (tmp_path / "s.toml").write_text("output = \n")
    with pytest.raises(MotionIdError, match="not valid TOML"):
        load_study(tmp_path / "s.toml")
    (tmp_path / "s.json").write_text("{}")
    with pytest.raises(MotionIdError, match="expected a .toml"):
        load_study(tmp_path / "s.json")


def test_a_network_in_a_study_is_warned_about_by_its_place_in_the_spec(tmp_path):
    from motionid.errors import MotionIdWarning

    # the suite turns MotionIdWarning into an error
    with pytest.raises(MotionIdWarning, match=r"controllers\[1\]: nn's random starts .* "
                                               r"--start-from FPD.json"):
        parse_study(study(controllers=[{"name": "pd"}, {"name": "nn"}]), tmp_path)
