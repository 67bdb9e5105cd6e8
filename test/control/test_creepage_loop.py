"""The creepage loop: sign conventions, the PI law's limits and anti-windup."""

from __future__ import annotations

import pytest

from wheel_rail_adhesion.control.creepage_loop import (
    BRAKING,
    MOTORING,
    CreepageLoop,
    LoopParameters,
)

R, J = 0.46, 220.0


def _loop(mode: str, **kwargs: float) -> CreepageLoop:
    return CreepageLoop(LoopParameters(**kwargs), mode=mode, declared_radius=R, wheel_inertia=J)


def test_creepage_magnitude_is_positive_in_the_loops_direction() -> None:
    speed = 30.0
    braking, motoring = _loop(BRAKING), _loop(MOTORING)
    assert braking.creepage_magnitude(speed * 0.99 / R, speed) == pytest.approx(0.01)
    assert motoring.creepage_magnitude(speed * 1.01 / R, speed) == pytest.approx(0.01)
    assert braking.creepage_magnitude(speed * 1.01 / R, speed) == pytest.approx(-0.01)


def test_slip_speed_is_regulated_below_min_speed() -> None:
    loop = _loop(BRAKING, min_speed=1.0)
    # 0.5 m/s with 0.01 m/s slip: creepage 0.02, but the loop sees 0.01 m/s over 1 m/s
    assert loop.creepage_magnitude((0.5 - 0.01) / R, 0.5) == pytest.approx(0.01)


def test_braking_applies_positive_torque_motoring_negative() -> None:
    speed = 30.0
    braking, motoring = _loop(BRAKING), _loop(MOTORING)
    assert braking.update(wheel_speed=speed / R, vehicle_speed=speed, target=0.01) > 0.0
    assert motoring.update(wheel_speed=speed / R, vehicle_speed=speed, target=0.01) < 0.0


def test_apply_rate_limit_and_clamp() -> None:
    p = LoopParameters(torque_rate_limit=50e3, torque_max=10e3)
    loop = CreepageLoop(p, mode=BRAKING, declared_radius=R, wheel_inertia=J)
    step = p.torque_rate_limit / p.sample_rate
    first = loop.update(wheel_speed=30.0 / R, vehicle_speed=30.0, target=0.05)
    assert first == pytest.approx(step)
    for _ in range(200):
        torque = loop.update(wheel_speed=30.0 / R, vehicle_speed=30.0, target=0.05)
    assert torque == pytest.approx(p.torque_max)


def test_release_is_faster_than_apply_and_integral_is_back_calculated() -> None:
    p = LoopParameters()
    loop = CreepageLoop(p, mode=BRAKING, declared_radius=R, wheel_inertia=J)
    for _ in range(400):  # wind up against a wheel that does not slip
        loop.update(wheel_speed=30.0 / R, vehicle_speed=30.0, target=0.05)
    assert loop.magnitude == pytest.approx(p.torque_max)
    held = loop.magnitude
    # the wheel slides (creepage 0.2 > target): the demand falls at the release rate
    after = loop.update(wheel_speed=30.0 * 0.8 / R, vehicle_speed=30.0, target=0.05)
    assert held - after == pytest.approx(p.release_rate_limit / p.sample_rate)
    # anti-windup (back-calculation): integral = demand - K_p * error, not a wound-up sum
    k_p = J * 30.0 * p.crossover / R
    assert loop.integral == pytest.approx(after - k_p * (0.05 - 0.2))


def test_integral_does_not_wind_up_at_the_clamp() -> None:
    p = LoopParameters()
    loop = CreepageLoop(p, mode=BRAKING, declared_radius=R, wheel_inertia=J)
    for _ in range(2000):
        loop.update(wheel_speed=30.0 / R, vehicle_speed=30.0, target=0.05)
    k_p = J * 30.0 * p.crossover / R
    assert loop.integral == pytest.approx(p.torque_max - k_p * 0.05)


def test_rejects_unknown_mode_and_bad_parameters() -> None:
    with pytest.raises(ValueError, match="mode"):
        CreepageLoop(LoopParameters(), mode="coasting", declared_radius=R, wheel_inertia=J)
    with pytest.raises(ValueError, match="crossover"):
        LoopParameters(crossover=0.0)
