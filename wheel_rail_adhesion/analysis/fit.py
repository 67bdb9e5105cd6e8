"""Close the loop with measured data: the residual of the base model, the effects it lacks,
the model with them, and the error before and after.

1. The measured pairs (s, mu) come from the very code the estimator runs (aligner and
   windowed wheelset balance, :mod:`wheel_rail_adhesion.estimation.measurement`).
2. The base model — a friction law inside Polach's model — is fitted by least squares.
3. Each candidate effect (:mod:`wheel_rail_adhesion.physics.effects`) is fitted jointly with the
   law. Its worth is judged held-out: blocked cross-validation over time (contiguous
   folds, so neighbouring samples do not leak across the split; Roberts et al. 2017:
   :mod:`~wheel_rail_adhesion.analysis.scoring`), and by the Bayesian information
   criterion; the gates it must pass are :mod:`wheel_rail_adhesion.analysis.gates`.
4. Forward selection (:mod:`wheel_rail_adhesion.analysis.selection`) adds effects one
   at a time under those gates; a change of surface is no effect but a split of the
   series into segments, each with its own law (:attr:`MeasuredSeries.changes`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.errors import RecordingError
from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.estimation.estimator import (
    CHANNEL_DELAY_KEYS,
    NO_EFFECT,
    AdhesionEstimator,
    EstimatorConfig,
)
from wheel_rail_adhesion.estimation.samples import Sample
from wheel_rail_adhesion.physics.effects import Drivers, Effect

Array = NDArray[np.float64]

MIN_CREEPAGE = 3e-4
"""Pairs with |s| below this carry no information on the friction law and are left out [-]."""
CV_FOLDS = 5
"""Contiguous folds of the blocked cross-validation."""
TRANSITION = 0.5
"""Half-width of the stretch around a change of surface left out of the fits [s] (the
change-point test's window, :data:`~wheel_rail_adhesion.analysis.segments.STEP_WINDOW`)."""
FIT_FTOL = 1e-6
"""The least squares stop when a step lowers the cost by less than this share of it [-]
(scipy's ``ftol``). A parameter drifting towards a bound of its range (its unbounded
coordinate to infinity) lowers the cost by ever less each step; a BIC moves by n ftol and
a held-out RMSE by ftol/2 of itself, far inside the gates' margins."""


@dataclass(frozen=True)
class MeasuredSeries:
    """Measured pairs of one axle: t [s], V [m/s], s [-], mu [-] and its variance; the
    surface segment of each pair (0 before the first change of surface, then 1, ...)."""

    axle: str
    t: Array
    vehicle_speed: Array
    creepage: Array
    adhesion: Array
    adhesion_var: Array
    normal_load: float
    changes: tuple[float, ...] = ()

    def __len__(self) -> int:
        return len(self.t)

    @property
    def segment(self) -> NDArray[np.intp]:
        """Index of the surface segment of each pair (split at :attr:`changes` [s])."""
        return np.searchsorted(np.asarray(self.changes, float), self.t, side="right")

    @property
    def n_segments(self) -> int:
        return len(self.changes) + 1

    @property
    def settled(self) -> NDArray[np.bool_]:
        """The pairs further than :data:`TRANSITION` from every change of surface: the
        ones the laws and effects are fitted to and scored on. Around a change the rail
        is neither surface (a water film building up, a slip controller overshooting as
        the adhesion drops), and the change-point test places the change only to within
        its window; the effects are still stepped through the transition."""
        keep = np.ones(len(self.t), bool)
        for change in self.changes:
            keep &= np.abs(self.t - change) > TRANSITION
        return keep

    def drivers(self) -> Drivers:
        return Drivers(self.t, self.vehicle_speed, self.creepage, self.adhesion, self.normal_load)


def measure(
    samples: Iterable[Sample],
    rig: RigParameters,
    config: EstimatorConfig | None = None,
    *,
    axle: str | None = None,
    delays: Mapping[str, float] | None = None,
    wheel_speed_delay: float = 0.0,
) -> MeasuredSeries:
    """The estimator's measurements of ``axle`` (default: the first) over ``samples``.

    ``delays`` [s]: stamping delays by key (:data:`CHANNEL_DELAY_KEYS`; a channel stamped
    d late shows at stamp t the value of t - d); ``wheel_speed_delay`` the older form.
    """
    config = config or EstimatorConfig()
    axle = axle or rig.axles[0]
    wanted = {k: 0.0 for k in CHANNEL_DELAY_KEYS.values()} | dict(delays or {})
    if wheel_speed_delay:
        wanted["wheel_speed_delay"] = wheel_speed_delay
    # the plain measurement, or shifted by the candidate delays: effects fitted earlier
    # (a model.yaml as --params) must not bias what the analyser fits anew
    plain = replace(config, effect=NO_EFFECT, effects=(), effect_parameters={})
    estimator = AdhesionEstimator(
        rig,
        replace(
            plain,
            wheel_speed_delay=wanted["wheel_speed_delay"],
            vehicle_speed_delay=wanted["vehicle_speed_delay"],
            brake_torque_delay=wanted["brake_torque_delay"],
        ),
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
    return series_of(axle, cols, rig.normal_load)


def series_of(axle: str, rows: Array, normal_load: float) -> MeasuredSeries:
    """A series from rows (t [s], V [m/s], s [-], mu [-], var(mu) [-^2])."""
    t, v, s, mu, var = (np.ascontiguousarray(c) for c in rows.T)
    return MeasuredSeries(axle, t, v, s, mu, var, normal_load)


@dataclass(frozen=True)
class Fit:
    """A fitted model: law parameters (unbounded u; of the first segment, all segments in
    ``segment_law_u``), effect parameters (physical), errors."""

    effect: str
    law_u: Array
    effect_parameters: dict[str, float]
    prediction: Array
    rmse: float
    bic: float
    n_parameters: int
    segment_law_u: tuple[Array, ...] = ()


class CreepModel:
    """Friction law in Polach's model, one per surface segment, with effects shared
    across the segments; fitted to a series. Several effects add their creepage shifts
    and multiply their friction scales."""

    def __init__(
        self,
        curve: CreepCurve,
        effect: Effect | Sequence[Effect] | None = None,
        *,
        n_segments: int = 1,
    ) -> None:
        self.curve = curve
        effects = [] if effect is None else [effect] if isinstance(effect, Effect) else effect
        self.effects = [e for e in effects if e.changes_prediction]
        self.effect = self.effects[-1] if self.effects else None
        self.effect_parameters = tuple(p for e in self.effects for p in e.parameters)
        self.n_segments = n_segments

    @property
    def n_law(self) -> int:
        return self.curve.dim * self.n_segments

    @property
    def n_parameters(self) -> int:
        return self.n_law + len(self.effect_parameters)

    def starts(
        self, series: MeasuredSeries, warm: Mapping[str, float] | None = None
    ) -> list[Array]:
        """Starting vectors: the law's prior in every segment, the earlier effects at
        ``warm`` (their fitted values), the newest effect at each of its starting points."""
        law = np.tile(self.curve.prior_mean(), self.n_segments)
        if not self.effect_parameters:
            return [law]
        assert self.effect is not None
        warm = dict(warm or {})
        earlier = {p.name: warm.get(p.name, p.default) for p in self.effect_parameters}
        return [
            np.concatenate(
                [law, [p.to_unbounded((earlier | start)[p.name]) for p in self.effect_parameters]]
            )
            for start in self.effect.starts(series.drivers())
        ]

    def split(self, z: Array) -> tuple[Array, dict[str, float]]:
        """(law rows (n_segments, dim) in unbounded u, physical effect parameters)."""
        law = z[: self.n_law].reshape(self.n_segments, self.curve.dim)
        eff = {
            p.name: float(p.from_unbounded(z[self.n_law + i]))
            for i, p in enumerate(self.effect_parameters)
        }
        return law, eff

    def segment_of(self, series: MeasuredSeries) -> NDArray[np.intp]:
        """The law row (surface segment) of each measurement of ``series``."""
        return np.minimum(series.segment, self.n_segments - 1)

    def predict(self, z: Array, series: MeasuredSeries) -> Array:
        """Predicted mu [-] at every measurement of ``series`` for parameters ``z``."""
        law, eff = self.split(z)
        shift, scale = effect_series(self.effects, eff, series)
        rows = law[0] if self.n_segments == 1 else law[self.segment_of(series)]
        return self.curve.adhesion(
            rows, series.creepage + shift, series.vehicle_speed, friction_scale=scale
        )

    def fit(
        self,
        series: MeasuredSeries,
        mask: NDArray[np.bool_] | None = None,
        start: Array | None = None,
        warm: Mapping[str, float] | None = None,
    ) -> Array:
        """Least-squares parameters on the measurements selected by ``mask`` (and
        settled: :attr:`MeasuredSeries.settled`)."""
        starts = self.starts(series, warm) if start is None else [start]
        return min((self.fit_from(series, z0, mask) for z0 in starts), key=lambda r: r[1])[0]

    def fit_from(
        self, series: MeasuredSeries, z0: Array, mask: NDArray[np.bool_] | None = None
    ) -> tuple[Array, float]:
        """(least-squares parameters, final cost) from the start ``z0``, on the settled
        measurements selected by ``mask``: one start of :meth:`fit`, a task of its own."""
        used = series.settled if mask is None else mask & series.settled

        def residual(z: Array) -> Array:
            return (self.predict(z, series) - series.adhesion)[used]

        def jacobian(z: Array) -> Array:
            return self.jacobian(z, series)[used]

        result = least_squares(
            residual, z0, jac=jacobian, method="trf", x_scale=1.0, ftol=FIT_FTOL, max_nfev=400
        )
        return result.x, float(result.cost)

    def jacobian(self, z: Array, series: MeasuredSeries) -> Array:
        """d mu / d z at every measurement of ``series``, (n, len(z)): forward differences
        with the steps of scipy's '2-point' scheme. A law parameter moves only its own
        segment's predictions and leaves the effects' series as they are, so the law
        columns of a segment come from one batched evaluation of the curve (rows
        (dim, 1, dim) against that segment's pairs); each effect parameter takes one
        prediction of its own (against the unmoved prediction, the batch's first row)."""
        step = _forward_steps(z)
        law, eff = self.split(z)
        shift, scale = effect_series(self.effects, eff, series)
        creepage, speed = series.creepage + shift, series.vehicle_speed
        jac = np.zeros((len(series), len(z)))
        base = np.empty(len(series))
        segment = self.segment_of(series)
        dim = self.curve.dim
        for k in range(self.n_segments):
            idx = np.flatnonzero(segment == k)
            h = step[k * dim : (k + 1) * dim]
            rows = np.vstack([law[k], law[k] + np.diag(h)])[:, None, :]
            mu = self.curve.adhesion(rows, creepage[idx], speed[idx], friction_scale=scale[idx])
            jac[idx, k * dim : (k + 1) * dim] = ((mu[1:] - mu[0]) / h[:, None]).T
            base[idx] = mu[0]
        if self.effect_parameters:
            for i in range(self.n_law, len(z)):
                moved = z.copy()
                moved[i] += step[i]
                jac[:, i] = (self.predict(moved, series) - base) / step[i]
        return jac


def _forward_steps(z: Array) -> Array:
    """Forward-difference steps of scipy's '2-point' scheme: sqrt(eps) max(1, |z|), signed
    as z (+ at 0), rounded to what z + h represents (Nocedal & Wright 2006, sec. 8.1)."""
    sign = np.where(z >= 0.0, 1.0, -1.0)
    h = math.sqrt(np.finfo(float).eps) * sign * np.maximum(1.0, np.abs(z))
    return (z + h) - z


def effect_series(
    effects: Sequence[Effect], parameters: Mapping[str, float], series: MeasuredSeries
) -> tuple[Array, Array]:
    """(creepage shift [-], friction scale [-]) of ``effects`` with ``parameters`` at every
    measurement of ``series``: the shifts add, the scales multiply."""
    n = len(series)
    shift, scale = np.zeros(n), np.ones(n)
    drivers = series.drivers()
    for effect in effects:
        ds, ms = effect.series(dict(parameters) | effect.fixed_values(drivers), drivers)
        shift, scale = shift + ds, scale * ms
    return shift, scale


def _bic(residual: Array, k: int) -> float:
    """BIC = n ln(RSS/n) + k ln n of a Gaussian least-squares fit (Schwarz 1978)."""
    n = len(residual)
    return n * math.log(max(float(residual @ residual) / n, 1e-300)) + k * math.log(n)


def finish_fit(
    model: CreepModel, series: MeasuredSeries, name: str, z: Array, extra_parameters: int = 0
) -> Fit:
    """The :class:`Fit` of ``model`` at its fitted parameters ``z``: in-sample RMSE and BIC."""
    pred = model.predict(z, series)
    r = (pred - series.adhesion)[series.settled]
    law, eff = model.split(z)
    k = model.n_parameters + extra_parameters
    rmse = float(np.sqrt(np.mean(r * r)))
    return Fit(name, law[0], eff, pred, rmse, _bic(r, k), k, tuple(law))


@dataclass
class CandidateScore:
    """How one model did: held-out and in-sample RMSE [-], BIC, fitted parameters (of the
    effect added; ``fit`` holds all), and the series it was measured on."""

    effect: str
    cv_rmse: float
    rmse: float
    bic: float
    parameters: dict[str, float]
    fit: Fit | None = field(default=None, repr=False)
    series: MeasuredSeries | None = field(default=None, repr=False)
    effects: tuple[str, ...] = ()
    """Every effect of the model, in the order added (the last one is ``effect``)."""
    delays: dict[str, float] = field(default_factory=dict)
    """Stamping delays [s] the series was measured with."""


@dataclass
class Analysis:
    """The outcome: the effects chosen in order, every step's score and candidates."""

    law: str
    curve: CreepCurve
    base: CandidateScore
    candidates: dict[str, CandidateScore]
    effect: str
    steps: list[CandidateScore] = field(default_factory=list)
    """The model after each effect added, in order (empty: ``none``)."""
    rounds: list[dict[str, CandidateScore]] = field(default_factory=list)
    """Every candidate's score in each round of the forward selection."""
    surface_changes: tuple[float, ...] = ()
    """Stamps [s] (header.stamp's clock) where the surface changed: the segments' edges."""

    @property
    def chosen(self) -> CandidateScore:
        return self.steps[-1] if self.steps else self.base

    @property
    def effects(self) -> tuple[str, ...]:
        return tuple(s.effect for s in self.steps)

    def base_prediction(self, series: MeasuredSeries) -> Array:
        """The base model's mu [-] at the measurements of ``series``."""
        assert self.base.fit is not None
        model = CreepModel(self.curve, n_segments=series.n_segments)
        z = np.concatenate(self.base.fit.segment_law_u or (self.base.fit.law_u,))
        return model.predict(z, series)
