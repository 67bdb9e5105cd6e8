"""Wheel–rail contact patch: Hertz semi-axes and Kalker's creepage coefficients.

Kalker's coefficients c11 (longitudinal), c22 (lateral) and c23 (spin) depend on the
semi-axis ratio and Poisson's ratio (Kalker 1990, table E.3; first published in Kalker's
1967 thesis). The table is exact at its nodes, linear in g between them (g = a/b for
a <= b, g = b/a for a > b) and, between the tabulated Poisson ratios 0, 0.25 and 0.5,
1/c is interpolated quadratically in nu (the usual way with Kalker's three tables).

:func:`hertz_contact` gives the semi-axes of the elliptic Hertz contact from the principal
curvatures of wheel and rail (or roller), Johnson 1985, *Contact Mechanics*, §3.5, §4.2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

STEEL_SHEAR_MODULUS = 8.1e10
"""Shear modulus of wheel and rail steel, G [Pa]."""

STEEL_YOUNG_MODULUS = 2.1e11
"""Young's modulus of wheel and rail steel, E [Pa]."""

STEEL_POISSON_RATIO = 0.3
"""Poisson's ratio of wheel and rail steel [-] (Hertz); Kalker's table is interpolated to it.
With E above it gives G = E/(2(1 + nu)) = 8.08e10 Pa, within 0.3 % of STEEL_SHEAR_MODULUS."""

KALKER_POISSON_RATIO = 0.25
"""Default nu of the creepage coefficients [-]: the middle node of Kalker's table, no
interpolation; the estimator's ``poisson_ratio`` default."""

# Kalker 1990, table E.3. Columns: g = 0.1, 0.2, ..., 1.0. Rows: nu = 0, 0.25, 0.5.
# "_LE": a <= b, g = a/b (ellipse narrow in the rolling direction);
# "_GT": a > b, g = b/a (ellipse long in the rolling direction). At g = 1 both agree.
# At nu = 0 c11 = c22, a property of the elastic solution (a check on the transcription).
_G_NODES = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0])
_NU_NODES = (0.0, 0.25, 0.5)
_C11_LE = np.array(
    [
        [2.51, 2.59, 2.68, 2.78, 2.88, 2.98, 3.09, 3.19, 3.29, 3.40],
        [3.31, 3.37, 3.44, 3.53, 3.62, 3.72, 3.81, 3.91, 4.01, 4.12],
        [4.85, 4.81, 4.80, 4.82, 4.83, 4.91, 4.97, 5.05, 5.12, 5.20],
    ]
)
_C11_GT = np.array(
    [
        [10.7, 6.96, 5.57, 4.84, 4.37, 4.06, 3.82, 3.65, 3.51, 3.40],
        [11.7, 7.78, 6.34, 5.57, 5.10, 4.78, 4.54, 4.36, 4.22, 4.12],
        [12.9, 8.82, 7.34, 6.57, 6.11, 5.80, 5.58, 5.42, 5.30, 5.20],
    ]
)
_C22_LE = np.array(
    [
        [2.51, 2.59, 2.68, 2.78, 2.88, 2.98, 3.09, 3.19, 3.29, 3.40],
        [2.52, 2.63, 2.75, 2.88, 3.01, 3.14, 3.28, 3.41, 3.54, 3.67],
        [2.53, 2.66, 2.81, 2.98, 3.14, 3.31, 3.48, 3.65, 3.82, 3.98],
    ]
)
_C22_GT = np.array(
    [
        [10.7, 6.96, 5.57, 4.84, 4.37, 4.06, 3.82, 3.65, 3.51, 3.40],
        [12.8, 8.14, 6.40, 5.48, 4.90, 4.50, 4.21, 3.99, 3.81, 3.67],
        [16.0, 9.79, 7.51, 6.31, 5.56, 5.04, 4.67, 4.39, 4.16, 3.98],
    ]
)
_C23_LE = np.array(
    [
        [0.334, 0.483, 0.607, 0.720, 0.827, 0.930, 1.03, 1.13, 1.23, 1.33],
        [0.473, 0.603, 0.715, 0.823, 0.929, 1.03, 1.14, 1.25, 1.36, 1.47],
        [0.731, 0.809, 0.889, 0.977, 1.07, 1.18, 1.29, 1.40, 1.51, 1.63],
    ]
)
_C23_GT = np.array(
    [
        [12.2, 5.72, 3.79, 2.88, 2.35, 2.01, 1.76, 1.58, 1.44, 1.33],
        [14.6, 6.63, 4.32, 3.24, 2.62, 2.23, 1.95, 1.75, 1.59, 1.47],
        [18.0, 7.89, 5.01, 3.70, 2.96, 2.50, 2.18, 1.94, 1.77, 1.63],
    ]
)
_TABLES = {"c11": (_C11_LE, _C11_GT), "c22": (_C22_LE, _C22_GT), "c23": (_C23_LE, _C23_GT)}

