"""Recordings and output messages without ROS (rosbags only): reading a recording into
samples, the estimator's outputs as ROS messages, /diagnostics, truth files.

Modules:
    facts: a recording's metadata and topics checked against the contract.
    reader: a recording folder read into time-ordered samples (``open_recording``).
    decoding: the channel topics' messages to samples sorted by stamp (``ChannelDecoder``).
    cdr: the contract's two input layouts read straight from their CDR bytes.
    columns: a topic's run of messages of one layout read as arrays.
    salvage: the intact part of a damaged MCAP file.
    writer: rosbag2 folders written (simulated recordings, output bags).
    messages: the estimator's outputs as messages, serialised once (node and replay).
    diagnostics: the per-axle /diagnostics report (``DiagnosticsReporter``).
    truth: the simulator's truth.csv and how well estimates match it.

May import: rosbags, numpy; :mod:`~wheel_rail_adhesion.estimation` (samples, outputs),
:mod:`~wheel_rail_adhesion.contract`, :mod:`~wheel_rail_adhesion.errors`. Never rclpy.
"""

__all__ = [
    "cdr",
    "columns",
    "decoding",
    "diagnostics",
    "facts",
    "messages",
    "reader",
    "salvage",
    "truth",
    "writer",
]
