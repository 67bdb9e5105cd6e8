"""The delay search: a channel stamped late is found by its lag relative to the others."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from wheel_rail_adhesion.analysis.delays import (
    EffectCorrection,
    Remeasurement,
    roughness,
    search_delays,
)
from wheel_rail_adhesion.estimation.samples import BRAKE_TORQUE, VEHICLE_SPEED, WHEEL_SPEED, Sample
from wheel_rail_adhesion.sim.scenarios import BUNDLED_RIG as RIG

AXLE = RIG.axles[0]
SPEED = 33.3  # m/s


def cleaned(tt: np.ndarray) -> np.ndarray:
    """A friction scale [-] that rises while the creepage is high and falls back as it
    drops (a layer cleaned by the sliding and returning)."""
    return 1.0 + 0.2 * np.sin(np.pi * (tt - 1.0) / 4.0) ** 2  # highest a second past s_max


def synthetic(
    wheel_lag: float, torque_lag: float, scale: Callable[[np.ndarray], np.ndarray] | None = None
) -> list[Sample]:
    """Braking through a creepage cycle 0 -> 0.04 -> 0 every 4 s on mu(s) = 0.3 (1 -
    exp(-s/0.004)), times ``scale(t)`` if given; each channel stamped its lag late (stamp t
    shows the value of t - lag)."""
    t = np.arange(0.0, 12.0, 0.005)

    def state(tt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = 0.02 * (1.0 - np.cos(2.0 * np.pi * tt / 4.0))
        mu = 0.3 * (1.0 - np.exp(-s / 0.004)) * (1.0 if scale is None else scale(tt))
        return s, mu

    def omega(tt: np.ndarray) -> np.ndarray:
        return SPEED * (1.0 - state(tt)[0]) / RIG.wheel_radius

    def torque(tt: np.ndarray) -> np.ndarray:
        acc = (omega(tt + 1e-4) - omega(tt - 1e-4)) / 2e-4
        n_q_r = RIG.contacts_per_axle * RIG.normal_load * RIG.wheel_radius
        return n_q_r * state(tt)[1] - RIG.wheel_inertia * acc

    rng = np.random.default_rng(1)
    samples = [
        Sample(x, WHEEL_SPEED, AXLE, float(v)) for x, v in zip(t, omega(t - wheel_lag), strict=True)
    ]
    samples += [Sample(x, VEHICLE_SPEED, None, SPEED) for x in t[::2]]
    samples += [
        Sample(x, BRAKE_TORQUE, AXLE, float(v + rng.normal(0.0, 20.0)))
        for x, v in zip(t, torque(t - torque_lag), strict=True)
    ]
    return sorted(samples, key=lambda s: s.stamp)


@pytest.mark.parametrize(("wheel", "torque"), [(0.0, 0.04), (0.02, 0.0), (0.0, -0.03)])
def test_the_lag_between_wheel_and_torque_is_found_within_5_ms(wheel: float, torque: float) -> None:
    # at a constant vehicle speed the wheel-speed lag shows only against the torque: the
    # lag between those two is what these data identify
    remeasure = Remeasurement(synthetic(wheel, torque), RIG, AXLE, derivative_window=0.04)
    t = np.arange(1.0, 11.0, 0.02)
    found = search_delays(remeasure, t, min_creepage=3e-4)
    assert found.delays["vehicle_speed_delay"] == 0.0  # pinned
    lag = found.brake_torque_delay - found.wheel_speed_delay
    assert abs(lag - (torque - wheel)) <= 0.005
    assert found.roughness < 0.1 * found.roughness_at_zero


def test_no_lag_no_delay() -> None:
    remeasure = Remeasurement(synthetic(0.0, 0.0), RIG, AXLE, derivative_window=0.04)
    found = search_delays(remeasure, np.arange(1.0, 11.0, 0.02), min_creepage=3e-4)
    assert abs(found.brake_torque_delay - found.wheel_speed_delay) <= 0.005
    assert found.roughness > 0.5 * found.roughness_at_zero  # nothing to gain


def test_an_effect_taken_off_the_pairs_is_no_delay() -> None:
    """Friction that moves with time opens branches as a lag does: left in the pairs, a
    delay is fitted to it; with the model's effect taken off, none is."""
    remeasure = Remeasurement(synthetic(0.0, 0.0, cleaned), RIG, AXLE, derivative_window=0.04)
    t = np.arange(1.0, 11.0, 0.02)
    raw = search_delays(remeasure, t, min_creepage=3e-4)
    assert abs(raw.brake_torque_delay - raw.wheel_speed_delay) > 0.01
    correction = EffectCorrection(t, np.zeros(t.size), cleaned(t))
    found = search_delays(remeasure, t, min_creepage=3e-4, correction=correction)
    assert abs(found.brake_torque_delay - found.wheel_speed_delay) <= 0.005


def test_roughness_is_the_noise_floor_on_one_curve_and_grows_with_a_loop() -> None:
    s = np.linspace(0.0, 0.02, 200)
    one = roughness(np.concatenate([s, s]), np.concatenate([s, s]))
    loop = roughness(np.concatenate([s, s]), np.concatenate([s, s + 0.01]))
    assert one < 1e-8 < loop
