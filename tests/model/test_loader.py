"""Robot files: every shipped robot loads, random robots survive a TOML round trip, and
every kind of bad input is rejected with one line ``file: field: problem``."""

from __future__ import annotations

import copy
import glob
import math
from pathlib import Path

import numpy as np
import pydantic
import pytest
from hypothesis import HealthCheck, given

from planner.errors import InputError
from planner.model.loader import ROBOTS_DIR, load_robot, robot_from_dict

from conftest import examples, planar3_r5_cases, robot_cases

SHIPPED = sorted(glob.glob(str(Path(__file__).resolve().parents[2] / "environments" / "robots" / "*.toml")))


# ---------------------------------------------------------------------------------------
# a tiny TOML writer for the robot-file subset (tables, arrays of tables, numbers, strings)


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(float(v))
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(type(v))


def _table(d: dict, prefix: str, out: list[str]) -> None:
    subs = []
    for k, v in d.items():
        if isinstance(v, dict):
            subs.append((k, v, False))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            subs.append((k, v, True))
        else:
            out.append(f"{k} = {_value(v)}")
    for k, v, is_array in subs:
        name = f"{prefix}.{k}" if prefix else k
        if is_array:
            for item in v:
                out.append(f"\n[[{name}]]")
                _table(item, name, out)
        else:
            out.append(f"\n[{name}]")
            _table(v, name, out)


def to_toml(d: dict) -> str:
    out: list[str] = []
    _table(d, "", out)
    return "\n".join(out) + "\n"


def assert_same_robot(a, b):
    """Field-by-field equality (``a == b`` raises, see test_robot_equality)."""
    assert (a.name, a.gravity, a.n, a.m, a.p) == (b.name, b.gravity, b.n, b.m, b.p)
    assert a.platform.model == b.platform.model and a.platform.mass == b.platform.mass
    for f in a.arrays._fields:
        np.testing.assert_array_equal(getattr(a.arrays, f), getattr(b.arrays, f))
    for x, y in zip(a.bases + a.cables, b.bases + b.cables):
        for k, v in vars(x).items():
            np.testing.assert_array_equal(v, vars(y)[k])
    assert a.constraint_labels == b.constraint_labels


# ---------------------------------------------------------------------------------------
# shipped robots


def test_there_are_shipped_robots():
    names = {Path(p).stem for p in SHIPPED}
    assert {"mopick", "planar_2base_4cable"} <= names


@pytest.mark.parametrize("path", SHIPPED, ids=[Path(p).stem for p in SHIPPED])
def test_shipped_robot_loads(path):
    robot = load_robot(path)
    # shipped files are named the same on every machine (no absolute paths in messages or records)
    assert robot.name and robot.source == f"environments/robots/{Path(path).name}"
    assert robot.m >= robot.n and robot.p >= 1
    assert robot.arrays.t_min.shape == (robot.m,)
    assert np.all(robot.arrays.t_min <= robot.arrays.t_max)
    # by name, without the path
    again = load_robot(Path(path).stem)
    assert_same_robot(again, robot)
    assert again.source == robot.source and (ROBOTS_DIR / Path(path).name).is_file()


def test_mopick_fields():
    r = load_robot("mopick")
    assert (r.n, r.m, r.p, r.r) == (3, 4, 4, 1)
    assert r.platform.model.name == "point3" and r.platform.mass == 1.0
    assert all(b.mass == 5.0 and b.radius == 0.25 and b.mobility == "diff-drive" for b in r.bases)
    np.testing.assert_allclose(r.arrays.t_max, 15.0)
    np.testing.assert_allclose(r.arrays.exit_local[:, 2], 1.2)
    assert [c.name for c in r.cables] == ["c1", "c2", "c3", "c4"]  # default names
    assert all(c.drum_radius == 0.1 for c in r.cables)  # from [defaults.cable]


def test_robot_equality():
    """Robots compare and hash by value (the fields hold numpy arrays; the generated
    dataclass __eq__ once raised 'truth value of an array is ambiguous')."""
    a = load_robot("mopick")
    b = load_robot("mopick")
    assert a == b and hash(a) == hash(b)
    assert a != load_robot("planar_2base_4cable")
    assert len({a, b}) == 1


def test_robot_arrays_are_read_only():
    r = load_robot("planar_2base_4cable")
    with pytest.raises(ValueError):
        r.bases[0].contacts[0, 0] = 1.0
    with pytest.raises(ValueError):
        r.cables[0].exit[0] = 1.0


