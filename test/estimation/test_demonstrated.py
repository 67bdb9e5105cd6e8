"""The demonstrated adhesion: a lower bound of the peak that one glitch cannot raise, held
along the falling branch, aged with the vehicle speed and the heating of the contact,
restarted beyond a band of speed and where the rails no longer transmit it."""

from __future__ import annotations

import math

import pytest

from wheel_rail_adhesion.estimation.demonstrated import (
    HEAT_TIME_CONSTANT,
    SPEED_BAND,
    SPEED_SENSITIVITY,
    DemonstratedAdhesion,
)
from wheel_rail_adhesion.estimation.measurement import AdhesionMeasurement

SIGMA_MU = 1e-3
LOAD = 63765.0  # Q per contact [N] (the bundled rig's)


def measurement(t: float, s: float, mu: float, speed: float = 33.3) -> AdhesionMeasurement:
    return AdhesionMeasurement(t, "a1", speed, s, 2.5e-9, mu, SIGMA_MU**2)


def test_demonstrated_adhesion_is_a_lower_bound_one_glitch_cannot_raise() -> None:
    d = DemonstratedAdhesion(LOAD)
    for i, mu in enumerate([0.30, 0.31, 0.32, 0.50, 0.32, 0.31]):  # 0.50: one glitch
        d.add(measurement(0.02 * i, 0.01, mu))
    assert d.value == pytest.approx(0.32 - 2 * SIGMA_MU)  # min of 3 in a row, less 2 sigma
    assert d.sigma == pytest.approx(SIGMA_MU)


def test_demonstrated_adhesion_restarts_at_another_speed_and_when_not_transmitted() -> None:
    d = DemonstratedAdhesion(LOAD)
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


def test_the_rising_branch_below_the_bound_does_not_restart_it() -> None:
    """A slip controller backing off below the bound's creepage sees the rising branch
    transmit less by its slope; only a shortfall from the bound's creepage on restarts
    (around a bracketed peak, below it too: the next test)."""
    d = DemonstratedAdhesion(LOAD)
    for i in range(5):
        d.add(measurement(0.02 * i, 0.0035, 0.17))
    held = d.value
    for i in range(10):  # down to s = 0.0028 (within the revisit band), 20 % lower
        d.add(measurement(0.2 + 0.02 * i, 0.0035 - 0.00007 * i, 0.17 - 0.0035 * i))
    assert d.value == held
    for i in range(5):  # back at the bound's creepage, 10 % short: no longer transmitted
        d.add(measurement(0.5 + 0.02 * i, 0.0035, 0.153))
    assert d.value == pytest.approx(0.153 - 2 * SIGMA_MU)


def test_below_a_bracketed_peak_a_shortfall_restarts_the_bound() -> None:
    """Around a bracketed peak the curve is flat within the revisit band: a revisit 10 %
    short below the peak's creepage means the rails no longer transmit it."""
    d = DemonstratedAdhesion(LOAD)
    for i, (s, mu) in enumerate([(0.01, 0.30)] * 3 + [(0.02, 0.40)] * 5 + [(0.04, 0.35)] * 3):
        d.add(measurement(0.02 * i, s, mu))  # up to the peak and past it: bracketed
    assert d.bracketed
    for i in range(5):  # back below the peak's creepage (within the band), 10 % short
        d.add(measurement(0.5 + 0.02 * i, 0.018, 0.36))
    assert d.value == pytest.approx(0.36 - 2 * SIGMA_MU)


def _held(d: DemonstratedAdhesion, s: float, mu: float, t0: float, duration: float) -> None:
    """``d`` fed mu at creepage s every 5 ms for ``duration`` s from ``t0``."""
    for i in range(round(duration / 0.005)):
        d.add(measurement(t0 + 0.005 * i, s, mu))


def test_the_heat_state_lags_the_frictional_power_and_cools_once_the_wheel_rolls() -> None:
    """Sliding at s = 0.2 with mu = 0.25 at 33.3 m/s puts P = mu Q s V = 106 kW into the
    contact: the heat state reaches 1 - 1/e of it one time constant later, and once the
    wheel rolls (s = 1e-5) it falls by 1/e per time constant."""
    d = DemonstratedAdhesion(LOAD)
    power = 0.25 * LOAD * 0.2 * 33.3
    _held(d, 0.2, 0.25, 0.0, HEAT_TIME_CONSTANT + 0.005)
    assert d.heat == pytest.approx((1.0 - math.exp(-1.0)) * power, rel=0.01)
    hot = d.heat
    _held(d, 1e-5, 0.001, HEAT_TIME_CONSTANT + 0.005, HEAT_TIME_CONSTANT + 0.005)
    assert d.heat == pytest.approx(math.exp(-1.0) * hot, rel=0.01)


def test_a_heavier_contact_heats_more_for_the_same_readings() -> None:
    """The same readings on a contact with twice the normal load: twice the frictional
    power, twice the rise of the heat state (the heating goes with the power, not with the
    work per unit load)."""
    light, heavy = DemonstratedAdhesion(LOAD), DemonstratedAdhesion(2.0 * LOAD)
    for d in (light, heavy):
        _held(d, 0.2, 0.25, 0.0, 3.0 * HEAT_TIME_CONSTANT + 0.005)
    assert heavy.heat == pytest.approx(2.0 * light.heat)
    assert light.heat == pytest.approx((1.0 - math.exp(-3.0)) * 0.25 * LOAD * 0.2 * 33.3, rel=0.01)
