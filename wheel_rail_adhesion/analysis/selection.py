"""Forward selection of effects, stamping delays among them, on one recording.

The base model (the law, one per surface segment) is fitted first; then every candidate
effect of :data:`~wheel_rail_adhesion.physics.effects.EFFECTS` is added to it and scored
(:mod:`~wheel_rail_adhesion.analysis.scoring`). The one with the lowest
held-out error among those that pass the gates (:func:`~wheel_rail_adhesion.analysis.gates.
earns`: held-out RMSE below CV_MARGIN of the current model's AND BIC lower by BIC_MARGIN)
joins the model, and the remaining candidates are tried again on top of it, until none
passes (forward stepwise selection; Hastie, Tibshirani & Friedman 2009, sec. 3.3.2).

The sensor-delay candidate is the recording re-measured through the estimator's path with
the stamping delays of :mod:`wheel_rail_adhesion.analysis.delays` (vehicle speed pinned at
0: only the lags between channels are identifiable), the current effects refitted on it;
its two delays count as parameters in the BIC. Once an effect is in the model, the delays
are searched again with that effect taken off the pairs
(:class:`~wheel_rail_adhesion.analysis.delays.EffectCorrection`): an effect that moves the
curve in time opens branches as a late channel does.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import replace

from wheel_rail_adhesion.analysis.delays import (
    DelaySearch,
    EffectCorrection,
    Remeasurement,
    search_delays,
)
from wheel_rail_adhesion.analysis.fit import (
    MIN_CREEPAGE,
    Analysis,
    CandidateScore,
    MeasuredSeries,
    effect_series,
    measure,
)
from wheel_rail_adhesion.analysis.gates import earns
from wheel_rail_adhesion.analysis.scoring import Candidate, ScoredRound
from wheel_rail_adhesion.analysis.segments import find_surface_changes
from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.errors import ConfigurationError
from wheel_rail_adhesion.estimation.creep_curve import CreepCurve
from wheel_rail_adhesion.estimation.estimator import EstimatorConfig, make_contact
from wheel_rail_adhesion.estimation.samples import Sample
from wheel_rail_adhesion.physics.effects import EFFECTS, Effect, SensorDelay

MIN_DELAY = 0.002
"""Delays found below this on every channel [s] are no candidate (the search's grid)."""
DELAY_PARAMETERS = 2
"""Free delays of the sensor-delay candidate: wheel speed and brake torque (the vehicle
speed's is pinned at 0: only relative lags are identifiable)."""


def find_delays(
    remeasure: Remeasurement,
    series: MeasuredSeries,
    effects: Sequence[Effect] = (),
    parameters: Mapping[str, float] | None = None,
) -> DelaySearch:
    """The stamping delays that put the pairs of ``series`` on one curve, with the
    ``effects`` already in the model (at ``parameters``) taken off the pairs."""
    correction = None
    if effects:
        shift, scale = effect_series(effects, parameters or {}, series)
        correction = EffectCorrection(series.t, shift, scale)
    return search_delays(remeasure, series.t, min_creepage=MIN_CREEPAGE, correction=correction)


def analyze_samples(
    samples: Sequence[Sample],
    rig: RigParameters,
    *,
    law: str = "polach_exponential",
    config: EstimatorConfig | None = None,
    axle: str | None = None,
    candidates: Sequence[str] | None = None,
    series: MeasuredSeries | None = None,
    executor: Executor | None = None,
) -> Analysis:
    """Fit the base model (split where the surface changed), then add effects by forward
    selection until none passes the gates. ``series``: measured pairs given directly (the
    live analysis; no delays are then searched). ``executor``: where a round's candidates
    are scored side by side (each score is a pure function of its inputs, so the outcome
    is the one of a serial run); None scores them one after the other."""
    config = config or EstimatorConfig()
    axle = axle or rig.axles[0]
    names = list(EFFECTS) if candidates is None else list(candidates)
    unknown = [n for n in names if n not in EFFECTS]
    if unknown:
        raise ConfigurationError(f"unknown effect(s) {unknown}; known: {', '.join(EFFECTS)}")
    contact = make_contact(rig, config)
    # the batch fit separates k_A and k_S reliably: always free here, so that a rig with
    # Polach's k_S < k_A is not mistaken for one with an effect
    curve = CreepCurve(law, contact, slip_area_ratio=None)
    if series is None:
        series = measure(samples, rig, config, axle=axle)
    else:
        names = [n for n in names if EFFECTS[n].changes_prediction]
    series = replace(series, changes=find_surface_changes(curve, series))
    scored = ScoredRound(curve, executor)
    scored.add(Candidate("none", None, series))
    base = scored.scores()[0]
    remeasure = (
        Remeasurement(samples, rig, series.axle, derivative_window=config.derivative_window)
        if SensorDelay.name in names
        else None
    )
    current = base
    chosen: list[CandidateScore] = []
    rounds: list[dict[str, CandidateScore]] = []
    measured: dict[tuple[tuple[str, float], ...], MeasuredSeries] = {}
    while True:
        scores = _round(
            curve, samples, rig, config, current, chosen, names, remeasure, executor, measured
        )
        if not scores:
            break
        rounds.append(scores)
        earning = [s for s in scores.values() if earns(s, current)]
        if not earning:
            break
        current = min(earning, key=lambda s: s.cv_rmse)
        chosen.append(current)
    first = rounds[0] if rounds else {}
    return Analysis(
        law,
        curve,
        base,
        first,
        chosen[0].effect if chosen else "none",
        chosen,
        rounds,
        series.changes,
    )


def _round(
    curve: CreepCurve,
    samples: Sequence[Sample],
    rig: RigParameters,
    config: EstimatorConfig,
    current: CandidateScore,
    chosen: Sequence[CandidateScore],
    names: Sequence[str],
    remeasure: Remeasurement | None,
    executor: Executor | None,
    measured: dict[tuple[tuple[str, float], ...], MeasuredSeries],
) -> dict[str, CandidateScore]:
    """Every remaining candidate added to the current model, scored (their fits on
    ``executor`` while the delays are searched here); ``measured``: the recording measured
    with delays found in an earlier round, by delays."""
    assert current.series is not None and current.fit is not None
    series = current.series
    have = [s.effect for s in chosen]
    effects = [EFFECTS[n] for n in have if EFFECTS[n].changes_prediction]
    warm = current.fit.effect_parameters
    extra = DELAY_PARAMETERS if SensorDelay.name in have else 0
    remaining = [n for n in names if n not in have]
    scored = ScoredRound(curve, executor)
    added = []
    for name in remaining:
        if name != SensorDelay.name:
            candidate = Candidate(
                name, [*effects, EFFECTS[name]], series, warm, extra, current.delays
            )
            scored.add(candidate)
            added.append(name)
    if SensorDelay.name in remaining:
        assert remeasure is not None
        delayed = _delay_candidate(
            samples, rig, config, series, effects, have, warm, remeasure, measured
        )
        if delayed is not None:
            delays, remeasured = delayed
            candidate = Candidate(
                SensorDelay.name, effects, remeasured, warm, DELAY_PARAMETERS, delays
            )
            scored.add(candidate)
            added.append(SensorDelay.name)
    by_name = dict(zip(added, scored.scores(), strict=True))
    return {name: by_name[name] for name in remaining if name in by_name}


def _delay_candidate(
    samples: Sequence[Sample],
    rig: RigParameters,
    config: EstimatorConfig,
    series: MeasuredSeries,
    effects: Sequence[Effect],
    have: Sequence[str],
    warm: Mapping[str, float],
    remeasure: Remeasurement,
    measured: dict[tuple[tuple[str, float], ...], MeasuredSeries],
) -> tuple[Mapping[str, float], MeasuredSeries] | None:
    """The sensor-delay candidate's delays and the recording re-measured with them (the
    current effects taken off the pairs before the search; its score refits them on it);
    None when no delay is found after the first round (scored then already, it cannot
    earn later). The same delays as an earlier round's reuse its measurement
    (``measured``: :func:`~wheel_rail_adhesion.analysis.fit.measure` is a function of
    the samples and the delays alone)."""
    delays = find_delays(remeasure, series, effects, warm).delays
    if max(abs(d) for d in delays.values()) < MIN_DELAY:  # within the grid of zero:
        if have:
            return None
        return delays, series  # the same pairs, scored with the delays' parameters
    key = tuple(sorted(delays.items()))
    if key not in measured:
        measured[key] = measure(samples, rig, config, axle=series.axle, delays=delays)
    return delays, replace(measured[key], changes=series.changes)