# ---------------------------------------------------------------------------------------
# random robots through a file


@examples(25, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(case=robot_cases() | planar3_r5_cases())
def test_random_robot_toml_round_trip(case, tmp_path):
    path = tmp_path / "random_robot.toml"
    path.write_text(to_toml(case.spec), encoding="utf-8")
    robot = load_robot(path)
    assert_same_robot(robot, case.robot)
    assert robot.source == str(path)


# ---------------------------------------------------------------------------------------
# bad input


def valid_robot() -> dict:
    base = {"mass": 20.0, "com": [0.0, 0.0, 0.3],
            "contacts": [[-0.3, -0.25], [0.3, -0.25], [0.3, 0.25], [-0.3, 0.25]],
            "friction": 0.6, "radius": 0.4, "height": 1.0, "mobility": "holonomic",
            "speed": 0.5, "yaw_rate": 1.0}
    return {
        "name": "test-robot",
        "gravity": 9.81,
        "platform": {"model": "point3", "mass": 2.0},
        "defaults": {"cable": {"tension": [0.0, 100.0], "speed": 1.0, "length": [0.1, 8.0]}},
        "bases": [dict(copy.deepcopy(base), name=n) for n in ("A", "B", "C")],
        "cables": [{"name": "ca", "base": "A", "exit": [0.0, 0.0, 2.0]},
                   {"name": "cb", "base": "B", "exit": [0.0, 0.0, 2.0]},
                   {"name": "cc", "base": "C", "exit": [0.0, 0.0, 2.0]},
                   {"name": "cd", "base": "C", "exit": [0.1, 0.0, 1.5]}],
    }


def test_valid_robot_loads(tmp_path):
    path = tmp_path / "ok.toml"
    path.write_text(to_toml(valid_robot()))
    robot = load_robot(path)
    assert (robot.n, robot.m, robot.p) == (3, 4, 3)


def _set(d: dict, path: str, value):
    """Set d[path] for a dotted path with [i] indices; value DELETE removes the key."""
    parts = path.replace("[", ".").replace("]", "").split(".")
    node = d
    for p in parts[:-1]:
        node = node[int(p)] if p.isdigit() else node[p]
    last = parts[-1]
    if value is DELETE:
        del node[last]
    elif last.isdigit():
        node[int(last)] = value
    else:
        node[last] = value


DELETE = object()

# (id, mutations, field that must be named, words the problem must contain)
BAD = [
    ("missing-field", [("bases[0].mass", DELETE)], "bases[0]", ["mass", "missing"]),
    ("missing-platform", [("platform", DELETE)], "platform", ["missing"]),
    ("wrong-type", [("bases[1].mass", "heavy")], "bases[1]", ["mass", "number", "heavy"]),
    ("wrong-type-list", [("cables[0].exit", 2.0)], "cables[0]", ["exit"]),
    ("negative-mass", [("bases[2].mass", -5.0)], "bases[2]", ["mass", "greater than 0"]),
    ("negative-platform-mass", [("platform.mass", -1.0)], "platform.mass", ["greater than 0"]),
    ("nan-mass", [("bases[0].mass", math.nan)], "bases[0]", ["mass", "finite"]),
    ("min-tension-above-max", [("cables[1].tension", [50.0, 10.0])], "cables[1].tension",
     ["minimum tension", "exceeds"]),
    ("negative-min-tension", [("cables[2].tension", [-1.0, 10.0])], "cables[2].tension", ["negative"]),
    ("negative-default-tension", [("defaults.cable.tension", [-1.0, 10.0])], "defaults.cable.tension",
     ["negative"]),
    ("infinite-tension", [("cables[0].tension", [0.0, math.inf])], "cables[0].tension", ["finite"]),
    ("non-convex-contacts", [("bases[1].contacts", [[-0.3, -0.3], [0.3, -0.3], [0.05, 0.0], [0.3, 0.3], [-0.3, 0.3]])],
     "bases[1]", ["contacts", "convex"]),
    ("clockwise-contacts", [("bases[0].contacts", [[-0.3, 0.25], [0.3, 0.25], [0.3, -0.25], [-0.3, -0.25]])],
     "bases[0]", ["contacts", "clockwise"]),
    ("two-contacts", [("bases[2].contacts", [[-0.3, 0.0], [0.3, 0.0]])], "bases[2]", ["contacts", "three"]),
    ("collinear-contacts", [("bases[2].contacts", [[-0.3, 0.0], [0.0, 0.0], [0.3, 0.0]])], "bases[2]",
     ["contacts", "convex"]),
    ("repeated-contacts", [("bases[2].contacts", [[-0.3, 0.0], [0.3, 0.0], [0.3, 0.0], [0.0, 0.3]])], "bases[2]",
     ["contacts", "repeated"]),
    ("star-contacts", [("bases[0].contacts", [[np.cos(a) * 0.3, np.sin(a) * 0.3] for a in np.arange(5) * 4 * np.pi / 5])],
     "bases[0]", ["contacts"]),
    ("unknown-base-in-cable", [("cables[3].base", "Z")], "cables[3].base", ["unknown base", "'Z'"]),
    ("duplicate-base-name", [("bases[2].name", "A")], "bases[2].name", ["duplicate base", "'A'"]),
    ("duplicate-cable-name", [("cables[3].name", "ca")], "cables[3].name", ["duplicate cable", "'ca'"]),
    ("duplicate-default-cable-name", [("cables[0].name", "c2"), ("cables[1].name", DELETE)],
     "cables[1].name", ["duplicate cable", "'c2'"]),
    ("base-name-with-space", [("bases[0].name", "A 1")], "bases[0].name", ["'A 1'", "' '", "letters, digits"]),
    ("base-name-with-comma", [("bases[2].name", "C,D")], "bases[2].name", ["','", "letters, digits"]),
    ("cable-name-with-colon", [("cables[1].name", "c: 2")], "cables[1].name", ["':'", "letters, digits"]),
    ("cable-name-with-quote", [("cables[0].name", "c'1 #x")], "cables[0].name", ["\"'\"", "'#'"]),
    ("cable-name-with-hyphen", [("cables[2].name", "c-3")], "cables[2].name", ["'-'", "ROS joint names"]),
    ("unknown-field", [("bases[0].colour", "red")], "bases[0]", ["colour", "unknown field"]),
    ("unknown-top-level-field", [("gravty", 9.81)], "gravty", ["unknown field"]),
    ("unknown-cable-field", [("cables[1].tensoin", [0.0, 1.0])], "cables[1]", ["tensoin", "unknown field"]),
    ("too-few-cables", [("cables", [{"base": "A", "exit": [0.0, 0.0, 2.0]},
                                    {"base": "B", "exit": [0.0, 0.0, 2.0]}])],
     "cables", ["2 cables", "point3", "at least 3"]),
    ("com-outside-contacts", [("bases[1].com", [0.5, 0.0, 0.3])], "bases[1]", ["com", "outside", "contact polygon"]),
    ("unknown-platform-model", [("platform.model", "point4")], "platform.model", ["point4"]),
    ("both-shapes", [("bases[0].footprint", [[-0.4, -0.4], [0.4, -0.4], [0.4, 0.4], [-0.4, 0.4]])],
     "bases[0]", ["exactly one", "radius", "footprint"]),
    ("diff-drive-without-wheels", [("bases[0].mobility", "diff-drive")], "bases[0]", ["wheel_radius"]),
    ("mobile-without-speed", [("bases[0].speed", DELETE)], "bases[0]", ["speed", "required"]),
    ("negative-friction", [("bases[0].friction", -0.1)], "bases[0]", ["friction"]),
    ("nan-friction", [("bases[0].friction", math.nan)], "bases[0]", ["friction"]),
    ("bad-length", [("cables[0].length", [5.0, 1.0])], "cables[0].length", ["min < max"]),
    ("no-tension", [("defaults.cable.tension", DELETE)], "cables[0].tension", ["missing"]),
    ("non-psd-inertia", [("platform.inertia", [1.0, -1.0, 1.0])], "platform.inertia", ["positive semi-definite"]),
    ("no-bases", [("bases", []), ("cables", [])], "bases", ["at least 1"]),
    ("negative-gravity", [("gravity", -9.81)], "gravity", ["greater than 0"]),
]


@pytest.mark.parametrize("mutations,field,words", [pytest.param(m, f, w, id=i) for i, m, f, w in BAD])
def test_bad_robot_file(tmp_path, mutations, field, words):
    raw = valid_robot()
    for path, value in mutations:
        _set(raw, path, value)
    file = tmp_path / "bad_robot.toml"
    file.write_text(to_toml(raw), encoding="utf-8")
    with pytest.raises(InputError) as exc:
        load_robot(file)
    err = exc.value
    msg = str(err)
    assert type(err) is InputError
    assert not isinstance(err, pydantic.ValidationError)
    # no chained pydantic/numpy traceback
    assert err.__cause__ is None and (err.__context__ is None or err.__suppress_context__)
    assert "\n" not in msg and "pydantic" not in msg.lower() and "Traceback" not in msg
    assert msg.startswith(f"{file}: "), msg
    assert err.source == str(file)
    assert field in err.field, (err.field, msg)
    for word in words:
        assert word in msg, (word, msg)
    # the same through robot_from_dict with a name for the source
    with pytest.raises(InputError) as exc2:
        robot_from_dict(raw, source="memory.toml")
    assert str(exc2.value) == msg.replace(str(file), "memory.toml")


def test_field_path_names_the_base(tmp_path):
    raw = valid_robot()
    raw["bases"][1]["mass"] = -1.0
    with pytest.raises(InputError) as exc:
        robot_from_dict(raw, source="robot.toml")
    assert str(exc.value).startswith("robot.toml: bases[1] ('B').mass: ")


def test_invalid_toml_syntax(tmp_path):
    file = tmp_path / "broken.toml"
    file.write_text('name = "x"\n[platform\nmodel = "point3"\n')
    with pytest.raises(InputError) as exc:
        load_robot(file)
    msg = str(exc.value)
    assert type(exc.value) is InputError
    assert msg.startswith(f"{file}: ") and "invalid TOML" in msg and "line 2" in msg
    assert exc.value.__cause__ is None


def test_missing_file(tmp_path):
    file = tmp_path / "nowhere" / "robot.toml"
    with pytest.raises(InputError) as exc:
        load_robot(file)
    assert str(exc.value).startswith(f"{file}: file not found")
    assert type(exc.value) is InputError and "\n" not in str(exc.value)
    with pytest.raises(InputError, match="^no_such_robot: file not found"):
        load_robot("no_such_robot")


def test_unreadable_path_is_input_error(tmp_path):
    with pytest.raises(InputError) as exc:
        load_robot(tmp_path)  # a directory
    assert str(tmp_path) in str(exc.value)


def test_robot_from_dict_default_source():
    raw = valid_robot()
    raw["bases"][0]["mass"] = 0.0
    with pytest.raises(InputError) as exc:
        robot_from_dict(raw)
    assert str(exc.value).startswith("<memory>: bases[0]")


def test_infinite_friction_disables_sliding():
    raw = valid_robot()
    raw["bases"][0]["friction"] = math.inf
    robot = robot_from_dict(raw)
    assert not any(lbl.startswith("sliding:A:") for lbl in robot.constraint_labels)
    assert any(lbl.startswith("sliding:B:") for lbl in robot.constraint_labels)
    assert "lift_off:A" in robot.constraint_labels


@pytest.mark.parametrize("path,value", [("bases[0].mass", True), ("platform.mass", "2.0"),
                                        ("cables[0].exit", ["0", "0", "2"])],
                         ids=["bool-mass", "string-mass", "string-exit"])
def test_booleans_and_strings_are_not_numbers(path, value):
    """A TOML boolean or a quoted number where a number belongs is an error (pydantic's lax
    mode once converted mass = true to 1.0 kg)."""
    raw = valid_robot()
    _set(raw, path, value)
    with pytest.raises(InputError, match=r"bad\.toml: .*(mass|exit)"):
        robot_from_dict(raw, source="bad.toml")


def test_inertia_errors_name_the_field():
    raw = valid_robot()
    raw["platform"]["inertia"] = [[1.0, 0.0], [0.0, 1.0]]
    with pytest.raises(InputError, match=r"^robot\.toml: platform\.inertia"):
        robot_from_dict(raw, source="robot.toml")


def test_inertia_nan_entry_is_reported():
    """The NaN entry of a 3 x 3 inertia is named (the first error of the union's 3-number
    branch, 'inertia[0]: Input should be a valid number', was once reported)."""
    raw = valid_robot()
    raw["platform"]["inertia"] = [[1.0, 0.0, 0.0], [0.0, math.nan, 0.0], [0.0, 0.0, 1.0]]
    with pytest.raises(InputError, match=r"^robot\.toml: platform\.inertia.*finite") as exc:
        robot_from_dict(raw, source="robot.toml")
    assert "[1][1]" in str(exc.value)
