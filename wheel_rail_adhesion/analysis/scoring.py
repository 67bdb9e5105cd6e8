"""A candidate model's score: its fit from every start and its held-out error, as tasks.

A candidate (the law per surface segment with some effects) is fitted by least squares
from each of its starting points, the best kept; its worth is the RMSE of blocked
cross-validation over time (contiguous folds, so that neighbouring samples do not leak
across the split; Roberts et al. 2017), each fold refitted from the full fit.

:class:`ScoredRound` makes each start's fit and each fold a task of its own on a pool, so
that a round's long candidate (thermal: four starts, five folds) spreads over the
workers instead of holding the round up on one of them. The numbers are those of a serial
run (:func:`score_candidate`): the same least-squares problems, the best start taken in
the same order, the folds summed in order.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from concurrent.futures import Executor, Future
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from wheel_rail_adhesion.analysis.fit import (
    CV_FOLDS,
    CandidateScore,
    CreepModel,
    Fit,
    MeasuredSeries,
    finish_fit,
)
from wheel_rail_adhesion.analysis.workers import submit
from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.physics.effects import Effect, SensorDelay

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Candidate:
    """One model to score: its name, its effects (the last one new), the series it is
    fitted on, the earlier effects' fitted values to start from, the parameters fitted
    outside the least squares (delays) that its BIC counts, and the stamping delays [s]
    the series was measured with (the sensor-delay candidate's parameters)."""

    name: str
    effects: Effect | Sequence[Effect] | None
    series: MeasuredSeries
    warm: Mapping[str, float] | None = None
    extra_parameters: int = 0
    delays: Mapping[str, float] = field(default_factory=dict)


def score_candidate(
    curve: CreepCurve,
    series: MeasuredSeries,
    effect: Effect | Sequence[Effect] | None,
    name: str,
    *,
    warm: Mapping[str, float] | None = None,
    extra_parameters: int = 0,
) -> CandidateScore:
    """Fit ``effect`` (or several, the last one new) with the law per segment, and its
    held-out error, here and now."""
    scored = ScoredRound(curve)
    scored.add(Candidate(name, effect, series, warm, extra_parameters))
    return scored.scores()[0]


class ScoredRound:
    """The candidates of one round, scored on ``executor`` (None: here, one task after
    the other). :meth:`add` submits a candidate's fits at once, so that the caller can
    work on meanwhile; :meth:`scores` waits for them, submits every candidate's folds and
    returns the scores in the order added."""

    def __init__(self, curve: CreepCurve, executor: Executor | None = None) -> None:
        self.curve = curve
        self.executor = executor
        self._added: list[tuple[Candidate, CreepModel, list[Future[tuple[Array, float]]]]] = []

    def add(self, candidate: Candidate) -> None:
        """Submit the fits of ``candidate`` from each of its starting points."""
        series = candidate.series
        model = CreepModel(self.curve, candidate.effects, n_segments=series.n_segments)
        starts = model.starts(series, candidate.warm)
        fits = [submit(self.executor, model.fit_from, series, z0) for z0 in starts]
        self._added.append((candidate, model, fits))

    def scores(self) -> list[CandidateScore]:
        """Every candidate's score, in the order added."""
        fitted = []
        for candidate, model, fits in self._added:
            z = min((f.result() for f in fits), key=lambda r: r[1])[0]
            fit = finish_fit(model, candidate.series, candidate.name, z, candidate.extra_parameters)
            folds = cv_folds(candidate.series)
            start = _cv_start(model, fit)
            held = [
                submit(
                    self.executor, fold_squared_error, model, candidate.series, start, folds == k
                )
                for k in range(CV_FOLDS)
            ]
            fitted.append((candidate, model, fit, held))
        return [
            _score(candidate, model, fit, [f.result() for f in held])
            for candidate, model, fit, held in fitted
        ]


def cv_folds(series: MeasuredSeries, folds: int = CV_FOLDS) -> NDArray[np.intp]:
    """The fold of each measurement: contiguous blocks in time; with several surface
    segments, fold k holds the k-th block of every segment (each segment's law keeps data
    to be fitted on)."""
    segment = series.segment
    fold = np.empty(len(series), np.intp)
    for k in range(series.n_segments):
        idx = np.flatnonzero(segment == k)
        fold[idx] = np.minimum((np.arange(idx.size) * folds) // max(idx.size, 1), folds - 1)
    return fold


def fold_squared_error(
    model: CreepModel, series: MeasuredSeries, start: Array, held: NDArray[np.bool_]
) -> float:
    """Sum of the squared errors [-^2] on the settled measurements ``held`` out, predicted
    by a fit from ``start`` on the others."""
    z = model.fit(series, mask=~held, start=start)
    r = (model.predict(z, series) - series.adhesion)[held & series.settled]
    return float(r @ r)


def _cv_start(model: CreepModel, fit: Fit) -> Array:
    """The full fit's parameters, where every fold's fit starts."""
    return np.concatenate(
        [
            *fit.segment_law_u,
            [p.to_unbounded(fit.effect_parameters[p.name]) for p in model.effect_parameters],
        ]
    )


def _score(
    candidate: Candidate, model: CreepModel, fit: Fit, fold_errors: Sequence[float]
) -> CandidateScore:
    """The candidate's score from its fit and its folds' squared errors (in fold order):
    held-out RMSE [-] over the settled measurements."""
    series = candidate.series
    cv = math.sqrt(sum(fold_errors) / max(int(series.settled.sum()), 1))
    name = candidate.name
    names = tuple(e.name for e in model.effects)
    if name == SensorDelay.name:  # it acts on the stamps: its parameters are the delays
        params, names = dict(candidate.delays), (*names, name)
    else:
        own = model.effect.parameters if model.effect is not None and name != "none" else ()
        params = {p.name: fit.effect_parameters[p.name] for p in own}
    delays = dict(candidate.delays)
    return CandidateScore(name, cv, fit.rmse, fit.bic, params, fit, series, names, delays)
