"""The replay's figure: creepage, adhesion and the limit over time, and the measured
adhesion–creepage pairs with the fitted curve (``replay.png``).

:func:`replay_figure` takes what the figure shows from the replay's series and estimator
(numpy only); :func:`draw_replay` draws it with matplotlib, in the replay's writer process,
which imports matplotlib while the estimator runs."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from wheel_rail_adhesion.estimation.estimator import AdhesionEstimate, AdhesionEstimator

POINTS_PER_LINE = 4000
"""Most points drawn per series [-]: the figure is ~1400 px wide, so a long recording's
50 Hz estimates are drawn at every k-th (the extremes of a line between them are lost to
the eye at that width anyway; the CSV and the bag keep every estimate)."""


@dataclass
class Series:
    """What the figure needs of one axle: time [s], s [-], mu [-], limit and std [-], V [m/s]."""

    t: list[float] = field(default_factory=list)
    creepage: list[float] = field(default_factory=list)
    adhesion: list[float] = field(default_factory=list)
    limit: list[float] = field(default_factory=list)
    limit_std: list[float] = field(default_factory=list)
    vehicle_speed: list[float] = field(default_factory=list)
    surface_changes: list[float] = field(default_factory=list)
    """Stamps [s] of the estimates whose measurement revealed a new surface."""


@dataclass(frozen=True)
class AxleTrace:
    """One axle as the figure draws it, thinned to :data:`POINTS_PER_LINE`: time since the
    figure's start t [s], s [-], mu [-], the limit and its std [-]; the fitted curve at the
    final parameters (``curve_creepage`` [-], ``curve_adhesion`` [-], its legend label);
    ``index``: the axle's place among the recording's (its colour); ``surface_changes``:
    the times since the figure's start [s] of the flagged changes of surface (all kept)."""

    axle: str
    index: int
    t: NDArray[np.float64]
    creepage: NDArray[np.float64]
    adhesion: NDArray[np.float64]
    limit: NDArray[np.float64]
    limit_std: NDArray[np.float64]
    curve_creepage: NDArray[np.float64]
    curve_adhesion: NDArray[np.float64]
    curve_label: str
    surface_changes: NDArray[np.float64] = field(default_factory=lambda: np.empty(0))


@dataclass(frozen=True)
class ReplayFigure:
    """What ``replay.png`` shows, as plain arrays (picklable: the replay's writer process
    draws it, :func:`draw_replay`): the title, the first stamp t0 [s], the axles with
    estimates."""

    title: str
    t0: float
    axles: tuple[AxleTrace, ...]


