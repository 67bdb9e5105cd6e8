"""A bank of law filters with model probabilities: automatic friction-law selection.

One :class:`~wheel_rail_adhesion.estimation.law_filter.LawFilter` per candidate law runs on every
measurement. Their innovation likelihoods update the model probabilities (the multiple
model adaptive estimator, MMAE: Magill 1965; Hussain & Mei 2013 use a bank of Kalman
filters to select the contact condition). filterpy's ``MMAEFilterBank`` and ``IMMEstimator``
need states of one dimension, and the laws have different parameter counts, so the
probability update is written out here: p_i <- p_i * L_i / sum_j p_j * L_j, mixed with a
small switching probability (the Markov transition of the IMM, Blom & Bar-Shalom 1988) so
that a law that lost can win again when the surface changes.

The reported adhesion limit is the probability-weighted mixture of the filters' limits:
mean = sum p_i m_i, variance = sum p_i (sigma_i^2 + (m_i - mean)^2).
A bank of one law is the single-law estimator: probability 1, the same code path.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.estimation.law_filter import FilterSettings, FilterStep, LawFilter
from wheel_rail_adhesion.estimation.limit_propagation import LimitEstimate, LimitPropagator
from wheel_rail_adhesion.estimation.measurement import AdhesionMeasurement


@dataclass(frozen=True, slots=True)
class BankLimit:
    """The bank's adhesion limit, the most probable law and its probability [-] (every
    law's is :attr:`LawBank.probabilities`)."""

    limit: LimitEstimate
    friction_law: str
    law_probability: float


class LawBank:
    """Filters for ``curves`` with model probabilities (see module docstring).

    ``switch_probability``: probability per update that the active law changes [-].
    """

    def __init__(
        self,
        curves: Sequence[CreepCurve],
        settings: FilterSettings | None = None,
        *,
        switch_probability: float = 0.002,
        creepage_max: float = 0.4,
    ) -> None:
        if not curves:
            raise ValueError("a law bank needs at least one creep curve")
        if not 0.0 <= switch_probability < 1.0:
            raise ValueError("switch_probability must lie in [0, 1)")
        self.filters = [LawFilter(c, settings or FilterSettings()) for c in curves]
        self.names = [c.law_name for c in curves]
        self._propagators = [LimitPropagator(c, creepage_max=creepage_max) for c in curves]
        self.switch_probability = switch_probability
        self.reset()

    def reset(self) -> None:
        """All filters back to their priors, equal probabilities."""
        for f in self.filters:
            f.reset()
        self.probabilities = np.full(len(self.filters), 1.0 / len(self.filters))

    def update(self, m: AdhesionMeasurement, friction_scale: float = 1.0) -> list[FilterStep]:
        """Update every filter with ``m`` and the model probabilities with their likelihoods."""
        steps = [f.update(m, friction_scale) for f in self.filters]
        if len(steps) > 1:
            log_l = np.array([s.log_likelihood for s in steps])
            p = self.probabilities * np.exp(log_l - log_l.max())
            p /= p.sum()
            n = len(p)
            self.probabilities = (1.0 - self.switch_probability) * p + self.switch_probability / n
        return steps

    def limit(self, vehicle_speed: float, friction_scale: float = 1.0) -> BankLimit:
        """Mixture of the filters' adhesion limits at vehicle speed V [m/s]."""
        p = self.probabilities
        if len(self.filters) == 1:
            f = self.filters[0]
            single = self._propagators[0].propagate(
                f.mean, f.covariance, vehicle_speed, friction_scale
            )
            return BankLimit(single, self.names[0], 1.0)
        limits = [
            prop.propagate(f.mean, f.covariance, vehicle_speed, friction_scale)
            if weight > 1e-4
            else None
            for prop, f, weight in zip(self._propagators, self.filters, p, strict=True)
        ]
        used = [(w, lim) for w, lim in zip(p, limits, strict=True) if lim is not None]
        weights = np.array([w for w, _ in used])
        weights /= weights.sum()
        mean_limit = _mixture(
            [lim.adhesion_limit for _, lim in used],
            [lim.adhesion_limit_std for _, lim in used],
            weights,
        )
        mean_creep = _mixture(
            [lim.optimal_creepage for _, lim in used],
            [lim.optimal_creepage_std for _, lim in used],
            weights,
        )
        # where the mixture reaches its peak: the filters' plateaus weighted (NaN if any is)
        plateau = float(weights @ np.array([lim.plateau_creepage for _, lim in used]))
        best = int(np.argmax(p))
        return BankLimit(
            LimitEstimate(mean_limit[0], mean_limit[1], mean_creep[0], mean_creep[1], plateau),
            self.names[best],
            float(p[best]),
        )


def _mixture(means: list[float], stds: list[float], weights: np.ndarray) -> tuple[float, float]:
    """Mean and std of a Gaussian mixture."""
    m = np.asarray(means)
    s = np.asarray(stds)
    mean = float(weights @ m)
    var = float(weights @ (s * s + (m - mean) ** 2))
    return mean, float(np.sqrt(max(var, 0.0)))
