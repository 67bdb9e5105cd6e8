"""Ground truth of simulated recordings, and how well estimates match it.

``truth.csv`` (docs/bag-format.md) holds the true creepage, adhesion, adhesion limit mu_max and
optimal creepage s_opt on the sensor clock. Only simulated recordings have one; nothing in
the estimator needs it — it serves tests, benchmarks and reports.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from wheel_rail_adhesion.contract import TRUTH_COLUMNS, TRUTH_FILE_NAME
from wheel_rail_adhesion.errors import RecordingError
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate

__all__ = [
    "TRUTH_COLUMNS",
    "TRUTH_FILE_NAME",
    "LimitScores",
    "Truth",
    "limit_errors",
    "load_truth",
    "score_limits",
    "truth_beside",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Truth:
    """Columns of truth.csv as arrays: t [s], creepage s [-], mu, mu_max [-], s_opt [-]."""

    t: Array
    creepage: Array
    adhesion: Array
    adhesion_limit: Array
    optimal_creepage: Array
    columns: dict[str, Array]

    def at(self, stamps: Array, column: str) -> Array:
        """Column ``column`` interpolated at ``stamps`` [s]."""
        return np.interp(stamps, self.t, self.columns[column])


def load_truth(path: str | Path) -> Truth:
    """Read a truth.csv; ValueError when a required column is missing."""
    data = np.genfromtxt(path, delimiter=",", names=True)
    names = data.dtype.names or ()
    missing = [c for c in TRUTH_COLUMNS if c not in names]
    if missing:
        raise RecordingError(f"{path}: truth.csv lacks column(s) {', '.join(missing)}")
    cols = {name: np.asarray(data[name], dtype=float) for name in names}
    return Truth(cols["t"], cols["s"], cols["mu"], cols["mu_max"], cols["s_opt"], cols)


def truth_beside(bag: str | Path) -> Truth | None:
    """The truth.csv of recording folder ``bag``, or None when it has none (a real rig)."""
    path = Path(bag) / TRUTH_FILE_NAME
    return load_truth(path) if path.is_file() else None


@dataclass(frozen=True)
class LimitScores:
    """Adhesion-limit accuracy against truth.

    Excited: from the first time the true |s| exceeded half the true s_opt onwards.
    median_error_excited: median |mu_max_est - mu_max| / mu_max there [-];
    coverage_excited / coverage_unexcited: share of estimates whose +-2 sigma band holds
    the true limit, after and before excitation [-];
    overclaimed_excited: share after excitation whose lower edge |mu_max_est| - 2 sigma lies
    above the true |mu_max| [-] (the unsafe side of a coverage miss: a wheel-slide
    protection braking there asks more adhesion than the rails have).
    """

    median_error_excited: float
    coverage_excited: float
    coverage_unexcited: float
    samples_excited: int
    samples_unexcited: int
    overclaimed_excited: float


def limit_errors(
    estimates: Sequence[AdhesionEstimate], truth: Truth
) -> tuple[Array, NDArray[np.bool_]]:
    """Per estimate: relative error of the limit [-] and whether truth lies within 2 sigma."""
    t = np.array([e.stamp for e in estimates])
    est = np.array([e.adhesion_limit for e in estimates])
    std = np.array([e.adhesion_limit_std for e in estimates])
    true = truth.at(t, "mu_max")
    return np.abs(est - true) / np.abs(true), np.abs(est - true) <= 2.0 * std


def score_limits(estimates: Sequence[AdhesionEstimate], truth: Truth) -> LimitScores:
    """The acceptance figures of the estimator against one recording's truth."""
    if not estimates:
        raise ValueError("no estimates to score")
    t = np.array([e.stamp for e in estimates])
    s_true = np.abs(truth.at(t, "s"))
    excited = np.maximum.accumulate(s_true > 0.5 * truth.at(t, "s_opt"))
    error, inside = limit_errors(estimates, truth)

    def share(mask: Array) -> float:
        return float(inside[mask].mean()) if mask.any() else float("nan")

    median = float(np.median(error[excited])) if excited.any() else float("nan")
    lower = np.array([abs(e.adhesion_limit) - 2.0 * e.adhesion_limit_std for e in estimates])
    over = lower > np.abs(truth.at(t, "mu_max"))
    overclaimed = float(over[excited].mean()) if excited.any() else float("nan")
    return LimitScores(
        median,
        share(excited),
        share(~excited),
        int(excited.sum()),
        int((~excited).sum()),
        overclaimed,
    )
