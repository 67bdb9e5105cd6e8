"""Close the loop with measured data: the residual of the base model, the effect it lacks,
the model with that effect, and the error before and after.

1. The measured pairs (s, mu) come from the very code the estimator runs (aligner and
   windowed wheelset balance, :mod:`wheel_rail_adhesion.estimation.measurement`).
2. The base model — a friction law inside Polach's model — is fitted by least squares.
3. Each candidate effect (:mod:`wheel_rail_adhesion.physics.effects`) is fitted jointly with the
   law. Its worth is judged held-out: blocked cross-validation over time (contiguous
   folds, so neighbouring samples do not leak across the split; Roberts et al. 2017), and
   by the Bayesian information criterion. An effect is chosen only when it lowers the
   held-out error by a clear margin AND the BIC; otherwise the answer is ``none``.
4. The chosen effect is refitted on all data; errors before and after are reported.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.errors import ConfigurationError, RecordingError
from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.estimation.estimator import (
    NO_EFFECT,
    AdhesionEstimator,
    EstimatorConfig,
    make_contact,
)
from wheel_rail_adhesion.estimation.samples import Sample
from wheel_rail_adhesion.physics.effects import EFFECTS, Drivers, Effect, SensorDelay

Array = NDArray[np.float64]

MIN_CREEPAGE = 3e-4
"""Pairs with |s| below this carry no information on the friction law and are left out [-]."""
CV_FOLDS = 5
"""Contiguous folds of the blocked cross-validation."""
CV_MARGIN = 0.8
"""A candidate must bring the held-out RMSE below this fraction of the base model's."""
BIC_MARGIN = 10.0
"""...and lower the BIC by at least this much ("very strong" evidence above 10, Kass &
Raftery 1995)."""
DELAY_GRID = np.round(np.arange(-0.06, 0.0601, 0.005), 3) + 0.0  # 0 exactly, not -2.8e-17
"""Wheel-speed delays tried by the sensor-delay candidate [s]."""


@dataclass(frozen=True)
class MeasuredSeries:
    """Measured pairs of one axle: t [s], V [m/s], s [-], mu [-] and its variance."""

    axle: str
    t: Array
    vehicle_speed: Array
    creepage: Array
    adhesion: Array
    adhesion_var: Array
    normal_load: float

    def __len__(self) -> int:
        return len(self.t)

    def drivers(self) -> Drivers:
        return Drivers(self.t, self.vehicle_speed, self.creepage, self.adhesion, self.normal_load)


def measure(
    samples: Iterable[Sample],
    rig: RigParameters,
    config: EstimatorConfig | None = None,
    *,
    axle: str | None = None,
    wheel_speed_delay: float = 0.0,
) -> MeasuredSeries:
    """The estimator's measurements of ``axle`` (default: the first) over ``samples``.

    ``wheel_speed_delay`` [s]: the wheel-speed stamps describe t - delay (sensor lag).
    """
    config = config or EstimatorConfig()
    axle = axle or rig.axles[0]
    # the plain measurement, or shifted by the candidate delay: effects fitted earlier
    # (a model.yaml as --params) must not bias what the analyser fits anew
    delay = {"wheel_speed_delay": wheel_speed_delay} if wheel_speed_delay else {}
    estimator = AdhesionEstimator(
        rig,
        replace(config, effect=SensorDelay.name if delay else NO_EFFECT, effect_parameters=delay),
    )
    pairs = [m for m in estimator.measurements(samples, axle) if abs(m.creepage) >= MIN_CREEPAGE]
    if len(pairs) < 4 * CV_FOLDS:
        raise RecordingError(
            f"axle {axle}: only {len(pairs)} measurements with creepage; "
            "the recording has no braking or traction to analyse"
        )
    cols = np.array(
        [(m.stamp, m.vehicle_speed, m.creepage, m.adhesion, m.adhesion_var) for m in pairs]
    )
    return MeasuredSeries(axle, *cols.T, normal_load=rig.normal_load)


@dataclass(frozen=True)
class Fit:
    """A fitted model: law parameters (unbounded u), effect parameters (physical), errors."""

    effect: str
    law_u: Array
    effect_parameters: dict[str, float]
    prediction: Array
    rmse: float
    bic: float
    n_parameters: int


