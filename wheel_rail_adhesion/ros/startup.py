"""What the node settles before it runs: the types of the parameters it is given, and the
output QoS sized for its axles and rate."""

from __future__ import annotations

import math
from collections.abc import Iterable, MutableMapping, Sequence

from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from wheel_rail_adhesion.config.keys import ConfigKey, type_problem

OUTPUT_BUFFER = 2.0
"""Seconds [s] of estimates each output queue holds (reliable, keep-last): depth = axles x
publish_rate x OUTPUT_BUFFER, at least MIN_OUTPUT_DEPTH (16 axles at 50 Hz: 1600
messages), so a subscriber or VM stalled for less than this loses nothing."""
MIN_OUTPUT_DEPTH = 100
"""Smallest output queue depth [-]: the burst of estimates after a delayed input."""


def output_qos_for(axles: int, publish_rate: float) -> QoSProfile:
    """Reliable keep-last output QoS holding OUTPUT_BUFFER seconds of ``axles`` estimates at
    ``publish_rate`` [Hz]."""
    depth = max(MIN_OUTPUT_DEPTH, math.ceil(axles * publish_rate * OUTPUT_BUFFER))
    return QoSProfile(
        reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=depth
    )


def override_type_problems(
    overrides: MutableMapping[str, Parameter], keys: Iterable[ConfigKey]
) -> list[str]:
    """Why the given values (rclpy's parameter overrides: params files and ``-p``) have the
    wrong type for their keys, checked before they are declared as replay and analyze
    check them (:func:`~wheel_rail_adhesion.config.keys.type_problem`), every one named at
    once. An integer for a float key is replaced by that float in ``overrides``: rclpy
    would refuse ``stale_timeout: 1``, the replay takes it."""
    table = {k.name: k for k in keys}
    problems = []
    for name, given in list(overrides.items()):
        key = table.get(name)
        if key is None:
            continue
        value = given.value
        if type(key.default) is float and type(value) is int:
            overrides[name] = Parameter(name, Parameter.Type.DOUBLE, float(value))
        elif (problem := type_problem(key, value)) is not None:
            problems.append(problem)
    return problems


def params_files(argv: Sequence[str]) -> list[str]:
    """The ``--params-file`` arguments of a ROS command line, for error messages."""
    return [argv[i + 1] for i, arg in enumerate(argv[:-1]) if arg == "--params-file"]
