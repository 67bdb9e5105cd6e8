"""MeasurementBuilder: (s, mu) from the wheelset balance over a window, spikes, statuses."""

from __future__ import annotations

import numpy as np
import pytest

from wheel_rail_adhesion.estimation.alignment import AlignedSample
from wheel_rail_adhesion.estimation.measurement import (
    AdhesionMeasurement,
    MeasurementBuilder,
    MeasurementStatus,
    SensorNoise,
)
from wheel_rail_adhesion.physics.wheelset import Wheelset, creepage

WHEELSET = Wheelset(
    wheel_radius=0.46, wheel_inertia=220.0, normal_load=63765.0, contacts_per_axle=2
)


def braking(mu: float, s: float, speed: float, t: np.ndarray) -> list[AlignedSample]:
    """Samples of a wheelset decelerating with the vehicle at constant creepage s."""
    decel = 0.5  # vehicle deceleration [m/s^2]
    v = speed - decel * t
    omega = v * (1.0 - s) / WHEELSET.wheel_radius
    acc = -decel * (1.0 - s) / WHEELSET.wheel_radius
    tb = mu * WHEELSET.torque_per_adhesion - WHEELSET.wheel_inertia * acc
    return [
        AlignedSample(float(ti), "a1", float(w), float(vi), float(tb))
        for ti, w, vi in zip(t, omega, v, strict=True)
    ]


def measurements(builder: MeasurementBuilder, samples: list[AlignedSample]) -> list:
    return [m for m in (builder.add(a) for a in samples) if m is not None]


def test_balance_gives_the_adhesion_and_creepage() -> None:
    builder = MeasurementBuilder("a1", WHEELSET, publish_rate=50.0)
    out = measurements(builder, braking(0.25, 0.01, 30.0, np.arange(0, 0.5, 0.005)))
    ms = [m for m in out if isinstance(m, AdhesionMeasurement)]
    assert len(ms) >= 20  # 50 Hz over 0.5 s
    for m in ms:
        assert m.adhesion == pytest.approx(0.25, abs=1e-9)
        assert m.creepage == pytest.approx(0.01, abs=1e-9)
    assert np.diff([m.stamp for m in ms[1:]]) == pytest.approx(0.02, abs=0.006)
    assert isinstance(out[0], MeasurementStatus) and out[0].reason == "gap"  # window filling


def test_variances_match_the_scatter_of_noisy_measurements() -> None:
    noise = SensorNoise(wheel_speed=0.01, vehicle_speed=0.003, brake_torque=100.0)
    rng = np.random.default_rng(3)
    clean = braking(0.2, 0.005, 40.0, np.arange(0, 20.0, 0.005))
    noisy = [
        AlignedSample(
            a.stamp,
            a.axle,
            a.wheel_speed + rng.normal(0, 0.01),
            a.vehicle_speed + rng.normal(0, 0.003),
            a.brake_torque + rng.normal(0, 100.0),
        )
        for a in clean
    ]
    ms = [
        m
        for m in measurements(MeasurementBuilder("a1", WHEELSET, noise=noise), noisy)
        if isinstance(m, AdhesionMeasurement)
    ]
    mu = np.array([m.adhesion for m in ms])
    predicted = np.sqrt(np.median([m.adhesion_var for m in ms]))
    assert np.std(mu) == pytest.approx(predicted, rel=0.25)


def test_wheel_speed_spike_is_rejected() -> None:
    samples = braking(0.25, 0.01, 30.0, np.arange(0, 0.3, 0.005))
    samples[30] = AlignedSample(
        samples[30].stamp,
        "a1",
        samples[30].wheel_speed + 20.0,
        samples[30].vehicle_speed,
        samples[30].brake_torque,
    )
    builder = MeasurementBuilder("a1", WHEELSET)
    ms = [m for m in measurements(builder, samples) if isinstance(m, AdhesionMeasurement)]
    assert builder.rejected_spikes == 1
    assert all(m.adhesion == pytest.approx(0.25, abs=1e-6) for m in ms)


def test_standstill_and_stale_give_a_status_not_a_measurement() -> None:
    slow = braking(0.1, 0.01, 0.5, np.arange(0, 0.1, 0.005))
    out = measurements(MeasurementBuilder("a1", WHEELSET, min_vehicle_speed=1.0), slow)
    assert len(out) > 2 and all(
        isinstance(m, MeasurementStatus) and m.reason == "standstill" for m in out[1:]
    )
    moving = braking(0.1, 0.01, 30, np.arange(0, 0.1, 0.005))
    stale = [
        AlignedSample(
            a.stamp, a.axle, a.wheel_speed, a.vehicle_speed, a.brake_torque, ("brake_torque",)
        )
        for a in moving
    ]
    out = measurements(MeasurementBuilder("a1", WHEELSET), stale)
    assert out and all(m.reason == "stale" and m.channels == ("brake_torque",) for m in out)
    assert not any(isinstance(m, AdhesionMeasurement) for m in out)


def test_traction_is_negative_creepage_and_adhesion() -> None:
    ms = [
        m
        for m in measurements(
            MeasurementBuilder("a1", WHEELSET), braking(-0.2, -0.01, 30.0, np.arange(0, 0.2, 0.005))
        )
        if isinstance(m, AdhesionMeasurement)
    ]
    assert ms and all(m.creepage < 0 and m.adhesion < 0 for m in ms)


def test_creepage_definition() -> None:
    assert creepage(30.0, 30.0 * 0.98 / 0.46, 0.46) == pytest.approx(0.02)
    assert WHEELSET.wheel_acceleration(WHEELSET.adhesion(1000.0, -2.0), 1000.0) == (
        pytest.approx(-2.0)
    )
