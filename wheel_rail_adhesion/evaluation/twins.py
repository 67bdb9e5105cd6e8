"""Twin surfaces: what a run's readings cannot tell, and the error no estimator can avoid.

A twin of a run's surface is another surface whose creep curve passes so close to the true
one wherever the run's readings fall that the readings cannot tell the two apart: the sum
over the readings of the squared curve difference over the readings' adhesion variance,
chi^2, stays within :data:`INDISTINGUISHABLE_CHI2` (a likelihood ratio of the two surfaces
of exp(-1/2): no test tells them apart). An estimator given those readings publishes
(nearly) the same limit on both; where the twins' peaks differ, it misses one of them
whatever it does. :func:`twin_range` searches the highest and the lowest peak among the
twins (SLSQP over the friction law's parameters and Polach's reduction factors, from the
true surface); :func:`information_floor` is the relative error an estimator cannot avoid
on one of a surface and its twin, :func:`sigma_floor` the smallest sigma with which one
estimate's +-2 sigma band holds the surface's peak and both extreme twins'.

Every simplification makes the floor smaller than it is, never larger: the twins are only
those within a factor of two of Polach's (2005) published sets (:data:`TWIN_BOUNDS`), the
chi^2 uses the measured adhesion's variance alone and the true creepage (the estimator
sees it with noise), the search may stop at a local extreme, and each stamp's floor is
taken from the readings up to the next checkpoint (more readings than it had).

:func:`run_floor` applies this to a matrix run without effects (a stationary Polach
surface at constant speed: what the simulator's truth is there), per surface segment: from
the start to the change, and from when the new surface has settled to the end.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize, minimize_scalar

from wheel_rail_adhesion.estimation.measurement import AdhesionMeasurement
from wheel_rail_adhesion.evaluation.matrix import MatrixScenario
from wheel_rail_adhesion.physics.contact import ContactPatch
from wheel_rail_adhesion.sim.simulator import SimulationConfig, build_contact
from wheel_rail_adhesion.sim.true_contact import RigContact, SurfaceCondition

Array = NDArray[np.float64]

INDISTINGUISHABLE_CHI2 = 1.0
"""Largest chi^2 of a twin's curve against the true one over the readings [-]."""
TWIN_BOUNDS: Mapping[str, tuple[float, float]] = {
    "mu0": (0.15, 0.8),
    "A": (0.2, 0.8),
    "B": (0.1, 1.2),
    "k_A": (0.15, 1.0),
    "k_S": (0.05, 1.0),
}
"""The twins' parameter box: within a factor of two of Polach's (2005, table 2) dry and
wet sets (mu0 0.55/0.3, A 0.4, B 0.6/0.2 s/m, k_A 1.0/0.3, k_S 0.4/0.1; k_S up to k_A,
the matrix's k_S/k_A = 1), and k_S <= k_A."""
TWIN_PARAMETERS = tuple(TWIN_BOUNDS)
CHECKPOINT_INTERVAL = 2.0
"""Time between the checkpoints at which a run's twins are searched [s]."""
IDENTIFIED = 1e-3
"""Twin range (relative, either side) below which the peak counts as identified [-]: later
checkpoints have more readings and cannot widen it, so they are not searched."""
SETTLED = 5e-3
"""Relative distance of the true limit from its median after a change within which the
new surface has settled [-] (the layer between the surfaces is gone)."""
MAX_READINGS = 300
"""Readings the chi^2 sums over at most [-]: beyond, every k-th carries the weights of the
k it stands for (the creepage moves smoothly between readings 20 ms apart)."""
INSIDE = 0.01
"""Share of the parameter box's width [-]: a surface within it of a bound (Polach's dry
k_A = 1) is searched from a start this far inside too, where the search can move."""
_LOWER = np.array([b[0] for b in TWIN_BOUNDS.values()])
_SPAN = np.array([b[1] - b[0] for b in TWIN_BOUNDS.values()])
_PEAK_GRID = np.geomspace(1e-4, 0.5, 300)


@dataclass(frozen=True)
class TwinRange:
    """The lowest and highest peak among a surface's twins, relative to its own peak
    (``low`` <= 0 <= ``high`` [-]), and the twins' parameters (name -> value)."""

    low: float
    high: float
    lowest: Mapping[str, float]
    highest: Mapping[str, float]


def surface_vector(surface: SurfaceCondition) -> Array:
    """The parameters of an exponential-law surface in :data:`TWIN_PARAMETERS` order."""
    if surface.law != "polach_exponential":
        raise ValueError(f"twins are searched on the exponential law, not {surface.law!r}")
    values = dict(surface.parameters) | {"k_A": surface.k_A, "k_S": surface.k_S}
    return np.array([values[name] for name in TWIN_PARAMETERS], dtype=float)


