"""The simulated rig's contact: two surface characteristics, the layer between them, effects.

The true adhesion coefficient of the simulated rig (what the rails transmit, mu = F_x/Q) is
Polach's model on the rig's contact patch (Polach 2005; :mod:`wheel_rail_adhesion.physics.polach`)
for two surface conditions - a clean one and a contaminated (wet) one - mixed by the
contaminant layer h [-]:

    mu(s, V; h, T) = (1 - h) * mu_P(s; f_clean(w) * theta(T), k_A,clean, k_S,clean)
                   +      h  * mu_P(s; f_cont(w) * theta(T) * phi(V), k_A,cont, k_S,cont)

with w = |s|*V, theta(T) the temperature factor of the ``thermal`` effect and phi(V) the
speed factor of the ``speed_dependence`` effect (:mod:`wheel_rail_adhesion.sim.true_effects`;
each is 1 when off). The mix of the two characteristics by the layer is the transition
between a contaminated and a cleaned characteristic of Voltr & Lata (2015). Lowering f lowers
Polach's slip-area traction only, the initial slope stays Kalker's (Polach 2005).

The published parameter sets of Polach (2005) serve as the default conditions:
dry k_A = 1, k_S = 0.4, mu0 = 0.55, A = 0.4, B = 0.6 s/m; wet k_A = 0.3, k_S = 0.1,
mu0 = 0.3, A = 0.4, B = 0.2 s/m.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from wheel_rail_adhesion.physics.contact import ContactPatch
from wheel_rail_adhesion.physics.friction_laws import FrictionLaw, make_friction_law
from wheel_rail_adhesion.physics.peak import adhesion_limit
from wheel_rail_adhesion.physics.polach import PolachModel, polach_adhesion_scalar
from wheel_rail_adhesion.sim.true_effects import RigSpeedDependence, RigThermal

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SurfaceCondition:
    """One surface characteristic: a friction law by registry name with its parameters,
    and Polach's reduction factors k_A, k_S [-]."""

    law: str = "polach_exponential"
    parameters: Mapping[str, float] = field(default_factory=dict)
    k_A: float = 1.0
    k_S: float = 0.4

    def friction_law(self) -> FrictionLaw:
        """The law, built (and checked) through the registry."""
        return make_friction_law(self.law, **dict(self.parameters))


POLACH_DRY = SurfaceCondition("polach_exponential", {"mu0": 0.55, "A": 0.4, "B": 0.6}, 1.0, 0.4)
"""Polach 2005, dry rail."""

POLACH_WET = SurfaceCondition("polach_exponential", {"mu0": 0.30, "A": 0.4, "B": 0.2}, 0.3, 0.1)
"""Polach 2005, wet rail."""


class RigContact:
    """True adhesion of the simulated rig: ``adhesion`` and its frozen-state ``limit``."""

    def __init__(
        self,
        patch: ContactPatch,
        clean: SurfaceCondition,
        contaminated: SurfaceCondition,
        *,
        thermal: RigThermal | None = None,
        speed_dependence: RigSpeedDependence | None = None,
    ) -> None:
        self.patch = patch
        self._clean_law = clean.friction_law()
        self._cont_law = contaminated.friction_law()
        self._clean = PolachModel(patch, clean.k_A, clean.k_S)
        self._cont = PolachModel(patch, contaminated.k_A, contaminated.k_S)
        self._thermal = thermal or RigThermal()
        self._speed = speed_dependence or RigSpeedDependence()
        self._clean_factors = (float(self._clean.stiffness_ratio), clean.k_A, clean.k_S)
        self._cont_factors = (
            float(self._cont.stiffness_ratio),
            contaminated.k_A,
            contaminated.k_S,
        )

    def adhesion(
        self,
        creepage: ArrayLike,
        vehicle_speed: ArrayLike,
        layer: ArrayLike,
        temperature: ArrayLike = 0.0,
    ) -> Array:
        """mu [-] at creepage s [-], speed V [m/s], layer h [-], temperature rise T [K].

        Odd in s; everything broadcasts. Sources: see the module docstring.
        """
        s = np.asarray(creepage, dtype=float)
        v = np.asarray(vehicle_speed, dtype=float)
        h = np.asarray(layer, dtype=float)
        s_abs = np.abs(s)
        w = s_abs * v
        theta = self._thermal.friction_factor(temperature)
        mu: float | NDArray[np.float64] = 0.0
        if np.any(h < 1.0):
            f_clean = self._clean_law.value(w, v) * theta
            mu = mu + (1.0 - h) * self._clean.adhesion_from_friction(s_abs, f_clean)
        if np.any(h > 0.0):
            f_cont = self._cont_law.value(w, v) * theta * self._speed.friction_factor(v)
            mu = mu + h * self._cont.adhesion_from_friction(s_abs, f_cont)
        return np.sign(s) * np.asarray(mu, dtype=float)

    def adhesion_at(
        self, creepage: float, vehicle_speed: float, layer: float, temperature: float
    ) -> float:
        """:meth:`adhesion` at one point, for float arguments: the same formula (the
        compiled scalar Polach kernel, the laws' own evaluation) without numpy's per-call
        overhead on tiny arrays - the integrator calls it three times per step."""
        s_abs = abs(creepage)
        w = s_abs * vehicle_speed
        theta = float(self._thermal.friction_factor(temperature))
        mu = 0.0
        if layer < 1.0:
            f = float(self._clean_law.evaluate(w, vehicle_speed)) * theta  # type: ignore[arg-type]
            mu += (1.0 - layer) * polach_adhesion_scalar(s_abs, f, *self._clean_factors)
        if layer > 0.0:
            f = float(self._cont_law.evaluate(w, vehicle_speed)) * theta  # type: ignore[arg-type]
            f *= float(self._speed.friction_factor(vehicle_speed))
            mu += layer * polach_adhesion_scalar(s_abs, f, *self._cont_factors)
        return math.copysign(mu, creepage) if creepage != 0.0 else 0.0

    def limit(
        self,
        vehicle_speed: ArrayLike,
        layer: ArrayLike,
        temperature: ArrayLike,
        *,
        creepage_max: float = 0.5,
    ) -> tuple[Array, Array]:
        """(mu_max, s_opt): peak of the curve mu(s) with V, h, T frozen, per element.

        The global maximum over 1e-5 <= s <= ``creepage_max`` by
        :func:`~wheel_rail_adhesion.physics.peak.adhesion_limit` (log grid, quartic
        refinement). Inputs broadcast to one shape; results have that shape.
        """
        v, h, t = np.broadcast_arrays(
            np.asarray(vehicle_speed, dtype=float),
            np.asarray(layer, dtype=float),
            np.asarray(temperature, dtype=float),
        )
        shape = v.shape
        v, h, t = (x.reshape(-1, 1) for x in (v, h, t))
        result = adhesion_limit(
            lambda grid: self.adhesion(grid[None, :], v, h, t), creepage_max=creepage_max
        )
        return (
            np.asarray(result.adhesion_max).reshape(shape),
            np.asarray(result.optimal_creepage).reshape(shape),
        )