class CreepModel:
    """Friction law in Polach's model, optionally with one effect, fitted to a series."""

    def __init__(self, curve: CreepCurve, effect: Effect | None = None) -> None:
        self.curve = curve
        self.effect = effect
        self.effect_parameters = (
            () if effect is None or not effect.changes_prediction else effect.parameters
        )

    @property
    def n_parameters(self) -> int:
        return self.curve.dim + len(self.effect_parameters)

    def starts(self, series: MeasuredSeries) -> list[Array]:
        """Starting vectors: the law's prior with each of the effect's starting points."""
        law = self.curve.prior_mean()
        if not self.effect_parameters:
            return [law]
        assert self.effect is not None
        return [
            np.concatenate([law, [p.to_unbounded(start[p.name]) for p in self.effect_parameters]])
            for start in self.effect.starts(series.drivers())
        ]

    def split(self, z: Array) -> tuple[Array, dict[str, float]]:
        law = z[: self.curve.dim]
        eff = {
            p.name: float(p.from_unbounded(z[self.curve.dim + i]))
            for i, p in enumerate(self.effect_parameters)
        }
        return law, eff

    def predict(self, z: Array, series: MeasuredSeries) -> Array:
        """Predicted mu [-] at every measurement of ``series`` for parameters ``z``."""
        law, eff = self.split(z)
        shift, scale = (np.zeros(len(series)), np.ones(len(series)))
        if self.effect_parameters:
            assert self.effect is not None
            drivers = series.drivers()
            shift, scale = self.effect.series(eff | self.effect.fixed_values(drivers), drivers)
        return self.curve.adhesion(
            law, series.creepage + shift, series.vehicle_speed, friction_scale=scale
        )

    def fit(
        self, series: MeasuredSeries, mask: Array | None = None, start: Array | None = None
    ) -> Array:
        """Least-squares parameters on the measurements selected by ``mask``."""
        mask = np.ones(len(series), bool) if mask is None else mask
        starts = self.starts(series) if start is None else [start]

        def residual(z: Array) -> Array:
            return (self.predict(z, series) - series.adhesion)[mask]

        results = [
            least_squares(residual, z0, method="trf", x_scale=1.0, max_nfev=400) for z0 in starts
        ]
        return min(results, key=lambda r: r.cost).x


def _bic(residual: Array, k: int) -> float:
    """BIC = n ln(RSS/n) + k ln n of a Gaussian least-squares fit (Schwarz 1978)."""
    n = len(residual)
    return n * math.log(max(float(residual @ residual) / n, 1e-300)) + k * math.log(n)


def fit_model(model: CreepModel, series: MeasuredSeries, name: str) -> Fit:
    """Fit on all data and report in-sample RMSE and BIC."""
    z = model.fit(series)
    pred = model.predict(z, series)
    r = pred - series.adhesion
    law, eff = model.split(z)
    return Fit(
        name,
        law,
        eff,
        pred,
        float(np.sqrt(np.mean(r * r))),
        _bic(r, model.n_parameters),
        model.n_parameters,
    )


def blocked_cv_rmse(
    model: CreepModel, series: MeasuredSeries, start: Array, folds: int = CV_FOLDS
) -> float:
    """Held-out RMSE [-]: each contiguous block predicted by a fit on the others."""
    edges = np.linspace(0, len(series), folds + 1).astype(int)
    squared = 0.0
    for lo, hi in itertools.pairwise(edges):
        held = np.zeros(len(series), bool)
        held[lo:hi] = True
        z = model.fit(series, mask=~held, start=start)
        r = (model.predict(z, series) - series.adhesion)[held]
        squared += float(r @ r)
    return math.sqrt(squared / len(series))


@dataclass
class CandidateScore:
    """How one candidate did: held-out and in-sample RMSE [-], BIC, fitted parameters."""

    effect: str
    cv_rmse: float
    rmse: float
    bic: float
    parameters: dict[str, float]
    fit: Fit | None = field(default=None, repr=False)
    series: MeasuredSeries | None = field(default=None, repr=False)


