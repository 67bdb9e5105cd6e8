"""Creepage and the wheelset balance (docs/bag-format.md), for one measurement and for arrays."""

from __future__ import annotations

import numpy as np
import pytest

from wheel_rail_adhesion.physics.wheelset import Wheelset, creepage

WHEELSET = Wheelset(
    wheel_radius=0.46, wheel_inertia=220.0, normal_load=63765.0, contacts_per_axle=2
)


def test_creepage_is_braking_positive_for_floats_and_arrays() -> None:
    s = creepage(30.0, 30.0 * 0.98 / 0.46, 0.46)
    assert isinstance(s, float) and s == pytest.approx(0.02)
    v = np.array([30.0, 30.0, 10.0])
    omega = np.array([30.0 / 0.46, 31.0 / 0.46, 9.0 / 0.46])
    assert creepage(v, omega, 0.46) == pytest.approx([0.0, -1.0 / 30.0, 0.1])  # traction < 0


def test_balance_measures_the_adhesion_the_rails_transmit() -> None:
    # n*Q*R = 2 * 63765 * 0.46 N m per unit mu; 10 kN m of brake torque, wheel decelerating
    torque, acceleration = 10_000.0, -5.0
    mu = WHEELSET.adhesion(torque, acceleration)
    assert isinstance(mu, float)
    assert mu == pytest.approx((10_000.0 - 220.0 * 5.0) / (2 * 63765.0 * 0.46))
    assert WHEELSET.wheel_acceleration(mu, torque) == pytest.approx(acceleration)
    mus = WHEELSET.adhesion(np.array([0.0, torque]), np.array([0.0, acceleration]))
    assert mus == pytest.approx([0.0, mu])
