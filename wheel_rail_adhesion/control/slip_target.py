"""Creepage targets of a slip controller: guided by the published estimate, fixed, or given.

The estimator-guided target follows the estimated optimal creepage s_opt, the creepage of
the adhesion peak mu_max (``AdhesionEstimate.optimal_creepage``), backed off towards the
stable side of the creep curve by what the estimate says about its own reliability:

    s* = min(s_opt - k_s * sigma_s,  s_opt * (1 - b_min)) * (1 - k_mu * sigma_mu / mu_max)
         * c(status),                 clipped to [s_opt * (1 - b_max), s_max]

with sigma_s, sigma_mu the published standard deviations of s_opt and mu_max, b_min the
smallest back-off (the curve is flat at its peak: 10 % below s_opt costs < 1 % adhesion on
Polach's curves, while 10 % beyond it starts the slide the falling branch makes unstable),
and c(status) = 1 for "ok", ``low_confidence_factor`` for "low_confidence". Only an
estimate with status "ok", a peak inside its search range and a limit that is not below the
adhesion it was made from sets the goal; otherwise ("not_excited": s_opt is the model's
extrapolation; "low_confidence", "model_mismatch" and the like) the controller seeks on the
measured slope of the curve instead (:class:`EstimateGuidedTarget`). A detected change of
surface (``surface_change``) with less adhesion than before drops the target to
``surface_change_factor`` of its value - the classic wheel-slide-protection reaction of
releasing on a sudden loss of adhesion. No estimate (stale inputs, standstill, none yet, or
none for ``estimate_timeout``) holds at most the ``fallback_creepage``, the installation's
commissioning creepage.

Setting the creep reference at the estimated optimum of the adhesion characteristic is the
estimator-guided slip control of Pichlik & Zdenek (2018), whose unscented Kalman filter
estimates the adhesion condition that the slip controller acts upon; the back-off by the
estimate's standard deviation is this module's use of the estimator's sigma/status contract.
The figure of merit is the one UIC 541-05 tests wheel-slide protection by: the use made of
the available adhesion.

Sources:
    Pichlik P., Zdenek J. (2018): Locomotive wheel slip control method based on an unscented
    Kalman filter. IEEE Transactions on Vehicular Technology 67(7), 5730-5739.
    Astrom K. J., Wittenmark B. (1995): Adaptive Control, 2nd ed. Addison-Wesley.
    Ariyur K. B., Krstic M. (2003): Real-Time Optimization by Extremum-Seeking Control.
    Wiley.
    UIC 541-05 (2005): Brakes - Specifications for the construction of various brake parts -
    Wheel Slide Protection device (WSP).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate, Output

OK = "ok"
LOW_CONFIDENCE = "low_confidence"


@dataclass(frozen=True)
class TargetParameters:
    """Back-off and probing of the estimator-guided target (all creepages as magnitudes).

    ``sigma_backoff`` k_s [-] (sigmas of s_opt), ``limit_sigma_backoff`` k_mu [-] (per unit
    relative sigma of mu_max), ``min_backoff`` b_min and ``max_backoff`` b_max [-] (fractions
    of s_opt), ``low_confidence_factor`` [-], ``surface_change_factor`` [-], ``probe_rate``
    [1/s] (relative rise of the target per second) and ``probe_floor_rate`` [1/s] (absolute
    rise of creepage per second), ``fallback_creepage`` and ``max_creepage`` [-],
    ``estimate_timeout`` [s]; an s_opt at or above ``peakless_creepage`` [-] means the
    model found no peak within its search range; ``dither_amplitude`` [-] and
    ``dither_frequency`` [Hz], the elasticity's ``gain_window`` [s] and its thresholds
    ``min_elasticity`` and ``high_elasticity`` [-] and the largest standard error of a
    usable elasticity ``elasticity_error`` [-] (see :class:`EstimateGuidedTarget`).
    """

    sigma_backoff: float = 0.5
    limit_sigma_backoff: float = 0.5
    min_backoff: float = 0.1
    max_backoff: float = 0.5
    low_confidence_factor: float = 0.9
    surface_change_factor: float = 0.7
    probe_rate: float = 0.5
    probe_floor_rate: float = 0.005
    fallback_creepage: float = 0.008
    max_creepage: float = 0.25
    estimate_timeout: float = 0.5
    peakless_creepage: float = 0.3
    dither_amplitude: float = 0.1
    dither_frequency: float = 1.0
    gain_window: float = 1.0
    min_elasticity: float = 0.05
    high_elasticity: float = 0.2
    elasticity_error: float = 0.05

    def __post_init__(self) -> None:
        if not 0.0 <= self.min_backoff <= self.max_backoff < 1.0:
            raise ValueError("slip target: need 0 <= min_backoff <= max_backoff < 1")
        for name in ("low_confidence_factor", "surface_change_factor"):
            if not 0.0 < getattr(self, name) <= 1.0:
                raise ValueError(f"slip target: {name} must lie in (0, 1]")
        if not 0.0 < self.fallback_creepage <= self.max_creepage < 1.0:
            raise ValueError("slip target: need 0 < fallback_creepage <= max_creepage < 1")
        for name in ("sigma_backoff", "limit_sigma_backoff", "probe_rate", "probe_floor_rate"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"slip target: {name} must be >= 0")
        if not self.estimate_timeout > 0.0:
            raise ValueError("slip target: estimate_timeout must be positive [s]")


def backed_off_creepage(estimate: AdhesionEstimate, parameters: TargetParameters) -> float:
    """The goal s* [-] of the module docstring for one estimate (its status included)."""
    p = parameters
    s_opt = abs(estimate.optimal_creepage)
    limit = abs(estimate.adhesion_limit)
    by_sigma = s_opt - p.sigma_backoff * estimate.optimal_creepage_std
    goal = min(by_sigma, s_opt * (1.0 - p.min_backoff))
    if limit > 0.0:
        goal *= max(1.0 - p.limit_sigma_backoff * estimate.adhesion_limit_std / limit, 0.0)
    if estimate.status == LOW_CONFIDENCE:
        goal *= p.low_confidence_factor
    goal = max(goal, s_opt * (1.0 - p.max_backoff))
    return min(goal, p.max_creepage)


class EstimateGuidedTarget:
    """Creepage target from the stream of estimates of one axle.

    Call :meth:`observe` with every output of the estimator for the axle (estimates and
    statuses, as they arrive) and :meth:`target` once per controller period.

    The target is a level s_c times a dither (1 + a sin(2 pi f t)), ``dither_amplitude`` a
    and ``dither_frequency`` f [Hz]. The dither excites the curve around the operating
    point: without it a controller holding s at the estimated peak shows the estimator one
    point only, and an estimate that echoes the operating point confirms itself (the
    persistent-excitation condition of adaptive control, Astrom & Wittenmark 1995, sec.
    6.2). From the (|s|, |mu|) pairs the estimates report over the last ``gain_window``
    the controller also takes the measured elasticity e = dln|mu|/dln|s| (least squares on
    ln|mu| = c0 + c1 t + e ln|s|, the time term absorbing the drift of mu with speed):
    the slope test of extremum-seeking re-adhesion control (Ariyur & Krstic 2003).

    The level follows the estimate's goal (:func:`backed_off_creepage`) while the estimate
    is reliable - status "ok", a peak inside the search range, and a limit not below the
    adhesion it was measured with (limit + 2 sigma >= |mu|) - rising at the probing rate
    only when the measured elasticity exceeds ``high_elasticity`` (the data say the peak is
    still ahead, whatever the model says). Otherwise the level seeks on the elasticity
    alone: up at the probing rate while e > ``min_elasticity``, held on the flat top, down
    past the peak (e < 0), and back to ``fallback_creepage`` (the commissioning value of
    the installation) while no elasticity can be told from the noise. Falls are
    immediate, rises rate-limited.
    """

    def __init__(self, parameters: TargetParameters | None = None) -> None:
        self.parameters = p = parameters or TargetParameters()
        self.level = p.fallback_creepage
        self.goal: float | None = None
        self.elasticity: float | None = None
        self.surface_changes = 0
        self._last_estimate: float | None = None
        self._window: deque[tuple[float, float, float]] = deque()

    def observe(self, output: Output, now: float) -> None:
        """Take one estimator output at controller time ``now`` [s]."""
        p = self.parameters
        if not isinstance(output, AdhesionEstimate):
            self.goal = None
            self.level = min(self.level, p.fallback_creepage)
            return
        if not (
            math.isfinite(output.optimal_creepage) and math.isfinite(output.adhesion_limit_std)
        ):
            return
        self._last_estimate = now
        creepage, adhesion = abs(output.creepage), abs(output.adhesion)
        if output.surface_change:
            self.surface_changes += 1
            if self._window and adhesion < math.exp(self._window[-1][2]):
                self.level *= p.surface_change_factor  # adhesion lost: release
            self._window.clear()
        if creepage > 0.0 and adhesion > 0.0:
            self._window.append((now, math.log(creepage), math.log(adhesion)))
        while self._window and self._window[0][0] < now - p.gain_window:
            self._window.popleft()
        self.elasticity = self._elasticity()
        limit = abs(output.adhesion_limit)
        reliable = (
            output.status == OK
            and abs(output.optimal_creepage) < p.peakless_creepage
            and limit + 2.0 * output.adhesion_limit_std >= adhesion
        )
        self.goal = backed_off_creepage(output, p) if reliable else None

    def _elasticity(self) -> float | None:
        """e of the class docstring over the window, or None while the window is short or
        e's standard error exceeds ``elasticity_error`` (noise, e.g. at low speed)."""
        p = self.parameters
        window = self._window
        if len(window) < 10 or window[-1][0] - window[0][0] < 0.8 * p.gain_window:
            return None
        data = np.array(window)
        t, ln_s, ln_mu = data[:, 0] - data[-1, 0], data[:, 1], data[:, 2]
        design = np.column_stack([np.ones_like(t), t, ln_s])
        coefficients, residuals, rank, _ = np.linalg.lstsq(design, ln_mu, rcond=None)
        if rank < 3 or residuals.size == 0:
            return None
        variance = float(residuals[0]) / (len(window) - 3)
        error = math.sqrt(variance * float(np.linalg.inv(design.T @ design)[2, 2]))
        return float(coefficients[2]) if error < p.elasticity_error else None

    def target(self, now: float, period: float) -> float:
        """The target creepage magnitude s* [-] for the period of ``period`` [s] at ``now``."""
        p = self.parameters
        if self._last_estimate is None or now - self._last_estimate > p.estimate_timeout:
            self.goal = None
            self.level = min(self.level, p.fallback_creepage)
        e = self.elasticity
        rise = self.level * p.probe_rate * period + p.probe_floor_rate * period
        if self.goal is not None:
            desired = self.goal
            if e is not None and e > p.high_elasticity:
                desired = max(desired, self.level + rise)
        elif e is None:
            desired = p.fallback_creepage
        elif e > p.min_elasticity:
            desired = self.level + rise
        elif e < 0.0:
            desired = self.level * (1.0 - p.probe_rate * period)
        else:
            desired = self.level
        self.level = desired if desired <= self.level else min(desired, self.level + rise)
        self.level = min(self.level, p.max_creepage)
        dither = 1.0 + p.dither_amplitude * math.sin(2.0 * math.pi * p.dither_frequency * now)
        return self.level * dither


@dataclass
class FixedTarget:
    """A constant creepage target ``creepage`` [-] (the fixed-creepage controller)."""

    creepage: float

    def observe(self, output: Output, now: float) -> None:
        """Ignores the estimate (the interface of :class:`EstimateGuidedTarget`)."""

    def target(self, now: float, period: float) -> float:
        """The constant target [-]."""
        return self.creepage
