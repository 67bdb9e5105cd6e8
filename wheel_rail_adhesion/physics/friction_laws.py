"""Local friction laws f(w) of the wheel–rail adhesion literature.

Each law is a small frozen value object: its parameters (with unit, bounds and default,
see :mod:`wheel_rail_adhesion.physics.parameters`), a vectorised ``value`` and ``derivative`` in the
sliding speed ``w = s * V`` [m/s], and a registry name to select it by (config, CLI).

The friction coefficient is even in the sliding speed: ``value`` uses ``|w|`` and returns
the magnitude f >= 0; ``derivative`` is df/d|w|. Parameters may be numpy arrays: a law
built with array parameters (``from_vector``) evaluates many parameter sets at once, which
is how the estimator pushes its sigma points and Jacobian columns through the model.

Sources: the 2023 review of friction models for wheel–rail adhesion (its table of laws,
eqs. 1–13) and the original papers it cites.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from wheel_rail_adhesion.physics.parameters import Parameter, describe_fields, parameter

Array = NDArray[np.float64]


class FrictionLaw:
    """Base of all friction laws: f(w) >= 0 for sliding speed w [m/s]."""

    name: ClassVar[str] = ""
    speed_dependent: ClassVar[bool] = False
    parameters: ClassVar[tuple[Parameter, ...]] = ()

    def __post_init__(self) -> None:
        # Parameter sets given as numpy arrays are the estimator's sigma points and Jacobian
        # steps: they come from bounded transforms and are evaluated as they are, unchecked.
        if not any(isinstance(getattr(self, p.name), np.ndarray) for p in self.parameters):
            for p in self.parameters:
                p.check(getattr(self, p.name))
            self._check_consistency()

    def _check_consistency(self) -> None:
        """Cross-parameter constraints; subclasses raise ValueError when violated."""

    # -- evaluation -------------------------------------------------------------------
    def value(self, sliding_speed: ArrayLike, vehicle_speed: ArrayLike | None = None) -> Array:
        """Friction coefficient f [-] at sliding speed ``sliding_speed`` [m/s]."""
        w = np.abs(np.asarray(sliding_speed, dtype=float))
        return np.asarray(self._value(w, self._speed(vehicle_speed)), dtype=float)

    def evaluate(self, sliding_speed_abs: Array, vehicle_speed: Array | float) -> Array:
        """f at |w| [m/s] given as a non-negative array, V [m/s] as array or float: the
        estimator's hot path, without the conversions and checks of :meth:`value`."""
        return self._value(sliding_speed_abs, vehicle_speed)

    def derivative(self, sliding_speed: ArrayLike, vehicle_speed: ArrayLike | None = None) -> Array:
        """df/d|w| [s/m] at sliding speed ``sliding_speed`` [m/s]."""
        w = np.abs(np.asarray(sliding_speed, dtype=float))
        return np.asarray(self._derivative(w, self._speed(vehicle_speed)), dtype=float)

    @property
    def static_value(self) -> Array:
        """f(0): the friction coefficient at zero sliding speed."""
        return self.value(0.0, self._reference_speed())

    @property
    def asymptote(self) -> Array:
        """f(w -> inf): the friction coefficient at large sliding speed."""
        return self.value(1e9, self._reference_speed())

    def _reference_speed(self) -> float | None:
        return 30.0 if self.speed_dependent else None

    def _speed(self, vehicle_speed: ArrayLike | None) -> Any:
        if vehicle_speed is None:
            if self.speed_dependent:
                raise ValueError(f"friction law {self.name} needs the vehicle speed [m/s]")
            return None
        return np.asarray(vehicle_speed, dtype=float)

    def _value(self, w: Array, vehicle_speed: Any) -> Array:
        raise NotImplementedError

    def _derivative(self, w: Array, vehicle_speed: Any) -> Array:
        raise NotImplementedError

    # -- parameter vectors (estimator coordinates) ------------------------------------
    def as_dict(self) -> dict[str, float]:
        """Parameter values by name (scalar laws only)."""
        return {p.name: float(getattr(self, p.name)) for p in self.parameters}

    def vector(self) -> Array:
        """Parameter values in declaration order, shape (n_parameters,)."""
        return np.array([getattr(self, p.name) for p in self.parameters], dtype=float)

    @classmethod
    def from_vector(cls, values: ArrayLike) -> FrictionLaw:
        """A law whose parameters are the last axis of ``values`` (shape (..., n))."""
        v = np.asarray(values, dtype=float)
        return cls(*(v[..., i] for i in range(len(cls.parameters))))  # fields in order


