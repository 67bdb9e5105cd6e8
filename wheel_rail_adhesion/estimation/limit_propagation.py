"""The adhesion limit of an uncertain creep curve: mean and spread by the unscented
transform of the parameter covariance (Julier & Uhlmann 1997; van der Merwe 2004).

The adhesion limit mu_max = max_s mu(s; u) and its creepage s_opt are strongly
non-linear in the parameters u: near the peak a small change of u moves s_opt a lot,
and while the creepage has never come near the peak the data leave mu_max open. Each
sigma point of N(u_mean, P) gets its own curve and its own peak; their weighted spread
is the honest sigma of the limit — large before the peak has been approached, small after.

It runs at every estimate, so the sigma points and the peak search with the moments are
compiled (numba): :func:`sigma_points` and :func:`peak_moments`; the friction law itself
is evaluated by numpy (:meth:`~wheel_rail_adhesion.estimation.creep_curve.CreepCurve.
friction_and_factors`) between the two.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from filterpy.kalman import MerweScaledSigmaPoints
from numba import njit
from numpy.typing import NDArray

from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.physics.polach import polach_adhesion_scalar

Array = NDArray[np.float64]

PLATEAU_SHARE = 0.99
"""Share of its peak from which the mean curve counts as at its peak [-]
(:attr:`LimitEstimate.plateau_creepage`): within 1 %, the spread a bracketed peak keeps
beyond its measurement sigma (:data:`~wheel_rail_adhesion.estimation.trust.BRACKET_SPREAD`),
so that a creepage there has shown the peak as well as a bracket shows it."""
TRUNCATION_SIGMAS = 1.0
"""The limit's Gaussian is cut at the ceiling where that lies within this many sigmas of
the mean [-] (:meth:`LimitEstimate.below`): then at least 16 % of it claims more adhesion
than any contact transmits. A ceiling further away is left alone: the published Gaussians
are a safe limit with a sigma widened by how much higher the peak may lie (a recovery, a
forgotten bound), and cutting one of them (at 0 below, with the ceiling above) would move
its mean up, to the unsafe side."""


@dataclass(frozen=True, slots=True)
class LimitEstimate:
    """Adhesion limit mu_max [-] with std, and the creepage s_opt [-] where it occurs.

    ``plateau_creepage``: the smallest |s| [-] from which the mean curve transmits
    :data:`PLATEAU_SHARE` of its peak (NaN when not known): a curve with a flat top reaches
    its limit's adhesion well before s_opt, and what the creepage has still to travel to
    show the limit is measured to there (:mod:`~wheel_rail_adhesion.estimation.extrapolation`).
    """

    adhesion_limit: float
    adhesion_limit_std: float
    optimal_creepage: float
    optimal_creepage_std: float
    plateau_creepage: float = math.nan

    def scaled(self, factor: float, spread: float = 0.0) -> LimitEstimate:
        """The limit and its std [-] multiplied by ``factor`` [-], ``spread`` [-] added to
        the std in quadrature (s_opt kept): the limit under another friction scale."""
        if factor == 1.0 and spread == 0.0:
            return self
        return LimitEstimate(
            self.adhesion_limit * factor,
            math.hypot(self.adhesion_limit_std * factor, spread),
            self.optimal_creepage,
            self.optimal_creepage_std,
            self.plateau_creepage,
        )

    def below(self, ceiling: float) -> LimitEstimate:
        """The limit with its Gaussian cut to |mu_max| <= ``ceiling`` [-] (no contact
        transmits more), and to |mu_max| >= 0 with it, so that the cut cannot push the mean
        below nothing: the mean and std of the doubly truncated normal (Johnson, Kotz &
        Balakrishnan 1994, ch. 13.10), the sign kept. Unchanged where the ceiling lies
        more than :data:`TRUNCATION_SIGMAS` sigmas above the mean."""
        m, sd = abs(self.adhesion_limit), self.adhesion_limit_std
        floor = 0.0  # [-]
        if not sd > 0.0 or ceiling - m > TRUNCATION_SIGMAS * sd:
            return self
        alpha, beta = (floor - m) / sd, (ceiling - m) / sd
        mass = _normal_cdf(beta) - _normal_cdf(alpha)
        if mass < 1e-12:  # the whole Gaussian beyond one cut: the cut itself
            mean, std = min(max(m, floor), ceiling), min(sd, (ceiling - floor) / math.sqrt(12.0))
        else:
            pa, pb = _normal_pdf(alpha), _normal_pdf(beta)
            shift = (pa - pb) / mass
            mean = m + sd * shift
            std = sd * math.sqrt(max(1.0 + (alpha * pa - beta * pb) / mass - shift * shift, 0.0))
        sign = -1.0 if self.adhesion_limit < 0 else 1.0
        return replace(self, adhesion_limit=sign * mean, adhesion_limit_std=std)


def _normal_pdf(x: float) -> float:
    return math.exp(-0.5 * x * x) / math.sqrt(2.0 * math.pi) if math.isfinite(x) else 0.0


def _normal_cdf(x: float) -> float:
    return 0.5 * math.erfc(-x / math.sqrt(2.0))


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
        # alpha = 1, kappa = 0: sigma points at +-sqrt(n) std, all weights positive;
        # filterpy takes the rows of an upper factor: numpy's lower Cholesky, transposed
        self._points = MerweScaledSigmaPoints(curve.dim, alpha=1.0, beta=2.0, kappa=0.0)
        n = curve.dim
        self._spread = self._points.alpha**2 * (n + self._points.kappa)  # lambda + n
        self._shape = (2 * n + 1, points)  # sigma points x grid points

    def propagate(
        self, mean: Array, cov: Array, vehicle_speed: float, friction_scale: float = 1.0
    ) -> LimitEstimate:
        """mu_max and s_opt at vehicle speed V [m/s] for parameters ~ N(mean, cov).

        A curve that still rises at the grid's last creepage (every sigma point's maximum
        at its end: a law without a falling branch) has no s_opt on the grid, only a lower
        bound: its s_opt is the grid's end with a sigma of 100 % of it, never the sigma
        points' zero spread (a controller must not aim at it as if it were known)."""
        try:  # numpy's Cholesky reads the lower triangle only: no symmetrising needed
            sigmas = self._sigma_points(mean, cov)
        except np.linalg.LinAlgError:  # rounding made P indefinite: nudge it
            sigmas = self._sigma_points(mean, _symmetric(cov))
        friction, k_a, k_s = self.curve.friction_and_factors(
            sigmas[:, None, :], self._grid, vehicle_speed, friction_scale
        )
        (limit, limit_var), (creepage, creepage_var), plateau = peak_moments(
            self._per_grid_point(friction),
            self._grid,
            self.curve.stiffness_ratio,
            np.ascontiguousarray(k_a, dtype=float).reshape(-1),
            np.ascontiguousarray(k_s, dtype=float).reshape(-1),
            self._step,
            self._points.Wm,
            self._points.Wc,
            PLATEAU_SHARE,
        )
        creepage_std = math.sqrt(max(creepage_var, 0.0))
        if creepage >= self._grid[-2]:  # the peak lies at or beyond the grid's end
            creepage_std = max(creepage_std, creepage)
        limit_std = math.sqrt(max(limit_var, 0.0))
        return LimitEstimate(limit, limit_std, creepage, creepage_std, plateau)

    def _per_grid_point(self, friction: Array) -> Array:
        """f as the kernel takes it: a C-ordered float array of one value per sigma point
        and grid point (a law constant in w gives one column)."""
        if np.shape(friction) != self._shape:
            friction = np.broadcast_to(friction, self._shape).copy()
        return np.ascontiguousarray(friction, dtype=float)

    def _sigma_points(self, mean: Array, cov: Array) -> Array:
        """:func:`sigma_points` of N(mean, cov) (LinAlgError: cov not positive definite)."""
        return sigma_points(
            np.ascontiguousarray(mean, dtype=float),
            np.ascontiguousarray(cov, dtype=float),
            self._spread,
        )


