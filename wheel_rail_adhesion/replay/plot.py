"""The replay's figure: creepage, adhesion and the limit over time, and the measured
adhesion–creepage pairs with the fitted curve (``replay.png``)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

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


def plot_replay(
    path: Path,
    series: Mapping[str, Series],
    last: Mapping[str, AdhesionEstimate],
    estimator: AdhesionEstimator,
    title: str,
) -> None:
    """replay.png: creepage and adhesion with the limit +-2 sigma over time (left), and the
    measured (s, mu) pairs with each axle's fitted curve at its final parameters (right)."""
    import numpy as np
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13, 7), layout="constrained")
    grid = fig.add_gridspec(2, 2, width_ratios=(1.6, 1))
    ax_s = fig.add_subplot(grid[0, 0])
    ax_mu = fig.add_subplot(grid[1, 0], sharex=ax_s)
    ax_curve = fig.add_subplot(grid[:, 1])
    starts = [s.t[0] for s in series.values() if s.t]
    t0 = min(starts) if starts else 0.0
    for i, (axle, s) in enumerate(series.items()):
        if not s.t:
            continue
        colour = f"C{i}"
        every = slice(None, None, -(-len(s.t) // POINTS_PER_LINE))  # at most POINTS_PER_LINE
        t = (np.asarray(s.t) - t0)[every]
        creepage, adhesion = np.asarray(s.creepage)[every], np.asarray(s.adhesion)[every]
        limit, std = np.asarray(s.limit)[every], np.asarray(s.limit_std)[every]
        ax_s.plot(t, creepage, color=colour, lw=0.8, label=axle)
        ax_mu.plot(t, adhesion, color=colour, lw=0.6, alpha=0.6, label=f"{axle} adhesion")
        ax_mu.plot(t, limit, color=colour, lw=1.4, label=f"{axle} limit")
        ax_mu.fill_between(t, limit - 2 * std, limit + 2 * std, color=colour, alpha=0.2)
        ax_curve.plot(creepage, adhesion, ".", color=colour, ms=2, alpha=0.4)
        bank = estimator.axles[axle].bank
        best = int(np.argmax(bank.probabilities))
        f = bank.filters[best]
        speed = s.vehicle_speed[-1]
        high = max(max(s.creepage), 3.0 * last[axle].optimal_creepage, 1e-3)
        grid_s = np.linspace(min(min(s.creepage), 0.0), 1.2 * high, 400)
        ax_curve.plot(
            grid_s,
            f.curve.adhesion(f.mean, grid_s, speed),
            color=colour,
            lw=1.6,
            label=f"{axle}: {bank.names[best]} at V = {speed:.1f} m/s",
        )
    ax_s.set_ylabel("creepage s [-]")
    ax_s.set_title(title)
    if not starts:  # nothing to draw: say so instead of empty legends
        for ax in (ax_s, ax_mu, ax_curve):
            ax.text(0.5, 0.5, "no estimates", ha="center", va="center", transform=ax.transAxes)
        fig.savefig(path, dpi=110)
        return
    ax_s.legend(loc="upper right", fontsize="small")
    ax_mu.set_xlabel(f"time since {t0:.3f} s [s]")
    ax_mu.set_ylabel("adhesion mu [-]")
    ax_mu.legend(loc="upper right", fontsize="small", ncols=2)
    ax_mu.set_title("adhesion and limit mu_max +-2 sigma", fontsize="medium")
    ax_curve.set_xlabel("creepage s [-]")
    ax_curve.set_ylabel("adhesion mu [-]")
    ax_curve.set_title("measured pairs, fitted curve at the final parameters", fontsize="medium")
    ax_curve.legend(loc="lower right", fontsize="small")
    for ax in (ax_s, ax_mu, ax_curve):
        ax.grid(True, alpha=0.3)
    fig.savefig(path, dpi=110)
