"""Tests of the ament_python packaging: package.xml, setup.py/setup.cfg, launch and config."""

from __future__ import annotations

import ast
import configparser
import importlib.metadata
import os
import py_compile
import re
import runpy
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest
import setuptools
import yaml

from wheel_rail_adhesion.config import keys as config_keys_module
from wheel_rail_adhesion.config.rig_sheet import RIG_KEYS, load_params_file

REPO = Path(__file__).resolve().parents[1]
PACKAGE = "wheel_rail_adhesion"
LAUNCH_FILE = REPO / "launch" / "adhesion_estimator.launch.py"
CONFIG_FILE = REPO / "config" / "adhesion_estimator.yaml"

ROS_EXEC_DEPENDS = {
    "rclpy",
    "rcl_interfaces",
    "builtin_interfaces",
    "sensor_msgs",
    "geometry_msgs",
    "diagnostic_msgs",
    "wheel_rail_adhesion_msgs",
    "launch",
    "launch_ros",
}
"""The ROS packages the package and its launch files import (checked against the source)."""
EXEC_DEPENDS = ROS_EXEC_DEPENDS | {
    "python3-numpy",
    "python3-scipy",
    "python3-yaml",
    "python3-matplotlib",
    "python3-numba",
}
TEST_DEPENDS = {"rosgraph_msgs", "python3-pytest"}
ESTIMATOR_KEYS = {key.name for key in config_keys_module.ESTIMATOR_KEYS}


@pytest.fixture(scope="module")
def manifest() -> ET.Element:
    return ET.parse(REPO / "package.xml").getroot()


@pytest.fixture(scope="module")
def setup_kwargs() -> dict[str, Any]:
    """The keyword arguments setup.py passes to setuptools.setup, run from the repo root."""
    captured: dict[str, Any] = {}
    original, cwd = setuptools.setup, os.getcwd()
    setuptools.setup = lambda **kwargs: captured.update(kwargs)  # type: ignore[assignment]
    try:
        os.chdir(REPO)
        runpy.run_path(str(REPO / "setup.py"), run_name="__main__")
    finally:
        setuptools.setup = original
        os.chdir(cwd)
    return captured


def installed_files(setup_kwargs: dict[str, Any]) -> dict[str, str]:
    """Source file (relative to the repo) to the share/ folder it is installed in."""
    return {src: dest for dest, sources in setup_kwargs["data_files"] for src in sources}


# --- package.xml ----------------------------------------------------------------------


def test_manifest_identity(manifest: ET.Element) -> None:
    assert manifest.tag == "package" and manifest.get("format") == "3"
    assert manifest.findtext("name") == PACKAGE
    assert manifest.findtext("version") == "0.1.0"
    assert manifest.findtext("license") == "Apache-2.0"
    assert (manifest.findtext("description") or "").strip()
    maintainer = manifest.find("maintainer")
    assert maintainer is not None and maintainer.get("email") and maintainer.text
    assert manifest.findtext("export/build_type") == "ament_python"


def test_manifest_dependencies(manifest: ET.Element) -> None:
    assert {e.text for e in manifest.findall("exec_depend")} == EXEC_DEPENDS
    assert {e.text for e in manifest.findall("test_depend")} == TEST_DEPENDS


# --- setup.py / setup.cfg -------------------------------------------------------------


def test_manifest_declares_exactly_the_ros_packages_imported() -> None:
    """Every ROS package imported by the package or a launch file is an exec_depend, and
    every ROS exec_depend is imported (rosgraph_msgs: by the tests only)."""
    ros = ROS_EXEC_DEPENDS | {"std_msgs", "rosgraph_msgs", "ament_index_python"}
    files = [*(REPO / PACKAGE).rglob("*.py"), *(REPO / "launch").glob("*.py")]
    imported = {n.split(".")[0] for f in files for n in _imports(f)} & ros
    assert imported == ROS_EXEC_DEPENDS
    tests = {n.split(".")[0] for f in (REPO / "test").rglob("*.py") for n in _imports(f)}
    assert "rosgraph_msgs" in tests