@njit("float64[:, ::1](float64[::1], float64[:, ::1], float64)", cache=True)
def sigma_points(mean: Array, cov: Array, spread: float) -> Array:
    """The sigma points of filterpy's MerweScaledSigmaPoints, in its order (so that its
    weights Wm, Wc apply): the mean, then mean +- the rows of the upper Cholesky factor of
    ``spread`` * P (spread = lambda + n). LinAlgError when P is not positive definite.

    Compiled (numba; its Cholesky reads the lower triangle, as numpy's does): filterpy
    loops over the dimensions in Python, an array version needs several numpy calls."""
    rows = np.linalg.cholesky(spread * cov).T
    n = len(mean)
    points = np.empty((2 * n + 1, n))
    points[0] = mean
    for i in range(n):
        points[1 + i] = mean + rows[i]
        points[1 + n + i] = mean - rows[i]
    return points


@njit(cache=True)
def _parabolic_peak(mu: Array, creepage: Array, best: int, log_step: float) -> tuple[float, float]:
    """Vertex of the parabola (in ln s) through the grid maximum ``best`` and its two
    neighbours: offset d = (l - r) / (2 (l - 2m + r)) steps, limited to one step, value
    m - (l - r) d / 4. A maximum at an end of the grid is no vertex (the curve still rises
    at the last creepage, or falls from the first): the end point itself."""
    if best == 0 or best == len(mu) - 1:
        return mu[best], creepage[best]
    i = best
    left, mid, right = mu[i - 1], mu[i], mu[i + 1]
    slope = left - right
    curvature = min(left - 2.0 * mid + right, -1e-300)  # <= 0 at a grid maximum
    offset = min(max(0.5 * slope / curvature, -1.0), 1.0)
    return max(mid - 0.25 * slope * offset, mid), creepage[i] * math.exp(offset * log_step)


