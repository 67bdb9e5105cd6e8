"""The demonstrated adhesion: a lower bound of the peak that one glitch cannot raise, held
along the falling branch, aged with the vehicle speed, restarted beyond a band of speed and
where the rails no longer transmit it."""

from __future__ import annotations

import math

import pytest

from wheel_rail_adhesion.estimation.demonstrated import (
    SPEED_BAND,
    SPEED_SENSITIVITY,
    DemonstratedAdhesion,
)
from wheel_rail_adhesion.estimation.measurement import AdhesionMeasurement

SIGMA_MU = 1e-3


def measurement(t: float, s: float, mu: float, speed: float = 33.3) -> AdhesionMeasurement:
    return AdhesionMeasurement(t, "a1", speed, s, 2.5e-9, mu, SIGMA_MU**2)


def test_demonstrated_adhesion_is_a_lower_bound_one_glitch_cannot_raise() -> None:
    d = DemonstratedAdhesion()
    for i, mu in enumerate([0.30, 0.31, 0.32, 0.50, 0.32, 0.31]):  # 0.50: one glitch
        d.add(measurement(0.02 * i, 0.01, mu))
    assert d.value == pytest.approx(0.32 - 2 * SIGMA_MU)  # min of 3 in a row, less 2 sigma
    assert d.sigma == pytest.approx(SIGMA_MU)


def test_demonstrated_adhesion_restarts_at_another_speed_and_when_not_transmitted() -> None:
    d = DemonstratedAdhesion()
    for i in range(5):
        d.add(measurement(0.02 * i, 0.02, 0.40))
    held = d.value
    for i in range(5):  # further down the falling branch: the bound holds
        d.add(measurement(0.2 + 0.02 * i, 0.10, 0.30))
    assert d.value == held
    for i in range(5):  # back at s = 0.02 and 10 % short of it: no longer transmitted
        d.add(measurement(0.4 + 0.02 * i, 0.02, 0.36))
    assert d.value == pytest.approx(0.36 - 2 * SIGMA_MU)
    bound = d.value
    assert d.speed_spread() == 0.0
    d.add(measurement(1.0, 0.02, 0.30, speed=33.3 * 1.1))  # 10 % faster: held, with a spread
    assert d.value == bound
    assert d.speed_spread() == pytest.approx(SPEED_SENSITIVITY * math.log(1.1))
    d.add(measurement(1.02, 0.02, 0.30, speed=33.3 * (1.0 + SPEED_BAND) * 1.01))  # beyond
    assert d.value == 0.0  # the band: starts again
