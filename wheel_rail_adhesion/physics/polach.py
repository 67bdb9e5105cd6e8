"""Polach's creep-force model for the longitudinal adhesion coefficient.

mu = (2 f / pi) * ( k_A*eps / (1 + (k_A*eps)^2) + arctan(k_S*eps) ),
eps = pi * G * a * b * c11 * s / (4 * Q * f)      (Polach 2005; the 2023 review, eqs. 14-15)

with f the friction coefficient at the sliding speed w = s * V, k_A and k_S the reduction
factors of the adhesion and slip areas (0 < k_S <= k_A <= 1 in Polach 2005; k_A = k_S = 1
gives the original model). Any :class:`~wheel_rail_adhesion.physics.friction_laws.FrictionLaw`
supplies f; everything broadcasts, so arrays of laws (from ``from_vector``), of k_A / k_S
and of creepage evaluate together.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, vectorize
from numpy.typing import ArrayLike, NDArray

from wheel_rail_adhesion.physics.contact import ContactPatch
from wheel_rail_adhesion.physics.friction_laws import FrictionLaw
from wheel_rail_adhesion.physics.parameters import Parameter

Array = NDArray[np.float64]

REDUCTION_FACTORS: tuple[Parameter, ...] = (
    Parameter("k_A", "-", 1.0, 1e-3, 1.0, "reduction factor in the adhesion area"),
    Parameter("k_S", "-", 0.4, 1e-3, 1.0, "reduction factor in the slip area"),
)
"""Polach's k_A and k_S as bounded parameters (the estimator tracks them with the law)."""


_TWO_OVER_PI = 2.0 / math.pi
_FRICTION_FLOOR = 1e-9
"""Smallest friction coefficient in eps = stiffness_ratio*|s|/f [-]: a law at f = 0 gives
mu = 0, not a division by zero."""


def _polach_formula(
    creepage_abs: float, friction: float, stiffness_ratio: float, k_A: float, k_S: float
) -> float:
    f = max(friction, _FRICTION_FLOOR)
    eps = stiffness_ratio * creepage_abs / f
    ka_eps = k_A * eps
    return _TWO_OVER_PI * f * (ka_eps / (1.0 + ka_eps * ka_eps) + math.atan(k_S * eps))


polach_adhesion_scalar = njit(cache=True)(_polach_formula)
""":func:`polach_adhesion` for one point, for the compiled kernels of the estimator
(:mod:`~wheel_rail_adhesion.estimation.limit_propagation`): the very same formula."""

polach_adhesion = vectorize(["float64(float64, float64, float64, float64, float64)"], cache=True)(
    _polach_formula
).ufunc  # the plain numpy ufunc: no dispatch layer
polach_adhesion.__doc__ = """polach_adhesion(creepage_abs, friction, stiffness_ratio, k_A, k_S)

mu [-] for |s| >= 0, friction f at the sliding speed, eps = stiffness_ratio*|s|/f
(Polach 2005; the review, eqs. 14-15). The bare equation, for callers that cache the ratio: a
numpy ufunc (compiled by numba), so every argument broadcasts and one pass over the
arrays does the whole formula."""


@dataclass(frozen=True)
class PolachModel:
    """Polach's model on one contact patch with reduction factors k_A, k_S [-]."""

    contact: ContactPatch
    k_A: float | Array = 1.0
    k_S: float | Array = 1.0

    def __post_init__(self) -> None:
        for p in REDUCTION_FACTORS:
            value = getattr(self, p.name)
            if np.ndim(value) == 0:
                p.check(value)

    @property
    def stiffness_ratio(self) -> float:
        """pi*G*a*b*c11/(4*Q) [-]: eps = stiffness_ratio * s / f (Polach 2005;
        the review, eqs. 14-15)."""
        c = self.contact
        return np.pi * c.creep_stiffness / (4.0 * c.normal_load)

    def adhesion(self, creepage: ArrayLike, vehicle_speed: ArrayLike, law: FrictionLaw) -> Array:
        """Adhesion coefficient mu = F_x/Q [-], odd in the creepage s [-].

        ``vehicle_speed`` V [m/s] sets the sliding speed w = |s| * V at which f is taken.
        """
        s = np.asarray(creepage, dtype=float)
        v = np.asarray(vehicle_speed, dtype=float)
        f = law.value(s * v, v)
        return np.sign(s) * self.adhesion_from_friction(np.abs(s), f)

    def adhesion_from_friction(self, creepage_abs: ArrayLike, friction: ArrayLike) -> Array:
        """mu for |s| >= 0 and the friction coefficient f already evaluated at w."""
        return polach_adhesion(creepage_abs, friction, self.stiffness_ratio, self.k_A, self.k_S)

    def initial_slope(self) -> Array:
        """d mu/d s at s = 0 [-]: (2/pi)*(k_A + k_S)*stiffness_ratio; for k_A = k_S = 1 this
        equals Kalker's linear theory G*a*b*c11/Q."""
        return np.asarray(_TWO_OVER_PI * (self.k_A + self.k_S) * self.stiffness_ratio)
