"""Offline replay: a recording through the very estimator the node runs, outputs to files.

    wheel-rail-adhesion replay BAG [--params YAML] [--law NAME|auto] [--out DIR] [--no-progress]

The samples of the recording (:func:`~wheel_rail_adhesion.bag.reader.open_recording`, in
header-stamp order) go one by one into :class:`~wheel_rail_adhesion.estimation.estimator.
AdhesionEstimator`, as the node's callbacks feed it live. Written into ``out_dir``:

- ``estimates.csv``: one row per estimate, columns :data:`CSV_COLUMNS`, ``t`` the estimate's
  stamp [s] on the sensor clock, floats written exactly (``repr``);
- ``estimates_bag/``: a rosbag2 (MCAP, version 9) with the node's output topics
  ``/adhesion_limit``, ``/adhesion_estimate`` and ``/diagnostics``, built and serialised
  by the node's own :mod:`~wheel_rail_adhesion.bag.messages` functions, so
  ``ros2 bag play`` replays the bytes the node would have published (receive time = stamp);
- ``replay.png``: creepage, adhesion and the limit +-2 sigma over time, and the measured
  adhesion-creepage pairs with the fitted creep curve at the final parameters.

The CSV and the bag are written as the estimates come, and closed properly on any error or
Ctrl-C, so an interrupted replay keeps what it had. A damaged (truncated, corrupt) recording
is replayed as far as it can be read; then :class:`IncompleteReplayError` names the damage.
"""

from __future__ import annotations

import sys
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from wheel_rail_adhesion.config.loading import load_configuration
from wheel_rail_adhesion.config.rig_sheet import DEFAULT_NODE_NAME
from wheel_rail_adhesion.errors import IncompleteReplayError, ReplayError
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate
from wheel_rail_adhesion.output_paths import claim_outputs
from wheel_rail_adhesion.replay.writer import BAG_NAME, CSV_NAME, BackgroundWriter, WriterError
from wheel_rail_adhesion.replay.writer import (
    CSV_COLUMNS as CSV_COLUMNS,  # the columns of estimates.csv
)

if TYPE_CHECKING:
    from wheel_rail_adhesion.analysis.live import LiveAnalysis
    from wheel_rail_adhesion.estimation.estimator import AdhesionEstimator
    from wheel_rail_adhesion.estimation.outputs import AxleStatus
    from wheel_rail_adhesion.estimation.samples import Sample

# The estimator, the recording reader and the messages are imported where used, matplotlib
# in the writer's process: ``replay --help`` imports this module for its file names.

PLOT_NAME = "replay.png"
DIAGNOSTICS_PERIOD = 1.0
"""Data time between two /diagnostics reports in the output bag [s] (the node's default)."""
NODE_NAME = DEFAULT_NODE_NAME
"""Name the diagnostics carry: the replay stands in for the node."""


@dataclass(frozen=True)
class AxleSummary:
    """The final estimate of one axle and what the replay produced for it.

    adhesion_limit, adhesion_limit_std: the last mu_max [-] and its std (NaN without any
    estimate); friction_law: the most probable law then; estimates: number of estimates;
    statuses: number of no-estimate outputs by reason ('stale', 'standstill', 'gap').
    """

    axle: str
    adhesion_limit: float
    adhesion_limit_std: float
    friction_law: str
    estimates: int
    statuses: dict[str, int]


