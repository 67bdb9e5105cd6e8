"""Carter's two-dimensional creep-force law (Carter 1926, "On the action of a locomotive
driving wheel", Proc. R. Soc. Lond. A 112, 151-157; derivation in Johnson 1985, §8.2).

A cylinder rolls on a plane (or on a second cylinder) under Hertz line-contact pressure
p(x) = p0*sqrt(1 - x^2/a^2), identical elastic materials, constant Coulomb friction f.
The tangential traction is Carter's difference of two semi-ellipses, f*p0*sqrt(1 - x^2/a^2)
minus (c/a)*f*p0*sqrt(1 - (x - a + c)^2/c^2); stick in the leading zone of length 2c, slip
behind it. The stick condition with p0 = a*E*/(2R) gives

    s = (f a / R) * (1 - c/a),          F/(f Q) = 1 - (c/a)^2,

so with the saturation creepage s_sat = f*a/R:

    mu/f = F/(f Q) = 1 - (1 - |s|/s_sat)^2 = 2|s|/s_sat - (s/s_sat)^2   for |s| < s_sat,
    mu/f = 1                                                             for |s| >= s_sat,

signed with s (odd). R is the relative radius in the rolling direction, 1/R = 1/R_wheel +
1/R_roller (R_roller = inf on track). The initial slope d mu/ds = 2R/a is elastic only
(free of f); per unit length it is pi*G*a/(2(1 - nu)), whose strip-wise integral over an
ellipse gives Kalker's slender-ellipse limit c11 -> pi^2/(4(1 - nu)) (Kalker 1990).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def relative_radius(*, wheel_radius: float, roller_radius: float = math.inf) -> float:
    """R [m] with 1/R = 1/wheel_radius + 1/roller_radius (roller_radius = inf on track)."""
    if not (math.isfinite(wheel_radius) and wheel_radius > 0.0):
        raise ValueError(f"wheel_radius must be positive and finite [m], got {wheel_radius!r}")
    if not roller_radius > 0.0:
        raise ValueError(
            f"roller_radius must be positive [m] (inf on track), got {roller_radius!r}"
        )
    return 1.0 / (1.0 / wheel_radius + 1.0 / roller_radius)


def carter_saturation_creepage(
    *,
    friction: ArrayLike,
    semi_axis_a: float,
    wheel_radius: float,
    roller_radius: float = math.inf,
) -> Array:
    """s_sat = f*a/R [-]: the creepage at which the stick zone vanishes (Carter 1926)."""
    f = _check_friction(friction)
    if not (math.isfinite(semi_axis_a) and semi_axis_a > 0.0):
        raise ValueError(f"semi_axis_a must be positive and finite [m], got {semi_axis_a!r}")
    radius = relative_radius(wheel_radius=wheel_radius, roller_radius=roller_radius)
    return np.asarray(f * semi_axis_a / radius)


def carter_stick_fraction(
    creepage: ArrayLike,
    *,
    friction: ArrayLike,
    semi_axis_a: float,
    wheel_radius: float,
    roller_radius: float = math.inf,
) -> Array:
    """c/a = max(1 - |s|/s_sat, 0) [-]: the share of the contact length that sticks."""
    s_sat = carter_saturation_creepage(
        friction=friction,
        semi_axis_a=semi_axis_a,
        wheel_radius=wheel_radius,
        roller_radius=roller_radius,
    )
    s = np.abs(np.asarray(creepage, dtype=float))
    return np.maximum(1.0 - s / s_sat, 0.0)


def carter_adhesion(
    creepage: ArrayLike,
    *,
    friction: ArrayLike,
    semi_axis_a: float,
    wheel_radius: float,
    roller_radius: float = math.inf,
) -> Array:
    """Adhesion coefficient mu = F/Q [-] of Carter's theory for creepage s [-].

    ``friction`` f [-] (constant Coulomb; arrays broadcast with ``creepage``),
    ``semi_axis_a`` the contact half-length a in the rolling direction [m],
    ``wheel_radius`` and ``roller_radius`` [m] set R. Odd in s, saturates at f.
    """
    f = _check_friction(friction)
    stick = carter_stick_fraction(
        creepage,
        friction=f,
        semi_axis_a=semi_axis_a,
        wheel_radius=wheel_radius,
        roller_radius=roller_radius,
    )
    s = np.asarray(creepage, dtype=float)
    return np.sign(s) * f * (1.0 - stick * stick)


def _check_friction(friction: ArrayLike) -> Array:
    f = np.asarray(friction, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f <= 0.0):
        raise ValueError(f"friction coefficient must be positive and finite, got {friction!r}")
    return f