FRICTION_LAWS: dict[str, type[FrictionLaw]] = {}


def register(cls: type[FrictionLaw]) -> type[FrictionLaw]:
    """Class decorator: describe the law's parameters and add it to the registry."""
    cls.parameters = describe_fields(cls)
    if not cls.name or cls.name in FRICTION_LAWS:
        raise ValueError(f"friction law needs a unique name, got {cls.name!r}")
    FRICTION_LAWS[cls.name] = cls
    return cls


def friction_law_type(name: str) -> type[FrictionLaw]:
    """The law class registered as ``name``; ValueError naming the known laws."""
    try:
        return FRICTION_LAWS[name]
    except KeyError:
        known = ", ".join(sorted(FRICTION_LAWS))
        raise ValueError(f"unknown friction law {name!r}; known laws: {known}") from None


def make_friction_law(name: str, **values: float) -> FrictionLaw:
    """Build the law registered as ``name``; unknown names and parameters raise ValueError."""
    cls = friction_law_type(name)
    names = {f.name for f in fields(cls)}  # type: ignore[arg-type]
    unknown = set(values) - names
    if unknown:
        raise ValueError(
            f"friction law {name}: unknown parameter(s) {sorted(unknown)}; it takes {sorted(names)}"
        )
    return cls(**values)


@register
@dataclass(frozen=True)
class Coulomb(FrictionLaw):
    """Coulomb: f = c, constant (the review, eq. 1). The creep curve saturates at c."""

    name: ClassVar[str] = "coulomb"
    c: float = parameter(0.3, "-", 0.0, 1.5, "friction coefficient")

    def _value(self, w: Array, vehicle_speed: Any) -> Array:
        return self.c + 0.0 * w

    def _derivative(self, w: Array, vehicle_speed: Any) -> Array:
        return 0.0 * (w + self.c)


@register
@dataclass(frozen=True)
class StaticKineticCoulomb(FrictionLaw):
    """Static/kinetic Coulomb (Kalker & Piotrowski): f_static while sticking, f_kinetic
    while sliding (w > 0). Used in FASTSIM and CONTACT; requires f_static >= f_kinetic."""

    name: ClassVar[str] = "static_kinetic_coulomb"
    f_static: float = parameter(0.35, "-", 0.0, 1.5, "friction coefficient in adhesion")
    f_kinetic: float = parameter(0.3, "-", 0.0, 1.5, "friction coefficient in slip")

    def _check_consistency(self) -> None:
        if np.any(np.asarray(self.f_static) < np.asarray(self.f_kinetic)):
            raise ValueError("static_kinetic_coulomb: f_static must be >= f_kinetic")

    def _value(self, w: Array, vehicle_speed: Any) -> Array:
        return np.where(w > 0.0, self.f_kinetic, self.f_static)

    def _derivative(self, w: Array, vehicle_speed: Any) -> Array:
        return 0.0 * (w + self.f_static)


@register
@dataclass(frozen=True)
class LinearCoulomb(FrictionLaw):
    """Linear + Coulomb: f = a - b*w for w <= v_c, f = c beyond, v_c = (a - c)/b
    (the review, eq. 3). a is the static value, c the asymptote; requires a >= c."""

    name: ClassVar[str] = "linear_coulomb"
    a: float = parameter(0.3, "-", 0.0, 1.5, "static friction coefficient")
    b: float = parameter(0.01, "s/m", 1e-6, 10.0, "slope of the falling branch")
    c: float = parameter(0.2, "-", 0.0, 1.5, "kinetic (asymptotic) friction coefficient")

    def _check_consistency(self) -> None:
        if np.any(np.asarray(self.a) < np.asarray(self.c)):
            raise ValueError("linear_coulomb: a (static) must be >= c (asymptote)")

    @property
    def characteristic_speed(self) -> Array:
        """v_c = (a - c)/b [m/s]: where the falling line meets the Coulomb floor."""
        return np.asarray((self.a - self.c) / self.b, dtype=float)

    def _value(self, w: Array, vehicle_speed: Any) -> Array:
        return _falling_line_value(w, self.a, self.b, self.c)

    def _derivative(self, w: Array, vehicle_speed: Any) -> Array:
        return _falling_line_derivative(w, self.a, self.b, self.c)