@dataclass
class Analysis:
    """The outcome: the chosen effect and every candidate's score."""

    law: str
    curve: CreepCurve
    base: CandidateScore
    candidates: dict[str, CandidateScore]
    effect: str

    @property
    def chosen(self) -> CandidateScore:
        return self.base if self.effect == "none" else self.candidates[self.effect]

    def base_prediction(self, series: MeasuredSeries) -> Array:
        """The base model's mu [-] at the measurements of ``series``."""
        assert self.base.fit is not None
        return CreepModel(self.curve).predict(self.base.fit.law_u, series)


def score_candidate(
    curve: CreepCurve, series: MeasuredSeries, effect: Effect | None, name: str
) -> CandidateScore:
    model = CreepModel(curve, effect)
    fit = fit_model(model, series, name)
    start = np.concatenate(
        [
            fit.law_u,
            [p.to_unbounded(fit.effect_parameters[p.name]) for p in model.effect_parameters],
        ]
    )
    cv = blocked_cv_rmse(model, series, start)
    return CandidateScore(name, cv, fit.rmse, fit.bic, fit.effect_parameters, fit, series)


def score_sensor_delay(
    curve: CreepCurve,
    samples: Sequence[Sample],
    rig: RigParameters,
    config: EstimatorConfig,
    axle: str,
) -> CandidateScore:
    """Sensor delay: re-measure with each delay of DELAY_GRID, keep the best in-sample fit;
    its held-out error refits the law only (the delay counts as one more parameter)."""
    best: tuple[float, float, MeasuredSeries, Fit] | None = None
    model = CreepModel(curve)
    for delay in DELAY_GRID:
        series = measure(samples, rig, config, axle=axle, wheel_speed_delay=float(delay))
        fit = fit_model(model, series, "sensor_delay")
        if best is None or fit.rmse < best[0]:
            best = (fit.rmse, float(delay), series, fit)
    assert best is not None
    _, delay, series, fit = best
    cv = blocked_cv_rmse(model, series, fit.law_u)
    r = fit.prediction - series.adhesion
    bic = _bic(r, model.n_parameters + 1)
    params = {"wheel_speed_delay": delay}
    return CandidateScore(
        "sensor_delay",
        cv,
        fit.rmse,
        bic,
        params,
        Fit("sensor_delay", fit.law_u, params, fit.prediction, fit.rmse, bic, fit.n_parameters + 1),
        series,
    )


def analyze_samples(
    samples: Sequence[Sample],
    rig: RigParameters,
    *,
    law: str = "polach_exponential",
    config: EstimatorConfig | None = None,
    axle: str | None = None,
    candidates: Sequence[str] | None = None,
) -> Analysis:
    """Fit the base model, score every candidate effect, choose one or ``none``."""
    config = config or EstimatorConfig()
    axle = axle or rig.axles[0]
    contact = make_contact(rig, config)
    # the batch fit separates k_A and k_S reliably: always free here, so that a rig with
    # Polach's k_S < k_A is not mistaken for one with an effect
    curve = CreepCurve(law, contact, slip_area_ratio=None)
    series = measure(samples, rig, config, axle=axle)
    base = score_candidate(curve, series, None, "none")
    names = list(EFFECTS) if candidates is None else list(candidates)
    unknown = [n for n in names if n not in EFFECTS]
    if unknown:
        raise ConfigurationError(f"unknown effect(s) {unknown}; known: {', '.join(EFFECTS)}")
    scores: dict[str, CandidateScore] = {}
    for name in names:
        if name == SensorDelay.name:  # an effect on the measurement: re-measure
            scores[name] = score_sensor_delay(curve, samples, rig, config, axle)
        else:
            scores[name] = score_candidate(curve, series, EFFECTS[name], name)
    return Analysis(law, curve, base, scores, choose_effect(base, scores))


def choose_effect(base: CandidateScore, scores: Mapping[str, CandidateScore]) -> str:
    """The candidate with the lowest held-out error among those that earn their
    parameters (CV_MARGIN and BIC_MARGIN), else 'none'."""
    earning = [
        s
        for s in scores.values()
        if s.cv_rmse < CV_MARGIN * base.cv_rmse and s.bic < base.bic - BIC_MARGIN
    ]
    if not earning:
        return "none"
    return min(earning, key=lambda s: s.cv_rmse).effect
