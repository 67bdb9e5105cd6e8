"""The truth-free score of one run of the estimator over a recording, the quantity the
tuning minimises (:mod:`wheel_rail_adhesion.tuning.tune` runs it over recordings, locally
or on Dask).

**Score of a run.** The filter predicts every measured adhesion one step ahead: the
innovation y = mu_meas - mu_pred with its predicted variance S. A setting is good when
the predictions are close *and* the claimed S is honest, which is what the Gaussian log
score measures: the mean negative log-likelihood

    NLL = mean( 0.5 * (min(y^2/S, NIS_CAP) + ln(2 pi S)) )          [nats per measurement]

(lower is better). For fixed errors it is minimal at S = y^2 on average (mean NIS = 1), so
it rewards both a small one-step-ahead error and a consistent sigma, and it is a proper
scoring rule (the log score). The NIS of each term is capped at :data:`NIS_CAP` (5 sigma),
the same for every candidate: a surface change or a spike costs a bounded amount, as the
filter's own Huber treatment bounds their influence, and does not decide the tuning alone.
Reported with it: the mean NIS (ideal 1) and its consistency |ln mean NIS| (ideal 0), the
RMSE of the one-step-ahead predicted adhesion, and the share of gated innovations.
Over several recordings the score is pooled: total NLL over all measurements, so each
measurement counts once (the joint likelihood of the data), not each recording.

**Bank of laws (friction_law auto).** The bank records one innovation per law per
measurement. The score takes, for each measurement, the innovation of the law the bank
published as most probable at the previous estimate of that axle (the first law of the
bank at its first measurement): the prediction the bank stood by *before* seeing the
measurement, so the score stays a one-step-ahead forecast and a single Gaussian whose NIS
means something. A probability-weighted mixture would need every law's probability, which
the estimates do not carry.

The search over the noise levels is :mod:`wheel_rail_adhesion.tuning.search`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from wheel_rail_adhesion.bag.reader import open_recording
from wheel_rail_adhesion.bag.truth import Truth, score_limits, truth_beside
from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.estimation.estimator import (
    AdhesionEstimate,
    AdhesionEstimator,
    EstimatorConfig,
    Innovation,
)
from wheel_rail_adhesion.estimation.samples import Sample

SCORE_VERSION = 1
"""Version of the score definition; part of every cache key (bump when the score changes)."""
NIS_CAP = 25.0
"""Cap of each term's NIS in the score (5 sigma) [-]."""


# --- the score of one run ----------------------------------------------------------------


