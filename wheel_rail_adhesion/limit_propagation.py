"""The adhesion limit of an uncertain creep curve: mean and spread by the unscented
transform of the parameter covariance (Julier & Uhlmann 1997; van der Merwe 2004).

The adhesion limit mu_max = max_s mu(s; u) and its creepage s_opt are strongly
non-linear in the parameters u: near the peak a small change of u moves s_opt a lot,
and while the creepage has never come near the peak the data leave mu_max open. Each
sigma point of N(u_mean, P) gets its own curve and its own peak; their weighted spread
is the honest sigma of the limit — large before the peak has been approached, small after.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from filterpy.kalman import MerweScaledSigmaPoints, unscented_transform
from numpy.typing import NDArray

from .creep_curve import CreepCurve

Array = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class LimitEstimate:
    """Adhesion limit mu_max [-] with std, and the creepage s_opt [-] where it occurs."""

    adhesion_limit: float
    adhesion_limit_std: float
    optimal_creepage: float
    optimal_creepage_std: float


class LimitPropagator:
    """Unscented transform of (mu_max, s_opt) for one creep curve family."""

    def __init__(
        self,
        curve: CreepCurve,
        *,
        creepage_min: float = 1e-4,
        creepage_max: float = 0.4,
        points: int = 48,
    ) -> None:
        self.curve = curve
        self._log_grid = np.linspace(np.log(creepage_min), np.log(creepage_max), points)
        self._grid = np.exp(self._log_grid)
        self._step = float(self._log_grid[1] - self._log_grid[0])
        self._neighbours = np.array([-1, 0, 1])
        # alpha = 1, kappa = 0: sigma points at +-sqrt(n) std, all weights positive;
        # filterpy takes the rows of an upper factor: numpy's lower Cholesky, transposed
        self._points = MerweScaledSigmaPoints(curve.dim, alpha=1.0, beta=2.0, kappa=0.0)
        n = curve.dim
        self._spread = self._points.alpha**2 * (n + self._points.kappa)  # lambda + n
        # flat index of (sigma point, grid point - 1 .. + 1) at grid index 0, per row
        self._stencil = (np.arange(2 * n + 1) * points)[:, None] + self._neighbours

    def propagate(
        self, mean: Array, cov: Array, vehicle_speed: float, friction_scale: float = 1.0
    ) -> LimitEstimate:
        """mu_max and s_opt at vehicle speed V [m/s] for parameters ~ N(mean, cov)."""
        try:  # numpy's Cholesky reads the lower triangle only: no symmetrising needed
            sigmas = self._sigma_points(mean, cov)
        except np.linalg.LinAlgError:  # rounding made P indefinite: nudge it
            sigmas = self._sigma_points(mean, _symmetric(cov))
        mu = self.curve.adhesion_magnitude(
            sigmas[:, None, :], self._grid, vehicle_speed, friction_scale
        )
        outputs = np.empty((len(sigmas), 2))
        outputs[:, 0], outputs[:, 1] = self._global_peak(mu)
        m, c = unscented_transform(outputs, self._points.Wm, self._points.Wc)
        return LimitEstimate(
            float(m[0]), math.sqrt(max(float(c[0, 0]), 0.0)),
            float(m[1]), math.sqrt(max(float(c[1, 1]), 0.0)),
        )


    def _sigma_points(self, mean: Array, cov: Array) -> Array:
        """The sigma points of filterpy's MerweScaledSigmaPoints (same order, so its weights
        Wm, Wc apply), in one vectorised expression instead of its loop over dimensions:
        the mean, then mean +- the rows of the factor of (lambda + n) P."""
        rows = np.linalg.cholesky(self._spread * cov).T
        return np.concatenate((mean[None, :], mean + rows, mean - rows))

    def _global_peak(self, mu: Array) -> tuple[Array, Array]:
        """Global maximum of each row of ``mu`` on the log grid and its creepage, refined by
        the parabola through the three grid points around it (in log creepage): vertex at
        offset d = (l - r) / (2 (l - 2m + r)) steps, value m - (l - r) d / 4.

        The hot path of the online estimator: one evaluation of the curve per sigma point
        and grid point, nothing else. :func:`~wheel_rail_adhesion.adhesion_limit.
        adhesion_limit` is the full analysis (first peak, saturation) for reports.
        """
        i = np.minimum(np.maximum(mu.argmax(axis=1), 1), mu.shape[1] - 2)  # interior index
        left, mid, right = mu.ravel()[self._stencil + i[:, None]].T
        slope = left - right
        curvature = np.minimum(left - 2.0 * mid + right, -1e-300)  # <= 0 at a grid maximum
        offset = np.minimum(np.maximum(0.5 * slope / curvature, -1.0), 1.0)
        peak = np.maximum(mid - 0.25 * slope * offset, mid)
        creepage = self._grid[i] * np.exp(offset * self._step)
        return peak, creepage


def _symmetric(cov: Array) -> Array:
    """The symmetric part, nudged positive definite for the Cholesky factor."""
    c = 0.5 * (cov + cov.T)
    return c + np.eye(len(c)) * (1e-12 + 1e-9 * float(np.max(np.abs(np.diag(c)))))
