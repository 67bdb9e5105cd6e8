"""configuration_values: the replay's and analyze's one validation, as the node's (issue 17):
types, ranges and integers, each refusal naming key and file in one line."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import BAGS

from wheel_rail_adhesion.config.keys import ALL_KEYS
from wheel_rail_adhesion.config.loading import configuration_values, load_configuration

RECORDING = BAGS / "rig_dry_120kmh"


def params_with(tmp_path: Path, line: str) -> Path:
    path = tmp_path / "params.yaml"
    path.write_text((RECORDING / "rig.yaml").read_text().rstrip() + f"\n    {line}\n")
    return path


@pytest.mark.parametrize(
    ("line", "reason"),
    [
        ("change_detection_count: 2.5", "change_detection_count must be an integer"),
        ("change_detection_count: 3.0", "change_detection_count must be an integer"),
        ("stale_timeout: true", "stale_timeout must be a number [s], got True"),
        ("reliable_inputs_typo: 1", None),  # unknown keys are the node's warning, not here
        ("friction_law: 3", "friction_law must be a string"),
        ("stale_timeout: 11.0", "stale_timeout = 11.0 above its maximum 10.0"),
    ],
)
def test_wrong_types_and_ranges_are_refused_naming_key_and_file(
    tmp_path: Path, line: str, reason: str | None
) -> None:
    path = params_with(tmp_path, line)
    if reason is None:
        configuration_values(RECORDING, path, None)
        return
    with pytest.raises(ValueError) as info:
        configuration_values(RECORDING, path, None)
    message = str(info.value)
    assert reason in message and str(path) in message and "\n" not in message


def test_an_integer_for_a_float_key_is_taken(tmp_path: Path) -> None:
    values = configuration_values(RECORDING, params_with(tmp_path, "stale_timeout: 1"), None)
    assert values["stale_timeout"] == 1


def test_every_documented_value_makes_an_estimator(tmp_path: Path) -> None:
    from wheel_rail_adhesion.estimation.estimator import AdhesionEstimator

    failures = []
    for key in ALL_KEYS:
        if key.minimum is None or key.maximum is None:
            continue
        for end in (key.minimum, key.maximum):
            value = type(key.default)(end)
            lines = [f"{key.name}: {value!r}"]
            if key.name.startswith("contact_semi_axis_"):  # a/b stays in Kalker's table
                lines = [f"contact_semi_axis_a: {value!r}", f"contact_semi_axis_b: {value!r}"]
            path = params_with(tmp_path, "\n    ".join(lines))
            try:
                AdhesionEstimator(*load_configuration(RECORDING, path, None))
            except Exception as err:  # every failure listed, not just the first
                failures.append(f"{key.name} = {value!r}: {type(err).__name__}: {err}")
    assert failures == []