@dataclass(frozen=True)
class ReplaySummary:
    """What a replay read, estimated and wrote.

    duration: span of the sample stamps [s]; read_seconds: wall time to read the bag;
    run_seconds: wall time of the estimator loop with the CSV and bag writing beside it;
    plot_seconds: from the loop's end to the files closed and the figure drawn (the
    writer's last batches and the figure). ``damage`` says where a damaged recording
    stopped being readable (None: read whole); ``warnings``: storage trouble that cost no
    data, and messages the reader skipped.
    """

    bag: Path
    out_dir: Path
    estimates_csv: Path
    estimates_bag: Path
    plot: Path
    friction_law: str
    samples: int
    duration: float
    axles: dict[str, AxleSummary]
    counters: dict[str, int]
    damage: str | None = None
    warnings: tuple[str, ...] = ()
    read_seconds: float = 0.0
    run_seconds: float = 0.0
    plot_seconds: float = 0.0

    @property
    def realtime_factor(self) -> float:
        """Data time per wall time of the estimator loop (bag reading excluded) [-]."""
        return self.duration / self.run_seconds if self.run_seconds > 0 else float("inf")


# --- outputs ---------------------------------------------------------------------------


class _Outputs:
    """What the replay keeps of its estimates — the plot series, counts, the latest
    estimate per axle, the diagnostics bookkeeping — with the files handed to ``writer``."""

    def __init__(self, writer: BackgroundWriter, axles: Sequence[str]) -> None:
        from wheel_rail_adhesion.bag import messages as ros_messages
        from wheel_rail_adhesion.bag.diagnostics import DiagnosticsReporter
        from wheel_rail_adhesion.replay.plot import Series

        self._rm = ros_messages
        self._writer = writer
        self.reporter = DiagnosticsReporter(NODE_NAME, axles)
        self.series = {axle: Series() for axle in axles}
        self.statuses: dict[str, Counter[str]] = {axle: Counter() for axle in axles}
        self.last: dict[str, AdhesionEstimate] = {}

    def write(self, outputs: Sequence[AdhesionEstimate | AxleStatus]) -> None:
        if not outputs:  # most samples complete nothing
            return
        for out in outputs:
            if not isinstance(out, AdhesionEstimate):
                self.statuses[out.axle][out.reason] += 1
                continue
            self._writer.add(out)
            s = self.series[out.axle]
            s.t.append(out.stamp)
            s.creepage.append(out.creepage)
            s.adhesion.append(out.adhesion)
            s.limit.append(out.adhesion_limit)
            s.limit_std.append(out.adhesion_limit_std)
            s.vehicle_speed.append(out.vehicle_speed)
            if out.surface_change:
                s.surface_changes.append(out.stamp)
            self.last[out.axle] = out
        self.reporter.observe(outputs)

    def diagnostics(self, stamp: float, estimator: AdhesionEstimator) -> None:
        """One /diagnostics report at data time ``stamp`` [s], after the estimates so far."""
        rm = self._rm
        msg = self.reporter.report(
            stamp,
            counters=estimator.counters,
            last_rejection=estimator.last_rejection,
            stale=estimator.stale_axles(),
        )
        self._writer.message(
            rm.DIAGNOSTICS_TOPIC, rm.seconds_to_nanoseconds(stamp), rm.serialize(msg)
        )
        self._writer.flush()


def _run(
    samples: Sequence[Sample],
    estimator: AdhesionEstimator,
    outputs: _Outputs,
    *,
    progress: bool,
    live: LiveAnalysis | None = None,
) -> None:
    """The replay loop: every sample into the estimator, every output to the files; with
    ``live`` the effects its worker finds are adopted as they come (on the data clock: see
    :class:`~wheel_rail_adhesion.analysis.live.LiveAnalysis`'s ``latency``)."""
    from tqdm import tqdm

    bar = tqdm(
        samples,
        total=len(samples),
        unit="sample",
        desc="replay",
        file=sys.stderr,
        leave=False,
        disable=True if not progress else None,  # None: only on a terminal
    )
    next_report = samples[0].stamp + DIAGNOSTICS_PERIOD if samples else 0.0
    try:
        for sample in bar:
            out = estimator.add(sample)
            outputs.write(out)
            if live is not None:
                for adoption in live.observe(out):
                    estimator.adopt(
                        adoption.params,
                        axle=adoption.axle,
                        states=adoption.states,
                        stamp=adoption.stamp,
                    )
            if sample.stamp >= next_report:  # samples come in stamp order: the data clock
                outputs.diagnostics(sample.stamp, estimator)
                next_report = sample.stamp + DIAGNOSTICS_PERIOD
        outputs.write(estimator.flush())
        if samples:
            outputs.diagnostics(samples[-1].stamp, estimator)
    finally:
        bar.close()


