"""Time profiles of a roller-rig test: creepage target, roller speed, contaminant supply.

A test campaign on a roller rig is a schedule: the roller runs at a set speed (or ramps),
the brake is engaged at some time and its controller asked for a creepage that ramps up,
holds and ramps down, and a nozzle may start wetting the roller at a given moment. These
are plain value objects of the simulator's configuration, evaluated on the time grid of
the integration once (vectorised) and scaled together when a test is shortened.

Times are in seconds from the start of the test, speeds in m/s, creepage dimensionless.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]
Knots = tuple[tuple[float, float], ...]


def _check_knots(knots: Knots, what: str) -> None:
    if len(knots) == 0:
        raise ValueError(f"{what}: needs at least one (time, value) knot")
    times = [k[0] for k in knots]
    if any(b < a for a, b in pairwise(times)):
        raise ValueError(f"{what}: knot times must not decrease, got {times}")
    if not all(np.isfinite(v) for k in knots for v in k):
        raise ValueError(f"{what}: knots must be finite, got {knots}")


def _interp(knots: Knots, t: ArrayLike) -> Array:
    """Piecewise-linear interpolation through ``knots``, constant beyond the ends."""
    times = np.array([k[0] for k in knots], dtype=float)
    values = np.array([k[1] for k in knots], dtype=float)
    return np.interp(np.asarray(t, dtype=float), times, values)


def _scale(knots: Knots, factor: float) -> Knots:
    return tuple((t * factor, v) for t, v in knots)


@dataclass(frozen=True)
class CreepageProfile:
    """Target creepage s* [-] of the brake controller, piecewise linear in time.

    The controller is engaged for ``start`` <= t < ``stop`` [s]; before and after, the brake
    demand is zero (released, ramping down at the torque rate limit).
    """

    knots: Knots
    start: float
    stop: float

    def __post_init__(self) -> None:
        _check_knots(self.knots, "creepage profile")
        if not self.start <= self.stop:
            raise ValueError(f"creepage profile: start {self.start} s after stop {self.stop} s")

    def target(self, t: ArrayLike) -> Array:
        """s*(t) [-]."""
        return _interp(self.knots, t)

    def active(self, t: ArrayLike) -> NDArray[np.bool_]:
        """True where the controller is engaged."""
        tt = np.asarray(t, dtype=float)
        return (tt >= self.start) & (tt < self.stop)

    def scaled(self, factor: float) -> CreepageProfile:
        """The same profile with every time multiplied by ``factor``."""
        return CreepageProfile(_scale(self.knots, factor), self.start * factor, self.stop * factor)


@dataclass(frozen=True)
class SpeedProfile:
    """Roller surface speed set-point V_ref [m/s], piecewise linear in time."""

    knots: Knots

    def __post_init__(self) -> None:
        _check_knots(self.knots, "speed profile")
        if any(v <= 0.0 for _, v in self.knots):
            raise ValueError(
                "speed profile: the roller speed must stay positive (braking "
                "tests at standstill have no creepage)"
            )

    @classmethod
    def constant(cls, speed: float) -> SpeedProfile:
        """A roller held at ``speed`` [m/s]."""
        return cls(((0.0, speed),))

    def speed(self, t: ArrayLike) -> Array:
        """V_ref(t) [m/s]."""
        return _interp(self.knots, t)

    def acceleration(self, t: ArrayLike) -> Array:
        """dV_ref/dt [m/s^2]: the slope of the segment holding t (zero beyond the ends)."""
        tt = np.asarray(t, dtype=float)
        times = np.array([k[0] for k in self.knots], dtype=float)
        values = np.array([k[1] for k in self.knots], dtype=float)
        if times.size < 2:
            return np.zeros_like(tt)
        dt = np.diff(times)
        slopes = np.divide(np.diff(values), dt, out=np.zeros_like(dt), where=dt > 0.0)
        index = np.searchsorted(times, tt, side="right") - 1
        inside = (index >= 0) & (index < slopes.size)
        return np.where(inside, slopes[np.clip(index, 0, slopes.size - 1)], 0.0)

    @property
    def initial(self) -> float:
        """V_ref(0) [m/s]."""
        return float(self.speed(0.0))

    def scaled(self, factor: float) -> SpeedProfile:
        """The same profile with every time multiplied by ``factor``."""
        return SpeedProfile(_scale(self.knots, factor))


@dataclass(frozen=True)
class SupplySchedule:
    """Contaminant supply h_s [-] on the running band: 0 dry, 1 fully contaminated (wet).

    A step function: ``initial`` until the first change, then each ``(time [s], supply)``
    of ``changes`` from its time on (e.g. the water nozzle switched on at 9 s). The layer
    on the band follows the supply at once, or, with the ``cleaning`` effect, through its
    removal/re-contamination dynamics.
    """

    initial: float = 0.0
    changes: Knots = ()

    def __post_init__(self) -> None:
        values = (self.initial, *(v for _, v in self.changes))
        if not all(0.0 <= v <= 1.0 for v in values):
            raise ValueError(f"supply schedule: values must lie in [0, 1], got {values}")
        if self.changes:
            _check_knots(self.changes, "supply schedule")

    @classmethod
    def dry(cls) -> SupplySchedule:
        return cls(0.0)

    @classmethod
    def wet(cls) -> SupplySchedule:
        return cls(1.0)

    def supply(self, t: ArrayLike) -> Array:
        """h_s(t) [-]."""
        tt = np.asarray(t, dtype=float)
        out = np.full(tt.shape, float(self.initial))
        for time, value in self.changes:
            out = np.where(tt >= time, value, out)
        return out

    def scaled(self, factor: float) -> SupplySchedule:
        """The same schedule with every time multiplied by ``factor``."""
        return SupplySchedule(self.initial, _scale(self.changes, factor))
