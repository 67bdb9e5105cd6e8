"""The launch file declares what the README says, and its node is the installed one.

The venv has no ``launch`` package (README), so the file is not imported: its
``generate_launch_description`` is evaluated on its syntax tree instead, by a small
interpreter that knows only what the file may use - constants, lists, f-strings, list
comprehensions, ``+``/``+=``, and calls of the launch API, which become records of their
arguments. Anything else (another statement or call, an argument the launch API's Jazzy
signature does not have, an import of a name that module does not export) fails the test:
nothing is stubbed, the launch API's surface is written down below from its Jazzy sources.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
LAUNCH_FILE = REPO / "launch" / "adhesion_estimator.launch.py"
PACKAGE = "wheel_rail_adhesion"

LAUNCH_API: dict[str, dict[str, tuple[str, ...]]] = {
    # module -> exported name -> keyword arguments of its constructor (ROS 2 Jazzy)
    "launch": {"LaunchDescription": ("initial_entities", "deprecated_reason")},
    "launch.actions": {
        "DeclareLaunchArgument": ("name", "default_value", "description", "choices"),
    },
    "launch.substitutions": {
        "LaunchConfiguration": ("variable_name", "default"),
        "PathJoinSubstitution": ("substitutions",),
    },
    "launch_ros.actions": {
        "Node": (
            "executable",
            "package",
            "name",
            "namespace",
            "exec_name",
            "parameters",
            "remappings",
            "ros_arguments",
            "arguments",
            "output",
        ),
    },
    "launch_ros.parameter_descriptions": {"ParameterValue": ("value", "value_type")},
    "launch_ros.substitutions": {"FindPackageShare": ("package",)},
}


@dataclass
class Call:
    """A launch API object as the file builds it: its class name and arguments."""

    kind: str
    args: list[Any]
    kwargs: dict[str, Any] = field(default_factory=dict)

    def arg(self, index: int, keyword: str) -> Any:
        return self.args[index] if len(self.args) > index else self.kwargs[keyword]


class Interpreter:
    """Evaluates the launch file's module constants and one function of it."""

    def __init__(self, tree: ast.Module) -> None:
        self.names: dict[str, Any] = {"bool": bool, "str": str, "int": int, "float": float}
        self.functions: dict[str, ast.FunctionDef] = {}
        for node in tree.body:
            if isinstance(node, ast.ImportFrom):
                exported = LAUNCH_API.get(node.module or "")
                assert exported is not None, f"import from {node.module}"
                for alias in node.names:
                    assert alias.name in exported, f"{node.module} has no {alias.name}"
                    self.names[alias.asname or alias.name] = ("launch-api", alias.name)
            elif isinstance(node, ast.Import):
                raise AssertionError(f"import of {[a.name for a in node.names]}")
            elif isinstance(node, ast.Assign):
                self.assign(node, self.names)
            elif isinstance(node, ast.FunctionDef):
                self.functions[node.name] = node
            elif isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
                continue  # docstring
            else:
                raise AssertionError(f"unexpected statement at line {node.lineno}")

    def assign(self, node: ast.Assign, scope: dict[str, Any]) -> None:
        (target,) = node.targets
        assert isinstance(target, ast.Name)
        scope[target.id] = self.eval(node.value, scope)

    def call(self, name: str) -> Any:
        function = self.functions[name]
        assert not function.args.args, "generate_launch_description takes no argument"
        scope = dict(self.names)
        for node in function.body:
            if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
                continue
            if isinstance(node, ast.Assign):
                self.assign(node, scope)
            elif isinstance(node, ast.AugAssign) and isinstance(node.op, ast.Add):
                assert isinstance(node.target, ast.Name)
                scope[node.target.id] = scope[node.target.id] + self.eval(node.value, scope)
            elif isinstance(node, ast.Return):
                return self.eval(node.value, scope)
            else:
                raise AssertionError(f"unexpected statement at line {node.lineno}")
        raise AssertionError(f"{name} returns nothing")

    def eval(self, node: ast.AST | None, scope: dict[str, Any]) -> Any:
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, ast.Name):
            return scope[node.id]
        if isinstance(node, ast.Tuple):
            return tuple(self.eval(e, scope) for e in node.elts)
        if isinstance(node, ast.List):
            out: list[Any] = []
            for e in node.elts:
                if isinstance(e, ast.Starred):
                    out.extend(self.eval(e.value, scope))
                else:
                    out.append(self.eval(e, scope))
            return out
        if isinstance(node, ast.Dict):
            return {
                self.eval(k, scope): self.eval(v, scope)
                for k, v in zip(node.keys, node.values, strict=True)
            }
        if isinstance(node, ast.JoinedStr):
            return "".join(str(self.eval(v, scope)) for v in node.values)
        if isinstance(node, ast.FormattedValue):
            assert node.format_spec is None and node.conversion == -1
            return self.eval(node.value, scope)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
            return self.eval(node.left, scope) + self.eval(node.right, scope)
        if isinstance(node, ast.ListComp):
            (generator,) = node.generators
            assert isinstance(generator.target, ast.Name) and not generator.ifs
            return [
                self.eval(node.elt, scope | {generator.target.id: item})
                for item in self.eval(generator.iter, scope)
            ]
        if isinstance(node, ast.Call):
            callee = self.eval(node.func, scope)
            assert isinstance(callee, tuple) and callee[0] == "launch-api", ast.dump(node.func)
            kind = callee[1]
            allowed = next(api[kind] for api in LAUNCH_API.values() if kind in api)
            kwargs = {k.arg: self.eval(k.value, scope) for k in node.keywords}
            assert set(kwargs) <= set(allowed), f"{kind} takes no {set(kwargs) - set(allowed)}"
            args = [self.eval(a, scope) for a in node.args]
            assert len(args) + len(kwargs) <= len(allowed), f"{kind}: too many arguments"
            return Call(kind, args, kwargs)
        raise AssertionError(f"cannot evaluate {ast.dump(node) if node else None}")


