"""Effects: the offline series and the online steps follow the same equations."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from wheel_rail_adhesion.physics.effects import EFFECT_KEYS, EFFECTS, Drivers

T = np.arange(0.0, 10.0, 0.02)
DRIVERS = Drivers(
    t=T,
    vehicle_speed=30.0 + 0.5 * T,
    creepage=np.where(T > 2.0, 0.05, 0.001),
    adhesion=np.where(T > 2.0, 0.25, 0.1),
    normal_load=60e3,
)
PARAMS = {
    "thermal": {
        "thermal_sensitivity": 2e-6,
        "thermal_time_constant": 0.5,
        "thermal_onset_power": 1000.0,
    },
    "cleaning": {"cleaning_gain": 0.5, "cleaning_energy": 2e5, "recontamination_time": 5.0},
    "creepage_offset": {"creepage_offset": -0.004},
    "speed_dependence": {"friction_speed_coefficient": 0.01, "friction_reference_speed": 30.0},
}


@pytest.mark.parametrize("name", sorted(PARAMS))
def test_online_steps_reproduce_the_offline_series(name: str) -> None:
    effect, p = EFFECTS[name], PARAMS[name]
    shift, scale = effect.series(p, DRIVERS)
    state = effect.initial_state(p)
    last = T[0]
    for i, t in enumerate(T):
        power = float(DRIVERS.frictional_power[i])
        state, s_i, m_i = effect.step(
            p, state, t - last, power=power, speed=float(DRIVERS.vehicle_speed[i])
        )
        last = t
        assert s_i == pytest.approx(shift[i]) and m_i == pytest.approx(scale[i], rel=1e-9)


def test_physics_directions() -> None:
    steady = replace(DRIVERS, vehicle_speed=np.full(len(T), 30.0))
    _, thermal = EFFECTS["thermal"].series(PARAMS["thermal"], steady)
    assert thermal[-1] < thermal[0] == pytest.approx(1.0, abs=1e-3)  # heating lowers f
    # steady state after 16 time constants at constant power: 1 - beta * P
    assert thermal[-1] == pytest.approx(1 - 2e-6 * (steady.frictional_power[-1] - 1000.0), rel=1e-6)
    p = PARAMS["cleaning"] | {"cleaning_energy": 2e4}  # fast: steady within the record
    _, cleaning = EFFECTS["cleaning"].series(p, steady)
    assert cleaning[-1] > cleaning[0]  # sliding cleans: friction recovers
    power = steady.frictional_power[-1]
    h_eq = (1 / p["recontamination_time"]) / (
        power / p["cleaning_energy"] + 1 / p["recontamination_time"]
    )
    assert cleaning[-1] == pytest.approx(1 + 0.5 * (1 - h_eq), rel=1e-3)
    _, speed = EFFECTS["speed_dependence"].series(PARAMS["speed_dependence"], DRIVERS)
    assert speed[0] == pytest.approx(1.0) and speed[-1] < 1.0  # wet friction falls with V
    shift, _ = EFFECTS["creepage_offset"].series(PARAMS["creepage_offset"], DRIVERS)
    assert np.all(shift == -0.004)


def test_every_effect_parameter_is_a_params_key() -> None:
    names = {p.name for e in EFFECTS.values() for p in e.parameters}
    assert names <= EFFECT_KEYS
    assert set(EFFECTS) == {
        "thermal",
        "cleaning",
        "creepage_offset",
        "sensor_delay",
        "speed_dependence",
    }


def test_online_speed_dependence_needs_its_reference_speed() -> None:
    from wheel_rail_adhesion.estimation.estimator import EstimatorConfig

    with pytest.raises(ValueError, match="needs friction_reference_speed"):
        EstimatorConfig(
            effect="speed_dependence", effect_parameters={"friction_speed_coefficient": 0.01}
        )
    effect = EFFECTS["speed_dependence"]
    p = PARAMS["speed_dependence"]
    _, _, at_reference = effect.step(p, 0.0, 0.01, power=0.0, speed=30.0)
    _, _, faster = effect.step(p, 0.0, 0.01, power=0.0, speed=40.0)
    assert at_reference == 1.0 and faster == pytest.approx(math.exp(-0.1))


def test_only_the_sensor_delay_leaves_the_prediction_alone() -> None:
    assert {n for n, e in EFFECTS.items() if not e.changes_prediction} == {"sensor_delay"}
    assert EFFECTS["speed_dependence"].keys == (
        "friction_speed_coefficient",
        "friction_reference_speed",
    )


def test_several_effects_read_from_params_and_the_older_single_form() -> None:
    from wheel_rail_adhesion.estimation.estimator import EstimatorConfig

    both = PARAMS["cleaning"] | PARAMS["creepage_offset"]
    config = EstimatorConfig.from_params({"effects": ["cleaning", "creepage_offset"]} | both)
    assert config.effects == ("cleaning", "creepage_offset") and config.effect == "cleaning"
    assert dict(config.effect_parameters) == both
    again = EstimatorConfig.from_params(config.to_params())
    assert again.effects == config.effects
    old = EstimatorConfig.from_params({"effect": "sensor_delay", "wheel_speed_delay": 0.015})
    assert old.channel_delays["wheel_speed"] == 0.015 and old.effects == ("sensor_delay",)
    assert EstimatorConfig.from_params({"effects": ["none"]}).effects == ()


def test_the_online_filter_steps_every_effect_shifts_add_scales_multiply() -> None:
    from wheel_rail_adhesion.estimation.estimator import EstimatorConfig, _Axle
    from wheel_rail_adhesion.estimation.measurement import AdhesionMeasurement
    from wheel_rail_adhesion.sim.scenarios import BUNDLED_RIG

    names = ("speed_dependence", "creepage_offset")
    params = PARAMS["speed_dependence"] | PARAMS["creepage_offset"]
    axle = _Axle(
        "wheelset_1", BUNDLED_RIG, EstimatorConfig(effects=names, effect_parameters=params)
    )
    m = AdhesionMeasurement(0.0, "wheelset_1", 40.0, 0.01, 1e-8, 0.2, 1e-6)
    shifted, shift, scale = axle._apply_effect(m)
    assert shift == pytest.approx(-0.004) and shifted.creepage == pytest.approx(0.006)
    assert scale == pytest.approx(math.exp(-0.01 * (40.0 - 30.0)))