def test_setup_identity_matches_manifest(
    setup_kwargs: dict[str, Any], manifest: ET.Element
) -> None:
    assert setup_kwargs["name"] == manifest.findtext("name")
    assert setup_kwargs["version"] == manifest.findtext("version")
    assert PACKAGE in setup_kwargs["packages"]
    assert not any(p == "test" or p.startswith("test.") for p in setup_kwargs["packages"])


def test_setup_installs_ament_files(setup_kwargs: dict[str, Any]) -> None:
    files = installed_files(setup_kwargs)
    assert files[f"resource/{PACKAGE}"] == "share/ament_index/resource_index/packages"
    assert files["package.xml"] == f"share/{PACKAGE}"
    assert (REPO / "resource" / PACKAGE).is_file()


def test_setup_installs_launch_and_config(setup_kwargs: dict[str, Any]) -> None:
    files = installed_files(setup_kwargs)
    assert files["launch/adhesion_estimator.launch.py"] == f"share/{PACKAGE}/launch"
    assert files["config/adhesion_estimator.yaml"] == f"share/{PACKAGE}/config"


def test_setup_installs_every_bundled_recording_file(setup_kwargs: dict[str, Any]) -> None:
    files = installed_files(setup_kwargs)
    bundled = sorted(p for p in (REPO / "bags").glob("*/*") if p.is_file())
    assert len(bundled) >= 12  # three recordings of metadata, mcap, rig.yaml, truth.csv
    for path in bundled:
        source = path.relative_to(REPO).as_posix()
        assert files.get(source) == f"share/{PACKAGE}/bags/{path.parent.name}", source


def test_setup_entry_points(setup_kwargs: dict[str, Any]) -> None:
    scripts = set(setup_kwargs["entry_points"]["console_scripts"])
    assert scripts == {
        "wheel-rail-adhesion = wheel_rail_adhesion.cli.main:console_script",
        "adhesion_estimator = wheel_rail_adhesion.ros.node:main",
        "slip_controller = wheel_rail_adhesion.ros.slip_controller:main",
        "wsp_rig = wheel_rail_adhesion.ros.rig_node:main",
    }


def test_setup_install_requires_runtime_deps(setup_kwargs: dict[str, Any]) -> None:
    requires = set(setup_kwargs["install_requires"])
    assert requires == {
        "numpy",
        "scipy",
        "filterpy",
        "numba",
        "rosbags",
        "matplotlib",
        "pyyaml",
        "tqdm",
        "dask",
        "distributed",
    }
    pinned = {
        line.split("==")[0].strip().lower()
        for line in (REPO / "requirements.txt").read_text().splitlines()
        if "==" in line and not line.lstrip().startswith("#")
    }
    assert requires <= pinned  # every runtime dependency is pinned for the venv


def test_setup_cfg_puts_scripts_where_ros2_run_looks() -> None:
    config = configparser.ConfigParser()
    config.read(REPO / "setup.cfg")
    assert config["develop"]["script_dir"] == f"$base/lib/{PACKAGE}"
    assert config["install"]["install_scripts"] == f"$base/lib/{PACKAGE}"


def test_installed_distribution_declares_the_scripts() -> None:
    try:
        dist = importlib.metadata.distribution(PACKAGE)
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("package not installed (run through `make test`)")
    names = {ep.name for ep in dist.entry_points if ep.group == "console_scripts"}
    assert {"wheel-rail-adhesion", "adhesion_estimator"} <= names


# --- launch file ----------------------------------------------------------------------


def test_launch_file_compiles(tmp_path: Path) -> None:
    py_compile.compile(str(LAUNCH_FILE), cfile=str(tmp_path / "launch.pyc"), doraise=True)


