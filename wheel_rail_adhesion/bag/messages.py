"""The estimator's outputs as ROS messages: built once, serialised once, the same bytes for
the live node (:mod:`wheel_rail_adhesion.ros.node`) and the offline replay
(:mod:`wheel_rail_adhesion.replay.run`).

Outputs are built as message objects of rosbags' ROS 2 Jazzy typestore (plain dataclasses
with the ROS field names) and turned into CDR bytes once, by :func:`serialize`: the node
publishes those bytes (rclpy's ``Publisher.publish`` takes a serialised message) and the
replay writes them into its bag. Building and serialising both messages of an estimate
this way takes ~33 us against ~46 us with rclpy messages, and the serialiser zeroes the
CDR padding, which rclpy's leaves uninitialised — so the same estimate always gives the
same bytes. No rclpy import: the replay runs without a ROS installation (the rclpy input
conversion is :mod:`wheel_rail_adhesion.ros.conversion`).

- ``adhesion_limit`` (``geometry_msgs/Vector3Stamped``), what a controller consumes in one
  line, ``mu_max = msg.vector.x``: x = adhesion limit mu_max [-], y = its standard deviation
  [-], z = the optimal creepage s_opt [-]; ``header.frame_id`` names the axle.
- ``adhesion_estimate`` (``wheel_rail_adhesion_msgs/AdhesionEstimate``, the interface
  package in ``interfaces/``): every field of the estimate, typed, one message per estimate.
  Its definition is read from the package's ``AdhesionEstimate.msg`` and registered in the
  rosbags typestore (:func:`interface_definition`), so the replay needs only the text, not
  the built package, and its bag stores the definition for any MCAP tool.
  :func:`estimates_from_message` also reads the ``DiagnosticArray`` of key/value pairs that
  older versions published there (bags recorded before).
- ``/diagnostics`` (``diagnostic_msgs/DiagnosticArray``): one status per axle saying exactly
  what is wrong (:mod:`wheel_rail_adhesion.bag.diagnostics`).
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable, Mapping
from dataclasses import MISSING, fields
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.interfaces import Nodetype
from rosbags.typesys import get_types_from_msg
from rosbags.typesys.store import Typestore

from wheel_rail_adhesion.bag.writer import ros2_typestore
from wheel_rail_adhesion.contract import (  # the output topics and types, re-exported
    DIAGNOSTIC_ARRAY_TYPE,
    ESTIMATE_TOPIC,
    ESTIMATE_TYPE,
    LIMIT_TOPIC,
    LIMIT_TYPE,
    MSGS_PACKAGE,
)
from wheel_rail_adhesion.contract import DIAGNOSTICS_TOPIC as DIAGNOSTICS_TOPIC
from wheel_rail_adhesion.contract import INPUT_TOPICS as INPUT_TOPICS
from wheel_rail_adhesion.contract import OUTPUT_TYPES as OUTPUT_TYPES
from wheel_rail_adhesion.errors import MessageError
from wheel_rail_adhesion.estimation.outputs import AdhesionEstimate
from wheel_rail_adhesion.estimation.samples import stamp_to_seconds

_NANO = 1_000_000_000


def interface_definition(name: str) -> Path:
    """The ``.msg`` file of message ``name`` of the interface package.

    Looked for beside this package's source (``interfaces/`` of the checkout: the text this
    code was written against), then in the ``share/`` of every ament prefix
    (``AMENT_PREFIX_PATH``, set by a workspace's ``setup.bash``) and of this Python's prefix
    (the venv, where ``make`` installs the package). FileNotFoundError when none has it.
    """
    relative = Path(MSGS_PACKAGE, "msg", f"{name}.msg")
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    candidates = [
        Path(__file__).resolve().parents[2] / "interfaces" / relative,
        *(Path(prefix, "share") / relative for prefix in [*prefixes, sys.prefix]),
    ]
    for path in candidates:
        if path.is_file():
            return path
    raise FileNotFoundError(
        f"no {relative} in the source tree or any ament prefix "
        f"({', '.join(str(c) for c in candidates)}): build {MSGS_PACKAGE} (make, or colcon build)"
    )


def output_typestore() -> Typestore:
    """The ROS 2 Jazzy typestore with the interface package's messages registered: the types
    of every output message, and what a bag writer stores as their definitions."""
    store = ros2_typestore()
    if ESTIMATE_TYPE not in store.fielddefs:
        text = interface_definition(ESTIMATE_TYPE.rsplit("/", 1)[1]).read_text(encoding="utf-8")
        store.register(get_types_from_msg(text, ESTIMATE_TYPE))
    return store


_STORE = output_typestore()
_TYPES = _STORE.types
_Time = _TYPES["builtin_interfaces/msg/Time"]
_Header = _TYPES["std_msgs/msg/Header"]
_Vector3 = _TYPES["geometry_msgs/msg/Vector3"]
Vector3Stamped: Any = _TYPES[LIMIT_TYPE]
"""Output message classes (rosbags typestore dataclasses, see the module docstring)."""
DiagnosticArray: Any = _TYPES[DIAGNOSTIC_ARRAY_TYPE]
DiagnosticStatus: Any = _TYPES["diagnostic_msgs/msg/DiagnosticStatus"]
KeyValue: Any = _TYPES["diagnostic_msgs/msg/KeyValue"]
AdhesionEstimateMessage: Any = _TYPES[ESTIMATE_TYPE]
"""The typed estimate (``wheel_rail_adhesion_msgs/msg/AdhesionEstimate``)."""


# --- time ------------------------------------------------------------------------------


def seconds_to_nanoseconds(seconds: float) -> int:
    """Float seconds as integer nanoseconds (a bag's receive time)."""
    sec, nanosec = stamp_parts(seconds)
    return sec * _NANO + nanosec


def stamp_parts(seconds: float) -> tuple[int, int]:
    """(sec, nanosec) of float seconds, nearest nanosecond; ValueError below 0 or NaN."""
    if not math.isfinite(seconds) or seconds < 0.0:
        raise ValueError(f"cannot stamp a message with time {seconds!r} s")
    sec = math.floor(seconds)
    nanosec = round((seconds - sec) * _NANO)  # seconds - sec is exact (Sterbenz)
    if nanosec >= _NANO:
        sec, nanosec = sec + 1, nanosec - _NANO
    return int(sec), int(nanosec)


def output_header(seconds: float, frame_id: str = "") -> Any:
    """An output message's std_msgs/Header at ``seconds`` [s]."""
    sec, nanosec = stamp_parts(seconds)
    return _Header(stamp=_Time(sec=sec, nanosec=nanosec), frame_id=frame_id)


# --- outputs ---------------------------------------------------------------------------


def serialize(message: Any) -> bytes:
    """CDR bytes (little endian, as ROS 2 sends them) of an output message of this module:
    what the node publishes and the replay writes."""
    return bytes(_STORE.serialize_cdr(message, message.__msgtype__))


def limit_message(estimate: AdhesionEstimate) -> Any:
    """The adhesion limit in one :data:`Vector3Stamped`: ``vector.x`` = mu_max [-],
    ``vector.y`` = its std [-], ``vector.z`` = optimal creepage s_opt [-];
    ``header.stamp`` = the estimate's stamp on the sensor clock, ``header.frame_id`` = the
    axle."""
    return Vector3Stamped(
        header=output_header(estimate.stamp, estimate.axle),
        vector=_Vector3(
            x=float(estimate.adhesion_limit),
            y=float(estimate.adhesion_limit_std),
            z=float(estimate.optimal_creepage),
        ),
    )


_ESTIMATE_FIELDS = tuple(fields(AdhesionEstimate))
_CONSTANTS, _MESSAGE_FIELDS = _STORE.fielddefs[ESTIMATE_TYPE]
ESTIMATE_STATUS: Mapping[str, int] = {
    name.removeprefix("STATUS_").lower(): int(value)
    for name, _, value in _CONSTANTS
    if name.startswith("STATUS_")
}
"""Estimate status (``AdhesionEstimate.status`` text) -> the message's ``STATUS_*`` constant."""
_STATUS_NAME = {value: name for name, value in ESTIMATE_STATUS.items()}


_SCALARS: Mapping[str, Callable[[Any], Any]] = {"string": str, "bool": bool, "uint8": int}


def _conversion(kind: Any) -> Callable[[Any], Any]:
    """How an estimate field's value becomes the message field of typestore kind ``kind``:
    scalars typed (floats for every float type), string sequences as lists, number
    sequences as numpy arrays (what the CDR serialiser takes)."""
    node, detail = kind
    if node == Nodetype.BASE:
        return _SCALARS.get(detail[0], float)
    element = detail[0][1][0]
    if element == "string":
        return lambda values: [str(v) for v in values]
    return lambda values: np.asarray(values, dtype=np.dtype(element))


_CONVERSIONS = {name: _conversion(kind) for name, kind in _MESSAGE_FIELDS if name != "header"}
"""Message fields filled from the estimate field of the same name (all but the header)."""
_DEFAULTS = {
    name: _CONVERSIONS[name](
        () if kind[0] != Nodetype.BASE else "" if kind[1][0] == "string" else 0
    )
    for name, kind in _MESSAGE_FIELDS
    if name != "header"
}
"""Values of the message fields an estimate does not have: 0, false, "", empty."""


def estimate_message(estimate: AdhesionEstimate) -> Any:
    """The full estimate as one typed :data:`AdhesionEstimateMessage`: ``header.stamp`` = the
    estimate's stamp on the sensor clock, ``header.frame_id`` = the axle, ``status`` the
    STATUS_* constant of the estimate's status, every other field of
    :class:`AdhesionEstimate` in the message field of the same name; message fields the
    estimate does not have stay at their defaults (0, false, empty). ValueError for a status
    without a constant."""
    try:
        status = ESTIMATE_STATUS[estimate.status]
    except KeyError:
        raise ValueError(
            f"estimate status {estimate.status!r} has no {ESTIMATE_TYPE} STATUS_ constant"
        ) from None
    values = {
        name: convert(getattr(estimate, name)) if hasattr(estimate, name) else _DEFAULTS[name]
        for name, convert in _CONVERSIONS.items()
        if name != "status"
    }
    return AdhesionEstimateMessage(
        header=output_header(estimate.stamp, estimate.axle), status=status, **values
    )


def output_messages(estimate: AdhesionEstimate) -> tuple[tuple[str, bytes], ...]:
    """(topic, CDR bytes) of both messages one estimate is published as: what the node
    publishes and the replay writes, in that order."""
    return (
        (LIMIT_TOPIC, serialize(limit_message(estimate))),
        (ESTIMATE_TOPIC, serialize(estimate_message(estimate))),
    )


def estimates_from_message(msg: Any) -> list[AdhesionEstimate]:
    """The estimates of an ``adhesion_estimate`` message: a typed AdhesionEstimate (this
    module's, or the rclpy message a subscriber receives) gives one; the DiagnosticArray
    of key/value pairs older versions published (one status per estimate) gives one per
    status. MessageError for an unknown status or a missing or garbled field."""
    if hasattr(msg, "axle"):
        return [_estimate_from_typed(msg)]
    return [_estimate_from_key_values(status) for status in msg.status]


def _estimate_from_typed(msg: Any) -> AdhesionEstimate:
    """An estimate from a typed message: the stamp to the nanosecond it carries, sequences as
    tuples."""
    try:
        status = _STATUS_NAME[int(msg.status)]
    except KeyError:
        raise MessageError(f"adhesion_estimate {msg.axle!r}: unknown status {msg.status}") from None
    kwargs: dict[str, Any] = {}
    for f in _ESTIMATE_FIELDS:
        if f.name == "stamp":
            kwargs["stamp"] = stamp_to_seconds(msg.header.stamp)
        elif f.name == "status":
            kwargs["status"] = status
        else:
            value = getattr(msg, f.name)
            kwargs[f.name] = value if isinstance(value, str | bool | int | float) else tuple(value)
    return AdhesionEstimate(**kwargs)


def _estimate_from_key_values(status: Any) -> AdhesionEstimate:
    """An estimate from one DiagnosticStatus of the key/value form (bags recorded before the
    typed message): a KeyValue per field, floats written with ``repr``."""
    values = {kv.key: kv.value for kv in status.values}
    try:
        kwargs: dict[str, Any] = {
            f.name: _parse(str(f.type), values[f.name])
            for f in _ESTIMATE_FIELDS
            if f.name in values or f.default is MISSING  # newer fields may be absent
        }
    except KeyError as err:
        raise MessageError(f"adhesion_estimate status {status.name!r}: no {err}") from None
    except ValueError as err:
        raise MessageError(f"adhesion_estimate status {status.name!r}: {err}") from None
    return AdhesionEstimate(**kwargs)


def _parse(kind: str, text: str) -> object:
    """A field's value from its KeyValue text (``repr`` of floats, ``str`` of the rest)."""
    if kind == "float":
        return float(text)
    if kind == "bool":
        if text not in ("True", "False"):
            raise ValueError(f"expected True or False, got {text!r}")
        return text == "True"
    return text
