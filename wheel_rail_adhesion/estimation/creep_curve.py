"""A creep curve family seen from the estimator: friction law inside Polach's model,
evaluated from vectors of unbounded parameters.

The estimator's state is the vector u of the law's parameters and Polach's reduction
factors k_A, k_S, each mapped to an unbounded coordinate
(:meth:`~wheel_rail_adhesion.physics.parameters.Parameter.to_unbounded`), so that every Gaussian
sigma point or Jacobian step is a physical parameter set. Rows of ``u`` evaluate together.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import expit

from wheel_rail_adhesion.physics.contact import ContactPatch
from wheel_rail_adhesion.physics.friction_laws import FrictionLaw, friction_law_type
from wheel_rail_adhesion.physics.parameters import Parameter
from wheel_rail_adhesion.physics.polach import REDUCTION_FACTORS, PolachModel, polach_adhesion

Array = NDArray[np.float64]

PRIOR_CENTRE: Mapping[str, float] = {"k_A": 0.55, "k_S": 0.25}
"""Prior centres of Polach's reduction factors, between his dry (1.0, 0.4) and wet
(0.3, 0.1) sets (Polach 2005, table 2); law parameters are centred on their defaults."""


class CreepCurve:
    """``law_name`` inside Polach's model on ``contact``, parameterised for estimation.

    By default k_A and k_S are both estimated (Polach 2005: dry rails near k_A = 1,
    k_S = 0.4; other rigs show k_S = k_A). With ``slip_area_ratio`` set, k_S = ratio * k_A
    and only k_A is estimated; ratio 1 is Polach's single reduction factor k (Polach 1999).
    """

    def __init__(
        self,
        law_name: str,
        contact: ContactPatch,
        *,
        slip_area_ratio: float | None = None,
        prior: Mapping[str, float] | None = None,
    ) -> None:
        self.law_type: type[FrictionLaw] = friction_law_type(law_name)
        self.law_name = law_name
        self.contact = contact
        if slip_area_ratio is not None and not 0.0 < slip_area_ratio <= 1.0:
            raise ValueError("slip_area_ratio k_S/k_A must lie in (0, 1]")
        self.slip_area_ratio = slip_area_ratio
        self.prior = dict(prior or {})
        factors = REDUCTION_FACTORS if slip_area_ratio is None else REDUCTION_FACTORS[:1]
        self.parameters: tuple[Parameter, ...] = self.law_type.parameters + factors
        self._n_law = len(self.law_type.parameters)
        self._stiffness = PolachModel(contact).stiffness_ratio
        lower = np.array([p.lower for p in self.parameters])
        upper = np.array([p.upper for p in self.parameters])
        self._lower = np.where(np.isfinite(lower), lower, 0.0)
        self._span = np.where(np.isfinite(upper), upper - self._lower, 0.0)
        self._logistic = np.isfinite(lower) & np.isfinite(upper)
        self._exponential = np.isfinite(lower) & ~np.isfinite(upper)
        self._all_logistic = bool(self._logistic.all())

    @property
    def stiffness_ratio(self) -> float:
        """pi*G*a*b*c11/(4*Q) [-] of the contact: eps = stiffness_ratio*|s|/f (Polach 2005;
        the review, eqs. 14-15)."""
        return self._stiffness

    @property
    def dim(self) -> int:
        """Number of estimated parameters (law parameters + k_A + k_S)."""
        return len(self.parameters)

    def prior_mean(self) -> Array:
        """Prior centre in unbounded coordinates: defaults, PRIOR_CENTRE, then the curve's
        ``prior`` (e.g. from an analysed recording)."""
        values = {p.name: p.default for p in self.parameters} | dict(PRIOR_CENTRE)
        values |= {k: v for k, v in self.prior.items() if k in values}
        return np.array([p.to_unbounded(values[p.name]) for p in self.parameters], float)

    def physical(self, u: ArrayLike) -> Array:
        """Physical parameter values of unbounded vectors ``u`` (shape (..., dim))."""
        # the maps of Parameter.from_unbounded, for all parameters at once (hot path);
        # expit(u) = 1/(1 + exp(-u)) without overflow
        if self._all_logistic:
            return self._lower + self._span * expit(u)
        logistic = self._lower + self._span * expit(u)
        exponential = self._lower + np.exp(np.minimum(u, 700.0))
        return np.where(self._logistic, logistic, np.where(self._exponential, exponential, u))

    def as_dict(self, u: ArrayLike) -> dict[str, float]:
        """Physical parameters of one unbounded vector, by name."""
        x = self.physical(u)
        return {p.name: float(x[i]) for i, p in enumerate(self.parameters)}

    def adhesion(
        self,
        u: ArrayLike,
        creepage: ArrayLike,
        vehicle_speed: float | NDArray[np.float64],
        friction_scale: float | NDArray[np.float64] = 1.0,
    ) -> Array:
        """mu [-] for parameter rows ``u`` (..., dim) at creepage s, broadcasting together
        (rows (k, 1, dim) against a creepage grid (m,) give (k, m)). ``friction_scale``
        multiplies the law's friction (an effect's m, :mod:`wheel_rail_adhesion.physics.effects`).

        Polach 2005 (the review, eqs. 14-15), with f taken at the sliding speed w = |s|*V.
        """
        s = np.asarray(creepage, dtype=float)
        return np.sign(s) * self.adhesion_magnitude(u, np.abs(s), vehicle_speed, friction_scale)

    def adhesion_magnitude(
        self,
        u: ArrayLike,
        creepage_abs: NDArray[np.float64],
        vehicle_speed: float | NDArray[np.float64],
        friction_scale: float | NDArray[np.float64] = 1.0,
    ) -> Array:
        """|mu| [-] at |s| >= 0 given as an array: :meth:`adhesion` without the sign, for
        the estimator's hot path (its callers know the sign)."""
        f, k_a, k_s = self.friction_and_factors(u, creepage_abs, vehicle_speed, friction_scale)
        return polach_adhesion(creepage_abs, f, self._stiffness, k_a, k_s)

    def friction_and_factors(
        self,
        u: ArrayLike,
        creepage_abs: NDArray[np.float64],
        vehicle_speed: float | NDArray[np.float64],
        friction_scale: float | NDArray[np.float64] = 1.0,
    ) -> tuple[Array, Array, Array]:
        """The arguments of Polach's formula for parameter rows ``u``: the friction f [-]
        at the sliding speed |s|*V, and k_A, k_S [-] (shape ``u.shape[:-1]``).

        mu = polach_adhesion(|s|, f, :attr:`stiffness_ratio`, k_A, k_S): what
        :meth:`adhesion_magnitude` evaluates, and what compiled kernels take apart.
        """
        x = self.physical(u)
        law = self.law_type.from_vector(x[..., : self._n_law])
        f = law.evaluate(creepage_abs * vehicle_speed, vehicle_speed)
        if not (isinstance(friction_scale, float) and friction_scale == 1.0):
            f = f * friction_scale
        k_a = x[..., self._n_law]
        if self.slip_area_ratio is None:
            k_s = x[..., self._n_law + 1]
        else:
            k_s = self.slip_area_ratio * k_a
        return f, k_a, k_s
