"""Bounded parameters and their unbounded coordinates."""

from __future__ import annotations

import numpy as np
import pytest

from wheel_rail_adhesion.physics.parameters import Parameter


@pytest.mark.parametrize(
    "p",
    [
        Parameter("mu0", "-", 0.3, 0.0, 1.5),
        Parameter("B", "s/m", 0.4, 0.0, np.inf),
        Parameter("x", "-", 0.0, -np.inf, np.inf),
    ],
)
def test_round_trip_and_always_inside_bounds(p: Parameter) -> None:
    values = np.array([p.default, p.default * 0.5 + 0.01])
    assert p.from_unbounded(p.to_unbounded(values)) == pytest.approx(values)
    extreme = p.from_unbounded(np.array([-1e3, -20.0, 0.0, 20.0, 1e3]))
    assert np.all(extreme >= p.lower) and np.all(extreme <= p.upper)
    assert np.all(np.diff(extreme) >= 0)  # monotone map


def test_check_names_the_parameter() -> None:
    p = Parameter("mu0", "-", 0.3, 0.0, 1.5)
    with pytest.raises(ValueError, match="mu0"):
        p.check(2.0)
    with pytest.raises(ValueError, match="finite"):
        p.check(float("nan"))
    with pytest.raises(ValueError):
        Parameter("bad", "-", 5.0, 0.0, 1.0)
