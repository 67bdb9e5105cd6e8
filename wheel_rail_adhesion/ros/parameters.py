"""The node's parameters: every key of the key table declared with its descriptor (unit,
range, read-only), the rig and the estimator configuration built from the values given,
and the validation of a change while running.

Through rclpy's public API only: the node is created with
``automatically_declare_parameters_from_overrides``, so the values given (params files,
``-p``, ``parameter_overrides``) are parameters it can read; :func:`declare_parameters`
type-checks them against the key table, undeclares them and declares every key again with
its descriptor (``ignore_override``: the given value, already checked, takes the place of
the default). A change of the runtime keys is validated in the on-set callback
(:func:`validate_tuning`) and applied in the post-set callback (the node's
``_apply_parameters``), as demo_nodes_py's ``set_parameters_callback.py`` does.
"""

from __future__ import annotations

from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.exceptions import ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter

from wheel_rail_adhesion.config.keys import (
    ESTIMATOR_KEYS,
    RIG_KEY_DESCRIPTIONS,
    ConfigKey,
    check_value,
    invalid_values,
)
from wheel_rail_adhesion.config.rig_sheet import RigParameters
from wheel_rail_adhesion.errors import NodeConfigurationError
from wheel_rail_adhesion.estimation.estimator import EstimatorConfig
from wheel_rail_adhesion.ros.startup import override_type_problems

NODE_KEYS: tuple[ConfigKey, ...] = (
    ConfigKey(
        "reliable_inputs",
        False,
        "-",
        "reliable keep-last 1000 input QoS instead of sensor-data QoS (tests, bags)",
    ),
    ConfigKey("diagnostics_period", 1.0, "s", "period of the /diagnostics reports", 0.05, 60.0),
    ConfigKey(
        "auto_effects",
        False,
        "-",
        "analyse a rolling window in a worker process and adopt the effects it finds",
    ),
)
"""Parameters of the node itself (read-only), declared like the config keys."""
RCLPY_PARAMETERS = frozenset({"use_sim_time", "start_type_description_service"})
"""Parameters rclpy declares on every node (besides ``qos_overrides.*``)."""
RUNTIME_KEYS = {k.name: k for k in ESTIMATOR_KEYS if k.runtime}
"""The keys that may be set while the node runs."""


def tuning_values(parameters: list[Parameter]) -> dict[str, Any]:
    """The runtime tuning keys among ``parameters``, name to value."""
    return {p.name: p.value for p in parameters if p.name in RUNTIME_KEYS}


_TYPE_OF = {
    bool: Parameter.Type.BOOL,
    int: Parameter.Type.INTEGER,
    float: Parameter.Type.DOUBLE,
    str: Parameter.Type.STRING,
    list: Parameter.Type.STRING_ARRAY,
}


def descriptor_of(key: ConfigKey) -> tuple[Parameter.Type, ParameterDescriptor]:
    """ROS type and descriptor of ``key``: description with unit, range, read-only."""
    kind = _TYPE_OF[type(key.default)]
    descriptor = ParameterDescriptor(
        description=f"{key.description} [{key.unit}]", read_only=not key.runtime
    )
    if key.minimum is not None and key.maximum is not None:
        if kind == Parameter.Type.INTEGER:
            descriptor.integer_range = [
                IntegerRange(from_value=int(key.minimum), to_value=int(key.maximum), step=1)
            ]
        elif kind == Parameter.Type.DOUBLE:
            descriptor.floating_point_range = [
                FloatingPointRange(
                    from_value=float(key.minimum), to_value=float(key.maximum), step=0.0
                )
            ]
    return kind, descriptor


def declare_parameters(node: Node) -> tuple[RigParameters, EstimatorConfig]:
    """Declare every key; build the rig and the configuration from their values.

    The values given to the node were declared as given (the constructor's
    ``automatically_declare_parameters_from_overrides``); they are type-checked against
    the key table, undeclared and declared again with the key's descriptor (unit, range,
    read-only), the given value taking the place of the default.
    """
    given = given_parameters(node)
    problems = override_type_problems(given, (*RIG_KEY_DESCRIPTIONS, *ESTIMATOR_KEYS, *NODE_KEYS))
    if problems:
        raise NodeConfigurationError("; ".join(problems))
    for name in given:
        node.undeclare_parameter(name)
    for key in RIG_KEY_DESCRIPTIONS:  # required: typed but without a default
        kind, descriptor = descriptor_of(key)
        if key.name in given:
            node.declare_parameter(
                key.name, given[key.name].value, descriptor, ignore_override=True
            )
        else:
            node.declare_parameter(key.name, kind, descriptor)
    for key in (*ESTIMATOR_KEYS, *NODE_KEYS):
        value = given[key.name].value if key.name in given else key.default
        node.declare_parameter(key.name, value, descriptor_of(key)[1], ignore_override=True)

    values: dict[str, Any] = {}
    law = node.get_parameter("friction_law").value
    try:  # prior centres of the law's parameters (model.yaml from analyze); NaN = unset
        prior_keys = EstimatorConfig(friction_law=law).prior_keys()
    except ValueError as err:
        raise NodeConfigurationError(str(err)) from None
    for name in prior_keys:
        node.declare_parameter(
            name,
            given[name].value if name in given else float("nan"),
            ParameterDescriptor(
                description="prior centre of a law parameter (written by analyze)",
                read_only=True,
            ),
            ignore_override=True,
        )
        values[name] = node.get_parameter(name).value
    missing = []
    for key in (*RIG_KEY_DESCRIPTIONS, *ESTIMATOR_KEYS):
        try:
            values[key.name] = node.get_parameter(key.name).value
        except ParameterUninitializedException:
            missing.append(key.name)
    if invalid := invalid_values(values):  # ranges rclpy cannot hold (one-sided ones)
        raise NodeConfigurationError("; ".join(invalid))
    if missing:
        raise NodeConfigurationError(
            f"rig parameter(s) {', '.join(missing)} not set; pass the rig sheet, e.g. "
            "--ros-args --params-file <recording>/rig.yaml"
        )
    unknown = sorted(name for name in given if not node.has_parameter(name))
    if unknown:
        node.get_logger().warning(f"ignoring unknown parameter(s): {', '.join(unknown)}")
    try:
        return RigParameters.from_params(values), EstimatorConfig.from_params(values)
    except ValueError as err:
        raise NodeConfigurationError(str(err)) from None


def given_parameters(node: Node) -> dict[str, Parameter]:
    """The parameters given to the node (declared from its overrides), without those
    rclpy declares itnode."""
    return {
        name: node.get_parameter(name)
        for name in node.get_parameters_by_prefix("")
        if name not in RCLPY_PARAMETERS and not name.startswith("qos_overrides.")
    }


def validate_tuning(config: EstimatorConfig, parameters: list[Parameter]) -> SetParametersResult:
    """The node's on-set callback: accept a change of runtime tuning keys only if an
    estimator configured with ``config`` would take it; nothing is applied here (the
    post-set callback retunes the estimator).

    rclpy has already refused read-only keys, wrong types and values out of range.
    """
    tuning = tuning_values(parameters)
    for name, value in tuning.items():
        if (reason := check_value(RUNTIME_KEYS[name], value)) is not None:
            return SetParametersResult(successful=False, reason=reason)
    if tuning:
        try:
            EstimatorConfig.from_params(config.to_params() | tuning)
        except ValueError as err:
            return SetParametersResult(successful=False, reason=str(err))
    return SetParametersResult(successful=True)