def _falling_line_value(w: Array, start: Any, slope: Any, floor: Any) -> Array:
    """max(start - slope*w, floor): a line falling from f(0) = start onto a Coulomb floor."""
    return np.maximum(start - slope * w, floor)


def _falling_line_derivative(w: Array, start: Any, slope: Any, floor: Any) -> Array:
    """-slope on the line, 0 on the floor (the floor's side at the kink itself)."""
    return np.where(start - slope * w > floor, -slope, 0.0)


@register
@dataclass(frozen=True)
class Gimenez(FrictionLaw):
    """Giménez's linear + Coulomb: f = f_s - (f_s - f_d)/v_c * w for w <= v_c, f_d beyond.

    The same law as :class:`LinearCoulomb` with a = f_s, b = (f_s - f_d)/v_c, c = f_d.
    """

    name: ClassVar[str] = "gimenez"
    f_s: float = parameter(0.3, "-", 0.0, 1.5, "static friction coefficient")
    f_d: float = parameter(0.2, "-", 0.0, 1.5, "dynamic friction coefficient")
    v_c: float = parameter(5.0, "m/s", 1e-3, 100.0, "characteristic sliding speed")

    def _check_consistency(self) -> None:
        if np.any(np.asarray(self.f_s) < np.asarray(self.f_d)):
            raise ValueError("gimenez: f_s must be >= f_d")

    def to_linear_coulomb(self) -> LinearCoulomb:
        """The identical law in the (a, b, c) parameterisation."""
        return LinearCoulomb(a=self.f_s, b=(self.f_s - self.f_d) / self.v_c, c=self.f_d)

    def _value(self, w: Array, vehicle_speed: Any) -> Array:
        return _falling_line_value(w, self.f_s, (self.f_s - self.f_d) / self.v_c, self.f_d)

    def _derivative(self, w: Array, vehicle_speed: Any) -> Array:
        return _falling_line_derivative(w, self.f_s, (self.f_s - self.f_d) / self.v_c, self.f_d)


@register
@dataclass(frozen=True)
class Rational(FrictionLaw):
    """Rational: f = c + b/(a + w), f(0) = c + b/a, f(inf) = c (the review, eq. 5)."""

    name: ClassVar[str] = "rational"
    a: float = parameter(5.0, "m/s", 1e-3, 1e3, "speed scale of the fall")
    b: float = parameter(0.5, "m/s", 0.0, 100.0, "height of the fall times a")
    c: float = parameter(0.1, "-", 0.0, 1.5, "asymptotic friction coefficient")

    def _value(self, w: Array, vehicle_speed: Any) -> Array:
        return self.c + self.b / (self.a + w)

    def _derivative(self, w: Array, vehicle_speed: Any) -> Array:
        return -self.b / (self.a + w) ** 2


BOCHET_PRESETS: dict[str, float] = {"very_dry": 0.31, "dry": 0.22, "moist": 0.14}
"""Bochet's static values f_s from wheel-sliding tests up to 22 m/s (the review, eq. 6)."""


