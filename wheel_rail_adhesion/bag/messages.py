"""The one place where ROS messages meet the estimator: inputs to samples, outputs to messages.

The live node (:mod:`wheel_rail_adhesion.ros.node`) and the offline replay
(:mod:`wheel_rail_adhesion.replay.run`) both use these functions, so an estimate published on a
topic and an estimate written to the replay's output bag are the same bytes.

Inputs (bag-format.md) arrive as rclpy messages: ``wheel_speed`` and ``brake_torque`` are
``sensor_msgs/JointState`` (``velocity[i]`` [rad/s] and ``effort[i]`` [N m] for axle
``name[i]``), ``vehicle_speed`` is ``geometry_msgs/TwistStamped`` (``twist.linear.x``
[m/s]). Time is always ``header.stamp``.

Outputs are built as message objects of rosbags' ROS 2 Jazzy typestore (plain dataclasses
with the ROS field names) and turned into CDR bytes once, by :func:`serialize`: the node
publishes those bytes (rclpy's ``Publisher.publish`` takes a serialised message) and the
replay writes them into its bag. Building and serialising both messages of an estimate
this way takes ~33 us against ~46 us with rclpy messages, and the serialiser zeroes the
CDR padding, which rclpy's leaves uninitialised — so the same estimate always gives the
same bytes.

- ``adhesion_limit`` (``geometry_msgs/Vector3Stamped``), what a controller consumes in one
  line, ``mu_max = msg.vector.x``: x = adhesion limit mu_max [-], y = its standard deviation
  [-], z = the optimal creepage s_opt [-]; ``header.frame_id`` names the axle.
- ``adhesion_estimate`` (``diagnostic_msgs/DiagnosticArray``): every field of the estimate
  as key/value pairs, one status per estimate.
- ``/diagnostics`` (``diagnostic_msgs/DiagnosticArray``): one status per axle saying exactly
  what is wrong (:class:`DiagnosticsReporter`).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import MISSING, dataclass, field, fields
from typing import Any

from builtin_interfaces.msg import Time
from geometry_msgs.msg import TwistStamped
from sensor_msgs.msg import JointState

from wheel_rail_adhesion.bag.writer import ros2_typestore
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate, AxleStatus, Output

# stamp_to_seconds, JOINT_STATE_FIELD: re-exported for the node
from wheel_rail_adhesion.estimation.samples import (
    BRAKE_TORQUE,
    JOINT_STATE_FIELD,
    VEHICLE_SPEED,
    WHEEL_SPEED,
    Sample,
    stamp_to_seconds,
)

LIMIT_TOPIC = "adhesion_limit"
"""Topic of the :func:`limit_message` outputs (relative: remappable, namespaced)."""
ESTIMATE_TOPIC = "adhesion_estimate"
"""Topic of the :func:`estimate_message` outputs (relative)."""
DIAGNOSTICS_TOPIC = "/diagnostics"
"""The ROS-wide diagnostics topic (absolute, as diagnostic_aggregator expects)."""
INPUT_TOPICS: Mapping[str, str] = {c: c for c in (WHEEL_SPEED, VEHICLE_SPEED, BRAKE_TORQUE)}
"""Input topic of each channel: relative names equal to the channel, so they are remappable."""

LIMIT_TYPE = "geometry_msgs/msg/Vector3Stamped"
DIAGNOSTIC_ARRAY_TYPE = "diagnostic_msgs/msg/DiagnosticArray"
OUTPUT_TYPES: Mapping[str, str] = {
    LIMIT_TOPIC: LIMIT_TYPE,
    ESTIMATE_TOPIC: DIAGNOSTIC_ARRAY_TYPE,
    DIAGNOSTICS_TOPIC: DIAGNOSTIC_ARRAY_TYPE,
}
"""Message type (rosbag2 spelling) of each output topic."""


REJECTION_REASONS: tuple[str, ...] = (
    "non_finite",
    "unknown_axle",
    "out_of_order",
    "duplicate_stamp",
    "unknown_channel",
    "spike",
)
"""Estimator counters that count refused input samples."""
NODE_ERRORS: tuple[str, ...] = ("malformed_message", "callback_error")
"""Node counters of messages that never became samples (:class:`MessageError`, or any other
exception while handling one message)."""

_NANO = 1_000_000_000

_STORE = ros2_typestore()
_TYPES = _STORE.types
_Time = _TYPES["builtin_interfaces/msg/Time"]
_Header = _TYPES["std_msgs/msg/Header"]
_Vector3 = _TYPES["geometry_msgs/msg/Vector3"]
Vector3Stamped = _TYPES[LIMIT_TYPE]
"""Output message classes (rosbags typestore dataclasses, see the module docstring)."""
DiagnosticArray = _TYPES[DIAGNOSTIC_ARRAY_TYPE]
DiagnosticStatus = _TYPES["diagnostic_msgs/msg/DiagnosticStatus"]
KeyValue = _TYPES["diagnostic_msgs/msg/KeyValue"]


class MessageError(ValueError):
    """An input message that cannot become samples; the text is a one-line reason."""


# --- time ------------------------------------------------------------------------------


def seconds_to_stamp(seconds: float) -> Time:
    """Float seconds as ``builtin_interfaces/Time`` (nearest nanosecond).

    A float holds an epoch time to about 0.2 us, so ``seconds -> Time -> seconds`` agrees to
    that, not to the nanosecond.
    """
    sec, nanosec = _stamp_parts(seconds)
    return Time(sec=sec, nanosec=nanosec)


def seconds_to_nanoseconds(seconds: float) -> int:
    """Float seconds as integer nanoseconds (a bag's receive time)."""
    sec, nanosec = _stamp_parts(seconds)
    return sec * _NANO + nanosec


def _stamp_parts(seconds: float) -> tuple[int, int]:
    """(sec, nanosec) of float seconds, nearest nanosecond; ValueError below 0 or NaN."""
    if not math.isfinite(seconds) or seconds < 0.0:
        raise ValueError(f"cannot stamp a message with time {seconds!r} s")
    sec = math.floor(seconds)
    nanosec = round((seconds - sec) * _NANO)  # seconds - sec is exact (Sterbenz)
    if nanosec >= _NANO:
        sec, nanosec = sec + 1, nanosec - _NANO
    return int(sec), int(nanosec)


def _header(seconds: float, frame_id: str = "") -> Any:
    """An output message's std_msgs/Header at ``seconds`` [s]."""
    sec, nanosec = _stamp_parts(seconds)
    return _Header(stamp=_Time(sec=sec, nanosec=nanosec), frame_id=frame_id)


# --- inputs ----------------------------------------------------------------------------


def samples_from_joint_state(msg: JointState, channel: str) -> list[Sample]:
    """The per-axle samples of a ``wheel_speed`` or ``brake_torque`` JointState.

    One sample per ``name[i]``, valued ``velocity[i]`` (wheel speed) or ``effort[i]`` (brake
    torque), stamped ``header.stamp``. Values are passed on as they are — NaN, negative
    speeds and unknown axle names are the estimator's to refuse and count — but a message
    whose arrays cannot be paired, or whose stamp was never set, raises
    :class:`MessageError`.
    """
    try:
        array = JOINT_STATE_FIELD[channel]
    except KeyError:
        raise ValueError(
            f"channel {channel!r} is not carried by a JointState; "
            f"expected one of {', '.join(JOINT_STATE_FIELD)}"
        ) from None
    names = msg.name
    values = getattr(msg, array)
    if len(names) == 0:
        raise MessageError(f"{channel}: JointState has no name[] entries")
    if len(values) != len(names):
        raise MessageError(
            f"{channel}: JointState has {len(names)} name[] but {len(values)} {array}[] values"
        )
    stamp = _measurement_time(msg, channel)
    return [
        Sample(stamp=stamp, channel=channel, axle=name, value=float(value))
        for name, value in zip(names, values, strict=True)
    ]


def sample_from_twist(msg: TwistStamped) -> Sample:
    """The vehicle-speed sample V = ``twist.linear.x`` [m/s] of a TwistStamped (MessageError
    when its stamp was never set)."""
    return Sample(
        stamp=_measurement_time(msg, VEHICLE_SPEED),
        channel=VEHICLE_SPEED,
        axle=None,
        value=float(msg.twist.linear.x),
    )


def _measurement_time(msg: JointState | TwistStamped, channel: str) -> float:
    """``header.stamp`` [s]; a zero stamp is a publisher that never set it, and would read
    as a backward jump of the data clock (which resets the estimator), so it is refused."""
    stamp = msg.header.stamp
    if stamp.sec == 0 and stamp.nanosec == 0:
        raise MessageError(f"{channel}: header.stamp is zero (not set by the publisher)")
    return stamp_to_seconds(stamp)


def joint_state_message(
    stamp: float, channel: str, values: Mapping[str, float], *, frame_id: str = ""
) -> JointState:
    """A JointState carrying ``values`` (axle name -> value) for ``channel`` at ``stamp``
    [s]; the inverse of :func:`samples_from_joint_state` (for tests and benchmarks)."""
    msg = JointState()
    msg.header.stamp = seconds_to_stamp(stamp)
    msg.header.frame_id = frame_id
    msg.name = list(values)
    setattr(msg, JOINT_STATE_FIELD[channel], [float(v) for v in values.values()])
    return msg


def twist_message(stamp: float, vehicle_speed: float, *, frame_id: str = "") -> TwistStamped:
    """A TwistStamped with ``twist.linear.x`` = V [m/s] at ``stamp`` [s]."""
    msg = TwistStamped()
    msg.header.stamp = seconds_to_stamp(stamp)
    msg.header.frame_id = frame_id
    msg.twist.linear.x = float(vehicle_speed)
    return msg


# --- outputs ---------------------------------------------------------------------------


def serialize(message: Any) -> bytes:
    """CDR bytes (little endian, as ROS 2 sends them) of an output message of this module:
    what the node publishes and the replay writes."""
    return bytes(_STORE.serialize_cdr(message, message.__msgtype__))


def limit_message(estimate: AdhesionEstimate) -> Vector3Stamped:
    """The adhesion limit in one :data:`Vector3Stamped`: ``vector.x`` = mu_max [-],
    ``vector.y`` = its std [-], ``vector.z`` = optimal creepage s_opt [-];
    ``header.stamp`` = the estimate's stamp on the sensor clock, ``header.frame_id`` = the
    axle."""
    return Vector3Stamped(
        header=_header(estimate.stamp, estimate.axle),
        vector=_Vector3(
            x=float(estimate.adhesion_limit),
            y=float(estimate.adhesion_limit_std),
            z=float(estimate.optimal_creepage),
        ),
    )


_ESTIMATE_FIELDS = tuple(fields(AdhesionEstimate))
_ESTIMATE_STATUS_LEVEL = {"ok": DiagnosticStatus.OK}


def estimate_message(estimate: AdhesionEstimate) -> DiagnosticArray:
    """The full estimate in one :data:`DiagnosticArray`: one DiagnosticStatus with
    ``name`` = axle, ``hardware_id`` = friction law, ``message`` = estimate status and a
    KeyValue for every field of :class:`AdhesionEstimate` (floats written with ``repr``, so
    they read back exactly). The level is OK for status 'ok', WARN otherwise."""
    values = [
        KeyValue(key=f.name, value=_format(getattr(estimate, f.name))) for f in _ESTIMATE_FIELDS
    ]
    status = DiagnosticStatus(
        level=_ESTIMATE_STATUS_LEVEL.get(estimate.status, DiagnosticStatus.WARN),
        name=estimate.axle,
        message=estimate.status,
        hardware_id=estimate.friction_law,
        values=values,
    )
    return DiagnosticArray(header=_header(estimate.stamp), status=[status])


def output_messages(estimate: AdhesionEstimate) -> tuple[tuple[str, bytes], ...]:
    """(topic, CDR bytes) of both messages one estimate is published as: what the node
    publishes and the replay writes, in that order."""
    return (
        (LIMIT_TOPIC, serialize(limit_message(estimate))),
        (ESTIMATE_TOPIC, serialize(estimate_message(estimate))),
    )


def estimates_from_message(msg: Any) -> list[AdhesionEstimate]:
    """The estimates of an ``adhesion_estimate`` message — :func:`estimate_message`'s, or
    the rclpy message a subscriber receives (same fields); MessageError when a field is
    missing."""
    out = []
    for status in msg.status:
        values = {kv.key: kv.value for kv in status.values}
        try:
            kwargs = {
                f.name: _parse(f.type, values[f.name])
                for f in _ESTIMATE_FIELDS
                if f.name in values or f.default is MISSING  # newer fields may be absent
            }
        except KeyError as err:
            raise MessageError(f"adhesion_estimate status {status.name!r}: no {err}") from None
        except ValueError as err:
            raise MessageError(f"adhesion_estimate status {status.name!r}: {err}") from None
        out.append(AdhesionEstimate(**kwargs))
    return out


def _format(value: object) -> str:
    return repr(value) if isinstance(value, float) else str(value)


def _parse(kind: str, text: str) -> object:
    """A field's value from its KeyValue text (the inverse of :func:`_format`)."""
    if kind == "float":
        return float(text)
    if kind == "bool":
        if text not in ("True", "False"):
            raise ValueError(f"expected True or False, got {text!r}")
        return text == "True"
    return text


# --- diagnostics -----------------------------------------------------------------------

_STATUS_WARNINGS = {
    "not_excited": (
        "not excited: the creepage has not reached half the optimal creepage yet, "
        "the limit is an extrapolation"
    ),
    "low_confidence": "low confidence: limit std above 10 % of the limit",
}
_AXLE_STATUS_WARNINGS = {
    "standstill": "standstill: vehicle speed below min_vehicle_speed, no estimate",
    "gap": "gap: too few wheel-speed samples in the derivative window, no estimate",
}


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
) -> DiagnosticArray:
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
        if isinstance(out, AxleStatus) and out.reason == "stale":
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
            if out.reason != "stale":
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
    return DiagnosticArray(header=_header(stamp), status=statuses)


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
    ) -> DiagnosticArray:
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
        described = set(REJECTION_REASONS) - {"spike"}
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