@dataclass(frozen=True)
class InnovationScore:
    """Sums over scored innovations; adding two pools them (several recordings).

    count: scored measurements; nll_sum: sum of the capped NLL terms [nats];
    nis_sum: sum of y^2/S [-]; squared_sum: sum of y^2 [-]; capped: terms whose NIS
    exceeded the cap; gated: innovations the filter's gate refused.
    """

    count: int = 0
    nll_sum: float = 0.0
    nis_sum: float = 0.0
    squared_sum: float = 0.0
    capped: int = 0
    gated: int = 0

    def __add__(self, other: InnovationScore) -> InnovationScore:
        return InnovationScore(
            *(getattr(self, f.name) + getattr(other, f.name) for f in fields(self))
        )

    @property
    def score(self) -> float:
        """Mean capped negative log-likelihood [nats per measurement]; NaN when empty."""
        return self.nll_sum / self.count if self.count else math.nan

    @property
    def mean_nis(self) -> float:
        """Mean normalised innovation squared (ideal 1) [-]."""
        return self.nis_sum / self.count if self.count else math.nan

    @property
    def consistency(self) -> float:
        """|ln mean NIS| (ideal 0: the claimed sigma matches the errors) [-]."""
        nis = self.mean_nis
        return abs(math.log(nis)) if nis > 0 else math.nan

    @property
    def rmse(self) -> float:
        """RMSE of the one-step-ahead predicted adhesion against the measured [-]."""
        return math.sqrt(self.squared_sum / self.count) if self.count else math.nan

    def to_dict(self) -> dict[str, Any]:
        """The sums and the derived figures (JSON-ready)."""
        return asdict(self) | {
            "score": self.score,
            "mean_nis": self.mean_nis,
            "consistency": self.consistency,
            "rmse": self.rmse,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> InnovationScore:
        """Back from :meth:`to_dict` (the derived figures are ignored)."""
        return cls(**{f.name: data[f.name] for f in fields(cls)})


def score_innovations(innovations: Iterable[Innovation]) -> InnovationScore:
    """The score sums of ``innovations`` (one per measurement)."""
    y = np.array(
        [(i.innovation, i.innovation_var, i.accepted) for i in innovations], dtype=float
    ).reshape(-1, 3)
    if not len(y):
        return InnovationScore()
    err, var = y[:, 0], y[:, 1]
    nis = err * err / var
    nll = 0.5 * (np.minimum(nis, NIS_CAP) + np.log(2.0 * math.pi * var))
    return InnovationScore(
        len(y),
        float(nll.sum()),
        float(nis.sum()),
        float((err * err).sum()),
        int((nis > NIS_CAP).sum()),
        int((y[:, 2] == 0).sum()),
    )


def predicting_innovations(
    estimates: Sequence[AdhesionEstimate],
    innovations: Sequence[Innovation],
    laws: Sequence[str],
) -> list[Innovation]:
    """One innovation per measurement: that of the law the bank published before it.

    The estimator appends ``len(laws)`` innovations (bank order) per estimate, in the
    order of the estimates; for a single law this returns ``innovations`` unchanged.
    """
    n = len(laws)
    if len(innovations) != n * len(estimates):
        raise ValueError(
            f"{len(innovations)} innovations for {len(estimates)} estimates of {n} law(s)"
        )
    if n == 1:
        return list(innovations)
    published: dict[str, str] = {}
    chosen = []
    for k, estimate in enumerate(estimates):
        group = innovations[k * n : (k + 1) * n]
        law = published.get(estimate.axle, laws[0])
        chosen.append(next(i for i in group if i.friction_law == law))
        published[estimate.axle] = estimate.friction_law
    return chosen


def pooled(results: Sequence[Mapping[str, Any]]) -> InnovationScore:
    """Several recordings' score sums pooled (in order: deterministic)."""
    total = InnovationScore()
    for r in results:
        total = total + InnovationScore.from_dict(r)
    return total


# --- evaluate one recording with one setting ---------------------------------------------


def evaluate(recording_path: str | Path, params: Mapping[str, Any]) -> dict[str, Any]:
    """Run the estimator over one recording with ``params`` and score it.

    ``params``: the flat parameter mapping with the rig keys and the estimator keys (as
    ``RigParameters.to_params() | EstimatorConfig.to_params()``, candidate values merged).
    Returns a JSON-ready dict: the :class:`InnovationScore` figures, ``estimates``,
    ``innovations`` (all laws), ``damage`` (None, or where a damaged recording stopped)
    and ``truth`` (the limit errors of :func:`~wheel_rail_adhesion.bag.truth.score_limits`
    when ``truth.csv`` is beside the recording, else None).

    A plain top-level function of picklable arguments: the job runners send it to worker
    processes and Dask workers. Samples and truth are cached per process.
    """
    path = Path(recording_path).resolve()
    rig = RigParameters.from_params(params)
    config = EstimatorConfig.from_params(params)
    samples, damage = _samples(str(path), _stat_key(path))
    estimator = AdhesionEstimator(rig, config, record_innovations=True)
    estimates: list[AdhesionEstimate] = []
    for sample in samples:
        estimates.extend(o for o in estimator.add(sample) if isinstance(o, AdhesionEstimate))
    estimates.extend(o for o in estimator.flush() if isinstance(o, AdhesionEstimate))
    innovations = estimator.innovations or []
    score = score_innovations(predicting_innovations(estimates, innovations, config.laws))
    truth = _truth(str(path), _stat_key(path))
    limits = None
    if truth is not None and estimates:
        limits = asdict(score_limits(estimates, truth))
    return score.to_dict() | {
        "estimates": len(estimates),
        "innovations": len(innovations),
        "damage": damage,
        "truth": limits,
    }


def _stat_key(path: Path) -> tuple[tuple[str, int, int], ...]:
    """Names, sizes and modification times of a recording's files (cache invalidation)."""
    return tuple(
        (f.name, st.st_size, st.st_mtime_ns)
        for f in sorted(path.iterdir())
        if f.is_file() and (st := f.stat())
    )


@lru_cache(maxsize=16)
def _samples(path: str, _stat: tuple[Any, ...]) -> tuple[tuple[Sample, ...], str | None]:
    """The recording's samples (a damaged one's readable part) and where it stopped."""
    recording = open_recording(path, allow_partial=True)
    return tuple(recording.samples()), recording.stopped


@lru_cache(maxsize=16)
def _truth(path: str, _stat: tuple[Any, ...]) -> Truth | None:
    return truth_beside(path)