def twin_surface(theta: Array) -> SurfaceCondition:
    """The surface of parameters ``theta`` (:data:`TWIN_PARAMETERS` order)."""
    mu0, a, b, k_a, k_s = (float(x) for x in theta)
    return SurfaceCondition("polach_exponential", {"mu0": mu0, "A": a, "B": b}, k_a, k_s)


def curve(theta: Array, patch: ContactPatch, creepage: Array, speed: float) -> Array:
    """|mu| [-] of the surface ``theta`` at |s| ``creepage`` [-] and speed [m/s] on
    ``patch``: the simulator's own contact (:class:`~wheel_rail_adhesion.sim.true_contact.
    RigContact`, the band covered by the one surface), Polach (2005) with the exponential
    law."""
    return _contact(tuple(float(x) for x in theta), patch).adhesion(creepage, speed, 1.0)


@lru_cache(maxsize=64)
def _contact(theta: tuple[float, ...], patch: ContactPatch) -> RigContact:
    """The contact of one twin, built once per parameter set (the search evaluates each
    set's curve many times: the readings, the peak's grid and its scalar search; building
    the contact's laws costs three evaluations)."""
    surface = twin_surface(np.array(theta))
    return RigContact(patch, surface, surface)


def peak(theta: Array, patch: ContactPatch, speed: float) -> float:
    """The curve's maximum over 1e-4 <= |s| <= 0.5 [-]: a log grid, then a bounded scalar
    search between the grid's neighbours of its best point (smooth in ``theta``, as the
    search's finite differences need)."""
    grid = curve(theta, patch, _PEAK_GRID, speed)
    i = int(np.argmax(grid))
    lo, hi = _PEAK_GRID[max(i - 1, 0)], _PEAK_GRID[min(i + 1, _PEAK_GRID.size - 1)]

    def negative(log_s: float) -> float:
        return -float(curve(theta, patch, np.array([math.exp(log_s)]), speed)[0])

    found = minimize_scalar(
        negative, bounds=(math.log(lo), math.log(hi)), method="bounded", options={"xatol": 1e-7}
    )
    return max(-float(found.fun), float(grid[i]))


def twin_range(
    surface: SurfaceCondition,
    patch: ContactPatch,
    speed: float,
    creepage: Array,
    variance: Array,
) -> TwinRange:
    """The twins of ``surface`` seen at |s| ``creepage`` [-] with adhesion ``variance``
    [-^2] per reading, at ``speed`` [m/s], on the rig's contact ``patch``."""
    truth = surface_vector(surface)
    s = np.abs(np.asarray(creepage, dtype=float))
    weight = 1.0 / np.asarray(variance, dtype=float)
    if s.size > MAX_READINGS:  # every k-th reading, weighted k times: chi^2 of a smooth path
        k = math.ceil(s.size / MAX_READINGS)
        s, weight = s[::k], np.add.reduceat(weight, np.arange(0, weight.size, k))
    shown = curve(truth, patch, s, speed)
    own = peak(truth, patch, speed)

    def theta(x: Array) -> Array:
        return _LOWER + x * _SPAN

    def chi2(x: Array) -> float:
        return float(np.sum((curve(theta(x), patch, s, speed) - shown) ** 2 * weight))

    constraints = (
        {"type": "ineq", "fun": lambda x: INDISTINGUISHABLE_CHI2 - chi2(x)},
        {"type": "ineq", "fun": lambda x: theta(x)[3] - theta(x)[4]},  # k_S <= k_A
    )
    start = np.clip((truth - _LOWER) / _SPAN, 0.0, 1.0)
    starts = [start]
    if np.any(np.minimum(start, 1.0 - start) < INSIDE):  # a corner of the box: SLSQP's
        starts.append(np.clip(start, INSIDE, 1.0 - INSIDE))  # steps stall there
    extremes = []
    for sign in (-1.0, 1.0):
        best = (0.0, truth)
        for x0 in starts:
            found = minimize(
                lambda x, sign=sign: -sign * peak(theta(x), patch, speed) / own,
                x0,
                method="SLSQP",
                bounds=[(0.0, 1.0)] * len(TWIN_PARAMETERS),
                constraints=constraints,
                options={"maxiter": 200, "ftol": 1e-10},
            )
            x = found.x
            if chi2(x) > INDISTINGUISHABLE_CHI2 * 1.01 or theta(x)[4] > theta(x)[3] + 1e-9:
                continue  # the search left the twins
            move = peak(theta(x), patch, speed) / own - 1.0
            if sign * move > sign * best[0]:
                best = (move, theta(x))
        extremes.append(best)
    (low, lowest), (high, highest) = extremes
    return TwinRange(
        min(low, 0.0),
        max(high, 0.0),
        dict(zip(TWIN_PARAMETERS, lowest.tolist(), strict=True)),
        dict(zip(TWIN_PARAMETERS, highest.tolist(), strict=True)),
    )


