"""The search over the tuned keys: the log-scaled search space and a deterministic batch
optimiser of a pooled score (:mod:`wheel_rail_adhesion.tuning.score`).

**Search space.** Each tuned key is searched on a log scale from its start value / 10^2
to its start value * 10^2, cut to its range in :data:`~wheel_rail_adhesion.config.keys.
ESTIMATOR_KEYS`; ``gate_probability`` on a log scale of 1 - p, ``change_detection_count``
log-scaled and rounded. Candidates are rounded to :data:`SIGNIFICANT_DIGITS` (tidy params
files, stable cache keys). Tuned by default (:data:`DEFAULT_KEYS`): ``model_noise`` (the
floor of S: how honest sigma is) and ``parameter_drift`` (the process noise of the law
parameters - one std for every unbounded parameter, as FilterSettings has it: how fast S
grows between updates and the estimate follows a change). Every measurement informs
these two. Not by default, but available (:data:`CANDIDATE_KEYS`, ``--keys``):
``prior_spread``, which acts only at the start and after a detected surface change, a
few dozen measurements per recording - tuned on recordings without a change it went to
0.02-0.07, and then the filter could not re-open on a held-out change (score and limit
error worse); the sensor noises, which come from the sensor data sheets and enter R
added to model_noise (tuned together they form a ridge of equal scores); the gate and the
change-detection count, which trade false alarms against detection delay, a decision the
likelihood barely sees on few changes; ``stale_timeout``, which changes nothing on a
recording without dropouts.

**Optimiser.** Batches, so that every batch is one task per recording x candidate: round
0 is the start point plus a scrambled Sobol batch (scipy.stats.qmc, seeded) over the whole
box; each further round a Sobol batch in a box around the best so far, ``shrink`` times
smaller per round. Same seed, same scores -> same candidates and result. The landscape is
rugged - at some settings a braking-onset transient triggers a false surface change and
the filter cascades into many more (hundreds of gated innovations), a pocket a small step
away from a good setting - which a space-filling search copes with better than a
gradient method. The result is not the best trial itself but, among the trials within
``tolerance`` (:data:`SELECTION_TOLERANCE`) of the best pooled score, the one with the
widest noise (:data:`WIDENING_KEYS`): where the data cannot tell settings apart, the one
that follows a change faster and is less sure of itself. Tuned on the bundled recordings
and held out on recordings of a different curve shape, the best trial (low drift) lost on
3 of 4, the widest within 0.02 nats won on 3 of 4; on held-out recordings like the tuned-on
ones the two differ by about 0.01 nats (``--tolerance 0`` takes the best).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.stats import qmc

from wheel_rail_adhesion.config.keys import ESTIMATOR_KEYS, ConfigKey
from wheel_rail_adhesion.errors import ConfigurationError, UsageError

SEARCH_DECADES = 2.0
"""Half-width of the log-scaled search box around the start value [decades]."""
SIGNIFICANT_DIGITS = 3
"""Significant digits of a candidate's values."""
DEFAULT_KEYS: tuple[str, ...] = ("model_noise", "parameter_drift")
"""Keys tuned by default (see the module docstring for why these)."""
SELECTION_TOLERANCE = 0.02
"""Scores within this of the best count as equal [nats per measurement] (a likelihood
ratio of 2 % per measurement; see :attr:`SearchResult.chosen`)."""
WIDENING_KEYS = frozenset(
    {
        "model_noise",
        "parameter_drift",
        "wheel_speed_noise",
        "vehicle_speed_noise",
        "brake_torque_noise",
    }
)
"""Keys whose larger values widen sigma and follow a change faster (the safer side)."""
CANDIDATE_KEYS: tuple[str, ...] = (*(k.name for k in ESTIMATOR_KEYS if k.runtime), "stale_timeout")
"""Keys that may be tuned: the runtime (tuning) keys and the stale timeout."""

_KEYS: dict[str, ConfigKey] = {k.name: k for k in ESTIMATOR_KEYS}
_COMPLEMENT = frozenset({"gate_probability"})
_INTEGER = frozenset({"change_detection_count"})


# --- the search space --------------------------------------------------------------------


def _significant(x: float) -> float:
    return float(f"{x:.{SIGNIFICANT_DIGITS}g}")


