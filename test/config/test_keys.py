"""The parameter key table: one range check for the node, the replay, analyze and tune."""

from __future__ import annotations

import math

from wheel_rail_adhesion.config.keys import (
    ALL_KEYS,
    ESTIMATOR_KEYS,
    RIG_KEY_DESCRIPTIONS,
    check_value,
    invalid_values,
)

KEYS = {key.name: key for key in ALL_KEYS}


def test_every_default_is_in_its_own_range() -> None:
    assert invalid_values({key.name: key.default for key in ALL_KEYS}) == []


def test_key_names_are_unique_and_cover_rig_and_estimator() -> None:
    names = [key.name for key in ALL_KEYS]
    assert len(names) == len(set(names))
    assert len(ALL_KEYS) == len(RIG_KEY_DESCRIPTIONS) + len(ESTIMATOR_KEYS)


def test_invalid_values_names_every_bad_key_and_skips_absent_ones() -> None:
    reasons = invalid_values(
        {
            "wheel_radius": 5.0,
            "model_noise": -1.0,
            "publish_rate": 50.0,
            "gate_probability": math.nan,
            "not_a_key": 1e9,
        }
    )
    assert reasons == [
        "wheel_radius = 5.0 above its maximum 2.0 [m]",
        "model_noise = -1.0 below its minimum 1e-05 [-]",
        "gate_probability must not be NaN",
    ]


def test_check_value_needs_a_number_where_a_range_is_set() -> None:
    assert "must be a number" in check_value(KEYS["normal_load"], "heavy")
    assert check_value(KEYS["friction_law"], "anything") is None  # no range: the law checks
    assert check_value(KEYS["contacts_per_axle"], 8) is None
    assert "above its maximum" in check_value(KEYS["contacts_per_axle"], 9)