# --- the replay ------------------------------------------------------------------------


def replay(
    bag: Path,
    *,
    params: Path | None,
    law: str | None,
    out_dir: Path,
    progress: bool = True,
    allow_partial: bool = False,
    auto_effects: bool = False,
) -> ReplaySummary:
    """Replay the recording folder ``bag`` through the estimator into ``out_dir``.

    Args:
        bag: rosbag2 recording folder (docs/bag-format.md).
        params: ROS 2 params file with the rig (and estimator) keys; None: the recording's
            ``rig.yaml``.
        law: overrides ``friction_law``: a registry name or 'auto'; None keeps the file's.
        out_dir: output directory, created if missing; earlier outputs of this tool are
            replaced, nothing else (:func:`~wheel_rail_adhesion.output_paths.claim_outputs`).
        progress: show a progress bar on stderr (when it is a terminal).
        allow_partial: return the summary of a damaged recording's readable part instead
            of raising :class:`IncompleteReplayError` (after writing either way).
        auto_effects: run the live analysis (:mod:`wheel_rail_adhesion.analysis.live`)
            beside the estimator and adopt the effects it finds (counted as
            'effects_adopted'; the summary's warnings name them).

    Raises:
        RecordingError: the recording cannot be read (not a rosbag2 folder, corrupt,
            missing topic, wrong message type).
        ReplayError: interrupted (outputs so far kept); writing the
            outputs failed (what was written is kept).
        IncompleteReplayError: the recording is damaged; its readable part was replayed.
        ValueError: no rig sheet, or the params file is invalid (ParamsFileError, a bad
            key value).
        OutputExistsError: an output would replace an input or a path this tool did not
            write.
    """
    from wheel_rail_adhesion.bag.reader import open_recording

    bag, out_dir = Path(bag), Path(out_dir)
    if params is None and not (bag / "metadata.yaml").is_file():
        open_recording(bag)  # not a recording folder: the reader says what is wrong
    rig, config = load_configuration(bag, params, law)  # before reading: fail fast
    names = (CSV_NAME, BAG_NAME, PLOT_NAME)
    claim_outputs(out_dir, names, inputs=(bag, params), what="replay outputs")
    writer = BackgroundWriter()  # its imports overlap the estimator's and the reading
    try:
        from wheel_rail_adhesion.estimation.estimator import AdhesionEstimator
        from wheel_rail_adhesion.replay.plot import replay_figure

        started = time.perf_counter()
        recording = open_recording(bag, allow_partial=True)  # damage: reported below
        read_seconds = time.perf_counter() - started

        samples = recording.take_samples()
        estimator = AdhesionEstimator(rig, config)
        writer.open(out_dir)
        outputs = _Outputs(writer, rig.axles)
        live = None
        if auto_effects:
            from wheel_rail_adhesion.analysis.live import REPLAY_LATENCY, LiveAnalysis

            live = LiveAnalysis(rig, config, latency=REPLAY_LATENCY)
        started = time.perf_counter()
        try:
            _run(samples, estimator, outputs, progress=progress, live=live)
        except KeyboardInterrupt:
            writer.close()
            raise ReplayError(f"interrupted; outputs so far kept in {out_dir}") from None
        finally:
            if live is not None:
                live.close()
        writer.flush()
        run_seconds = time.perf_counter() - started
        started = time.perf_counter()
        title = f"{bag.name}: {config.friction_law}" + ("" if recording.complete else " (damaged)")
        plot = out_dir / PLOT_NAME
        writer.draw(plot, replay_figure(outputs.series, outputs.last, estimator, title))
        writer.close()  # the files are complete, the figure drawn
        plot_seconds = time.perf_counter() - started
    except WriterError as err:
        raise ReplayError(f"{out_dir}: {err}") from None
    finally:
        writer.close()

    sample_count = len(samples)
    stamps = (samples[0].stamp, samples[-1].stamp) if samples else (0.0, 0.0)

    warnings = list(recording.warnings)
    if live is not None:
        adopted = {a: e for a, e in live.adopted.items() if e}
        warnings.append(
            f"auto effects: {live.analyses} analyses, {live.failures} failed; adopted "
            + (", ".join(f"{a}: {', '.join(e)}" for a, e in adopted.items()) or "none")
        )
    if recording.skipped:
        detail = ", ".join(f"{n} x {why}" for why, n in sorted(recording.skipped.items()))
        warnings.append(f"skipped {recording.skipped_total} unusable message(s): {detail}")
    if not estimator.counters["estimates"]:
        warnings.append(
            f"no estimates: {sample_count} samples over {stamps[1] - stamps[0]:.3f} s of data; "
            f"an estimate needs at least {config.derivative_window:g} s of all three inputs "
            f"with the vehicle speed above min_vehicle_speed = {config.min_vehicle_speed:g} m/s"
        )
    summary = ReplaySummary(
        bag=bag,
        out_dir=out_dir,
        estimates_csv=out_dir / CSV_NAME,
        estimates_bag=out_dir / BAG_NAME,
        plot=plot,
        friction_law=config.friction_law,
        samples=sample_count,
        duration=stamps[1] - stamps[0],
        axles=_axle_summaries(rig.axles, outputs),
        counters=dict(estimator.counters),
        damage=recording.stopped,
        warnings=tuple(warnings),
        read_seconds=read_seconds,
        run_seconds=run_seconds,
        plot_seconds=plot_seconds,
    )
    if recording.stopped is not None and not allow_partial:
        raise IncompleteReplayError(
            f"{bag}: recording is damaged: {recording.stopped}; replayed the readable "
            f"{recording.messages_read} of {recording.message_count} messages, "
            f"outputs in {out_dir}",
            summary=summary,
        )
    return summary


