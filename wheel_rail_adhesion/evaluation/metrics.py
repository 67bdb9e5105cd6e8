"""Scores of one run of the matrix: the published limit against the simulator's truth.

Every figure is taken after the peak was first approached - from the first estimate at
which the true |s| exceeded half the true s_opt on (the excitation split of
:func:`~wheel_rail_adhesion.bag.truth.score_limits`; for a test held below that, once the
creepage is half-way to its target) - over the estimates published from then on, at the
true values interpolated to the estimates' stamps:

- ``median_error``: median |mu_max_est - mu_max| / mu_max [-];
- ``coverage``: share of estimates with the true limit inside +-2 sigma [-];
- ``refuted``: share with mu_max_est + 2 sigma below the adhesion the rails transmit at
  that moment, |mu| of the truth [-] (a limit the data already refute);
- ``follow_time``: per surface change, the time from the change to the first estimate
  after which the limit stays within 5 % of the new truth until the next change or the
  end [s]; the worst change is reported, inf when the limit never settles, NaN without a
  change;
- ``sharpness``: median sigma / mu_max_est [-] (a sigma can be honest by being wide, and
  useless);
- ``z_spread``: standard deviation of the normalised errors (mu_max_est - mu_max)/sigma
  [-]; 1 for a calibrated Gaussian sigma, below 1 when sigma is wider than the errors;
- ``z_mean``: their mean (bias in sigmas);
- ``overclaimed``: share with mu_max_est - 2 sigma above the true limit [-]: a wheel-slide
  protection that braked at the lower edge of the band would ask more adhesion than the
  rails have (the unsafe side of a coverage miss; the rest of the miss, the truth above
  mu_max_est + 2 sigma, gives adhesion away).

The published limit is the magnitude of the peak (positive in braking and in traction),
compared with the truth's peak magnitude.

Acceptance (:func:`verdict`): trust - coverage >= 90 %, median error <= 5 %, refuted
<= 1 %; sharpness - sharpness <= 5 % on clean runs and <= 15 % on every run, z spread in
[0.5, 1.5] on clean runs.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

EXCITATION_FRACTION = 0.5
"""Excited once the true |s| has exceeded this fraction of the true s_opt (as
bag/truth.py's split)."""
FOLLOW_TOLERANCE = 0.05
"""A surface change is followed once the limit stays within this relative error [-]."""

COVERAGE_MIN = 0.90
MEDIAN_ERROR_MAX = 0.05
REFUTED_MAX = 0.01
SHARPNESS_CLEAN_MAX = 0.05
SHARPNESS_MAX = 0.15
Z_SPREAD_RANGE = (0.5, 1.5)
GAUSSIAN_OVERCLAIM = 0.5 * math.erfc(2.0 / math.sqrt(2.0))
"""Share of estimates a calibrated Gaussian sigma over-claims by, its one tail beyond
2 sigma, 1 - Phi(2) = 0.0228 [-]: the reference the matrix's over-claimed share is reported against
(not an acceptance criterion of the issues)."""


@dataclass(frozen=True)
class RunMetrics:
    """The figures of one run (see the module docstring); counts of estimates."""

    estimates: int
    excited: int
    median_error: float
    coverage: float
    refuted: float
    follow_time: float
    sharpness: float
    z_spread: float
    z_mean: float
    surface_changes_flagged: int
    overclaimed: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def excitation(
    true_creepage: Array, true_optimal_creepage: Array, fraction: float = EXCITATION_FRACTION
) -> NDArray[np.bool_]:
    """True from the first element at which |s| > ``fraction`` s_opt on (truth at the
    estimates; 0.5 by default)."""
    first = np.abs(true_creepage) > fraction * np.abs(true_optimal_creepage)
    return np.maximum.accumulate(first) if first.size else first


def excited_at(
    stamps: Array, truth: dict[str, Array], fraction: float = EXCITATION_FRACTION
) -> NDArray[np.bool_]:
    """:func:`excitation` at ``stamps`` [s], the truth (columns t, s, s_opt) interpolated
    there: which estimates the scores count."""
    return excitation(
        np.interp(stamps, truth["t"], truth["s"]),
        np.interp(stamps, truth["t"], truth["s_opt"]),
        fraction,
    )


def score_run(
    stamps: Array,
    limit: Array,
    limit_std: Array,
    truth: dict[str, Array],
    *,
    change_stamps: tuple[float, ...] = (),
    surface_changes_flagged: int = 0,
    excitation_fraction: float = EXCITATION_FRACTION,
) -> RunMetrics:
    """Score published limits ``limit`` +- ``limit_std`` [-] at ``stamps`` [s] against
    ``truth`` (columns t, s, mu, mu_max, s_opt on the same clock); ``change_stamps`` are the
    true surface changes [s]; ``excitation_fraction``: the share of the true s_opt the true
    |s| must pass for the scores to count (a test held below half of s_opt is scored once
    its creepage is half-way to its target)."""
    t = np.asarray(stamps, dtype=float)
    est = np.asarray(limit, dtype=float)
    std = np.asarray(limit_std, dtype=float)
    if not t.size == est.size == std.size:
        raise ValueError("stamps, limit and limit_std differ in length")

    def at(column: str) -> Array:
        return np.interp(t, truth["t"], truth[column])

    true_limit = np.abs(at("mu_max"))
    excited = excited_at(t, truth, excitation_fraction)
    error = est - true_limit
    relative = np.abs(error) / true_limit
    follow = follow_time(t, relative, change_stamps)
    n = int(excited.sum())
    if n == 0:
        nan = float("nan")
        return RunMetrics(
            t.size, 0, nan, nan, nan, follow, nan, nan, nan, surface_changes_flagged, nan
        )
    e, s, lim = error[excited], std[excited], est[excited]
    with np.errstate(divide="ignore", invalid="ignore"):
        z = e / s
    finite = np.isfinite(z)
    transmitted = np.abs(at("mu"))[excited]
    return RunMetrics(
        estimates=int(t.size),
        excited=n,
        median_error=float(np.median(relative[excited])),
        coverage=float(np.mean(np.abs(e) <= 2.0 * s)),
        refuted=float(np.mean(lim + 2.0 * s < transmitted)),
        follow_time=follow,
        sharpness=float(np.median(s / np.abs(lim))),
        z_spread=float(np.std(z[finite])) if finite.any() else float("nan"),
        z_mean=float(np.mean(z[finite])) if finite.any() else float("nan"),
        surface_changes_flagged=surface_changes_flagged,
        overclaimed=float(np.mean(lim - 2.0 * s > true_limit[excited])),
    )


def follow_time(stamps: Array, relative_error: Array, change_stamps: tuple[float, ...]) -> float:
    """The worst time to follow a surface change [s] (module docstring); NaN without one."""
    if not change_stamps:
        return float("nan")
    ends = (*sorted(change_stamps)[1:], math.inf)
    worst = 0.0
    for start, end in zip(sorted(change_stamps), ends, strict=True):
        inside = (stamps >= start) & (stamps < end)
        if not inside.any():
            return float("nan")
        t, bad = stamps[inside], relative_error[inside] > FOLLOW_TOLERANCE
        if bad[-1]:
            return math.inf
        last_bad = np.flatnonzero(bad)
        settled = t[last_bad[-1] + 1] if last_bad.size else t[0]
        worst = max(worst, float(settled - start))
    return worst


@dataclass(frozen=True)
class Verdict:
    """Pass/fail of one run: the trust and the sharpness acceptance, and what failed."""

    trust: bool
    sharp: bool
    failures: tuple[str, ...]

    @property
    def passed(self) -> bool:
        return self.trust and self.sharp


def verdict(m: RunMetrics, *, clean: bool) -> Verdict:
    """Check ``m`` against the acceptance lists (module docstring); a NaN figure (no
    excited estimate) fails."""

    def bad(value: float, ok: bool) -> bool:
        return not (math.isfinite(value) and ok)

    trust = []
    if bad(m.coverage, m.coverage >= COVERAGE_MIN):
        trust.append("coverage")
    if bad(m.median_error, m.median_error <= MEDIAN_ERROR_MAX):
        trust.append("error")
    if bad(m.refuted, m.refuted <= REFUTED_MAX):
        trust.append("refuted")
    sharp = []
    limit = SHARPNESS_CLEAN_MAX if clean else SHARPNESS_MAX
    if bad(m.sharpness, m.sharpness <= limit):
        sharp.append("sharpness")
    low, high = Z_SPREAD_RANGE
    if clean and bad(m.z_spread, low <= m.z_spread <= high):
        sharp.append("z_spread")
    return Verdict(not trust, not sharp, (*trust, *sharp))