def test_launch_file_declares_its_arguments() -> None:
    tree = ast.parse(LAUNCH_FILE.read_text())
    functions = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
    assert "generate_launch_description" in functions
    strings = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)}
    assert {"params_file", "use_sim_time", "adhesion_estimator", PACKAGE} <= strings
    assert {"wheel_speed", "vehicle_speed", "brake_torque"} <= strings  # remapped inputs
    assert "adhesion_estimator.yaml" in strings  # the installed default params file
    source = LAUNCH_FILE.read_text()
    assert re.search(r'f"\{name\}_topic"', source)  # <input>_topic arguments


# --- config ---------------------------------------------------------------------------


def config_params() -> dict[str, Any]:
    document = yaml.safe_load(CONFIG_FILE.read_text())
    return document["adhesion_estimator"]["ros__parameters"]


def test_config_loads_as_params_file_of_the_node() -> None:
    params = config_params()
    assert set(RIG_KEYS) <= set(params)
    assert set(params) >= ESTIMATOR_KEYS
    assert load_params_file(CONFIG_FILE) == params  # the rclpy-free reader agrees


def test_config_matches_the_key_table() -> None:
    """Every key of config_keys.ALL_KEYS is in the file with the table's default, and the
    file holds no key that is neither in the table nor in ESTIMATOR_KEYS."""
    config_keys = config_keys_module
    params = config_params()
    table = {key.name: key.default for key in config_keys.ALL_KEYS}
    for name, default in table.items():
        assert name in params, name
        if isinstance(default, float):
            assert params[name] == pytest.approx(default), name
        else:
            assert params[name] == default, name
    assert set(params) <= set(table) | ESTIMATOR_KEYS


def test_config_defaults() -> None:
    params = config_params()
    assert params["friction_law"] == "polach_exponential"
    assert params["effect"] == "none"
    assert params["publish_rate"] == 50.0
    assert params["alignment_delay"] == 0.15
    assert params["shear_modulus"] == 8.1e10
    assert params["change_detection_count"] == 3
    assert isinstance(params["shear_modulus"], float)  # YAML 1.1 needs the sign: 8.1e+10


def test_every_config_key_is_commented() -> None:
    lines = CONFIG_FILE.read_text().splitlines()
    key = re.compile(r"^(\s*)([A-Za-z_][A-Za-z0-9_]*):")
    uncommented = []
    for number, line in enumerate(lines):
        match = key.match(line)
        if not match or match.group(2) in {"adhesion_estimator", "ros__parameters"}:
            continue
        previous = lines[number - 1].strip() if number else ""
        if "#" not in line and not previous.startswith("#"):
            uncommented.append(match.group(2))
    assert uncommented == []


def test_every_config_comment_gives_a_unit_and_the_estimator_defaults() -> None:
    lines = CONFIG_FILE.read_text().splitlines()
    for number, line in enumerate(lines):
        match = re.match(r"^\s{4}([a-z_]+):", line)
        if not match:
            continue
        comment = line.partition("#")[2]
        back = number - 1
        while back >= 0 and lines[back].strip().startswith("#"):
            comment = lines[back] + comment
            back -= 1
        assert "[" in comment, f"{match.group(1)}: no unit"
        if match.group(1) in ESTIMATOR_KEYS:
            assert "default" in comment, f"{match.group(1)}: no default"


# --- CI -------------------------------------------------------------------------------


def test_ci_script_runs_make_test() -> None:
    script = REPO / ".ci" / "run"
    text = script.read_text()
    assert text.startswith("#!/usr/bin/env bash")
    assert "set -euo pipefail" in text
    assert re.search(r"^make test$", text, re.MULTILINE)
    assert os.access(script, os.X_OK)


# --- the layout: subpackages, their public names and what they may import -----------------