@dataclass(frozen=True)
class SearchKey:
    """One tuned key on a log scale: x = value (or 1 - value for a probability near 1),
    ln x uniform over [ln lower, ln upper] as the unit coordinate goes 0 -> 1."""

    name: str
    start: float | int
    lower: float
    upper: float
    complement: bool = False
    integer: bool = False

    def value(self, u: float) -> float | int:
        """The key's value at unit coordinate ``u`` in [0, 1], rounded."""
        x = math.exp(math.log(self.lower) + u * (math.log(self.upper) - math.log(self.lower)))
        if self.integer:
            return round(x)
        x = _significant(x)
        return float(f"{1.0 - x:.12g}") if self.complement else x

    def unit(self, value: float) -> float:
        """Unit coordinate of ``value`` (clipped to [0, 1])."""
        x = 1.0 - value if self.complement else value
        u = (math.log(x) - math.log(self.lower)) / (math.log(self.upper) - math.log(self.lower))
        return min(max(u, 0.0), 1.0)


@dataclass(frozen=True)
class SearchSpace:
    """The tuned keys; a candidate is a dict of their values."""

    keys: tuple[SearchKey, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(k.name for k in self.keys)

    def start(self) -> dict[str, float | int]:
        """The start values, unrounded (the 'before' setting)."""
        return {k.name: k.start for k in self.keys}

    def candidate(self, u: Sequence[float]) -> dict[str, float | int]:
        """The candidate at unit coordinates ``u``."""
        return {k.name: k.value(float(x)) for k, x in zip(self.keys, u, strict=True)}

    def unit(self, candidate: Mapping[str, float]) -> np.ndarray:
        """Unit coordinates of ``candidate``."""
        return np.array([k.unit(float(candidate[k.name])) for k in self.keys])

    def describe(self) -> list[dict[str, Any]]:
        """The box as JSON-ready rows (for the report)."""
        rows = []
        for k in self.keys:
            ends = sorted((k.value(0.0), k.value(1.0)))
            rows.append(
                {
                    "key": k.name,
                    "start": k.start,
                    "lower": ends[0],
                    "upper": ends[1],
                    "scale": "log(1-p)" if k.complement else "log",
                }
            )
        return rows


def search_space(
    start: Mapping[str, Any], keys: Sequence[str] = DEFAULT_KEYS, *, decades: float = SEARCH_DECADES
) -> SearchSpace:
    """The log-scaled box around ``start`` (a flat params mapping holding ``keys``).

    Raises:
        ValueError: a key that may not be tuned, repeated, or whose start is not positive
            (no log scale around 0).
    """
    if not keys:
        raise ConfigurationError("no keys to tune")
    if len(set(keys)) != len(keys):
        raise ConfigurationError(f"tuned keys repeated: {', '.join(keys)}")
    out = []
    factor = 10.0**decades
    for name in keys:
        if name not in CANDIDATE_KEYS:
            raise ConfigurationError(
                f"cannot tune {name!r}; tunable keys: {', '.join(CANDIDATE_KEYS)}"
            )
        key = _KEYS[name]
        value = start.get(name, key.default)
        complement = name in _COMPLEMENT
        x = 1.0 - float(value) if complement else float(value)
        if not x > 0:
            raise ConfigurationError(
                f"cannot search {name} on a log scale around {value}; "
                "start from a value inside its range"
            )
        low, high = key.minimum, key.maximum
        if complement:  # bounds of 1 - value
            low, high = (None if high is None else 1.0 - high), (None if low is None else 1.0 - low)
        lower, upper = x / factor, x * factor
        if low is not None and low > 0:
            lower = max(lower, low)
        if high is not None:
            upper = min(upper, high)
        integer = name in _INTEGER
        start_value = int(value) if integer else float(value)
        out.append(SearchKey(name, start_value, lower, upper, complement, integer))
    return SearchSpace(tuple(out))


# --- the optimiser -----------------------------------------------------------------------


@dataclass(frozen=True)
class Trial:
    """One evaluated candidate: its place in the search, its values and pooled score."""

    index: int
    round: int
    candidate: dict[str, float | int]
    score: float


@dataclass(frozen=True)
class SearchResult:
    """Every trial in evaluation order; the start (trial 0), the best and the chosen."""

    trials: tuple[Trial, ...]
    space: SearchSpace
    tolerance: float = SELECTION_TOLERANCE

    @property
    def start(self) -> Trial:
        return self.trials[0]

    @property
    def best(self) -> Trial:
        """Lowest score; ties and NaN go to the earlier trial."""
        return min(self.trials, key=lambda t: (_finite(t.score), t.index))

    @property
    def chosen(self) -> Trial:
        """The widest trial within ``tolerance`` of the best score: largest sum of the
        unit coordinates of the :data:`WIDENING_KEYS` tuned (then score, then index)."""
        limit = _finite(self.best.score) + self.tolerance
        near = [t for t in self.trials if _finite(t.score) <= limit]
        widening = [i for i, k in enumerate(self.space.keys) if k.name in WIDENING_KEYS]

        def width(t: Trial) -> float:
            return float(self.space.unit(t.candidate)[widening].sum()) if widening else 0.0

        return min(near, key=lambda t: (-round(width(t), 12), _finite(t.score), t.index))


def _finite(score: float) -> float:
    return score if math.isfinite(score) else math.inf


def candidate_key(candidate: Mapping[str, Any]) -> str:
    """Canonical text of a candidate (dedup and cache keys)."""
    return json.dumps(dict(candidate), sort_keys=True)


def propose(
    space: SearchSpace,
    n: int,
    *,
    seed: int,
    round_index: int,
    centre: Sequence[float] | NDArray[np.float64] | None = None,
    width: float = 1.0,
) -> list[dict[str, float | int]]:
    """``n`` candidates from a scrambled Sobol sequence (seeded by seed and round) in the
    unit box of side ``width`` around ``centre`` (shifted to stay inside [0, 1]^d)."""
    d = len(space.keys)
    sampler = qmc.Sobol(d, scramble=True, rng=np.random.default_rng([seed, round_index]))
    points = sampler.random(1 << max(n - 1, 0).bit_length())[:n]  # a power of 2, then cut
    c = np.full(d, 0.5) if centre is None else np.asarray(centre, dtype=float)
    low = np.clip(c - 0.5 * width, 0.0, 1.0 - width)
    return [space.candidate(low + width * p) for p in points]


def optimise(
    space: SearchSpace,
    score_batch: Callable[[int, list[dict[str, float | int]]], list[float]],
    *,
    candidates: int = 16,
    rounds: int = 2,
    seed: int = 0,
    shrink: float = 0.25,
    tolerance: float = SELECTION_TOLERANCE,
) -> SearchResult:
    """Batch search: the start and ``candidates`` Sobol points over the box, then
    ``rounds`` rounds of ``candidates`` points in a box ``shrink``**r around the best.

    ``score_batch(round, candidates)`` returns their pooled scores (lower is better) in
    order; it sees each distinct candidate once. Deterministic for a seed.
    """
    if candidates < 1 or rounds < 0:
        raise UsageError("candidates must be >= 1 and rounds >= 0")
    if not 0.0 < shrink < 1.0:
        raise UsageError("shrink must lie in (0, 1)")
    if not tolerance >= 0.0:
        raise UsageError(f"tolerance must be >= 0, got {tolerance}")
    trials: list[Trial] = []
    seen: set[str] = set()
    for r in range(rounds + 1):
        if r == 0:
            batch = [space.start(), *propose(space, candidates, seed=seed, round_index=0)]
        else:
            best = SearchResult(tuple(trials), space).best
            batch = propose(
                space,
                candidates,
                seed=seed,
                round_index=r,
                centre=space.unit(best.candidate),
                width=shrink**r,
            )
        fresh = []
        for candidate in batch:
            if (key := candidate_key(candidate)) not in seen:
                seen.add(key)
                fresh.append(candidate)
        if not fresh:
            continue
        scores = score_batch(r, fresh)
        if len(scores) != len(fresh):
            raise ValueError(f"score_batch returned {len(scores)} scores for {len(fresh)}")
        trials.extend(
            Trial(len(trials), r, c, float(s)) for c, s in zip(fresh, scores, strict=True)
        )
    return SearchResult(tuple(trials), space, tolerance)