SEMI_AXIS_RATIO_RANGE = (0.1, 10.0)
"""Tabulated range of a/b [-]; outside it Kalker's table says nothing and we refuse."""


class KalkerCoefficients(NamedTuple):
    """Kalker's creepage coefficients [-]: longitudinal c11, lateral c22, spin c23."""

    c11: float
    c22: float
    c23: float


def _check_table_input(semi_axis_a: float, semi_axis_b: float, poisson_ratio: float) -> None:
    if not (semi_axis_a > 0.0 and semi_axis_b > 0.0):
        raise ValueError(f"semi-axes must be positive, got a={semi_axis_a!r}, b={semi_axis_b!r}")
    ratio = semi_axis_a / semi_axis_b
    lo, hi = SEMI_AXIS_RATIO_RANGE
    if not lo * (1 - 1e-12) <= ratio <= hi * (1 + 1e-12):
        raise ValueError(f"semi-axis ratio a/b = {ratio:.4g} outside Kalker's table [{lo}, {hi}]")
    if not 0.0 <= poisson_ratio <= 0.5:
        raise ValueError(
            f"Poisson ratio must lie in [0, 0.5] for Kalker's table, got {poisson_ratio!r}"
        )


def _lagrange_weights(poisson_ratio: float) -> np.ndarray:
    """Weights of the quadratic through nu = 0, 0.25, 0.5 (Kronecker delta at the nodes)."""
    nu = poisson_ratio
    w = np.ones(3)
    for i, ni in enumerate(_NU_NODES):
        for j, nj in enumerate(_NU_NODES):
            if i != j:
                w[i] *= (nu - nj) / (ni - nj)
    return w


def kalker_coefficient(
    name: str, semi_axis_a: float, semi_axis_b: float, poisson_ratio: float = KALKER_POISSON_RATIO
) -> float:
    """One of Kalker's coefficients ``name`` in {'c11', 'c22', 'c23'} [-] (Kalker 1990, E.3).

    ``semi_axis_a`` is the semi-axis in the rolling direction [m], ``semi_axis_b`` lateral.
    Linear in g between the table's nodes; 1/c quadratic in nu between nu = 0, 0.25, 0.5.
    """
    _check_table_input(semi_axis_a, semi_axis_b, poisson_ratio)
    le, gt = _TABLES[name]
    if semi_axis_a <= semi_axis_b:
        table, g = le, semi_axis_a / semi_axis_b
    else:
        table, g = gt, semi_axis_b / semi_axis_a
    if poisson_ratio in _NU_NODES:  # exact at a node, without rounding through 1/c
        return float(np.interp(g, _G_NODES, table[_NU_NODES.index(poisson_ratio)]))
    by_nu = [float(np.interp(g, _G_NODES, row)) for row in table]
    inverse = float(np.dot(_lagrange_weights(poisson_ratio), 1.0 / np.array(by_nu)))
    return 1.0 / inverse


def kalker_coefficients(
    semi_axis_a: float, semi_axis_b: float, poisson_ratio: float = KALKER_POISSON_RATIO
) -> KalkerCoefficients:
    """c11, c22, c23 [-] for semi-axes a (rolling direction), b [m] and Poisson ratio [-]."""
    return KalkerCoefficients(
        *(kalker_coefficient(n, semi_axis_a, semi_axis_b, poisson_ratio) for n in _TABLES)
    )


