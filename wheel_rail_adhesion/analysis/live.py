"""Live loop closure: the analyser on a rolling window of recent measurements, in a worker
process, and the effects it finds adopted by the running filter.

The node (``auto_effects: true``) and the replay (``--auto-effects``) hand every output of
the estimator to :meth:`LiveAnalysis.observe`; it keeps the measured pairs of the last
``window`` seconds per axle and, every ``period`` seconds of data, submits them to one
worker process (``concurrent.futures``) that runs the forward selection of
:mod:`wheel_rail_adhesion.analysis.selection` on them (the effects on the prediction; the
stamping delays need the raw samples and are an offline matter). Live (the node),
``observe`` never waits: it only looks whether the worker is done. A replay runs many times
faster than the data's clock, so there the worker is granted ``latency`` seconds of data
time instead: the analysis of a window submitted at stamp t is adopted once the data reach
t + latency, and ``observe`` waits for it then if it is not done. The replay's estimates
are then the same on any machine, and they show what the node gets from a worker that
needs ``latency`` seconds per analysis. When the worker's effects pass the gates and
differ from those adopted, ``observe`` returns an :class:`Adoption` - the params of
model.yaml and the effects' states at the window's end - which the caller hands to
:meth:`~wheel_rail_adhesion.estimation.estimator.AdhesionEstimator.adopt`. A worker that
fails or is slow costs the adoption, nothing else (failures are counted).

ROS-free: the node and the replay use this same class.
"""

from __future__ import annotations

import math
import multiprocessing
from collections import deque
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures import Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.estimation.estimator import EstimatorConfig
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate, Output

LIVE_WINDOW = 12.0
"""Measurements the live analysis looks back over [s]."""
LIVE_PERIOD = 3.0
"""Data time between two analyses [s]."""
REPLAY_LATENCY = LIVE_PERIOD
"""Data time a replay grants the worker per analysis [s]: one analysis per period, as a
worker that keeps up live does."""
REPLAY_TIMEOUT = 600.0
"""Wall time a replay waits for one analysis before it counts it as failed [s]."""
MIN_PAIRS = 100
"""Fewest measured pairs with creepage a window needs to be analysed."""


@dataclass(frozen=True)
class Adoption:
    """Effects for ``axle`` from the window ending at ``stamp`` [s]: ``params`` as in
    model.yaml, the effects' ``states`` there."""

    axle: str
    stamp: float
    effects: tuple[str, ...]
    params: dict[str, Any]
    states: dict[str, float] = field(default_factory=dict)


def analyse_window(
    rig_params: Mapping[str, Any],
    config_params: Mapping[str, Any],
    axle: str,
    columns: np.ndarray,
) -> Adoption | None:
    """The worker's task: forward selection on the pairs ``columns`` (rows t [s], V [m/s],
    s [-], mu [-], var [-^2]); an Adoption of the effects that passed, else None."""
    from wheel_rail_adhesion.analysis.fit import MIN_CREEPAGE, series_of
    from wheel_rail_adhesion.analysis.report import all_parameters, model_params
    from wheel_rail_adhesion.analysis.selection import analyze_samples
    from wheel_rail_adhesion.physics.effects import EFFECTS, frictional_power

    rig = RigParameters.from_params(dict(rig_params))
    config = EstimatorConfig.from_params(dict(config_params))
    rows = columns[np.abs(columns[:, 2]) >= MIN_CREEPAGE]
    if len(rows) < MIN_PAIRS:
        return None
    series = series_of(axle, rows, rig.normal_load)
    law = config.laws[0]
    analysis = analyze_samples([], rig, law=law, config=config, axle=axle, series=series)
    if not analysis.effects:
        return None
    chosen = analysis.chosen
    final = chosen.series or series
    parameters = all_parameters(analysis, final)
    params = model_params(analysis, parameters, segment=-1)
    states: dict[str, float] = {}
    power = frictional_power(final.adhesion, rig.normal_load, final.creepage, final.vehicle_speed)
    for name in analysis.effects:  # each effect's state at the window's end
        effect = EFFECTS[name]
        state = effect.initial_state(parameters)
        for i in range(len(final)):
            dt = final.t[i] - final.t[i - 1] if i else 0.0
            state, _, _ = effect.step(
                parameters,
                state,
                float(dt),
                power=float(power[i]),
                speed=float(final.vehicle_speed[i]),
            )
        states[name] = state
    return Adoption(axle, float(final.t[-1]), analysis.effects, params, states)