def _axle_summaries(axles: Sequence[str], outputs: _Outputs) -> dict[str, AxleSummary]:
    out = {}
    for axle in axles:
        last = outputs.last.get(axle)
        out[axle] = AxleSummary(
            axle=axle,
            adhesion_limit=last.adhesion_limit if last else float("nan"),
            adhesion_limit_std=last.adhesion_limit_std if last else float("nan"),
            friction_law=last.friction_law if last else "",
            estimates=len(outputs.series[axle].t),
            statuses=dict(outputs.statuses[axle]),
        )
    return out


# --- summary ---------------------------------------------------------------------------


def format_summary(summary: ReplaySummary) -> str:
    """The summary as a few lines of text."""
    lines = [
        f"replayed {summary.bag} ({summary.samples} samples, {summary.duration:.1f} s, "
        f"{summary.friction_law}) in {summary.run_seconds:.1f} s "
        f"({summary.realtime_factor:.0f}x real time)",
    ]
    for a in summary.axles.values():
        statuses = ", ".join(f"{n} {k}" for k, n in sorted(a.statuses.items())) or "none"
        lines.append(
            f"  {a.axle}: mu_max {a.adhesion_limit:.4f} +- {a.adhesion_limit_std:.4f} "
            f"({a.friction_law}), {a.estimates} estimates, no estimate: {statuses}"
        )
    rejected = {
        k: n
        for k, n in summary.counters.items()
        if k not in {"estimates", "stale", "standstill", "gap"} and n
    }
    if rejected:
        lines.append("  counters: " + ", ".join(f"{k} {n}" for k, n in sorted(rejected.items())))
    lines.append(f"wrote {summary.estimates_csv}, {summary.estimates_bag}/, {summary.plot}")
    return "\n".join(lines)
