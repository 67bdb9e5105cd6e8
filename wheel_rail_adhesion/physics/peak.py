"""The adhesion limit of a creep curve: its maximum, where it lies, and its first peak.

This is the full analysis, for reports, the case study and the simulator's truth (many
parameter sets at once); the online estimator uses the leaner global-peak search of
:mod:`~wheel_rail_adhesion.estimation.limit_propagation`. The search is one vectorised pass over all
sets, no per-set loop and no per-set iteration on the curve:

1. the curve on a fixed log-spaced creepage grid (one call for all sets);
2. local maxima from the signs of the grid differences (steps below a tolerance count as
   flat and are skipped, so a plateau that never falls is no peak);
3. each peak refined to the maximum of the quartic through the five grid points around it,
   in log-creepage (two Newton steps on its derivative from the grid point, kept within
   the neighbouring grid points; the grid point itself if the quartic does not beat it);
4. for saturating curves the creepage where ``saturation_fraction`` of the end value is
   reached: bracketed on the grid, then three Illinois regula-falsi steps in log-creepage
   (three more calls of the curve, only when some curve saturates; ~1e-6 relative on a
   smooth curve, ~1 % where the curve has a kink, e.g. min(k*s, f)).

On a smooth creep curve (Polach, exponential law) 64 grid points give the peak creepage to
~0.1 % and the peak value to ~2e-5 relative (interpolated, so it may exceed the curve's
true maximum by that much); sharper peaks, a few grid steps wide, less well (a Gaussian
bump of width 0.5 in ln s to ~5e-4): raise ``points`` for those. Curves whose maximum
lies at the end of the range with an interior first peak (adhesion recovering beyond
``creepage_max``) report that end value.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from wheel_rail_adhesion.physics.fastsim import FastSim
from wheel_rail_adhesion.physics.friction_laws import FrictionLaw
from wheel_rail_adhesion.physics.polach import PolachModel

Array = NDArray[np.float64]
CurveFunction = Callable[[Array], ArrayLike]
"""Maps a creepage grid (m,) [-] to adhesion coefficients (..., m) [-]."""

_NEWTON_STEPS = 2
_SATURATION_CALLS = 3
_STENCIL_INVERSE = np.linalg.inv(np.vander(np.arange(-2.0, 3.0), 5, increasing=True))


@dataclass(frozen=True)
class AdhesionLimit:
    """Adhesion limit of one or many creep curves; arrays of the curves' leading shape.

    ``adhesion_max`` [-] is the global maximum of mu over the creepage range, at
    ``optimal_creepage`` [-]; ``first_peak`` [-] is the first local maximum, at
    ``first_peak_creepage`` [-] (below the global one on curves that recover after a valley).
    ``saturating`` curves have no interior maximum and rise to the end of the range (e.g.
    Coulomb): then the maximum is the value at ``creepage_max`` and both creepages are the
    smallest creepage where ``saturation_fraction`` of it is reached.
    """

    adhesion_max: Array
    optimal_creepage: Array
    first_peak: Array
    first_peak_creepage: Array
    saturating: NDArray[np.bool_]


@lru_cache(maxsize=16)
def _log_grid(creepage_min: float, creepage_max: float, points: int) -> tuple[Array, Array]:
    """The creepage grid and its natural logarithm (cached: callers ask for the same grid
    again and again)."""
    grid = np.logspace(np.log10(creepage_min), np.log10(creepage_max), points)
    log_grid = np.log(grid)
    grid.flags.writeable = log_grid.flags.writeable = False
    return grid, log_grid


def adhesion_limit(
    curve: CurveFunction,
    *,
    creepage_min: float = 1e-5,
    creepage_max: float = 0.5,
    points: int = 64,
    saturation_fraction: float = 0.99,
    flat_tolerance: float = 1e-9,
) -> AdhesionLimit:
    """The adhesion limit of ``curve`` over [creepage_min, creepage_max] (see module doc).

    ``points`` grid points, log-spaced; steps of the curve smaller than ``flat_tolerance``
    times its largest |mu| count as flat (raise it for noisy curves, e.g. FASTSIM's).
    """
    if not 0.0 < creepage_min < creepage_max:
        raise ValueError(
            f"need 0 < creepage_min < creepage_max, got {creepage_min!r}, {creepage_max!r}"
        )
    if int(points) != points or points < 8:
        raise ValueError(f"points must be an integer >= 8, got {points!r}")
    if not 0.0 < saturation_fraction <= 1.0:
        raise ValueError(f"saturation_fraction must lie in (0, 1], got {saturation_fraction!r}")
    grid, log_grid = _log_grid(float(creepage_min), float(creepage_max), int(points))
    mu_full = _evaluate(curve, grid)
    shape, m = mu_full.shape[:-1], grid.size
    mu = mu_full.reshape(-1, m)
    rows = np.arange(mu.shape[0])

    tol = flat_tolerance * np.abs(mu).max(axis=1)
    peaks = _interior_maxima(mu, tol)
    has_peak = peaks.any(axis=1)
    first = np.where(has_peak, np.argmax(peaks, axis=1), 0)
    best = np.argmax(mu, axis=1)
    saturating = ~has_peak & (mu[:, -1] >= mu[rows, best] - tol)

    # the global maximum where it is interior and first peaks that are not the global one,
    # refined by the quartic through the grid points around them
    value, creepage = mu[rows, best], grid[best]
    inner = rows[(best > 0) & (best < m - 1)]
    x, q = _quartic_peak(mu, inner, best[inner], log_grid)
    value[inner], creepage[inner] = q, np.exp(x)
    first_value, first_creepage = value.copy(), creepage.copy()
    other = rows[has_peak & (first != best)]
    if other.size:
        x, q = _quartic_peak(mu, other, first[other], log_grid)
        first_value[other], first_creepage[other] = q, np.exp(x)
        beaten = other[q > value[other]]  # two near-equal peaks: the refined first wins
        value[beaten], creepage[beaten] = first_value[beaten], first_creepage[beaten]

    # saturating curves: the end value, reached to saturation_fraction at s_99 (bracketed
    # on the grid, then Illinois regula falsi in log s on a few more calls of the curve)
    sat = rows[saturating]
    if sat.size:
        target = saturation_fraction * mu[sat, -1]
        s_sat = _saturation_creepage(curve, log_grid, mu, sat, target)
        value[sat] = first_value[sat] = mu[sat, -1]
        creepage[sat] = first_creepage[sat] = s_sat
    return AdhesionLimit(
        adhesion_max=value.reshape(shape),
        optimal_creepage=creepage.reshape(shape),
        first_peak=first_value.reshape(shape),
        first_peak_creepage=first_creepage.reshape(shape),
        saturating=saturating.reshape(shape),
    )


def model_adhesion_limit(
    model: PolachModel | FastSim, law: FrictionLaw, vehicle_speed: ArrayLike, **kw: Any
) -> AdhesionLimit:
    """:func:`adhesion_limit` of a creep-force model's curve at vehicle speed V [m/s].

    Array-valued parameter sets (a law from ``from_vector``, arrays of k_A / k_S or of
    speeds) give one limit per set: for Polach they get a trailing axis to broadcast
    against the creepage grid; FASTSIM evaluates one set at a time and loops.
    """
    if isinstance(model, FastSim):
        return _fastsim_limit(model, law, vehicle_speed, **kw)
    trailing = {p.name: _trailing(getattr(law, p.name)) for p in law.parameters}
    law_b = replace(law, **trailing)  # type: ignore[type-var]  # every law is a dataclass
    model_b = replace(model, k_A=_trailing(model.k_A), k_S=_trailing(model.k_S))
    speed_b = _trailing(vehicle_speed)
    return adhesion_limit(lambda s: model_b.adhesion(s, speed_b, law_b), **kw)


# -- helpers ----------------------------------------------------------------------------


def _evaluate(curve: CurveFunction, creepage: Array) -> Array:
    mu = np.asarray(curve(creepage), dtype=float)
    if mu.ndim == 0 or mu.shape[-1] != creepage.size:
        raise ValueError(
            f"creep curve must map creepage ({creepage.size},) to (..., "
            f"{creepage.size}), got shape {mu.shape}"
        )
    if not np.isfinite(mu.sum()):
        raise ValueError("creep curve returned non-finite adhesion values")
    return mu


def _evaluate_own(curve: CurveFunction, probes: Array, who: Array, n_sets: int) -> Array:
    """mu of set ``who[j]`` at ``probes[j]``: one call of the curve on the sorted probes."""
    if probes.size == 0:
        return probes
    order = np.argsort(probes)
    values = _evaluate(curve, probes[order]).reshape(n_sets, probes.size)
    own = np.empty(probes.size)
    own[order] = values[who[order], np.arange(probes.size)]
    return own


def _interior_maxima(mu: Array, tol: Array) -> NDArray[np.bool_]:
    """Grid points i (0 < i < m-1) reached by a rise whose next non-flat step
    (|step| > tol) falls; a plateau that never falls is no maximum."""
    d = mu[:, 1:] - mu[:, :-1]
    up, down = d > tol[:, None], d < -tol[:, None]
    changes = up | down
    if changes.all():
        falls_next = down
    else:  # carry the next non-flat step back over flat ones
        n = d.shape[1]
        position = np.where(changes, np.arange(n), n)
        next_change = np.minimum.accumulate(position[:, ::-1], axis=1)[:, ::-1]
        down_padded = np.zeros((mu.shape[0], n + 1), dtype=bool)
        down_padded[:, :n] = down
        falls_next = down_padded[np.arange(mu.shape[0])[:, None], next_change]
    peaks = np.zeros(mu.shape, dtype=bool)
    peaks[:, 1:-1] = up[:, :-1] & falls_next[:, 1:]
    return peaks


_OFFSETS = np.arange(-2, 3)


def _quartic_peak(mu: Array, who: Array, index: Array, log_grid: Array) -> tuple[Array, Array]:
    """Maximiser (log-creepage) and maximum of the quartic q(u) through mu[who, index-2 ..
    index+2] (u in grid steps of the uniform log grid), by Newton steps on q' from the grid
    point, kept within [index-1, index+1]; the grid point itself where q does not beat it."""
    m = log_grid.size
    centre = np.minimum(np.maximum(index, 2), m - 3)
    window = mu[who[:, None], centre[:, None] + _OFFSETS]
    c0, c1, c2, c3, c4 = (window @ _STENCIL_INVERSE.T).T
    s2, s3, s4, k3, k4 = 2.0 * c2, 3.0 * c3, 4.0 * c4, 6.0 * c3, 12.0 * c4
    u0 = (index - centre).astype(float)
    u = u0
    for _ in range(_NEWTON_STEPS):
        slope = c1 + u * (s2 + u * (s3 + u * s4))
        curvature = np.minimum(s2 + u * (k3 + u * k4), -1e-300)
        u = np.minimum(np.maximum(u - slope / curvature, u0 - 1.0), u0 + 1.0)
    value = c0 + u * (c1 + u * (c2 + u * (c3 + u * c4)))
    grid_value = mu[who, index]
    better = value > grid_value
    x = log_grid[centre] + np.where(better, u, u0) * (log_grid[1] - log_grid[0])
    return x, np.where(better, value, grid_value)


def _saturation_creepage(
    curve: CurveFunction, log_grid: Array, mu: Array, sat: Array, target: Array
) -> Array:
    """Smallest creepage where the curves ``sat`` reach ``target``: the first grid interval
    that brackets it, then _SATURATION_CALLS Illinois regula-falsi steps in log s (one call
    of the curve each), then a last secant within the final bracket."""
    upper = np.minimum(
        np.maximum(np.argmax(mu[sat] >= target[:, None], axis=1), 1), log_grid.size - 1
    )
    x_lo, x_hi = log_grid[upper - 1], log_grid[upper]
    f_lo, f_hi = mu[sat, upper - 1] - target, mu[sat, upper] - target
    side = np.zeros(sat.size)  # +1: the last step moved the upper end, -1: the lower one
    for _ in range(_SATURATION_CALLS):
        x = _secant(x_lo, f_lo, x_hi, f_hi)
        f = _evaluate_own(curve, np.exp(x), sat, mu.shape[0]) - target
        above = f >= 0.0
        f_lo = np.where(above & (side > 0), 0.5 * f_lo, f_lo)  # Illinois: a stale end
        f_hi = np.where(~above & (side < 0), 0.5 * f_hi, f_hi)  # counts half
        x_hi, f_hi = np.where(above, x, x_hi), np.where(above, f, f_hi)
        x_lo, f_lo = np.where(above, x_lo, x), np.where(above, f_lo, f)
        side = np.where(above, 1.0, -1.0)
    return np.exp(_secant(x_lo, f_lo, x_hi, f_hi))


def _secant(x_lo: Array, f_lo: Array, x_hi: Array, f_hi: Array) -> Array:
    """Root of the chord through (x_lo, f_lo < 0) and (x_hi, f_hi >= 0), within them."""
    span = f_hi - f_lo
    fraction = np.where(span > 0.0, -f_lo / np.where(span > 0.0, span, 1.0), 1.0)
    return x_lo + np.minimum(np.maximum(fraction, 0.0), 1.0) * (x_hi - x_lo)


def _trailing(value: Any) -> Any:
    """Arrays get a trailing axis (to broadcast against the creepage grid); scalars stay."""
    return np.asarray(value, dtype=float)[..., None] if np.ndim(value) > 0 else value


def _fastsim_limit(
    model: FastSim, law: FrictionLaw, vehicle_speed: ArrayLike, **kw: Any
) -> AdhesionLimit:
    values = {p.name: np.asarray(getattr(law, p.name), dtype=float) for p in law.parameters}
    speed = np.asarray(vehicle_speed, dtype=float)
    shape = np.broadcast_shapes(speed.shape, *(v.shape for v in values.values()))
    limits = []
    for idx in np.ndindex(*shape):
        point = {k: float(np.broadcast_to(v, shape)[idx]) for k, v in values.items()}
        law_i: FrictionLaw = replace(law, **point)  # type: ignore[type-var]  # a dataclass
        speed_i = float(np.broadcast_to(speed, shape)[idx])

        def curve(s: Any, li: FrictionLaw = law_i, vi: float = speed_i) -> Any:
            return model.adhesion(s, vi, li)

        limits.append(adhesion_limit(curve, **kw))
    fields = ("adhesion_max", "optimal_creepage", "first_peak", "first_peak_creepage", "saturating")
    return AdhesionLimit(
        **{f: np.array([getattr(lim, f) for lim in limits]).reshape(shape) for f in fields}
    )
