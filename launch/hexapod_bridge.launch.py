# Copyright 2026 The leg_controller Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Six realtime legs and the bridge, driving a robot's running ros2_control stack.

``ros2 launch leg_controller hexapod_bridge.launch.py [description_file:=my_robot.yaml]
[group_commands:=false trajectory:=true] [rate_hz:=200.0]``. The robot's own bring-up
(its hardware interface, ``ros2_control_node`` with ``config/ros2_controllers.yaml`` or
an equivalent, and the spawners of ``joint_state_broadcaster`` and ONE of the two command
controllers) runs beside it. Example only: the launch tools are not available as wheels
here, so the tests only check this file's declarations against stand-ins for them
(test/test_launch_files.py). A robot is driven in realtime (a lockstep bridge commands as
fast as the legs compute); the legs and the default ``rate_hz`` come from the package's
topology and parameter tables.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue

from leg_controller.model.topology import LEGS
from leg_controller.runtime.modes import REALTIME
from leg_controller.schema import Spec
from leg_controller.tables import BRIDGE_SPECS, LEG_NODE_SPECS


def _bool(spec: Spec) -> str:
    """Return a bool parameter's default as a launch argument string."""
    return 'true' if spec.default else 'false'


def generate_launch_description() -> LaunchDescription:
    """Return the launch description: six realtime ``leg_node`` and one ``hexapod_bridge``."""
    share = get_package_share_directory('leg_controller')
    params_file = LaunchConfiguration('params_file')
    description_file = LaunchConfiguration('description_file')
    rate_hz = LaunchConfiguration('rate_hz')
    trajectory = LaunchConfiguration('trajectory')
    group_commands = LaunchConfiguration('group_commands')
    actions = [
        DeclareLaunchArgument('params_file',
                              default_value=os.path.join(share, 'config', 'stick_insect.yaml'),
                              description='ROS 2 params file of the model'),
        DeclareLaunchArgument('description_file',
                              default_value=os.path.join(share, 'config', 'hexapod.yaml'),
                              description='robot description (legs, joints, limits)'),
        DeclareLaunchArgument('rate_hz', default_value=str(LEG_NODE_SPECS['rate_hz'].default),
                              description='leg tick and command rate (Hz)'),
        DeclareLaunchArgument('group_commands',
                              default_value=_bool(BRIDGE_SPECS['publish_group_commands']),
                              description='publish the Float64MultiArray group command'),
        DeclareLaunchArgument('trajectory',
                              default_value=_bool(BRIDGE_SPECS['publish_trajectory']),
                              description='publish the one-point JointTrajectory'),
    ]
    rate = ParameterValue(rate_hz, value_type=float)
    for leg in LEGS:
        actions.append(Node(package='leg_controller', executable='leg_node',
                            name=f'leg_{leg}', output='screen',
                            parameters=[params_file, {'leg': leg, 'mode': REALTIME,
                                                      'rate_hz': rate}]))
    actions.append(Node(
        package='leg_controller', executable='hexapod_bridge', name='hexapod_bridge',
        output='screen',
        parameters=[{'mode': REALTIME, 'rate_hz': rate, 'description_file': description_file,
                     'publish_group_commands': ParameterValue(group_commands, value_type=bool),
                     'publish_trajectory': ParameterValue(trajectory, value_type=bool)}]))
    return LaunchDescription(actions)