def sigma_floor(low: float, high: float) -> float:
    """The smallest sigma [-, of the estimate] with which one estimate e +- 2 sigma holds
    the peaks of a surface and of its lowest and highest twin (``low``, ``high``
    relative): 4 sigma spans them, e at their middle."""
    return max((high - low) / (2.0 * (2.0 + high + low)), 0.0)


def information_floor(low: float, high: float) -> float:
    """The relative error [-] an estimator cannot avoid on one of a surface and a twin
    whose peak is ``low`` or ``high`` relative to it: the same estimate e on both misses
    by the same share of each at best, (P' - P)/(P' + P)."""
    above = high / (2.0 + high)
    below = -low / (2.0 + low)
    return max(above, below, 0.0)


@dataclass(frozen=True)
class Segment:
    """Readings of one stationary surface: from ``start`` to ``end`` [s, the run's clock]."""

    surface: SurfaceCondition
    start: float
    end: float


def segments(
    scenario: MatrixScenario, config: SimulationConfig, truth: Mapping[str, Array]
) -> list[Segment]:
    """The run's stationary surfaces: the first until the change, the second from when the
    true limit first comes within :data:`SETTLED` of its median after the change (the
    layer follows the supply at once without the cleaning effect; the whole run without a
    change); ``config``: the scenario's."""
    clock, end = float(truth["t"][0]), float(truth["t"][-1])
    first, _, second = scenario.surface.partition("_to_")
    surfaces = {"dry": config.clean, "wet": config.contaminated}
    if not second:
        return [Segment(surfaces[first], clock, end)]
    assert scenario.change_time is not None
    change = clock + scenario.change_time
    t = np.asarray(truth["t"], dtype=float)
    limit = np.asarray(truth["mu_max"], dtype=float)
    after = t >= change
    final = np.median(limit[after])
    near = after & (np.abs(limit / final - 1.0) <= SETTLED)
    settled = float(t[np.argmax(near)]) if near.any() else end
    return [Segment(surfaces[first], clock, change), Segment(surfaces[second], settled, end)]


@dataclass(frozen=True)
class RunFloors:
    """Per estimate stamp of a run: :func:`information_floor` (``error``) and
    :func:`sigma_floor` (``sigma``) of the twins its readings leave [-]."""

    error: Array
    sigma: Array


def run_floor(
    scenario: MatrixScenario,
    readings: Sequence[AdhesionMeasurement],
    truth: Mapping[str, Array],
    stamps: Array,
    scored_from: float,
) -> RunFloors:
    """The floors at each estimate stamp of a run without effects (NaN before
    ``scored_from`` [s], 0 between a change and the new surface's settling): those of the
    twins seen by the readings of the stamp's surface up to the next checkpoint (every
    :data:`CHECKPOINT_INTERVAL` from ``scored_from``, and the segment's end). More
    readings leave fewer twins, so the highest twin peak found at a later checkpoint is a
    twin of every earlier one too (and the lowest likewise): each side is carried back
    to the earlier checkpoints where the search found less."""
    if scenario.effects:
        raise ValueError(f"{scenario.name}: twins are searched on runs without effects")
    config = scenario.config()
    patch = build_contact(config).patch
    speed = config.speed.initial
    t = np.array([m.stamp for m in readings])
    s_true = np.abs(np.interp(t, truth["t"], truth["s"]))  # the creepage, not its noise
    variance = np.array([m.adhesion_var for m in readings])
    floor = np.where(stamps >= scored_from, 0.0, np.nan)
    sigma = floor.copy()
    for seg in segments(scenario, config, truth):
        begin = max(seg.start, scored_from)
        checkpoints = [*np.arange(begin + CHECKPOINT_INTERVAL, seg.end, CHECKPOINT_INTERVAL)]
        previous = begin - 1e-9
        found: list[tuple[NDArray[np.bool_], float, float]] = []
        for checkpoint in [*checkpoints, seg.end]:
            seen = (t >= seg.start) & (t <= checkpoint) & (s_true > 0.0)
            here = (stamps > previous) & (stamps <= checkpoint) & (stamps >= begin)
            previous = checkpoint
            if not seen.any() or not here.any():
                continue
            twins = twin_range(seg.surface, patch, speed, s_true[seen], variance[seen])
            found.append((here, twins.low, twins.high))
            if twins.high < IDENTIFIED and -twins.low < IDENTIFIED:
                break  # more readings cannot widen it: the rest stays 0
        low = high = 0.0
        for here, later_low, later_high in reversed(found):
            low, high = min(low, later_low), max(high, later_high)
            floor[here] = information_floor(low, high)
            sigma[here] = sigma_floor(low, high)
    return RunFloors(floor, sigma)