@pytest.fixture(scope="module")
def description() -> Call:
    tree = ast.parse(LAUNCH_FILE.read_text(encoding="utf-8"))
    result = Interpreter(tree).call("generate_launch_description")
    assert isinstance(result, Call) and result.kind == "LaunchDescription"
    return result


def entities(description: Call, kind: str) -> list[Call]:
    return [e for e in description.arg(0, "initial_entities") if e.kind == kind]


def declared(description: Call) -> dict[str, Call]:
    return {a.arg(0, "name"): a for a in entities(description, "DeclareLaunchArgument")}


def readme_arguments() -> set[str]:
    """The launch arguments the README names (``name:=``)."""
    text = (REPO / "README.md").read_text(encoding="utf-8")
    section = text[text.index("The launch file takes") :]
    section = section[: section.index("\n\n")]
    return set(re.findall(r"`(\w+):=", section))


def test_the_arguments_are_the_readmes(description: Call) -> None:
    names = set(declared(description))
    assert names == readme_arguments()
    assert names == {
        "params_file",
        "use_sim_time",
        "wheel_speed_topic",
        "vehicle_speed_topic",
        "brake_torque_topic",
    }
    for argument in declared(description).values():
        assert argument.kwargs.get("description"), argument


def test_the_default_params_file_is_the_installed_config(description: Call) -> None:
    default = declared(description)["params_file"].kwargs["default_value"]
    assert default.kind == "PathJoinSubstitution"
    share, *parts = default.arg(0, "substitutions")
    assert share == Call("FindPackageShare", [PACKAGE])
    assert parts == ["config", "adhesion_estimator.yaml"]
    config = REPO / "config" / "adhesion_estimator.yaml"
    assert "adhesion_estimator" in yaml.safe_load(config.read_text())  # the node's name


def test_use_sim_time_is_a_boolean_defaulting_to_false(description: Call) -> None:
    argument = declared(description)["use_sim_time"]
    assert argument.kwargs["default_value"] == "false"
    assert {"true", "false"} <= set(argument.kwargs["choices"])
    (node,) = entities(description, "Node")
    by_name = [p for p in node.kwargs["parameters"] if isinstance(p, dict)]
    (value,) = [p["use_sim_time"] for p in by_name]
    assert value == Call(
        "ParameterValue", [Call("LaunchConfiguration", ["use_sim_time"])], {"value_type": bool}
    )


def test_the_node_is_the_installed_entry_point_with_its_params_and_remappings(
    description: Call,
) -> None:
    (node,) = entities(description, "Node")
    assert node.kwargs["package"] == PACKAGE
    assert node.kwargs["name"] == "adhesion_estimator"
    setup = (REPO / "setup.py").read_text(encoding="utf-8")
    assert f'"{node.kwargs["executable"]} = {PACKAGE}.ros.node:main"' in setup
    assert Call("LaunchConfiguration", ["params_file"]) in node.kwargs["parameters"]
    remaps = dict(node.kwargs["remappings"])
    inputs = ("wheel_speed", "vehicle_speed", "brake_torque")
    assert remaps == {name: Call("LaunchConfiguration", [f"{name}_topic"]) for name in inputs}
    for name in inputs:  # each default: the node's own (relative) input topic name
        assert declared(description)[f"{name}_topic"].kwargs["default_value"] == name


def test_the_interpreter_refuses_what_the_launch_api_does_not_have() -> None:
    broken = LAUNCH_FILE.read_text(encoding="utf-8").replace("remappings=", "remapings=")
    with pytest.raises(AssertionError, match="takes no"):
        Interpreter(ast.parse(broken)).call("generate_launch_description")
    broken = LAUNCH_FILE.read_text(encoding="utf-8").replace(
        "from launch_ros.actions import Node", "from launch_ros.actions import Nod as Node"
    )
    with pytest.raises(AssertionError, match="has no Nod"):
        Interpreter(ast.parse(broken))