def _ready() -> None:
    """The worker's first task: nothing (it makes the pool start its process)."""


class LiveAnalysis:
    """Rolling-window analysis beside a running estimator (see module docstring)."""

    def __init__(
        self,
        rig: RigParameters,
        config: EstimatorConfig,
        *,
        window: float = LIVE_WINDOW,
        period: float = LIVE_PERIOD,
        latency: float | None = None,
        start_method: str = "spawn",
        task: Callable[..., Adoption | None] = analyse_window,
    ) -> None:
        if config.friction_law == "auto":
            config = EstimatorConfig.from_params(
                config.to_params() | {"friction_law": "polach_exponential"}
            )
        self._rig_params = rig.to_params()
        self._config_params = config.to_params()
        self.window = window
        self.period = period
        self.latency = latency
        self._task = task  # the worker's function: analyse_window (a test may pass another)
        self._due = -math.inf  # data time at which the running task is collected [s]
        self._newest = -math.inf  # newest estimate's stamp [s]
        self._pairs: dict[str, deque[tuple[float, float, float, float, float]]] = {
            a: deque() for a in rig.axles
        }
        context = multiprocessing.get_context(start_method)  # spawn: no fork of threads
        self._executor = ProcessPoolExecutor(max_workers=1, mp_context=context)
        # the worker process starts now, not at the first submission on the hot path
        self._future: Future[Adoption | None] | None = self._executor.submit(_ready)
        self._next = dict.fromkeys(rig.axles, -math.inf)
        self.adopted: dict[str, tuple[str, ...]] = dict.fromkeys(rig.axles, ())
        self.analyses = 0
        self.failures = 0
        self.last_error: str | None = None
        self.log: list[str] = []
        """One line per adoption: axle, effects, end of the window [s]."""

    def observe(self, outputs: Iterable[Output]) -> list[Adoption]:
        """Take the estimator's outputs; return the adoptions ready now (never waits)."""
        for out in outputs:
            if isinstance(out, AdhesionEstimate):
                pairs = self._pairs[out.axle]
                pairs.append((out.stamp, out.vehicle_speed, out.creepage, out.adhesion, 0.0))
                self._newest = max(self._newest, out.stamp)
                while pairs and pairs[0][0] < out.stamp - self.window:
                    pairs.popleft()
                if self._future is None and out.stamp >= self._next[out.axle]:
                    self._submit(out.axle, out.stamp)
        if self.latency is not None:
            return self._collect_when_due()
        return self._collect()

    def _collect_when_due(self) -> list[Adoption]:
        """With ``latency``: the running analysis once the data reach its due time, waited
        for (at most :data:`REPLAY_TIMEOUT`) if the worker is not done by then."""
        future = self._future
        if future is None or self._newest < self._due:
            return []
        if not wait([future], timeout=REPLAY_TIMEOUT).done:
            self._future = None  # abandoned: the pool runs it to its end, unread
            self.failures += 1
            self.last_error = f"no result within {REPLAY_TIMEOUT:g} s"
            return []
        return self._collect()

    def _submit(self, axle: str, stamp: float) -> None:
        self._next[axle] = stamp + self.period
        pairs = self._pairs[axle]
        if len(pairs) < MIN_PAIRS or pairs[-1][0] - pairs[0][0] < 0.5 * self.window:
            return
        columns = np.array(pairs)
        try:
            self._future = self._executor.submit(
                self._task, self._rig_params, self._config_params, axle, columns
            )
            self._due = stamp + (self.latency or 0.0)
            self.analyses += 1
        except RuntimeError as err:  # the pool is broken or shut down
            self.failures += 1
            self.last_error = f"{type(err).__name__}: {err}"

    def _collect(self) -> list[Adoption]:
        future = self._future
        if future is None or not future.done():
            return []
        self._future = None
        try:
            result = future.result()
        except Exception as err:  # a failed worker costs the adoption only
            self.failures += 1
            self.last_error = f"{type(err).__name__}: {err}"
            return []
        if result is None or result.effects == self.adopted[result.axle]:
            return []
        self.log.append(f"{result.axle}: {', '.join(result.effects)} to {result.stamp:.3f} s")
        self.adopted[result.axle] = result.effects
        return [result]

    def close(self) -> None:
        """Stop the worker without waiting for a running analysis."""
        self._executor.shutdown(wait=False, cancel_futures=True)
