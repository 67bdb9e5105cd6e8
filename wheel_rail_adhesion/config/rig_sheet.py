"""The rig parameter sheet: wheelset and contact data of one roller rig, from a params file.

Every recording carries a ``rig.yaml`` beside its ``metadata.yaml`` (docs/bag-format.md). It is a
ROS 2 parameter file for the ``adhesion_estimator`` node, so the same file serves
``ros2 run ... --ros-args --params-file rig.yaml`` on a ROS system and the offline replay
here. This module reads such files without rclpy and validates the rig keys; the estimator
keys that may share the file are left to the estimator configuration.
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import yaml

from wheel_rail_adhesion.errors import ConfigurationError, ParamsFileError

DEFAULT_NODE_NAME = "adhesion_estimator"
"""Node name whose ``ros__parameters`` section a params file is read from."""

_WILDCARD_SECTIONS = ("/**", "**")
"""Node sections that apply to every node (rclpy accepts ``/**``)."""
MAX_PARAMS_FILE_BYTES = 1 << 20
"""Largest params file read [bytes]: a rig sheet is ~1 kB, a tuned model ~5 kB."""
MAX_PARAMS_DEPTH = 32
"""Deepest nesting of mappings and lists in a params file [-] (a ROS 2 params file needs 3
plus dotted namespaces)."""


class _ParamsLoader(yaml.SafeLoader):
    """YAML loader that reads numbers as ROS 2 does.

    PyYAML follows YAML 1.1, where ``8.1e10`` and ``1e3`` are strings (it wants a dot and a
    signed exponent); ROS 2's parameter parser reads them as doubles. This loader resolves
    them as floats too, so a rig sheet means the same here and on a ROS system.
    """


_ParamsLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


@dataclass(frozen=True)
class RigParameters:
    """Wheelset and contact data of the rig (the rig keys of docs/bag-format.md).

    Attributes:
        wheel_radius: declared rolling radius R [m].
        wheel_inertia: polar moment of inertia J of the braked wheelset with its discs
            [kg m^2].
        normal_load: normal force Q per wheel-rail contact [N].
        contacts_per_axle: number n of contacts sharing the brake torque [-].
        contact_semi_axis_a: Hertz semi-axis a in the rolling direction [m].
        contact_semi_axis_b: Hertz semi-axis b in the lateral direction [m].
        axles: wheelset names as they appear in the JointState ``name`` arrays.
    """

    wheel_radius: float
    wheel_inertia: float
    normal_load: float
    contacts_per_axle: int
    contact_semi_axis_a: float
    contact_semi_axis_b: float
    axles: tuple[str, ...]

    def __post_init__(self) -> None:
        for key in _FLOAT_KEYS:
            _check_positive_finite(key, getattr(self, key))
        _check_positive_int("contacts_per_axle", self.contacts_per_axle)
        _check_axles(self.axles)

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> RigParameters:
        """Build from a parameter mapping (e.g. :func:`load_params_file`'s result).

        Unknown keys are ignored: they belong to the estimator configuration that shares the
        file. A missing rig key, or a value of the wrong type or range, raises ValueError
        naming the key.
        """
        if not isinstance(params, Mapping):
            raise ConfigurationError(
                f"rig parameters must be a mapping, got {type(params).__name__}"
            )
        missing = [name for name in RIG_KEYS if name not in params]
        if missing:
            raise ConfigurationError(f"rig parameters: missing key(s) {', '.join(missing)}")
        values: dict[str, Any] = {key: _as_float(key, params[key]) for key in _FLOAT_KEYS}
        values["contacts_per_axle"] = _as_int("contacts_per_axle", params["contacts_per_axle"])
        values["axles"] = _as_axles(params["axles"])
        return cls(**values)

    @classmethod
    def from_file(cls, path: str | Path, *, node_name: str = DEFAULT_NODE_NAME) -> RigParameters:
        """Read the rig keys of ``node_name`` from the ROS 2 params file at ``path``."""
        params = load_params_file(path, node_name=node_name)
        try:
            return cls.from_params(params)
        except ValueError as err:
            raise ConfigurationError(f"{path}: {err}") from None

    def to_params(self) -> dict[str, Any]:
        """The rig keys as a plain parameter mapping (``axles`` as a list, as ROS wants)."""
        params: dict[str, Any] = {f.name: getattr(self, f.name) for f in fields(self)}
        params["axles"] = list(self.axles)
        return params


RIG_KEYS: tuple[str, ...] = tuple(f.name for f in fields(RigParameters))
"""Names of the rig keys, in the order of docs/bag-format.md."""

_FLOAT_KEYS = (
    "wheel_radius",
    "wheel_inertia",
    "normal_load",
    "contact_semi_axis_a",
    "contact_semi_axis_b",
)


def load_params_file(path: str | Path, *, node_name: str = DEFAULT_NODE_NAME) -> dict[str, Any]:
    """Read the parameters of ``node_name`` from a ROS 2 params file, without rclpy.

    Accepted layouts, as rclpy accepts them:

    - ``<node_name>: {ros__parameters: {...}}``, also written ``/<node_name>``;
    - ``/**: {ros__parameters: {...}}``, the wildcard applying to every node; when both a
      wildcard and a node section exist, the node's values win;
    - a plain mapping of parameter names to values (no ``ros__parameters`` anywhere).

    Nested mappings inside ``ros__parameters`` become dotted names (``a: {b: 1}`` gives
    ``a.b``), which is how ROS 2 names them.

    Raises:
        ParamsFileError: the file is missing or unreadable, is not valid YAML, is not a
            mapping, or is a ROS 2 params file without a section for ``node_name``.
    """
    path = Path(path)
    try:
        with path.open("rb") as stream:
            raw = stream.read(MAX_PARAMS_FILE_BYTES + 1)
        text = raw.decode("utf-8")
    except FileNotFoundError:
        raise ParamsFileError(f"params file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as err:
        raise ParamsFileError(f"cannot read params file {path}: {err}") from None
    if len(raw) > MAX_PARAMS_FILE_BYTES:
        raise ParamsFileError(
            f"params file {path} is larger than {MAX_PARAMS_FILE_BYTES} bytes; not a params file"
        )
    try:
        _check_structure(text, path)
        document = yaml.load(text, Loader=_ParamsLoader)  # a SafeLoader: no objects
    except yaml.YAMLError as err:
        detail = " ".join(str(err).split())
        raise ParamsFileError(f"params file {path} is not valid YAML: {detail}") from None
    if document is None:
        raise ParamsFileError(f"params file {path} is empty")
    if not isinstance(document, dict):
        raise ParamsFileError(
            f"params file {path} must hold a mapping, got {type(document).__name__}"
        )

    sections = {
        str(key): value
        for key, value in document.items()
        if isinstance(value, dict) and "ros__parameters" in value
    }
    if not sections:
        return _flatten(document, where=str(path))

    candidates = (*_WILDCARD_SECTIONS, node_name, f"/{node_name}")  # later ones win
    chosen = [name for name in candidates if name in sections]
    if not chosen:
        raise ParamsFileError(
            f"params file {path} has no section for node {node_name!r} "
            f"(found: {', '.join(sorted(sections))}); expected '{node_name}: ros__parameters:'"
        )
    params: dict[str, Any] = {}
    for name in chosen:
        body = sections[name]["ros__parameters"]
        if body is None:
            continue
        if not isinstance(body, dict):
            raise ParamsFileError(
                f"params file {path}: {name}.ros__parameters must be a mapping, "
                f"got {type(body).__name__}"
            )
        params.update(_flatten(body, where=f"{path}: {name}.ros__parameters"))
    return params


def _check_structure(text: str, path: Path) -> None:
    """Refuse, before anything is built, what no params file needs and what could exhaust
    the reader: aliases (ROS 2's own params parser refuses them too; nested ones expand
    exponentially, the "billion laughs") and nesting deeper than MAX_PARAMS_DEPTH (the
    builder recurses). The event stream is read iteratively, so neither can hurt here."""
    depth = 0
    for event in yaml.parse(text, Loader=_ParamsLoader):
        if isinstance(event, yaml.AliasEvent):
            mark = event.start_mark
            where = f" (line {mark.line + 1})" if mark is not None else ""
            raise ParamsFileError(
                f"params file {path} uses a YAML alias{where}; ROS 2 params files cannot"
            )
        if isinstance(event, yaml.MappingStartEvent | yaml.SequenceStartEvent):
            depth += 1
            if depth > MAX_PARAMS_DEPTH:
                raise ParamsFileError(
                    f"params file {path} nests deeper than {MAX_PARAMS_DEPTH} levels"
                )
        elif isinstance(event, yaml.MappingEndEvent | yaml.SequenceEndEvent):
            depth -= 1


def params_file_text(
    values: Mapping[str, Any],
    *,
    comments: Sequence[str] = (),
    node_name: str = DEFAULT_NODE_NAME,
) -> str:
    """A ROS 2 params file ``<node_name>: ros__parameters:`` holding ``values``, after
    ``comments`` as ``#`` lines: what rig sheets, analyze's model.yaml and tune's
    tuned.yaml are, and what :func:`load_params_file` and ``--params-file`` read back."""
    body = {key: _plain(value) for key, value in values.items()}
    header = "".join(f"# {line}".rstrip() + "\n" for line in comments)
    document = {node_name: {"ros__parameters": body}}
    return header + yaml.dump(document, Dumper=_ParamsDumper, sort_keys=False)


class _ParamsDumper(yaml.SafeDumper):
    """Block mappings, one parameter a line; lists on their line (``axles: [a, b]``)."""


_ParamsDumper.add_representer(
    list,
    lambda dumper, data: dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=True),
)


def _plain(value: Any) -> Any:
    """A parameter value as a YAML scalar or list (numpy numbers, tuples)."""
    if isinstance(value, bool | str) or value is None:
        return value
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        return float(value)
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    raise TypeError(f"cannot write parameter value {value!r} to a params file")


def _flatten(mapping: Mapping[Any, Any], *, where: str, prefix: str = "") -> dict[str, Any]:
    """Nested parameter namespaces as dotted names, ROS 2 style."""
    flat: dict[str, Any] = {}
    for key, value in mapping.items():
        if not isinstance(key, str):
            raise ParamsFileError(f"{where}: parameter name {key!r} is not a string")
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(_flatten(value, where=where, prefix=f"{name}."))
        else:
            flat[name] = value
    return flat


def _as_float(key: str, value: Any) -> float:
    """``value`` as a float; bools and strings are rejected (ROS types are strict too)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigurationError(f"rig parameter {key} must be a number, got {value!r}")
    return float(value)


def _as_int(key: str, value: Any) -> int:
    """``value`` as an int; a float with an integral value is accepted (``2.0``)."""
    if isinstance(value, bool):
        raise ConfigurationError(f"rig parameter {key} must be an integer, got {value!r}")
    if isinstance(value, float) and value.is_integer():
        return int(value)
    if not isinstance(value, int):
        raise ConfigurationError(f"rig parameter {key} must be an integer, got {value!r}")
    return value


def _as_axles(value: Any) -> tuple[str, ...]:
    """``value`` as a tuple of axle names; a single string is one axle."""
    if isinstance(value, str):
        return (value,)
    if not isinstance(value, list | tuple):
        raise ConfigurationError(f"rig parameter axles must be a list of names, got {value!r}")
    return tuple(value)


def _check_positive_finite(key: str, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigurationError(f"rig parameter {key} must be a number, got {value!r}")
    if not math.isfinite(value) or value <= 0.0:
        raise ConfigurationError(f"rig parameter {key} must be positive and finite, got {value!r}")


def _check_positive_int(key: str, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConfigurationError(f"rig parameter {key} must be an integer, got {value!r}")
    if value < 1:
        raise ConfigurationError(f"rig parameter {key} must be at least 1, got {value!r}")


def _check_axles(axles: Any) -> None:
    if not isinstance(axles, tuple):
        raise ConfigurationError(f"rig parameter axles must be a tuple of names, got {axles!r}")
    if not axles:
        raise ConfigurationError("rig parameter axles must name at least one axle")
    for name in axles:
        if not isinstance(name, str) or not name.strip():
            raise ConfigurationError(
                f"rig parameter axles: each name must be a non-empty string, got {name!r}"
            )
    duplicates = sorted({name for name in axles if axles.count(name) > 1})
    if duplicates:
        raise ConfigurationError(f"rig parameter axles: duplicate name(s) {', '.join(duplicates)}")