def replay_figure(
    series: Mapping[str, Series],
    last: Mapping[str, AdhesionEstimate],
    estimator: AdhesionEstimator,
    title: str,
) -> ReplayFigure:
    """The figure's data: each axle's series thinned to :data:`POINTS_PER_LINE`, and its
    most probable law's curve at the final parameters, over 400 creepages from the
    smallest seen to 1.2 times the largest of the creepages seen and 3 s_opt."""
    starts = [s.t[0] for s in series.values() if s.t]
    t0 = min(starts) if starts else 0.0
    traces = []
    for i, (axle, s) in enumerate(series.items()):
        if not s.t:
            continue
        every = slice(None, None, -(-len(s.t) // POINTS_PER_LINE))  # at most POINTS_PER_LINE
        bank = estimator.axles[axle].bank
        best = int(np.argmax(bank.probabilities))
        f = bank.filters[best]
        speed = s.vehicle_speed[-1]
        high = max(max(s.creepage), 3.0 * last[axle].optimal_creepage, 1e-3)
        grid_s = np.linspace(min(min(s.creepage), 0.0), 1.2 * high, 400)
        traces.append(
            AxleTrace(
                axle=axle,
                index=i,
                t=(np.asarray(s.t) - t0)[every],
                creepage=np.asarray(s.creepage)[every],
                adhesion=np.asarray(s.adhesion)[every],
                limit=np.asarray(s.limit)[every],
                limit_std=np.asarray(s.limit_std)[every],
                curve_creepage=grid_s,
                curve_adhesion=np.asarray(f.curve.adhesion(f.mean, grid_s, speed)),
                curve_label=f"{axle}: {bank.names[best]} at V = {speed:.1f} m/s",
                surface_changes=np.asarray(s.surface_changes, dtype=float) - t0,
            )
        )
    return ReplayFigure(title, t0, tuple(traces))


def draw_replay(path: Path, figure: ReplayFigure) -> None:
    """replay.png: creepage and adhesion with the limit +-2 sigma over time (left), and the
    measured (s, mu) pairs with each axle's fitted curve at its final parameters (right)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13, 7), layout="constrained")
    grid = fig.add_gridspec(2, 2, width_ratios=(1.6, 1))
    ax_s = fig.add_subplot(grid[0, 0])
    ax_mu = fig.add_subplot(grid[1, 0], sharex=ax_s)
    ax_curve = fig.add_subplot(grid[:, 1])
    for a in figure.axles:
        colour = f"C{a.index}"
        ax_s.plot(a.t, a.creepage, color=colour, lw=0.8, label=a.axle)
        ax_mu.plot(a.t, a.adhesion, color=colour, lw=0.6, alpha=0.6, label=f"{a.axle} adhesion")
        ax_mu.plot(a.t, a.limit, color=colour, lw=1.4, label=f"{a.axle} limit")
        low, high = a.limit - 2 * a.limit_std, a.limit + 2 * a.limit_std
        ax_mu.fill_between(a.t, low, high, color=colour, alpha=0.2)
        for k, t in enumerate(a.surface_changes):
            label = f"{a.axle} surface change" if k == 0 else None
            for ax in (ax_s, ax_mu):
                ax.axvline(t, color=colour, ls="--", lw=0.9, alpha=0.8, label=label)
                label = None  # one legend entry per axle, in the creepage plot
        ax_curve.plot(a.creepage, a.adhesion, ".", color=colour, ms=2, alpha=0.4)
        ax_curve.plot(a.curve_creepage, a.curve_adhesion, color=colour, lw=1.6, label=a.curve_label)
    ax_s.set_ylabel("creepage s [-]")
    ax_s.set_title(figure.title)
    if not figure.axles:  # nothing to draw: say so instead of empty legends
        for ax in (ax_s, ax_mu, ax_curve):
            ax.text(0.5, 0.5, "no estimates", ha="center", va="center", transform=ax.transAxes)
        fig.savefig(path, dpi=110)
        return
    ax_s.legend(loc="upper right", fontsize="small")
    ax_mu.set_xlabel(f"time since {figure.t0:.3f} s [s]")
    ax_mu.set_ylabel("adhesion mu [-]")
    ax_mu.set_ylim(*_adhesion_range(figure.axles))
    ax_mu.legend(loc="upper right", fontsize="small", ncols=2)
    ax_mu.set_title("adhesion and limit mu_max +-2 sigma", fontsize="medium")
    ax_curve.set_xlabel("creepage s [-]")
    ax_curve.set_ylabel("adhesion mu [-]")
    ax_curve.set_title("measured pairs, fitted curve at the final parameters", fontsize="medium")
    ax_curve.legend(loc="lower right", fontsize="small")
    for ax in (ax_s, ax_mu, ax_curve):
        ax.grid(True, alpha=0.3)
    fig.savefig(path, dpi=110)


def _adhesion_range(axles: tuple[AxleTrace, ...]) -> tuple[float, float]:
    """The adhesion plot's y range [-]: the measured adhesion and the limit, and the limit's
    +-2 sigma band where it lies for most of the recording (the 2nd percentile of its lower
    edge, the 98th of its upper one), so that the wide band of the first readings, before
    the creepage has shown the curve, does not flatten the rest: it runs off the plot."""
    seen = np.concatenate([np.concatenate([a.adhesion, a.limit]) for a in axles])
    lower = np.concatenate([a.limit - 2.0 * a.limit_std for a in axles])
    upper = np.concatenate([a.limit + 2.0 * a.limit_std for a in axles])
    low = min(float(np.nanmin(seen)), float(np.nanpercentile(lower, 2.0)))
    high = max(float(np.nanmax(seen)), float(np.nanpercentile(upper, 98.0)))
    margin = 0.05 * max(high - low, 1e-3)
    return low - margin, high + margin
