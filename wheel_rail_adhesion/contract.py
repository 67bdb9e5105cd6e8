"""The recording and topic contract in code: channels, topics, message types, file names,
truth columns, and the vocabulary the estimator publishes (statuses, no-estimate reasons,
rejection reasons). docs/bag-format.md is the prose; every module takes these from here.

Standard library only: the command line, the replay's writer process and a consumer of the
topics import it without numpy or ROS. The enums are ``StrEnum``s: a member *is* its
published string (``EstimateStatus.OK == "ok"``, ``str(...)`` and f-strings give the
value), so what goes on the wire is unchanged while the code names a closed set.
"""

from __future__ import annotations

from collections.abc import Mapping
from enum import StrEnum

# --- channels -----------------------------------------------------------------------------

WHEEL_SPEED = "wheel_speed"
"""Channel of the wheel angular speed omega [rad/s], positive forward, per axle."""
VEHICLE_SPEED = "vehicle_speed"
"""Channel of the vehicle (roller surface) speed V [m/s], positive forward, shared."""
BRAKE_TORQUE = "brake_torque"
"""Channel of the brake torque T_b [N m] on the wheelset, positive retards the wheel."""
CHANNELS: tuple[str, ...] = (WHEEL_SPEED, VEHICLE_SPEED, BRAKE_TORQUE)
"""Every input channel."""
JOINT_STATE_FIELD: Mapping[str, str] = {WHEEL_SPEED: "velocity", BRAKE_TORQUE: "effort"}
"""JointState array carrying each per-axle channel."""

# --- message types (rosbag2 spelling) -----------------------------------------------------

JOINT_STATE = "sensor_msgs/msg/JointState"
TWIST_STAMPED = "geometry_msgs/msg/TwistStamped"
LIMIT_TYPE = "geometry_msgs/msg/Vector3Stamped"
DIAGNOSTIC_ARRAY_TYPE = "diagnostic_msgs/msg/DiagnosticArray"
MSGS_PACKAGE = "wheel_rail_adhesion_msgs"
"""The interface package of this repository (``interfaces/wheel_rail_adhesion_msgs``)."""
ESTIMATE_TYPE = f"{MSGS_PACKAGE}/msg/AdhesionEstimate"
"""The typed estimate message."""

# --- topics -------------------------------------------------------------------------------

DEFAULT_TOPICS: Mapping[str, str] = {
    WHEEL_SPEED: "/wheel_speed",
    VEHICLE_SPEED: "/vehicle_speed",
    BRAKE_TORQUE: "/brake_torque",
}
"""Topic of each channel in a recording (the reader's defaults)."""
EXPECTED_TYPES: Mapping[str, str] = {
    WHEEL_SPEED: JOINT_STATE,
    VEHICLE_SPEED: TWIST_STAMPED,
    BRAKE_TORQUE: JOINT_STATE,
}
"""Message type of each channel."""
INPUT_TOPICS: Mapping[str, str] = {c: c for c in CHANNELS}
"""The node's input topic of each channel: relative names equal to the channel, so they are
remappable and namespaced."""
LIMIT_TOPIC = "adhesion_limit"
"""The node's limit output (relative): ``vector.x`` = mu_max [-], ``y`` its std [-], ``z`` the
optimal creepage [-]; ``header.frame_id`` the axle."""
ESTIMATE_TOPIC = "adhesion_estimate"
"""The node's full estimate output (relative): every field of the estimate, typed."""
DIAGNOSTICS_TOPIC = "/diagnostics"
"""The ROS-wide diagnostics topic (absolute, as diagnostic_aggregator expects)."""
OUTPUT_TYPES: Mapping[str, str] = {
    LIMIT_TOPIC: LIMIT_TYPE,
    ESTIMATE_TOPIC: ESTIMATE_TYPE,
    DIAGNOSTICS_TOPIC: DIAGNOSTIC_ARRAY_TYPE,
}
"""Message type of each output topic."""

# --- files of a recording folder ----------------------------------------------------------

METADATA_FILE_NAME = "metadata.yaml"
"""rosbag2's metadata file: what makes a folder a recording."""
RIG_FILE_NAME = "rig.yaml"
"""The rig parameter sheet beside ``metadata.yaml`` (a ROS 2 params file)."""
TRUTH_FILE_NAME = "truth.csv"
"""The simulator's truth beside ``metadata.yaml`` (simulated recordings only)."""
TRUTH_COLUMNS: tuple[str, ...] = ("t", "V", "omega", "Tb", "s", "mu", "mu_max", "s_opt")
"""Columns every truth.csv has: t [s] (sensor clock), V [m/s], omega [rad/s], T_b [N m],
creepage s [-], adhesion mu [-], the true limit mu_max [-] and its creepage s_opt [-]."""

# --- what the estimator publishes ---------------------------------------------------------


class EstimateStatus(StrEnum):
    """``status`` of an estimate (``AdhesionEstimate.status``, ``adhesion_estimate``'s
    message)."""

    OK = "ok"
    NOT_EXCITED = "not_excited"
    """|s| has not yet reached half of s_opt: the limit is an extrapolation."""
    MODEL_MISMATCH = "model_mismatch"
    """The data contradict the model; sigma is widened."""
    LOW_CONFIDENCE = "low_confidence"
    """The limit's sigma is above 10 % of the limit."""


class NoEstimateReason(StrEnum):
    """``reason`` of an axle's status without estimate (``AxleStatus.reason``)."""

    STALE = "stale"
    """An input is older than ``stale_timeout`` on the data clock."""
    STANDSTILL = "standstill"
    """The vehicle speed is below ``min_vehicle_speed``."""
    GAP = "gap"
    """Too few wheel-speed samples in the derivative window."""


class RejectionReason(StrEnum):
    """Why the estimator refuses an input sample; each is an estimator counter and is
    reported on ``/diagnostics``."""

    # the aligner's (estimation.alignment)
    NON_FINITE = "non_finite"
    UNKNOWN_AXLE = "unknown_axle"
    UNKNOWN_CHANNEL = "unknown_channel"
    OUT_OF_ORDER = "out_of_order"
    DUPLICATE_STAMP = "duplicate_stamp"
    STALE_STAMP = "stale_stamp"
    # the plausibility gate's (estimation.plausibility)
    OUT_OF_RANGE = "out_of_range"
    REVERSE_MOTION = "reverse_motion"
    IMPLAUSIBLE_RATE = "implausible_rate"
    FUTURE_STAMP = "future_stamp"
    # the measurement builder's wheel-speed spikes
    SPIKE = "spike"


class DroppedMessage(StrEnum):
    """Node counters of messages that never became samples."""

    MALFORMED_MESSAGE = "malformed_message"
    """A message that cannot become samples (``MessageError``)."""
    CALLBACK_ERROR = "callback_error"
    """Any other exception while handling one message."""
