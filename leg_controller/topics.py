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

"""Every topic name of the graph, defined once.

Names are relative (no leading ``/``) so that a whole hexapod (legs, bridge, simulator,
recorder) lives in the namespace of its nodes: started with ``--ros-args -r __ns:=/robot1``
a leg publishes ``/robot1/legs/L1/state``. Two names stay absolute because ROS tools expect
them there: ``/diagnostics`` (the diagnostic aggregator) and ``/clock`` (``use_sim_time``).

Pure Python, no rclpy: the bag reader and the analysis tools use these names too, through
:func:`resolve` with the namespace a bag was recorded in.
"""

import re
from typing import Pattern

from leg_controller.model.topology import leg_index

CMD_VEL = 'cmd_vel'
"""``geometry_msgs/Twist``: walking speed and turning of the whole hexapod."""

DIAGNOSTICS = '/diagnostics'
"""``diagnostic_msgs/DiagnosticArray`` of every node (absolute, as ROS tools expect)."""

CLOCK = '/clock'
"""``rosgraph_msgs/Clock`` from the simulator under ``use_sim_time`` (absolute)."""

JOINT_GROUP_COMMANDS = 'joint_group_position_controller/commands'
"""``std_msgs/Float64MultiArray``: input of ros2_control's JointGroupPositionController."""

JOINT_TRAJECTORY = 'joint_trajectory_controller/joint_trajectory'
"""``trajectory_msgs/JointTrajectory``: input of ros2_control's joint_trajectory_controller."""

JOINT_STATES = 'joint_states'
"""``sensor_msgs/JointState`` of the (simulated or real) robot."""

ODOM = 'odom'
"""``nav_msgs/Odometry`` of the body (frame ``odom`` to ``base_link``)."""

FOOT_CONTACTS = 'hexapod/foot_contacts'
"""``coordinator_msgs/FootContacts``: ground contact and normal force of each foot."""

HEADING_HOLD_CMD_VEL = 'hexapod/heading_hold/cmd_vel'
"""``geometry_msgs/Twist``: the body velocity asked for while the bridge's heading hold is on
(the bridge publishes it with the corrected ``angular.z`` on :data:`CMD_VEL`)."""


def state_topic(leg: str) -> str:
    """Return the (relative) ``LegState`` topic of ``leg``: ``legs/<ID>/state``."""
    leg_index(leg)
    return f'legs/{leg}/state'


LEG_STATES = 'legs/*/state'
"""Glob pattern (as the recorder takes it) of every leg's state topic."""


def legacy_influence_topic(leg: str) -> str:
    """Return the topic on which legs of version 0.1 published their shifts (``Influence``).

    Since 0.2 they are fields of ``LegState``; the name is kept to recognise old bags.
    """
    leg_index(leg)
    return f'legs/{leg}/influence'


def normalise_namespace(namespace: str) -> str:
    """Return ``namespace`` as ROS writes it: ``''`` for the root, else ``/a/b`` (no ``/`` end).

    Raises:
        ValueError: the namespace holds characters ROS does not allow in names.

    """
    ns = namespace.strip()
    parts = [p for p in ns.split('/') if p]
    for p in parts:
        if not (p[0].isalpha() or p[0] == '_') or not all(c.isalnum() or c == '_' for c in p):
            raise ValueError(
                f'namespace {namespace!r} is invalid: each part must start with a letter or '
                "'_' and hold only letters, digits and '_'")
    return ''.join('/' + p for p in parts)


def resolve(name: str, namespace: str = '') -> str:
    """Return the absolute topic of ``name`` in ``namespace`` (absolute names stay)."""
    if name.startswith('/'):
        return name
    ns = normalise_namespace(namespace)
    return f'{ns}/{name}'


def glob_to_regex(pattern: str) -> Pattern[str]:
    """Return the regex of a topic glob: ``*`` within a segment, ``**`` any, ``?`` one char."""
    out = []
    i = 0
    while i < len(pattern):
        if pattern.startswith('**', i):
            out.append('.*')
            i += 2
        elif pattern[i] == '*':
            out.append('[^/]*')
            i += 1
        elif pattern[i] == '?':
            out.append('[^/]')
            i += 1
        else:
            out.append(re.escape(pattern[i]))
            i += 1
    return re.compile('^' + ''.join(out) + '$')
