"""The gates an effect must pass to join the model: it must lower the held-out error by a
clear margin AND the BIC, with its fitted parameters inside what is physically plausible.
Otherwise the answer is ``none`` (or the current model stays as it is)."""

from __future__ import annotations

import math
from collections.abc import Mapping

from wheel_rail_adhesion.analysis.fit import CandidateScore
from wheel_rail_adhesion.physics.effects import EFFECTS
from wheel_rail_adhesion.physics.parameters import Parameter

CV_MARGIN = 0.8
"""A candidate must bring the held-out RMSE below this fraction of the base model's."""
BIC_MARGIN = 10.0
"""...and lower the BIC by at least this much ("very strong" evidence above 10, Kass &
Raftery 1995)."""
LIMIT_MARGIN = 1e-3
"""Share of a parameter's range next to a non-zero bound that counts as at the limit of
what is physically plausible [-] (:func:`at_plausibility_limit`)."""


def earns(candidate: CandidateScore, current: CandidateScore) -> bool:
    """The gates: held-out RMSE below CV_MARGIN of the current model's AND BIC lower by
    BIC_MARGIN, with no fitted parameter of the new effect at a limit of its physical
    range (:func:`at_plausibility_limit`)."""
    return (
        candidate.cv_rmse < CV_MARGIN * current.cv_rmse
        and candidate.bic < current.bic - BIC_MARGIN
        and not at_plausibility_limit(candidate)
    )


def at_plausibility_limit(candidate: CandidateScore) -> bool:
    """Whether a fitted parameter of the candidate's effect lies within LIMIT_MARGIN of a
    non-zero bound of its range. A zero bound is a natural value (no loss, no onset, an
    immediate response); the others bound what is physically plausible, and an effect that
    needs a value there does not explain the residual but absorbs a misfit no candidate
    models (e.g. a friction trend with the speed under slip control, where the sliding
    velocity s V that the law already depends on moves with V alone). Ranges spanning two
    decades or more are measured on a log scale."""
    effect = EFFECTS.get(candidate.effect)
    if effect is None or not effect.changes_prediction:
        return False
    for p in effect.parameters:
        position = _position_in_range(p, candidate.parameters[p.name])
        if (p.lower != 0.0 and position < LIMIT_MARGIN) or (
            p.upper != 0.0 and position > 1.0 - LIMIT_MARGIN
        ):
            return True
    return False


def _position_in_range(p: Parameter, value: float) -> float:
    """Where ``value`` lies in [lower, upper], 0 to 1 (log scale over two decades or more)."""
    if p.lower > 0.0 and p.upper / p.lower >= 100.0:
        return math.log(value / p.lower) / math.log(p.upper / p.lower)
    return (value - p.lower) / (p.upper - p.lower)


def choose_effect(base: CandidateScore, scores: Mapping[str, CandidateScore]) -> str:
    """The candidate with the lowest held-out error among those that earn their
    parameters (:func:`earns`), else 'none'."""
    earning = [s for s in scores.values() if earns(s, base)]
    if not earning:
        return "none"
    return min(earning, key=lambda s: s.cv_rmse).effect
