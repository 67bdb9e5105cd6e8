"""Changes of surface in a recording: where the adhesion jumped, found on the residual.

Water or leaves on the rail change the whole creep curve at once; no effect of
:mod:`wheel_rail_adhesion.physics.effects` does that (they move friction with a driver:
power, energy, speed). So a change of surface is not a candidate effect but a split of
the recording into segments, each with its own law (the analyser's
:class:`~wheel_rail_adhesion.analysis.fit.CreepModel` with ``n_segments``).

The test is a change-point test on the residual of the base model: around each
measurement, a line plus a step is fitted to the residual over STEP_WINDOW on either side
(a local level-shift test, Chow 1960, with a local trend so that a drift of the residual -
the signature of an effect - is no step), and the step's t-statistic is taken against the
residual's white-noise level (from its first differences; a robust MAD scale). The largest
step above STEP_T and STEP_MIN is a change; the search repeats away from it, up to
MAX_CHANGES times.
"""

from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import NDArray

from wheel_rail_adhesion.analysis.fit import CreepModel, MeasuredSeries
from wheel_rail_adhesion.estimation.creep_curve import CreepCurve

Array = NDArray[np.float64]

STEP_WINDOW = 0.5
"""Residual on each side of a candidate change that the local test fits [s]."""
STEP_T = 12.0
"""t-statistic a step of the residual needs to be a change of surface [-]."""
STEP_MIN = 0.02
"""Smallest jump of the adhesion coefficient that counts as a change of surface [-]."""
MAX_GAP = 0.2
"""A window with a gap in the measurements longer than this is not tested [s] (braking
stopped and started again is no change of surface)."""
MIN_SEGMENT = 1.0
"""Shortest segment [s]: a change closer than this to the ends or to another is refused."""
MAX_CHANGES = 3
"""Most changes of surface one recording is split at."""
MAD_TO_SIGMA = 1.4826
"""Scale of the median absolute deviation to a Gaussian's sigma."""


def step_statistics(t: Array, r: Array, w: int) -> tuple[Array, Array]:
    """(step size, t-statistic) of a line-plus-step fit to ``r`` over the w samples
    before and the w from each index on (NaN where the window does not fit)."""
    n = len(r)
    step = np.full(n, np.nan)
    stat = np.full(n, np.nan)
    if n < 2 * w + 1:
        return step, stat
    tw = sliding_window_view(t, 2 * w)  # row j: samples j .. j + 2w - 1, step at j + w
    rw = sliding_window_view(r, 2 * w)
    centre = tw[:, w : w + 1]
    dt = tw - centre
    after = np.zeros(2 * w)
    after[w:] = 1.0
    x = np.stack([np.ones_like(dt), dt, np.broadcast_to(after, dt.shape)], axis=-1)
    xtx = np.einsum("nki,nkj->nij", x, x)
    xty = np.einsum("nki,nk->ni", x, rw)
    ok = np.abs(np.linalg.det(xtx)) > 1e-12
    ok &= np.max(np.diff(tw, axis=1), axis=1) <= MAX_GAP
    beta = np.zeros((len(tw), 3))
    inv = np.zeros_like(xtx)
    beta[ok] = np.linalg.solve(xtx[ok], xty[ok][..., None])[..., 0]
    inv[ok] = np.linalg.inv(xtx[ok])
    noise = MAD_TO_SIGMA * np.median(np.abs(np.diff(r) - np.median(np.diff(r)))) / np.sqrt(2.0)
    se = max(noise, 1e-9) * np.sqrt(np.maximum(inv[:, 2, 2], 0.0))
    idx = np.arange(len(tw)) + w
    step[idx[ok]] = beta[ok, 2]
    stat[idx[ok]] = beta[ok, 2] / se[ok]
    return step, stat


def find_surface_changes(curve: CreepCurve, series: MeasuredSeries) -> tuple[float, ...]:
    """Stamps [s] (the recording's clock) where the surface changed, in time order."""
    model = CreepModel(curve)
    z = model.fit(series)
    r = series.adhesion - model.predict(z, series)
    t = series.t
    period = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    w = max(int(STEP_WINDOW / max(period, 1e-6)), 3)
    step, stat = step_statistics(t, r, w)
    score = np.where(np.isfinite(stat) & (np.abs(step) >= STEP_MIN), np.abs(stat), 0.0)
    score[(t < t[0] + MIN_SEGMENT) | (t > t[-1] - MIN_SEGMENT)] = 0.0
    changes: list[float] = []
    while len(changes) < MAX_CHANGES:
        k = int(np.argmax(score))
        if score[k] < STEP_T:
            break
        changes.append(float(t[k]))
        score[np.abs(t - t[k]) < MIN_SEGMENT] = 0.0
    return tuple(sorted(changes))
