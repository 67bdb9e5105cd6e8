"""Launch the wheel-slide-protection loop over DDS (ROS 2 Jazzy): the real-time rig, the
adhesion estimator and the reference slip controller.

    ros2 launch wheel_rail_adhesion wsp_loop.launch.py scenario:=braking_120kmh wet:=true

Arguments:
    scenario: a closed-loop scenario of wheel_rail_adhesion.sim.closed_loop (braking_200kmh,
        braking_120kmh, motoring_0_80kmh).
    wet: whether the scenario's wet patch is on the track.
    effects: whether the undeclared effects act (cleaning, worn wheel, late torque channel).
    params_file: the estimator's params file (default the installed
        share/wheel_rail_adhesion/config/adhesion_estimator.yaml, the bundled rig's sheet).
    mode: braking (wheel-slide protection) or motoring (anti-slip); must match the scenario.
"""

from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from launch_ros.substitutions import FindPackageShare

from launch import LaunchDescription

PACKAGE = "wheel_rail_adhesion"


def generate_launch_description() -> LaunchDescription:
    """The rig, the estimator and the controller on the contract's topic names."""
    default_params = PathJoinSubstitution(
        [FindPackageShare(PACKAGE), "config", "adhesion_estimator.yaml"]
    )
    arguments = [
        DeclareLaunchArgument("scenario", default_value="braking_200kmh"),
        DeclareLaunchArgument("wet", default_value="true", choices=["true", "false"]),
        DeclareLaunchArgument("effects", default_value="true", choices=["true", "false"]),
        DeclareLaunchArgument("params_file", default_value=default_params),
        DeclareLaunchArgument("mode", default_value="braking", choices=["braking", "motoring"]),
    ]
    rig = Node(
        package=PACKAGE,
        executable="wsp_rig",
        name="wsp_rig",
        output="screen",
        parameters=[
            {
                "scenario": LaunchConfiguration("scenario"),
                "wet": ParameterValue(LaunchConfiguration("wet"), value_type=bool),
                "effects": ParameterValue(LaunchConfiguration("effects"), value_type=bool),
            }
        ],
    )
    estimator = Node(
        package=PACKAGE,
        executable="adhesion_estimator",
        name="adhesion_estimator",
        output="screen",
        parameters=[LaunchConfiguration("params_file")],
    )
    controller = Node(
        package=PACKAGE,
        executable="slip_controller",
        name="slip_controller",
        output="screen",
        parameters=[{"mode": LaunchConfiguration("mode")}],
    )
    return LaunchDescription([*arguments, rig, estimator, controller])
