"""Tests of the rig parameter sheet: reading ROS 2 params files and validating rig keys."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

from wheel_rail_adhesion.config.rig_sheet import (
    RIG_KEYS,
    ParamsFileError,
    RigParameters,
    load_params_file,
    params_file_text,
)

REPO = Path(__file__).resolve().parents[2]
BUNDLED_RIG_FILES = sorted((REPO / "bags").glob("*/rig.yaml"))

RIG = {
    "wheel_radius": 0.46,
    "wheel_inertia": 220.0,
    "normal_load": 63765.0,
    "contacts_per_axle": 2,
    "contact_semi_axis_a": 0.0065,
    "contact_semi_axis_b": 0.0055,
    "axles": ["wheelset_1"],
}


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("rig_file", BUNDLED_RIG_FILES, ids=lambda p: p.parent.name)
def test_bundled_rig_files_load(rig_file: Path) -> None:
    rig = RigParameters.from_file(rig_file)
    assert rig == RigParameters.from_params(RIG)
    assert rig.axles == ("wheelset_1",)
    assert isinstance(rig.contacts_per_axle, int)


def test_three_bundled_rig_files_exist() -> None:
    assert len(BUNDLED_RIG_FILES) == 3


def test_config_file_holds_the_rig_keys() -> None:
    params = load_params_file(REPO / "config" / "adhesion_estimator.yaml")
    rig = RigParameters.from_params(params)  # estimator keys are ignored
    assert rig.wheel_radius > 0.0
    assert set(RIG_KEYS) <= set(params)


def test_from_params_ignores_unknown_keys() -> None:
    rig = RigParameters.from_params({**RIG, "friction_law": "auto", "publish_rate": 50.0})
    assert rig.normal_load == 63765.0


def test_from_params_converts_types() -> None:
    rig = RigParameters.from_params({**RIG, "wheel_inertia": 220, "contacts_per_axle": 2.0})
    assert rig.wheel_inertia == 220.0 and isinstance(rig.wheel_inertia, float)
    assert rig.contacts_per_axle == 2 and isinstance(rig.contacts_per_axle, int)
    assert RigParameters.from_params({**RIG, "axles": "front"}).axles == ("front",)


def test_to_params_round_trips() -> None:
    rig = RigParameters.from_params({**RIG, "axles": ["a1", "a2"]})
    params = rig.to_params()
    assert params["axles"] == ["a1", "a2"]
    assert RigParameters.from_params(params) == rig


def test_rig_parameters_are_frozen() -> None:
    rig = RigParameters.from_params(RIG)
    with pytest.raises(dataclasses.FrozenInstanceError):
        rig.wheel_radius = 0.5  # type: ignore[misc]


@pytest.mark.parametrize("key", RIG_KEYS)
def test_missing_rig_key_is_named(key: str) -> None:
    params = {k: v for k, v in RIG.items() if k != key}
    with pytest.raises(ValueError, match=f"missing key.*{key}"):
        RigParameters.from_params(params)


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("wheel_radius", 0.0),
        ("wheel_radius", -0.46),
        ("wheel_radius", math.nan),
        ("wheel_inertia", math.inf),
        ("normal_load", "63765"),
        ("normal_load", True),
        ("contact_semi_axis_a", None),
        ("contact_semi_axis_b", -1e-3),
        ("contacts_per_axle", 0),
        ("contacts_per_axle", 1.5),
        ("contacts_per_axle", "2"),
        ("axles", []),
        ("axles", ["wheelset_1", "wheelset_1"]),
        ("axles", ["ok", ""]),
        ("axles", [1]),
        ("axles", 3),
    ],
)
def test_bad_value_is_rejected_naming_the_key(key: str, value: object) -> None:
    with pytest.raises(ValueError, match=key):
        RigParameters.from_params({**RIG, key: value})


def test_direct_construction_is_validated() -> None:
    with pytest.raises(ValueError, match="axles"):
        RigParameters(0.46, 220.0, 63765.0, 2, 0.0065, 0.0055, ())
    with pytest.raises(ValueError, match="wheel_radius"):
        RigParameters(-1.0, 220.0, 63765.0, 2, 0.0065, 0.0055, ("a",))


def test_from_params_needs_a_mapping() -> None:
    with pytest.raises(ValueError, match="mapping"):
        RigParameters.from_params([("wheel_radius", 0.46)])  # type: ignore[arg-type]


def test_load_node_section(tmp_path: Path) -> None:
    path = write(
        tmp_path / "p.yaml",
        "adhesion_estimator:\n  ros__parameters:\n    wheel_radius: 0.5\n    axles: [a, b]\n"
        "other_node:\n  ros__parameters:\n    wheel_radius: 9.0\n",
    )
    assert load_params_file(path) == {"wheel_radius": 0.5, "axles": ["a", "b"]}
    assert load_params_file(path, node_name="other_node") == {"wheel_radius": 9.0}


def test_load_wildcard_and_node_section_node_wins(tmp_path: Path) -> None:
    path = write(
        tmp_path / "p.yaml",
        "/**:\n  ros__parameters:\n    use_sim_time: true\n    wheel_radius: 1.0\n"
        "/adhesion_estimator:\n  ros__parameters:\n    wheel_radius: 0.46\n",
    )
    assert load_params_file(path) == {"use_sim_time": True, "wheel_radius": 0.46}


def test_load_wildcard_only(tmp_path: Path) -> None:
    path = write(tmp_path / "p.yaml", "/**:\n  ros__parameters:\n    wheel_radius: 0.46\n")
    assert load_params_file(path, node_name="anything") == {"wheel_radius": 0.46}


def test_load_plain_mapping(tmp_path: Path) -> None:
    path = write(tmp_path / "p.yaml", "wheel_radius: 0.46\nlimits:\n  max: 2\n")
    assert load_params_file(path) == {"wheel_radius": 0.46, "limits.max": 2}


def test_nested_parameters_become_dotted_names(tmp_path: Path) -> None:
    path = write(
        tmp_path / "p.yaml",
        "adhesion_estimator:\n  ros__parameters:\n    law:\n      name: polach\n      b: 0.6\n",
    )
    assert load_params_file(path) == {"law.name": "polach", "law.b": 0.6}


def test_empty_ros_parameters_section(tmp_path: Path) -> None:
    path = write(tmp_path / "p.yaml", "adhesion_estimator:\n  ros__parameters:\n")
    assert load_params_file(path) == {}


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ParamsFileError, match=r"not found.*nope\.yaml"):
        load_params_file(tmp_path / "nope.yaml")


def test_bad_yaml(tmp_path: Path) -> None:
    path = write(tmp_path / "bad.yaml", "adhesion_estimator: [unclosed\n")
    with pytest.raises(ParamsFileError, match="not valid YAML") as info:
        load_params_file(path)
    assert "\n" not in str(info.value)


def test_binary_file(tmp_path: Path) -> None:
    path = tmp_path / "bin.yaml"
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(ParamsFileError, match="cannot read"):
        load_params_file(path)


def test_empty_file(tmp_path: Path) -> None:
    with pytest.raises(ParamsFileError, match="empty"):
        load_params_file(write(tmp_path / "e.yaml", "# nothing\n"))


def test_not_a_mapping(tmp_path: Path) -> None:
    with pytest.raises(ParamsFileError, match="mapping"):
        load_params_file(write(tmp_path / "l.yaml", "- 1\n- 2\n"))


def test_missing_node_section_lists_what_was_found(tmp_path: Path) -> None:
    path = write(tmp_path / "p.yaml", "some_other_node:\n  ros__parameters:\n    x: 1\n")
    with pytest.raises(ParamsFileError, match="no section for node 'adhesion_estimator'") as info:
        load_params_file(path)
    assert "some_other_node" in str(info.value)


def test_ros_parameters_must_be_a_mapping(tmp_path: Path) -> None:
    path = write(tmp_path / "p.yaml", "adhesion_estimator:\n  ros__parameters: [1, 2]\n")
    with pytest.raises(ParamsFileError, match="must be a mapping"):
        load_params_file(path)


def test_params_file_error_is_a_value_error() -> None:
    assert issubclass(ParamsFileError, ValueError)


def test_from_file_names_the_file_on_bad_values(tmp_path: Path) -> None:
    path = write(
        tmp_path / "rig.yaml",
        "adhesion_estimator:\n  ros__parameters:\n    wheel_radius: 0.46\n",
    )
    with pytest.raises(ValueError, match=r"rig\.yaml.*missing key"):
        RigParameters.from_file(path)


def test_exponent_numbers_read_as_ros_reads_them(tmp_path: Path) -> None:
    # YAML 1.1 (PyYAML) would read these as strings; ROS 2 reads them as doubles.
    path = write(
        tmp_path / "p.yaml",
        "adhesion_estimator:\n  ros__parameters:\n"
        "    normal_load: 6.3765e4\n    shear_modulus: 8.1e10\n    wheel_inertia: 22E1\n"
        "    name: e10\n    count: 3\n",
    )
    params = load_params_file(path)
    assert params["normal_load"] == 63765.0
    assert params["shear_modulus"] == 8.1e10
    assert params["wheel_inertia"] == 220.0
    assert params["name"] == "e10"
    assert params["count"] == 3 and isinstance(params["count"], int)


def test_params_file_text_reads_back(tmp_path: Path) -> None:
    import numpy as np

    values = RIG | {
        "axles": ("wheelset_1", "wheelset_2"),
        "model_noise": np.float64(0.004),
        "change_detection_count": np.int64(3),
        "shear_modulus": 8.1e10,
        "effect": "none",
        "reliable_inputs": True,
    }
    path = write(tmp_path / "p.yaml", params_file_text(values, comments=["a sheet", "", "x"]))
    text = path.read_text()
    assert text.startswith("# a sheet\n#\n# x\nadhesion_estimator:\n  ros__parameters:\n")
    assert "axles: [wheelset_1, wheelset_2]" in text
    back = load_params_file(path)
    assert back == values | {"axles": ["wheelset_1", "wheelset_2"]}
    assert type(back["model_noise"]) is float and type(back["change_detection_count"]) is int


def test_params_file_text_refuses_what_ros_cannot_hold() -> None:
    with pytest.raises(TypeError, match="cannot write parameter value"):
        params_file_text({"x": {"nested": 1}})


def test_a_params_file_alias_bomb_is_refused_at_once(tmp_path: Path) -> None:
    lines = ["    a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"    a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 10)]
    path = tmp_path / "bomb.yaml"
    path.write_text("adhesion_estimator:\n  ros__parameters:\n" + "\n".join(lines) + "\n")
    with pytest.raises(ParamsFileError, match=r"uses a YAML alias \(line 4\)"):
        load_params_file(path)


def test_a_params_file_nested_20000_deep_is_refused_in_one_line(tmp_path: Path) -> None:
    path = tmp_path / "deep.yaml"
    path.write_text("a: " + "[" * 20000 + "]" * 20000 + "\n")
    with pytest.raises(ParamsFileError, match="nests deeper than 32 levels") as info:
        load_params_file(path)
    assert "\n" not in str(info.value)


def test_a_params_file_over_one_megabyte_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_text("a: [" + "1, " * 400_000 + "1]\n")
    with pytest.raises(ParamsFileError, match="larger than 1048576 bytes"):
        load_params_file(path)
