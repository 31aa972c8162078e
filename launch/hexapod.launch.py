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

"""Six leg nodes and the recorder, for ROS 2 installations with the launch tools.

``ros2 launch leg_controller hexapod.launch.py [params_file:=...] [mode:=realtime]``.
Kept minimal on purpose: the launch tools are not available as PyPI wheels, so the tests
only check this file's declarations against stand-ins for them
(test/test_launch_files.py); ``hexapod run`` is the tested bring-up that does the same
(and also waits for every leg, shows progress and stops the recorder last). The legs and
the defaults (``mode`` lockstep, as ``hexapod run`` and a bare leg node) come from the
package's topology and parameter tables.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from leg_controller.model.topology import LEGS
from leg_controller.tables import LEG_NODE_SPECS


def generate_launch_description() -> LaunchDescription:
    """Return the launch description: six ``leg_node`` and one ``recorder``."""
    default_params = os.path.join(get_package_share_directory('leg_controller'), 'config',
                                  'stick_insect.yaml')
    params_file = LaunchConfiguration('params_file')
    mode = LaunchConfiguration('mode')
    namespace = LaunchConfiguration('namespace')
    actions = [
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='ROS 2 params file of the model'),
        DeclareLaunchArgument('mode', default_value=LEG_NODE_SPECS['mode'].default,
                              description=' or '.join(LEG_NODE_SPECS['mode'].choices)),
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the whole graph (topics are '
                                          'relative: <namespace>/legs/<ID>/state ...)'),
    ]
    for leg in LEGS:
        actions.append(Node(package='leg_controller', executable='leg_node',
                            name=f'leg_{leg}', namespace=namespace, output='screen',
                            parameters=[params_file, {'leg': leg, 'mode': mode}]))
    actions.append(Node(package='leg_controller', executable='recorder', name='recorder',
                        namespace=namespace, output='screen'))
    return LaunchDescription(actions)
