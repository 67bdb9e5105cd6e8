"""Every estimator parameter key: meaning, unit, default, range, and whether it may change
at run time. The node declares its ROS parameters from this table, the params files
(config/adhesion_estimator.yaml, a recording's rig.yaml, tune/analyze outputs) use these
names, and :meth:`EstimatorConfig.from_params` reads them — one list, no drift between them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from wheel_rail_adhesion.physics.effects import EFFECTS


@dataclass(frozen=True)
class ConfigKey:
    """One parameter key. ``runtime``: may be set while the node runs (tuning keys);
    ``provenance``: where the default came from (the data or source it was chosen on)."""

    name: str
    default: Any
    unit: str
    description: str
    minimum: float | None = None
    maximum: float | None = None
    runtime: bool = False
    provenance: str = ""


RIG_KEY_DESCRIPTIONS: tuple[ConfigKey, ...] = (
    ConfigKey("wheel_radius", 0.46, "m", "declared rolling radius R", 0.05, 2.0),
    ConfigKey("wheel_inertia", 220.0, "kg m^2", "polar inertia J of the braked wheelset", 1.0, 1e4),
    ConfigKey("normal_load", 63765.0, "N", "normal force Q per wheel-rail contact", 100.0, 1e6),
    ConfigKey("contacts_per_axle", 2, "-", "contacts n sharing the brake torque", 1, 8),
    ConfigKey(
        "contact_semi_axis_a",
        0.0065,
        "m",
        "Hertz semi-axis a, rolling (a/b within Kalker's table, 0.1-10)",
        1e-4,
        0.05,
    ),
    ConfigKey(
        "contact_semi_axis_b",
        0.0055,
        "m",
        "Hertz semi-axis b, lateral (a/b within Kalker's table, 0.1-10)",
        1e-4,
        0.05,
    ),
    ConfigKey("axles", ["wheelset_1"], "-", "wheelset names as in JointState name[]"),
)
"""The rig keys (docs/bag-format.md); read-only in the node."""

ESTIMATOR_KEYS: tuple[ConfigKey, ...] = (
    ConfigKey(
        "friction_law",
        "polach_exponential",
        "-",
        "friction law inside Polach's model, or 'auto' for the bank",
    ),
    ConfigKey("publish_rate", 50.0, "Hz", "rate of measurements and estimates", 1.0, 200.0),
    ConfigKey("derivative_window", 0.04, "s", "window of the wheel-acceleration fit", 0.01, 0.5),
    ConfigKey("min_vehicle_speed", 1.0, "m/s", "no estimate below this speed", 0.1, 50.0),
    ConfigKey("stale_timeout", 0.3, "s", "inputs older than this are stale", 0.01, 10.0),
    ConfigKey("alignment_delay", 0.15, "s", "wait for a late channel before holding", 0.0, 1.0),
    ConfigKey(
        "slip_area_ratio",
        0.0,
        "-",
        "k_S/k_A; <= 0 estimates k_S separately",
        -1.0,
        1.0,
        provenance="on Polach's published sets (k_S = 0.4 k_A dry, 0.33 wet; "
        "simulated sweep_dry_120, sweep_wet_200, sweep_no_effect) the tie k_S = k_A missed "
        "the limit by 8-13 % with coverage 25-34 %; k_S estimated: 0.04-0.3 %, coverage 100 %; "
        "bundled recordings dry/wet/dry-to-wet 0.29/0.20/0.57 % (tie: 0.35/0.26/2.45 %)",
    ),
    ConfigKey(
        "other_axles",
        ["none"],
        "-",
        "wheelset names on the input topics that other estimator nodes own: skipped, not "
        "refused (one node per group of axles, each on a core; [none]: every name is ours)",
    ),
    ConfigKey("shear_modulus", 8.1e10, "Pa", "shear modulus G of wheel and rail", 1e9, 1e12),
    ConfigKey("poisson_ratio", 0.25, "-", "Poisson's ratio of wheel and rail", 0.0, 0.5),
    ConfigKey(
        "wheel_speed_noise", 0.01, "rad/s", "std of the wheel-speed noise", 1e-6, 10.0, runtime=True
    ),
    ConfigKey(
        "vehicle_speed_noise",
        0.003,
        "m/s",
        "std of the vehicle-speed noise",
        1e-6,
        10.0,
        runtime=True,
    ),
    ConfigKey(
        "brake_torque_noise", 100.0, "N m", "std of the brake-torque noise", 1e-3, 1e5, runtime=True
    ),
    ConfigKey(
        "model_noise",
        0.004,
        "-",
        "std of what the creep curve cannot represent",
        1e-5,
        0.2,
        runtime=True,
    ),
    ConfigKey(
        "parameter_drift",
        0.02,
        "1/sqrt(s)",
        "random walk of the law parameters",
        0.0,
        10.0,
        runtime=True,
    ),
    ConfigKey(
        "prior_spread",
        1.0,
        "-",
        "prior std of the unbounded law parameters",
        0.01,
        10.0,
        runtime=True,
    ),
    ConfigKey(
        "gate_probability",
        0.999,
        "-",
        "chi-square probability of the outlier gate",
        0.51,
        0.999999,
        runtime=True,
    ),
    ConfigKey(
        "change_detection_count",
        3,
        "-",
        "outliers in a row that mean a new surface",
        1,
        100,
        runtime=True,
    ),
    ConfigKey("max_vehicle_speed", 120.0, "m/s", "plausibility: fastest the rig runs", 1.0, 1000.0),
    ConfigKey(
        "max_vehicle_acceleration",
        10.0,
        "m/s^2",
        "plausibility: largest |dV/dt| of the vehicle speed (braking or driving)",
        0.1,
        1000.0,
    ),
    ConfigKey(
        "min_brake_torque",
        -1.0e5,
        "N m",
        "plausibility: lowest brake torque (negative: traction) the actuator gives",
        -1.0e7,
        0.0,
    ),
    ConfigKey(
        "max_brake_torque",
        1.0e5,
        "N m",
        "plausibility: highest brake torque the actuator gives",
        1.0,
        1.0e7,
    ),
    ConfigKey(
        "max_brake_torque_rate",
        1.0e6,
        "N m/s",
        "plausibility: fastest slew of the brake torque (the simulated actuator: 6e4)",
        1.0e3,
        1.0e9,
    ),
    ConfigKey(
        "max_stamp_lead",
        1.0,
        "s",
        "plausibility: how far a stamp may lead the newest stamp (data clock)",
        0.05,
        60.0,
    ),
    ConfigKey(
        "radius_calibration",
        True,
        "-",
        "learn the rolling-radius error while the wheelset rolls freely (WSP diameter "
        "compensation, EN 15595) and correct creepage and adhesion with it",
        provenance="radius errors of -1.6 and +-3 mm on simulated sweeps "
        "(sweep_dry_120 with creepage_offset) bent the limit by 30-120 % uncorrected",
    ),
    ConfigKey(
        "radius_calibration_bound",
        0.03,
        "-",
        "largest |R_true/R - 1| the radius calibration applies",
        0.0,
        0.2,
        provenance="+-3 % of the radius (+-14 mm at R = 0.46 m); the "
        "simulated radius errors tested are +-3 mm (+-0.65 %)",
    ),
    ConfigKey(
        "effect",
        "none",
        "-",
        "effect added to the model ('none' or a name of effects.EFFECTS; from analyze)",
    ),
    ConfigKey(
        "effects",
        ["none"],
        "-",
        "effects added to the model, in the order analyze added them ([none]: none)",
    ),
    *(
        ConfigKey(p.name, p.default, p.unit, f"{effect.name}: {p.description}", p.lower, p.upper)
        for effect in EFFECTS.values()
        for p in (*effect.parameters, *effect.fixed)
    ),
)
"""The estimator keys; ``runtime`` ones are tuning parameters the node lets you set live."""

ALL_KEYS: tuple[ConfigKey, ...] = RIG_KEY_DESCRIPTIONS + ESTIMATOR_KEYS


def invalid_values(values: Mapping[str, Any], keys: Sequence[ConfigKey] = ALL_KEYS) -> list[str]:
    """Why the values of ``keys`` in ``values`` are unacceptable, one reason per key (keys
    not in ``values`` are skipped): the one range check of the node and the replay."""
    return [
        reason
        for key in keys
        if key.name in values and (reason := check_value(key, values[key.name])) is not None
    ]


def type_problem(key: ConfigKey, value: Any) -> str | None:
    """Why ``value`` has the wrong type for ``key`` (the type of its default, as the node
    declares it), or None. As ROS 2 types a parameter: a bool is no number, a float no
    integer (``2.5`` and ``2.0`` alike); an integer is taken for a float key (the node
    converts it before declaring)."""
    kind = type(key.default)
    if kind is bool:
        ok = isinstance(value, bool)
    elif kind is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif kind is float:
        ok = isinstance(value, int | float) and not isinstance(value, bool)
    elif kind is str:
        ok = isinstance(value, str)
    elif kind is list:
        ok = isinstance(value, list | tuple) and all(isinstance(v, str) for v in value)
    else:
        ok = True
    if ok:
        return None
    wanted = _TYPE_NAMES.get(kind, kind.__name__)
    return f"{key.name} must be {wanted} [{key.unit}], got {value!r}"


_TYPE_NAMES = {
    bool: "true or false",
    int: "an integer",
    float: "a number",
    str: "a string",
    list: "a list of strings",
}


def check_value(key: ConfigKey, value: Any) -> str | None:
    """Why ``value`` is not acceptable for ``key`` (type, then range), or None when it is."""
    if (problem := type_problem(key, value)) is not None:
        return problem
    if key.minimum is None and key.maximum is None:
        return None
    number = float(value)
    if number != number:  # NaN
        return f"{key.name} must not be NaN"
    if key.minimum is not None and number < key.minimum:
        return f"{key.name} = {value} below its minimum {key.minimum} [{key.unit}]"
    if key.maximum is not None and number > key.maximum:
        return f"{key.name} = {value} above its maximum {key.maximum} [{key.unit}]"
    return None
