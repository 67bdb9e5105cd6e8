"""Extended Kalman filter on the parameters of one creep curve (friction law in Polach).

State: the unbounded parameter vector u of a :class:`~wheel_rail_adhesion.estimation.creep_curve.
CreepCurve` (law parameters, k_A, k_S), a random walk so that a change of surface can be
followed. Measurement: the adhesion coefficient from the wheelset balance at the measured
creepage, z = mu_meas, h(u) = mu_Polach(s_meas, V; u).

Why the parameters, with the wheelset balance as the measurement equation: the wheelset
dynamics are stiff — J*V/(n*Q*R^2*dmu/ds) is about 2 ms in the creep region, shorter than
the 5 ms sample period — so carrying omega as a state would need an implicit integrator
inside the filter and adds nothing the windowed fit of omega does not give
(:mod:`wheel_rail_adhesion.estimation.measurement`).

Why extended rather than unscented: the parameter process is a random walk (F = I), so
the predict step is exact; the measurement is scalar and smooth in u, and its Jacobian
comes from one vectorised call. A UKF was tried: its sigma points, spread over the wide
prior, land where the bounded coordinates saturate (a law that no longer falls), their
gradients vanish and the filter sticks to a curve without a peak. The non-linear part
that matters most — the maximum over creepage — is in the output, and there the limit's
spread is propagated by the unscented transform
(:mod:`wheel_rail_adhesion.estimation.limit_propagation`).

Errors in the measured creepage enter the measurement variance through the local slope,
R = var(mu) + (dmu/ds)^2 var(s) + model_noise^2 (the effective-variance treatment of
errors in variables). Innovations beyond the gate (chi-square, ``gate_probability``) are
outliers; more than ``change_detection_count`` outliers in a row mean the surface has
changed, and the covariance is re-opened to the prior's so the filter follows the new
surface. Outliers within :data:`CHANGE_HOLDOFF` of a change, or at |s| below
:data:`CHANGE_MIN_CREEPAGE`, do not count: at braking onset the
filter is still settling on the initial slope, and a curve's friction is not yet seen there.
No variance grows past the prior's — not by re-opening (each diagonal is raised to the
prior's, never added to it) nor by the random walk — so repeated changes cannot run away
to a covariance whose sigma points leave the physical curves. An outlier is not dropped
but down-weighted (Huber's bounded influence: R is raised until the innovation sits on the
gate), so a spike moves little while a real change still pulls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from filterpy.kalman import KalmanFilter
from numpy.typing import NDArray
from scipy.stats import chi2

from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.estimation.measurement import AdhesionMeasurement

Array = NDArray[np.float64]

_JACOBIAN_STEP = 1e-4
"""Forward-difference step of the Jacobian in unbounded coordinates [-]."""
_CREEPAGE_STEP = 1e-6
"""Step of the local slope dmu/ds [-]."""
CHANGE_HOLDOFF = 1.0
"""Time after a change of surface during which outliers do not count towards another [s]:
the re-opened filter is still learning the new curve, and its outliers then are its own
settling, not another surface (without it: cascades of 30-110 changes within seconds)."""
CHANGE_MIN_CREEPAGE = 1e-3
"""|s| below which outliers do not count towards a change of surface [-]: a tenth of the
smallest optimal creepage of Polach's sets on the bundled rig (wet, ~0.01), where the curve
is still on Kalker's initial slope and tells the friction little (without it: false changes at
braking onset)."""


@dataclass(frozen=True)
class FilterSettings:
    """Noise levels and thresholds of one law filter.

    model_noise: std of what the creep curve cannot represent [-, adhesion coefficient].
    parameter_drift: random-walk std of each unbounded parameter [1/sqrt(s)].
    prior_spread: prior std of each unbounded parameter [-] (~x2.7 in a log coordinate).
    gate_probability: chi-square probability of the innovation gate [-].
    change_detection_count: consecutive gated innovations that signal a new surface.
    """

    model_noise: float = 0.004
    parameter_drift: float = 0.02
    prior_spread: float = 1.0
    gate_probability: float = 0.999
    change_detection_count: int = 3

    def __post_init__(self) -> None:
        if not (self.model_noise > 0 and self.parameter_drift >= 0 and self.prior_spread > 0):
            raise ValueError("model_noise, prior_spread must be > 0 and parameter_drift >= 0")
        if not 0.5 < self.gate_probability < 1.0:
            raise ValueError("gate_probability must lie in (0.5, 1)")
        if self.change_detection_count < 1:
            raise ValueError("change_detection_count must be >= 1")


@dataclass(frozen=True, slots=True)
class FilterStep:
    """Outcome of one measurement update: innovation y [-], its variance S, the
    normalised innovation squared, the Gaussian log-likelihood, whether it was used, and
    whether it triggered a change of surface."""

    innovation: float
    innovation_var: float
    nis: float
    log_likelihood: float
    accepted: bool
    surface_change: bool


def _scalar_inverse(s: Array) -> Array:
    """Inverse of the 1x1 innovation covariance: its reciprocal (filterpy's ``inv`` hook;
    a general matrix inverse costs more than the rest of the update)."""
    return 1.0 / s


class LawFilter:
    """The EKF of one creep curve (see module docstring).

    The update is filterpy's Kalman update on the measurement linearised at the mean,
    z - h(x) + H x with H = dh/du: the extended Kalman filter's update, exactly, through a
    :class:`~filterpy.kalman.KalmanFilter` (whose ``inv`` takes the scalar reciprocal).
    """

    def __init__(self, curve: CreepCurve, settings: FilterSettings | None = None) -> None:
        self.curve = curve
        self._ekf = KalmanFilter(dim_x=curve.dim, dim_z=1)
        self._ekf.inv = _scalar_inverse
        n = curve.dim
        # rows of one vectorised evaluation: the mean, one forward step per parameter, and
        # the mean at a slightly larger creepage for the local slope dmu/ds
        self._state_steps = np.vstack([np.zeros(n), np.eye(n) * _JACOBIAN_STEP, np.zeros(n)])
        self._creepage_steps = _CREEPAGE_STEP * np.r_[np.zeros(n + 1), 1.0]
        self._identity = np.eye(n)
        self.retune(settings or FilterSettings())
        self.reset()

    def retune(self, settings: FilterSettings) -> None:
        """New noise levels and thresholds; the state and covariance stay."""
        self.settings = settings
        self._prior_cov = np.eye(self.curve.dim) * settings.prior_spread**2
        self._gate = float(chi2.ppf(settings.gate_probability, df=1))
        self._prior_var = settings.prior_spread**2

    @property
    def gate(self) -> float:
        """NIS of the outlier gate [-] (chi-square, one degree of freedom)."""
        return self._gate

    def reset(self) -> None:
        """Back to the prior (after a time jump)."""
        self._ekf.x = self.curve.prior_mean()
        self._ekf.P = self._prior_cov.copy()
        self._last_stamp: float | None = None
        self._outlier_run = 0
        self._changed_at = -math.inf
        self.surface_changes = 0

    @property
    def mean(self) -> Array:
        """Posterior mean of the unbounded parameters."""
        return self._ekf.x

    @property
    def covariance(self) -> Array:
        """Posterior covariance of the unbounded parameters."""
        return self._ekf.P

    def predict(self, stamp: float) -> None:
        """Random walk of the parameters up to ``stamp`` [s]: x stays, P += Q*dt.

        This is filterpy's EKF predict with F = I and no control input, written out: its
        products with the identity cost more than the step itself on the hot path.
        """
        if self._last_stamp is not None:
            dt = min(max(stamp - self._last_stamp, 0.0), 1.0)
            ekf = self._ekf
            # the random walk stops where a variance reaches the prior's
            p = ekf.P.copy()
            diagonal = p.reshape(-1)[:: self.curve.dim + 1]  # a view of P's diagonal
            diagonal += (diagonal < self._prior_var) * (self.settings.parameter_drift**2 * dt)
            ekf.P = p
        self._last_stamp = stamp

    def update(self, m: AdhesionMeasurement, friction_scale: float = 1.0) -> FilterStep:
        """Predict to the measurement's stamp, test the innovation, and update.

        ``friction_scale``: an effect's factor on the law's friction (default none).
        """
        self.predict(m.stamp)
        h, jac, slope = self._linearise(m, friction_scale)
        r = m.adhesion_var + slope * slope * m.creepage_var + self.settings.model_noise**2
        y = m.adhesion - h
        step = self._test(y, jac, r)
        if step.accepted:
            self._outlier_run = 0
        elif abs(m.creepage) >= CHANGE_MIN_CREEPAGE and (
            m.stamp >= self._changed_at + CHANGE_HOLDOFF
        ):
            self._outlier_run += 1
        if self._outlier_run > self.settings.change_detection_count:  # a new surface
            raise_to = np.maximum(self._prior_var - np.diag(self._ekf.P), 0.0)
            self._ekf.P = self._ekf.P + np.diag(raise_to)
            self.surface_changes += 1
            self._changed_at = m.stamp
            step = replace(self._test(y, jac, r), surface_change=True)
            self._outlier_run = 0 if step.accepted else 1
        if not step.accepted:  # Huber: raise R until the innovation sits on the gate
            r += step.innovation_var * (step.nis / self._gate - 1.0)
        self._ekf.update(y + jac @ self._ekf.x, R=np.array([[r]]), H=jac)
        return step

    def _test(self, y: float, jac: Array, r: float) -> FilterStep:
        """Innovation statistics and the gate decision for innovation ``y``."""
        s = float((jac @ self._ekf.P @ jac.T)[0, 0]) + r
        nis = y * y / s
        log_likelihood = -0.5 * (min(nis, self._gate) + math.log(2.0 * math.pi * s))
        return FilterStep(y, s, nis, log_likelihood, nis <= self._gate, False)

    def _linearise(
        self, m: AdhesionMeasurement, friction_scale: float
    ) -> tuple[float, Array, float]:
        """h(u), dh/du (1, dim) and dmu/ds at the measurement, in one vectorised call."""
        n = self.curve.dim
        sign = 1.0 if m.creepage >= 0 else -1.0  # mu is odd in s: evaluate |s|, restore sign
        ds = sign * _CREEPAGE_STEP
        mu = sign * self.curve.adhesion_magnitude(
            self._ekf.x + self._state_steps,
            abs(m.creepage) + self._creepage_steps,
            m.vehicle_speed,
            float(friction_scale),
        )
        jac = ((mu[1 : n + 1] - mu[0]) / _JACOBIAN_STEP)[None, :]
        return float(mu[0]), jac, float((mu[-1] - mu[0]) / ds)
