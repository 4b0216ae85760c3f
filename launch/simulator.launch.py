"""Launch the simulator with a params file under a namespace.

    ros2 launch multistring_sim simulator.launch.py namespace:=/crane \\
        params_file:=/path/to/params.yaml use_sim_time:=true
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue

from launch import LaunchDescription


def generate_launch_description() -> LaunchDescription:
    default_params = os.path.join(get_package_share_directory('multistring_sim'), 'config',
                                  'simulator_params.yaml')
    return LaunchDescription([
        DeclareLaunchArgument('namespace', default_value='', description='Namespace of the node and its topics'),
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='ROS 2 params file for the simulator'),
        DeclareLaunchArgument('use_sim_time', default_value='false', description='Follow /clock'),
        Node(
            package='multistring_sim',
            executable='simulator',
            name='simulator',
            namespace=LaunchConfiguration('namespace'),
            parameters=[LaunchConfiguration('params_file'),
                        {'use_sim_time': ParameterValue(LaunchConfiguration('use_sim_time'), value_type=bool)}],
            output='screen',
            emulate_tty=True,
        ),
    ])
