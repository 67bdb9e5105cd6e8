"""``/diagnostics``: one ``diagnostic_msgs/DiagnosticStatus`` per axle saying exactly what is
wrong, built by the same bookkeeping for the node (on a timer) and the replay (every
diagnostics period of data time): :class:`DiagnosticsReporter`.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from wheel_rail_adhesion.bag.messages import (
    DiagnosticArray,
    DiagnosticStatus,
    KeyValue,
    output_header,
)
from wheel_rail_adhesion.contract import (
    DroppedMessage,
    EstimateStatus,
    NoEstimateReason,
    RejectionReason,
)
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate, AxleStatus, Output

REJECTION_REASONS: tuple[str, ...] = tuple(RejectionReason)
"""Estimator counters of refused input samples: every :class:`~wheel_rail_adhesion.contract.
RejectionReason`, so /diagnostics reports whatever the estimator can refuse."""
NODE_ERRORS: tuple[str, ...] = tuple(DroppedMessage)
"""Node counters of messages that never became samples
(:class:`~wheel_rail_adhesion.contract.DroppedMessage`)."""

_STATUS_WARNINGS: dict[str, str] = {
    EstimateStatus.NOT_EXCITED: (
        "not excited: the creepage has not reached half the optimal creepage yet, "
        "the limit is an extrapolation"
    ),
    EstimateStatus.LOW_CONFIDENCE: "low confidence: limit std above 10 % of the limit",
    EstimateStatus.MODEL_MISMATCH: (
        "model mismatch: the innovations fail the NIS test or the rails transmitted more "
        "than the model's limit; sigma widened, limit held at the adhesion demonstrated"
    ),
}
"""The warning of each estimate status but ``ok``."""
_AXLE_STATUS_WARNINGS: dict[str, str] = {
    NoEstimateReason.STANDSTILL: "standstill: vehicle speed below min_vehicle_speed, no estimate",
    NoEstimateReason.GAP: "gap: too few wheel-speed samples in the derivative window, no estimate",
}
"""The warning of each no-estimate reason but ``stale`` (an error)."""


def diagnostics_message(
    stamp: float,
    *,
    node_name: str,
    latest: Mapping[str, Output | None],
    counters: Mapping[str, int],
    rejected: Mapping[str, int],
    last_rejection: str | None = None,
    last_error: str | None = None,
    stale: Sequence[AxleStatus] = (),
    resets: int = 0,
    input_errors: Sequence[str] = (),
    input_warnings: Sequence[str] = (),
    surface_changes: Mapping[str, int] | None = None,
) -> Any:
    """``/diagnostics`` at ``stamp`` [s]: one DiagnosticStatus per axle of ``latest``.

    Levels: ERROR for a stale input (``stale`` from ``AdhesionEstimator.stale_axles()``, or
    a latest status 'stale'), for inputs rejected since the last report (``rejected``:
    reason -> count) and for ``input_errors`` (e.g. a silent topic); WARN for a latest
    estimate 'not_excited' or 'low_confidence', a latest status 'standstill' or 'gap', no
    output yet, estimator ``resets`` since the last report, a change of surface detected
    since the last report (``surface_changes``: axle -> count) and ``input_warnings``; OK
    otherwise. The message lists every problem, worst first; the values carry the
    cumulative ``counters`` and the latest estimate. ``last_rejection`` (the estimator's)
    and ``last_error`` (the caller's, e.g. a malformed message) describe the newest refused
    input; pass them only when such a refusal happened since the last report.
    """
    stale_channels = {s.axle: s.channels for s in stale}
    rejected = {k: n for k, n in rejected.items() if n > 0}
    statuses = []
    for axle, out in latest.items():
        errors = list(input_errors)
        warnings = list(input_warnings)
        if axle in stale_channels:
            errors.append(
                f"stale input: {', '.join(stale_channels[axle])} older than stale_timeout "
                "on the data clock"
            )
        if isinstance(out, AxleStatus) and out.reason == NoEstimateReason.STALE:
            errors.append(f"stale input: {', '.join(out.channels) or 'unknown'}, no estimate")
        if rejected:
            detail = ", ".join(f"{n} {k}" for k, n in sorted(rejected.items()))
            text = f"rejected {sum(rejected.values())} input(s) since last report ({detail})"
            lasts = [f"last: {t}" for t in (last_error, last_rejection) if t]
            errors.append("; ".join([text, *lasts]))
        if resets:
            warnings.append(f"estimator reset {resets} time(s): time jumped back")
        if changes := (surface_changes or {}).get(axle, 0):
            warnings.append(
                f"surface change detected ({changes}x since last report): "
                "the limit is being learnt anew"
            )
        if out is None:
            warnings.append("no estimate yet")
        elif isinstance(out, AxleStatus):
            if out.reason != NoEstimateReason.STALE:
                warnings.append(_AXLE_STATUS_WARNINGS.get(out.reason, out.reason))
        elif out.status in _STATUS_WARNINGS:
            warnings.append(_STATUS_WARNINGS[out.status])

        if errors:
            level = DiagnosticStatus.ERROR
        elif warnings:
            level = DiagnosticStatus.WARN
        else:
            level = DiagnosticStatus.OK
        if errors or warnings:
            text = "; ".join(errors + warnings)
        else:
            assert isinstance(out, AdhesionEstimate)
            text = (
                f"ok: mu_max {out.adhesion_limit:.3f} +- {out.adhesion_limit_std:.3f} "
                f"({out.friction_law})"
            )
        values = [KeyValue(key=k, value=str(n)) for k, n in sorted(counters.items())]
        values.append(KeyValue(key="rejected_since_last_report", value=str(sum(rejected.values()))))
        for key, what in (("last_error", last_error), ("last_rejection", last_rejection)):
            if what:
                values.append(KeyValue(key=key, value=what))
        if isinstance(out, AdhesionEstimate):
            values += [
                KeyValue(key="estimate_stamp", value=repr(out.stamp)),
                KeyValue(key="adhesion_limit", value=repr(out.adhesion_limit)),
                KeyValue(key="adhesion_limit_std", value=repr(out.adhesion_limit_std)),
                KeyValue(key="friction_law", value=out.friction_law),
                KeyValue(key="estimate_status", value=out.status),
            ]
        elif isinstance(out, AxleStatus):
            values.append(KeyValue(key="no_estimate_reason", value=out.reason))
        statuses.append(
            DiagnosticStatus(
                level=level,
                name=f"{node_name}: {axle}",
                message=text,
                hardware_id=axle,
                values=values,
            )
        )
    return DiagnosticArray(header=output_header(stamp), status=statuses)


@dataclass
class DiagnosticsReporter:
    """Remembers the latest output per axle and the counters at the last report, and turns
    them into :func:`diagnostics_message` — the same bookkeeping for the node (on a timer)
    and the replay (every diagnostics period of data time)."""

    node_name: str
    axles: Sequence[str]
    latest: dict[str, Output | None] = field(init=False)
    _reported: Counter[str] = field(init=False, default_factory=Counter)
    _surface_changes: Counter[str] = field(init=False, default_factory=Counter)

    def __post_init__(self) -> None:
        self.latest = dict.fromkeys(self.axles)

    def observe(self, outputs: Iterable[Output]) -> None:
        """Note the newest estimate or status of each axle, and changes of surface."""
        for out in outputs:
            if out.axle in self.latest:
                self.latest[out.axle] = out
                if isinstance(out, AdhesionEstimate) and out.surface_change:
                    self._surface_changes[out.axle] += 1

    def forget(self) -> None:
        """Forget the latest outputs (after an estimator reset)."""
        self.latest = dict.fromkeys(self.axles)

    def report(
        self,
        stamp: float,
        *,
        counters: Mapping[str, int],
        last_rejection: str | None = None,
        last_error: str | None = None,
        stale: Sequence[AxleStatus] = (),
        input_errors: Sequence[str] = (),
        input_warnings: Sequence[str] = (),
    ) -> Any:
        """The diagnostics at ``stamp`` [s]; rejections and resets count since the last
        call. ``counters`` merges the estimator's and the caller's own (NODE_ERRORS);
        ``last_rejection`` is the estimator's, ``last_error`` the caller's description of
        its newest refused message — each shown only if its kind of refusal happened since
        the last report (the estimator does not describe spikes)."""
        current = Counter(counters)
        since = {
            k: current[k] - self._reported[k]
            for k in (*REJECTION_REASONS, *NODE_ERRORS)
            if current[k] > self._reported[k]
        }
        resets = max(current["resets"] - self._reported["resets"], 0) + max(
            current["time_jumps"] - self._reported["time_jumps"], 0
        )
        self._reported = current
        surface_changes, self._surface_changes = self._surface_changes, Counter()
        described = set(REJECTION_REASONS) - {RejectionReason.SPIKE}
        return diagnostics_message(
            stamp,
            node_name=self.node_name,
            latest=self.latest,
            counters=current,
            rejected=since,
            last_rejection=last_rejection if described & since.keys() else None,
            last_error=last_error if set(NODE_ERRORS) & since.keys() else None,
            stale=stale,
            resets=resets,
            input_errors=input_errors,
            input_warnings=input_warnings,
            surface_changes=surface_changes,
        )


def level_name(level: bytes | int) -> str:
    """'OK', 'WARN', 'ERROR' or 'STALE' for a DiagnosticStatus level."""
    value = level[0] if isinstance(level, bytes | bytearray) else int(level)
    return {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}.get(value, str(value))
