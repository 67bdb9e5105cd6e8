"""ament_python build of wheel_rail_adhesion (colcon in a ROS 2 workspace, or pip)."""

import os
from glob import glob

from setuptools import find_packages, setup

package_name = "wheel_rail_adhesion"


def recording_data_files() -> list[tuple[str, list[str]]]:
    """Each bundled recording folder bags/<name>/ installed as share/<package>/bags/<name>/.

    Paths are relative to the package root, where colcon and pip run this file.
    """
    entries = []
    for folder in sorted(glob("bags/*/")):
        name = os.path.basename(os.path.normpath(folder))
        files = sorted(f for f in glob(os.path.join(folder, "*")) if os.path.isfile(f))
        if files:
            entries.append((f"share/{package_name}/bags/{name}", files))
    return entries


setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{package_name}"]),
        (f"share/{package_name}", ["package.xml"]),
        (f"share/{package_name}/launch", sorted(glob("launch/*.launch.py"))),
        (f"share/{package_name}/config", sorted(glob("config/*.yaml"))),
        *recording_data_files(),
    ],
    # ROS packages (rclpy, message packages) come from apt/rosdep on a ROS system and
    # from the ros-jazzy-* wheels of requirements.txt in the venv; they are not listed here.
    install_requires=[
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
    ],
    # colcon test runs pytest only for a package declaring it as a test dependency (the
    # "test" extra); without it colcon test runs nothing and passes.
    extras_require={"test": ["pytest"]},
    python_requires=">=3.11",
    zip_safe=False,  # numba caches its compiled kernels beside the modules
    maintainer="wheel_rail_adhesion maintainers",
    maintainer_email="wheel-rail-adhesion@example.com",
    description="Online wheel-rail adhesion estimation: ROS-free core, ROS 2 node, bag replay.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "wheel-rail-adhesion = wheel_rail_adhesion.cli.main:console_script",
            "adhesion_estimator = wheel_rail_adhesion.ros.node:main",
            "slip_controller = wheel_rail_adhesion.ros.slip_controller:main",
            "wsp_rig = wheel_rail_adhesion.ros.rig_node:main",
        ],
    },
)