@register
@dataclass(frozen=True)
class Bochet(FrictionLaw):
    """Bochet: f = f_s/(1 + k*w), k = 0.03 s/m in Bochet's tests (the review, eq. 6).

    A rational law with c = 0, a = 1/k, b = f_s/k. The review's case study fits k too.
    """

    name: ClassVar[str] = "bochet"
    f_s: float = parameter(0.22, "-", 0.0, 1.5, "static friction coefficient")
    k: float = parameter(0.03, "s/m", 1e-6, 10.0, "speed coefficient")

    @classmethod
    def preset(cls, condition: str) -> Bochet:
        """Bochet's 'very_dry', 'dry' or 'moist' rail."""
        try:
            return cls(f_s=BOCHET_PRESETS[condition])
        except KeyError:
            raise ValueError(
                f"unknown Bochet condition {condition!r}; known: {sorted(BOCHET_PRESETS)}"
            ) from None

    def to_rational(self) -> Rational:
        """The identical law in the rational (a, b, c) parameterisation."""
        return Rational(a=1.0 / self.k, b=self.f_s / self.k, c=0.0)

    def _value(self, w: Array, vehicle_speed: Any) -> Array:
        return self.f_s / (1.0 + self.k * w)

    def _derivative(self, w: Array, vehicle_speed: Any) -> Array:
        return -self.f_s * self.k / (1.0 + self.k * w) ** 2


@register
@dataclass(frozen=True)
class Zhang(FrictionLaw):
    """Zhang's speed-dependent rational law: f = c + f_s(V)/(1 + alpha(V)*w).

    f_s(V) = f_s0 + f_s1*V + f_s2*V^2 (quadratic in vehicle speed V [m/s]) and
    alpha(V) piecewise linear: alpha_0 + alpha_1*V below V_b, continuing with slope
    alpha_2 above. Zhang fitted these to water-contaminated roller-rig tests and used the
    law inside FASTSIM. The defaults are illustrative of a wet rail (f_s falls with speed),
    not Zhang's published coefficients.
    """

    name: ClassVar[str] = "zhang"
    speed_dependent: ClassVar[bool] = True
    c: float = parameter(0.05, "-", 0.0, 1.5, "asymptotic friction coefficient")
    f_s0: float = parameter(0.25, "-", 0.0, 1.5, "f_s at standstill")
    f_s1: float = parameter(-2.0e-3, "s/m", -0.1, 0.1, "linear speed term of f_s")
    f_s2: float = parameter(0.0, "s^2/m^2", -1e-3, 1e-3, "quadratic speed term of f_s")
    alpha_0: float = parameter(0.05, "s/m", 0.0, 10.0, "alpha at standstill")
    alpha_1: float = parameter(2.0e-3, "s^2/m^2", -0.1, 0.1, "slope of alpha below V_b")
    alpha_2: float = parameter(1.0e-3, "s^2/m^2", -0.1, 0.1, "slope of alpha above V_b")
    v_b: float = parameter(30.0, "m/s", 0.0, 200.0, "break speed of alpha")

    def static_at(self, vehicle_speed: ArrayLike) -> Array:
        """f_s(V): the static term at vehicle speed V [m/s], floored at zero."""
        v = np.asarray(vehicle_speed, dtype=float)
        return np.maximum(self.f_s0 + self.f_s1 * v + self.f_s2 * v * v, 0.0)

    def alpha_at(self, vehicle_speed: ArrayLike) -> Array:
        """alpha(V) [s/m] at vehicle speed V [m/s], floored at zero."""
        v = np.asarray(vehicle_speed, dtype=float)
        below = self.alpha_0 + self.alpha_1 * np.minimum(v, self.v_b)
        return np.maximum(below + self.alpha_2 * np.maximum(v - self.v_b, 0.0), 0.0)

    def _value(self, w: Array, vehicle_speed: Any) -> Array:
        return self.c + self.static_at(vehicle_speed) / (1.0 + self.alpha_at(vehicle_speed) * w)

    def _derivative(self, w: Array, vehicle_speed: Any) -> Array:
        alpha = self.alpha_at(vehicle_speed)
        return -self.static_at(vehicle_speed) * alpha / (1.0 + alpha * w) ** 2