SUBPACKAGES = sorted(p.parent.name for p in (REPO / PACKAGE).glob("*/__init__.py"))
ROS_MODULES = {
    "rclpy",
    "rcl_interfaces",
    "builtin_interfaces",
    "std_msgs",
    "sensor_msgs",
    "geometry_msgs",
    "diagnostic_msgs",
    "rosgraph_msgs",
    "wheel_rail_adhesion_msgs",
}
MAY_NOT_IMPORT = {
    "physics": {"config", "estimation", "bag", "ros", "replay", "analysis", "tuning", "sim"},
    "estimation": {"bag", "ros", "replay", "analysis", "tuning", "sim", "cli", "evaluation"},
    "bag": {"ros", "replay", "analysis", "tuning", "sim", "cli", "evaluation"},
    "config": {"ros", "replay", "analysis", "tuning", "sim", "cli", "evaluation"},
}
"""Subpackages a subpackage must not import (the data's way reads top-down)."""


def _imports(path: Path) -> set[str]:
    """Absolute module names imported anywhere in ``path`` (also inside functions)."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def test_top_level_has_at_most_six_modules() -> None:
    modules = sorted(p.name for p in (REPO / PACKAGE).glob("*.py"))
    assert len(modules) <= 6, modules
    assert len(SUBPACKAGES) >= 5


@pytest.mark.parametrize("name", SUBPACKAGES)
def test_each_subpackage_states_what_lives_there_and_may_import(name: str) -> None:
    import importlib

    module = importlib.import_module(f"{PACKAGE}.{name}")
    doc = module.__doc__ or ""
    assert "May import" in doc, name
    on_disk = {p.stem for p in (REPO / PACKAGE / name).glob("*.py") if p.stem != "__init__"}
    if name == "control":  # re-exports its public classes
        assert set(module.__all__) <= {n for n in dir(module) if not n.startswith("_")}
        return
    assert sorted(module.__all__) == sorted(on_disk), name
    for sub in on_disk:
        assert f"    {sub}" in doc or f"{sub}," in doc or f" {sub}:" in doc, (name, sub)


def test_no_module_over_450_lines() -> None:
    long = {
        str(p.relative_to(REPO)): n
        for p in (REPO / PACKAGE).rglob("*.py")
        if (n := len(p.read_text(encoding="utf-8").splitlines())) > 450
    }
    assert not long, long


def test_only_ros_imports_rclpy_and_ros_messages() -> None:
    offenders = {}
    for path in (REPO / PACKAGE).rglob("*.py"):
        if path.parent.name == "ros":
            continue
        ros = {n for n in _imports(path) if n.split(".")[0] in ROS_MODULES}
        if ros:
            offenders[str(path.relative_to(REPO))] = sorted(ros)
    assert not offenders, offenders


@pytest.mark.parametrize("name", sorted(MAY_NOT_IMPORT))
def test_the_core_does_not_import_downstream(name: str) -> None:
    offenders = {}
    for path in (REPO / PACKAGE / name).glob("*.py"):
        bad = {
            n
            for n in _imports(path)
            if n.startswith(f"{PACKAGE}.") and n.split(".")[1] in MAY_NOT_IMPORT[name]
        }
        if bad:
            offenders[path.name] = sorted(bad)
    assert not offenders, offenders


def test_contract_and_errors_import_only_the_standard_library() -> None:
    import sys

    for name in ("contract", "errors"):
        outside = {
            n
            for n in _imports(REPO / PACKAGE / f"{name}.py")
            if n.split(".")[0] not in sys.stdlib_module_names
            and n != "__future__"
            and not n.startswith(f"{PACKAGE}.")
        }
        assert not outside, (name, outside)


def test_node_reference_page_is_generated_from_the_code() -> None:
    """docs/adhesion_estimator_node.md is what docs/node_reference.py writes from the key
    table, the contract and the node (run the script after changing any of them)."""
    script = runpy.run_path(str(REPO / "docs" / "node_reference.py"))
    text = (REPO / "docs" / "adhesion_estimator_node.md").read_text(encoding="utf-8")
    assert text == script["page"](), "run .venv/bin/python docs/node_reference.py"
    for key in (*config_keys_module.RIG_KEY_DESCRIPTIONS, *config_keys_module.ESTIMATOR_KEYS):
        assert f"| `{key.name}` |" in text
