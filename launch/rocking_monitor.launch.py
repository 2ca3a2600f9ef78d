"""Launch the rocking_monitor node with the installed parameters file.

    ros2 launch rocking_monitor rocking_monitor.launch.py [params_file:=FILE] [namespace:=NS]

The shipped file is keyed ``/**``, so it applies whatever name or namespace the node gets.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription

PACKAGE = 'rocking_monitor'
EXECUTABLE = 'rocking_monitor_node'
PARAMS_FILE = 'deck_equipment.yaml'


def generate_launch_description():
    default_params = os.path.join(get_package_share_directory(PACKAGE), 'config', PARAMS_FILE)
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='ROS 2 parameters file for the monitor'),
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the node (e.g. /vessel)'),
        Node(package=PACKAGE, executable=EXECUTABLE, name='rocking_monitor',
             namespace=LaunchConfiguration('namespace'),
             parameters=[LaunchConfiguration('params_file')], output='screen'),
    ])