def kalker_c11(
    semi_axis_a: float, semi_axis_b: float, poisson_ratio: float = KALKER_POISSON_RATIO
) -> float:
    """Kalker's longitudinal creepage coefficient c11 [-] (default nu = 0.25).

    ``semi_axis_a`` is the semi-axis in the rolling direction [m], ``semi_axis_b`` lateral.
    """
    return kalker_coefficient("c11", semi_axis_a, semi_axis_b, poisson_ratio)


@dataclass(frozen=True)
class ContactPatch:
    """An elliptic Hertz contact: semi-axes a (rolling direction), b [m], normal load Q [N],
    shear modulus G [Pa] and Poisson ratio nu [-] (for Kalker's coefficients)."""

    semi_axis_a: float
    semi_axis_b: float
    normal_load: float
    shear_modulus: float = STEEL_SHEAR_MODULUS
    poisson_ratio: float = KALKER_POISSON_RATIO

    def __post_init__(self) -> None:
        for name in ("semi_axis_a", "semi_axis_b", "normal_load", "shear_modulus"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"contact {name} must be positive and finite, got {value!r}")
        _check_table_input(self.semi_axis_a, self.semi_axis_b, self.poisson_ratio)

    @property
    def kalker(self) -> KalkerCoefficients:
        """Kalker's c11, c22, c23 for this patch."""
        return KalkerCoefficients(self.c11, self.c22, self.c23)

    # each coefficient is looked up once per patch (Polach's model asks for c11 per call)
    @cached_property
    def c11(self) -> float:
        """Kalker's longitudinal creepage coefficient [-]."""
        return kalker_coefficient("c11", self.semi_axis_a, self.semi_axis_b, self.poisson_ratio)

    @cached_property
    def c22(self) -> float:
        """Kalker's lateral creepage coefficient [-]."""
        return kalker_coefficient("c22", self.semi_axis_a, self.semi_axis_b, self.poisson_ratio)

    @cached_property
    def c23(self) -> float:
        """Kalker's lateral spin coefficient [-]."""
        return kalker_coefficient("c23", self.semi_axis_a, self.semi_axis_b, self.poisson_ratio)

    @property
    def area(self) -> float:
        """Contact area pi*a*b [m^2]."""
        return math.pi * self.semi_axis_a * self.semi_axis_b

    @property
    def peak_pressure(self) -> float:
        """Hertz peak pressure p0 = 3Q/(2 pi a b) [Pa] (Johnson 1985, §3.5)."""
        return 1.5 * self.normal_load / self.area

    @cached_property
    def creep_stiffness(self) -> float:
        """Kalker's linear-theory longitudinal stiffness G*a*b*c11 [N] (F_x = that * s)."""
        return self.shear_modulus * self.semi_axis_a * self.semi_axis_b * self.c11


# -- Hertz ----------------------------------------------------------------------------


def _hertz_ratio(m: float) -> float:
    """B/A of the Hertz ellipse with eccentricity e^2 = m: ((1/k^2)E - K)/(K - E), k^2 = 1 - m
    (Johnson 1985, §3.5: the ratio of the two curvature equations; K, E complete elliptic
    integrals of parameter m)."""
    k, e = ellipk(m), ellipe(m)
    return float((e / (1.0 - m) - k) / (k - e))


def hertz_eccentricity_squared(curvature_ratio: float) -> float:
    """e^2 = 1 - (minor/major)^2 of the Hertz ellipse for B/A = ``curvature_ratio`` >= 1."""
    if not curvature_ratio >= 1.0:
        raise ValueError(f"curvature ratio B/A must be >= 1, got {curvature_ratio!r}")
    if curvature_ratio - 1.0 < 1e-10:
        return 0.0
    return brentq(
        lambda m: _hertz_ratio(m) - curvature_ratio,
        1e-12,
        1.0 - 1e-15,
        xtol=1e-16,
        rtol=4.0 * np.finfo(float).eps,
    )


def _curvature(radius: float, name: str) -> float:
    if radius == 0.0 or not (math.isfinite(radius) or radius == math.inf):
        raise ValueError(f"{name} must be a non-zero radius [m] (inf for flat), got {radius!r}")
    return 1.0 / radius