@register
@dataclass(frozen=True)
class KraftFingberg(FrictionLaw):
    """Kraft / Fingberg: f = c + b1/(a1 + w) + b2/(a2 + w^2), five parameters
    (the review, eq. 8; used for curve-squeal studies)."""

    name: ClassVar[str] = "kraft_fingberg"
    a1: float = parameter(5.0, "m/s", 1e-3, 1e3, "speed scale of the first term")
    a2: float = parameter(1.0, "m^2/s^2", 1e-6, 1e4, "squared speed scale of the second term")
    b1: float = parameter(0.5, "m/s", 0.0, 100.0, "weight of the first term")
    b2: float = parameter(0.05, "m^2/s^2", 0.0, 100.0, "weight of the second term")
    c: float = parameter(0.1, "-", 0.0, 1.5, "asymptotic friction coefficient")

    def _value(self, w: Array, vehicle_speed: Any) -> Array:
        return self.c + self.b1 / (self.a1 + w) + self.b2 / (self.a2 + w * w)

    def _derivative(self, w: Array, vehicle_speed: Any) -> Array:
        return -self.b1 / (self.a1 + w) ** 2 - 2.0 * self.b2 * w / (self.a2 + w * w) ** 2


@register
@dataclass(frozen=True)
class Exponential(FrictionLaw):
    """Exponential: f = a*exp(-b*w) + c, f(0) = a + c, f(inf) = c (the review, eq. 10)."""

    name: ClassVar[str] = "exponential"
    a: float = parameter(0.2, "-", 0.0, 1.5, "height of the fall")
    b: float = parameter(0.5, "s/m", 0.0, 100.0, "decay rate in sliding speed")
    c: float = parameter(0.1, "-", 0.0, 1.5, "asymptotic friction coefficient")

    def _value(self, w: Array, vehicle_speed: Any) -> Array:
        return self.a * np.exp(-self.b * w) + self.c

    def _derivative(self, w: Array, vehicle_speed: Any) -> Array:
        return -self.a * self.b * np.exp(-self.b * w)


@register
@dataclass(frozen=True)
class PolachExponential(FrictionLaw):
    """Polach's exponential law: f = mu0*((1 - A)*exp(-B*w) + A), A = mu_inf/mu0
    (Polach 2005). The usual parameterisation of the exponential family."""

    name: ClassVar[str] = "polach_exponential"
    mu0: float = parameter(0.3, "-", 0.0, 1.5, "static friction coefficient")
    A: float = parameter(0.4, "-", 0.0, 1.0, "ratio mu_inf/mu0")
    B: float = parameter(0.4, "s/m", 0.0, 100.0, "decay rate in sliding speed")

    def to_exponential(self) -> Exponential:
        """The identical law as a*exp(-b*w) + c."""
        return Exponential(a=self.mu0 * (1.0 - self.A), b=self.B, c=self.mu0 * self.A)

    def _value(self, w: Array, vehicle_speed: Any) -> Array:
        return self.mu0 * ((1.0 - self.A) * np.exp(-self.B * w) + self.A)

    def _derivative(self, w: Array, vehicle_speed: Any) -> Array:
        return -self.mu0 * (1.0 - self.A) * self.B * np.exp(-self.B * w)


@register
@dataclass(frozen=True)
class Savkoor(FrictionLaw):
    """Savkoor: f = f0 + (f_m - f0)*exp(-h^2 * log^2(w/v_m)); peak f_m at w = v_m,
    f(0) = f(inf) = f0 (the review, eq. 12; rubber/road origin)."""

    name: ClassVar[str] = "savkoor"
    f0: float = parameter(0.15, "-", 0.0, 1.5, "friction coefficient at zero and large sliding")
    f_m: float = parameter(0.35, "-", 0.0, 1.5, "peak friction coefficient")
    h: float = parameter(0.5, "-", 1e-3, 10.0, "width of the peak in log sliding speed")
    v_m: float = parameter(0.5, "m/s", 1e-6, 100.0, "sliding speed of the peak")

    def _log_ratio(self, w: Array) -> Array:
        with np.errstate(divide="ignore"):
            return np.log(np.maximum(w, 1e-300) / self.v_m)

    def _value(self, w: Array, vehicle_speed: Any) -> Array:
        g = self._log_ratio(w)
        return self.f0 + (self.f_m - self.f0) * np.exp(-(self.h**2) * g * g)

    def _derivative(self, w: Array, vehicle_speed: Any) -> Array:
        g = self._log_ratio(w)
        bump = np.exp(-(self.h**2) * g * g)
        return (self.f_m - self.f0) * bump * (-2.0 * self.h**2 * g) / np.maximum(w, 1e-300)