@njit(cache=True)
def _weighted_moments(values: Array, wm: Array, wc: Array) -> tuple[float, float]:
    """sum Wm_i v_i and sum Wc_i (v_i - mean)^2: the unscented transform of one output."""
    mean = 0.0
    for i in range(len(values)):
        mean += wm[i] * values[i]
    var = 0.0
    for i in range(len(values)):
        var += wc[i] * (values[i] - mean) ** 2
    return mean, var


@njit(cache=True)
def _plateau_creepage(mu: Array, creepage: Array, level: float) -> float:
    """The smallest creepage on the grid at which ``mu`` reaches ``level``, interpolated
    linearly in ln s from the grid point below it; the grid's first creepage if it starts
    there, NaN if it never does."""
    for j in range(len(mu)):
        if mu[j] >= level:
            if j == 0:
                return creepage[0]
            share = (level - mu[j - 1]) / (mu[j] - mu[j - 1])
            return creepage[j - 1] * (creepage[j] / creepage[j - 1]) ** share
    return math.nan


@njit(
    "Tuple((UniTuple(float64, 2), UniTuple(float64, 2), float64))(float64[:, ::1], "
    "float64[::1], float64, float64[::1], float64[::1], float64, float64[::1], float64[::1], "
    "float64)",
    cache=True,
)
def peak_moments(
    friction: Array,
    creepage: Array,
    stiffness_ratio: float,
    k_a: Array,
    k_s: Array,
    log_step: float,
    wm: Array,
    wc: Array,
    plateau_share: float,
) -> tuple[tuple[float, float], tuple[float, float], float]:
    """Weighted mean and variance of the global peak mu_max and of its creepage s_opt over
    the sigma points: the unscented transform's moments (filterpy's
    ``unscented_transform`` with weights Wm, Wc, its diagonal); and the mean curve's (row
    0, the first sigma point) plateau creepage: the smallest creepage at which it transmits
    ``plateau_share`` of its peak, interpolated in ln s between grid points.

    Row r of ``friction`` (sigma points x grid points) is f on the log-spaced ``creepage``
    grid (step ``log_step`` in ln s) with reduction factors ``k_a[r]``, ``k_s[r]``; mu is
    Polach's (:func:`~wheel_rail_adhesion.physics.polach.polach_adhesion_scalar`). Each row's
    maximum on the grid is refined by the parabola through the grid points around it.

    The online estimator's hot path, compiled (numba) so that the ~20 numpy calls of an
    array version become one: the curve of every sigma point, its peak and the moments,
    nothing else. :func:`~wheel_rail_adhesion.physics.peak.adhesion_limit` is the full
    analysis (first peak, saturation) for reports.
    """
    rows, points = friction.shape
    peaks = np.empty(rows)
    peak_creepages = np.empty(rows)
    mu = np.empty(points)
    plateau = math.nan
    for r in range(rows):
        best = 0
        for j in range(points):
            mu[j] = polach_adhesion_scalar(
                creepage[j], friction[r, j], stiffness_ratio, k_a[r], k_s[r]
            )
            if mu[j] > mu[best]:
                best = j
        peaks[r], peak_creepages[r] = _parabolic_peak(mu, creepage, best, log_step)
        if r == 0:
            plateau = _plateau_creepage(mu, creepage, plateau_share * peaks[0])
    return _weighted_moments(peaks, wm, wc), _weighted_moments(peak_creepages, wm, wc), plateau


def _symmetric(cov: Array) -> Array:
    """The symmetric part, nudged positive definite for the Cholesky factor."""
    c = 0.5 * (cov + cov.T)
    return c + np.eye(len(c)) * (1e-12 + 1e-9 * float(np.max(np.abs(np.diag(c)))))