def hertz_contact(
    *,
    wheel_radius: float,
    rail_radius: float,
    normal_load: float,
    roller_radius: float = math.inf,
    wheel_profile_radius: float = math.inf,
    young_modulus: float = STEEL_YOUNG_MODULUS,
    poisson_ratio: float = STEEL_POISSON_RATIO,
) -> ContactPatch:
    """The Hertz contact ellipse of a wheel on a rail or on a roller of a roller rig.

    Curvatures [1/m], convex positive, wheel and rail of the same steel:

    - rolling direction x: 1/``wheel_radius`` (wheel rolling radius) + 1/``roller_radius``
      (roller rolling radius on a roller rig; ``inf`` for straight track);
    - lateral direction y: 1/``rail_radius`` (transverse crown radius of the rail head, or
      of the roller's rail-shaped head profile) + 1/``wheel_profile_radius`` (transverse
      radius of the wheel tread; ``inf`` for a conical tread, negative if concave).

    With A = kx/2 and B = ky/2 the eccentricity solves B/A = ((1/k^2)E(e) - K(e))/(K(e) - E(e))
    and the major semi-axis follows from A = 3Q(K - E)/(2 pi E* major^3 e^2), 1/E* =
    2(1 - nu^2)/E (Johnson 1985, §3.5 and §4.2, with p0 = 3Q/(2 pi a b)). The major
    axis lies along the smaller curvature. The patch gets G = E/(2(1 + nu)) and Kalker's
    coefficients at this nu. E.g. a 0.46 m wheel on a 0.3 m rail head at 65 kN gives
    a = 6.2 mm, b = 4.7 mm; on a 0.5 m roller with a 0.3 m head, a = 4.5 mm, b = 5.2 mm.

    ``normal_load`` Q [N], ``young_modulus`` E [Pa], ``poisson_ratio`` nu [-].
    """
    if not (math.isfinite(normal_load) and normal_load > 0.0):
        raise ValueError(f"normal_load must be positive and finite [N], got {normal_load!r}")
    if not (math.isfinite(young_modulus) and young_modulus > 0.0):
        raise ValueError(f"young_modulus must be positive [Pa], got {young_modulus!r}")
    if not 0.0 <= poisson_ratio < 0.5:
        raise ValueError(f"poisson_ratio must lie in [0, 0.5), got {poisson_ratio!r}")
    if not (math.isfinite(wheel_radius) and wheel_radius > 0.0):
        raise ValueError(f"wheel_radius must be positive and finite [m], got {wheel_radius!r}")
    if not rail_radius > 0.0:
        raise ValueError(f"rail_radius must be positive [m], got {rail_radius!r}")
    if not roller_radius > 0.0:
        raise ValueError(
            f"roller_radius must be positive [m] (inf for track), got {roller_radius!r}"
        )
    kx = 1.0 / wheel_radius + _curvature(roller_radius, "roller_radius")
    ky = _curvature(rail_radius, "rail_radius") + _curvature(
        wheel_profile_radius, "wheel_profile_radius"
    )
    if not ky > 0.0:
        raise ValueError(
            "the lateral curvatures do not close a point contact "
            f"(1/rail_radius + 1/wheel_profile_radius = {ky:.4g} 1/m <= 0)"
        )
    effective_modulus = young_modulus / (2.0 * (1.0 - poisson_ratio**2))
    smaller, larger = sorted((0.5 * kx, 0.5 * ky))
    m = hertz_eccentricity_squared(larger / smaller)
    # (K - E)/e^2, with its limit pi/4 for a circle
    k_minus_e_over_m = math.pi / 4.0 if m == 0.0 else float((ellipk(m) - ellipe(m)) / m)
    major = (
        3.0 * normal_load * k_minus_e_over_m / (2.0 * math.pi * effective_modulus * smaller)
    ) ** (1.0 / 3.0)
    minor = major * math.sqrt(1.0 - m)
    a, b = (major, minor) if kx <= ky else (minor, major)
    return ContactPatch(
        semi_axis_a=a,
        semi_axis_b=b,
        normal_load=normal_load,
        shear_modulus=young_modulus / (2.0 * (1.0 + poisson_ratio)),
        poisson_ratio=poisson_ratio,
    )
