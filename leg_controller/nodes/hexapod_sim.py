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

"""``hexapod_sim``: the MuJoCo hexapod as a ROS 2 node, standing in for a ros2_control robot.

Inputs (either; the newest message wins):

- ``std_msgs/Float64MultiArray`` on ``joint_group_position_controller/commands``: the 18
  joint targets (rad) in the robot description's joint order;
- ``trajectory_msgs/JointTrajectory`` on ``joint_trajectory_controller/joint_trajectory``:
  joints by name (any subset); the first point's positions are taken as the targets (the
  bridge streams one point per message).

A message of the wrong size, with a non-finite value, an unknown or repeated joint name or
no point is ignored and counted (``bad_commands`` on ``/diagnostics``). A target beyond a
joint's range is clipped to it and counted (``clipped_targets``).

Each tick (every ``control_period_s``, or with ``step_on_command`` once per accepted
command) the physics advances by ``control_period_s`` and the node publishes
``sensor_msgs/JointState`` on ``joint_states``, ``nav_msgs/Odometry`` on ``odom`` (frame
``odom``, child ``base_link``; twist in ``base_link`` axes as ROS defines it) and
``coordinator_msgs/FootContacts`` on ``hexapod/foot_contacts``. With ``publish_clock`` the
stamps are simulated time, published on ``/clock`` (``rosgraph_msgs/Clock``), and the
timer ticks are paced at ``real_time_factor``: the other nodes run with ``use_sim_time``.
With ``step_on_command`` the stamps are simulated time too (as lockstep legs stamp
``tick * dt_s``), without a ``/clock``; otherwise they are the node clock's. The
real-time factor achieved (simulated time advanced per second of the node's own clock) is
reported on ``/diagnostics``, with the number of command publishers matched
(``command_publishers``) and the fewest subscribers of the three state topics
(``state_subscribers``): a bring-up waits on those.

``step_on_command`` with lockstep legs and a lockstep bridge makes the whole walk
deterministic: the sim waits for each command, so a slow machine only makes it slower
(its command subscription and state publishers are then deep, so that none is lost while
it lags; the legs, the bridge and this node then compute exactly
what :func:`leg_controller.experiments.openloop.run_open_loop` computes).
"""

import math
import sys
from typing import Any, Dict, List, Optional, Sequence

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from coordinator_msgs.msg import FootContacts
from leg_controller import topics
from leg_controller.kinematics.description import (
    default_description, load_description, RobotDescription)
from leg_controller.model.params import ParameterError
from leg_controller.nodes.conversions import diagnostic_array, stamp_from_ns
from leg_controller.nodes.descriptors import check_changes, declare_table
from leg_controller.nodes.main import run_node
from leg_controller.nodes.qos import (
    CLOCK_QOS, COMMAND_QOS, DIAGNOSTICS_QOS, LOCKSTEP_COMMAND_QOS, LOCKSTEP_SIM_STATE_QOS,
    SIM_STATE_QOS)
from leg_controller.sim.mjcf import BODY_NAME
from leg_controller.sim.physics import BodyState, FootContactState, HexapodPhysics
from leg_controller.tables import HEXAPOD_SIM_SPECS

ODOM_FRAME = 'odom'
"""Frame of the odometry pose (the simulation's world frame)."""
RTF_WARN_FRACTION = 0.9
"""``/diagnostics`` warns when the real-time factor falls below this fraction of its aim."""


def joint_state_msg(names: Sequence[str], physics: HexapodPhysics, stamp: Time,
                    msg: Optional[JointState] = None) -> JointState:
    """Return the joint state (positions rad, velocities rad/s, efforts N m) of ``physics``.

    ``msg``, if given (its ``name`` already set), is filled and returned: the node reuses
    one message per topic instead of building one each tick.
    """
    msg = JointState(name=list(names)) if msg is None else msg
    msg.header.stamp = stamp
    msg.position = physics.joint_positions_rad().tolist()
    msg.velocity = physics.joint_velocities_rad_s().tolist()
    msg.effort = physics.joint_efforts_nm().tolist()
    return msg


def odometry_msg(body: BodyState, stamp: Time, msg: Optional[Odometry] = None) -> Odometry:
    """Return the odometry of ``body``: pose in ``odom``, twist in ``base_link`` axes.

    ``msg``, if given, is filled and returned.
    """
    msg = Odometry() if msg is None else msg
    msg.header.stamp = stamp
    msg.header.frame_id = ODOM_FRAME
    msg.child_frame_id = BODY_NAME
    p = msg.pose.pose.position
    p.x, p.y, p.z = (float(v) for v in body.position_m)
    q = msg.pose.pose.orientation
    q.w, q.x, q.y, q.z = (float(v) for v in body.quaternion_wxyz)
    v = msg.twist.twist.linear
    v.x, v.y, v.z = (float(c) for c in body.linear_velocity_body_m_s)
    w = msg.twist.twist.angular
    w.x, w.y, w.z = (float(c) for c in body.angular_velocity_body_rad_s)
    return msg


def foot_contacts_msg(contacts: FootContactState, stamp: Time,
                      msg: Optional[FootContacts] = None) -> FootContacts:
    """Return the FootContacts message of ``contacts`` (``msg``, if given, filled)."""
    msg = FootContacts() if msg is None else msg
    msg.header.stamp = stamp
    msg.header.frame_id = BODY_NAME
    msg.legs = list(contacts.legs)
    msg.contact = [bool(c) for c in contacts.contact]
    msg.normal_force_n = [float(f) for f in contacts.normal_force_n]
    return msg


def targets_from_trajectory(msg: JointTrajectory, index: Dict[str, int],
                            current: Sequence[float]) -> List[float]:
    """Return ``current`` with the joints named in ``msg`` set to its first point.

    Raises:
        ValueError: no point, an unknown or repeated joint name, a size mismatch or a value
            that is not finite (the message is unusable).

    """
    names = list(msg.joint_names)
    if not msg.points:
        raise ValueError('JointTrajectory has no point')
    positions = list(msg.points[0].positions)
    if not names or len(positions) != len(names):
        raise ValueError(f'JointTrajectory has {len(names)} joint names and '
                         f'{len(positions)} positions in its first point')
    unknown = [n for n in names if n not in index]
    if unknown:
        raise ValueError(f'unknown joint(s) {", ".join(repr(n) for n in unknown)}; known: '
                         f'{", ".join(index)}')
    if len(set(names)) != len(names):
        raise ValueError('JointTrajectory names a joint twice')
    if not all(math.isfinite(v) for v in positions):
        raise ValueError('JointTrajectory holds a position that is not finite')
    out = list(current)
    for n, v in zip(names, positions):
        out[index[n]] = float(v)
    return out


class HexapodSimNode(Node):
    """The simulated hexapod (see the module docstring).

    Args:
        **kwargs: passed to ``rclpy.node.Node`` (e.g. ``parameter_overrides``, ``context``).

    Raises:
        ParameterError: a parameter is invalid (names it and what is allowed), or the robot
            description file cannot be read or is invalid.

    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('hexapod_sim', **kwargs)
        try:
            self._values = declare_table(self, HEXAPOD_SIM_SPECS)
        except ParameterError:
            self.destroy_node()
            raise
        path = str(self._values['description_file'])
        try:
            desc: RobotDescription = load_description(path) if path else default_description()
        except ParameterError as exc:
            self.destroy_node()
            raise ParameterError(f"parameter 'description_file' = {path!r}: {exc}") from None
        self._publish_clock = bool(self._values['publish_clock'])
        if self._publish_clock and self.get_parameter('use_sim_time').value:
            self.destroy_node()
            raise ParameterError("parameter 'publish_clock' = true needs use_sim_time = false: "
                                 'the simulator is the clock, it cannot wait for one')
        self._physics = HexapodPhysics(desc)
        self._names = desc.joint_names
        self._index = {n: i for i, n in enumerate(self._names)}
        period = float(self._values['control_period_s'])
        self._steps_per_tick = self._physics.steps_for(period)
        self._min_force_n = float(self._values['contact_force_threshold_n'])
        self._commands = 0
        self._bad_commands = 0
        self._last_bad = ''
        self._clipped = 0
        self._ticks = 0
        self._rtf = math.nan
        self._rtf_mark: Optional[tuple] = None
        # Messages filled anew each tick (rclpy serializes at publish).
        self._joint_msg = JointState(name=list(self._names))
        self._odom_msg = Odometry()
        self._contact_msg = FootContacts()

        state_qos = (LOCKSTEP_SIM_STATE_QOS if self._values['step_on_command']
                     else SIM_STATE_QOS)
        self._joint_pub = self.create_publisher(JointState, topics.JOINT_STATES, state_qos)
        self._odom_pub = self.create_publisher(Odometry, topics.ODOM, state_qos)
        self._contact_pub = self.create_publisher(FootContacts, topics.FOOT_CONTACTS,
                                                  state_qos)
        self._diag_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS,
                                               DIAGNOSTICS_QOS)
        self._clock_pub = (self.create_publisher(Clock, topics.CLOCK, CLOCK_QOS)
                           if self._publish_clock else None)
        command_qos = (LOCKSTEP_COMMAND_QOS if self._values['step_on_command']
                       else COMMAND_QOS)
        self._group_sub = self.create_subscription(
            Float64MultiArray, topics.JOINT_GROUP_COMMANDS, self._on_group_command, command_qos)
        self._trajectory_sub = self.create_subscription(
            JointTrajectory, topics.JOINT_TRAJECTORY, self._on_trajectory, command_qos)
        pace = float(self._values['real_time_factor']) if self._publish_clock else 1.0
        self._step_on_command = bool(self._values['step_on_command'])
        self._rtf_aim = math.nan if self._step_on_command else pace
        tick_s = self._steps_per_tick * self._physics.timestep_s
        self._tick_timer = (None if self._step_on_command
                            else self.create_timer(tick_s / pace, self._on_tick))
        self._diag_timer = self.create_timer(float(self._values['diagnostics_period_s']),
                                             self._publish_diagnostics)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.get_logger().info(
            f'hexapod_sim: {len(self._names)} joints, physics step '
            f'{self._physics.timestep_s * 1e3:.3f} ms x {self._steps_per_tick} per tick, '
            + ('one tick per command' if self._step_on_command
               else f'real-time factor {pace:g}')
            + (', simulated time on /clock' if self._publish_clock else ''))

    # ------------------------------------------------------------------ parameters
    def _check_parameters(self, params: List[Parameter]) -> SetParametersResult:
        return check_changes(HEXAPOD_SIM_SPECS, params)

    def _apply_parameters(self, params: List[Parameter]) -> None:
        for p in params:
            if p.name == 'contact_force_threshold_n':
                self._min_force_n = float(p.value)

    # ------------------------------------------------------------------ state
    @property
    def physics(self) -> HexapodPhysics:
        """Return the physics this node steps."""
        return self._physics

    @property
    def bad_commands(self) -> int:
        """Return the number of command messages ignored as unusable."""
        return self._bad_commands

    def command_publisher_count(self) -> int:
        """Return how many publishers the two command subscriptions are matched with."""
        return (self._group_sub.get_publisher_count()
                + self._trajectory_sub.get_publisher_count())

    @property
    def commands(self) -> int:
        """Return the number of command messages applied."""
        return self._commands

    def state_subscriber_count(self) -> int:
        """Return the fewest subscriptions any of the three state publishers is matched with."""
        return min(self._joint_pub.get_subscription_count(),
                   self._odom_pub.get_subscription_count(),
                   self._contact_pub.get_subscription_count())

    def _stamp(self) -> Time:
        if self._publish_clock or self._step_on_command:
            return stamp_from_ns(self._physics.steps * int(round(
                self._physics.timestep_s * 1e9)))
        return self.get_clock().now().to_msg()

    # ------------------------------------------------------------------ callbacks
    def _bad(self, why: str) -> None:
        self._bad_commands += 1
        self._last_bad = why
        self.get_logger().warning(f'ignored a joint command: {why}', throttle_duration_sec=5.0)

    def _apply(self, targets: Sequence[float]) -> None:
        self._clipped += self._physics.set_joint_targets(targets)
        self._commands += 1
        if self._step_on_command:
            self._on_tick()

    def _on_group_command(self, msg: Float64MultiArray) -> None:
        data = list(msg.data)
        if len(data) != len(self._names):
            self._bad(f'Float64MultiArray has {len(data)} values; expected {len(self._names)} '
                      'in the joint order of the robot description')
            return
        if not all(math.isfinite(v) for v in data):
            self._bad('Float64MultiArray holds a value that is not finite')
            return
        self._apply(data)

    def _on_trajectory(self, msg: JointTrajectory) -> None:
        try:
            targets = targets_from_trajectory(msg, self._index, self._physics.joint_targets_rad())
        except ValueError as exc:
            self._bad(str(exc))
            return
        self._apply(targets)

    def _on_tick(self) -> None:
        self._physics.step(self._steps_per_tick)
        self._ticks += 1
        stamp = self._stamp()
        if self._clock_pub is not None:
            self._clock_pub.publish(Clock(clock=stamp))
        self._joint_pub.publish(joint_state_msg(self._names, self._physics, stamp,
                                                self._joint_msg))
        self._odom_pub.publish(odometry_msg(self._physics.body_state(), stamp, self._odom_msg))
        self._contact_pub.publish(foot_contacts_msg(
            self._physics.foot_contacts(self._min_force_n), stamp, self._contact_msg))

    def _publish_diagnostics(self) -> None:
        now_ns = self.get_clock().now().nanoseconds
        sim_s = self._physics.time_s
        if self._rtf_mark is not None and now_ns > self._rtf_mark[0]:
            self._rtf = (sim_s - self._rtf_mark[1]) / ((now_ns - self._rtf_mark[0]) * 1e-9)
        self._rtf_mark = (now_ns, sim_s)
        slow = (math.isfinite(self._rtf) and math.isfinite(self._rtf_aim)
                and self._rtf < RTF_WARN_FRACTION * self._rtf_aim)
        message = (f'real-time factor {self._rtf:.2f} below its aim {self._rtf_aim:g}'
                   if slow else 'running')
        contacts = self._physics.foot_contacts(self._min_force_n)
        values = [('sim_time_s', f'{sim_s:.3f}'), ('real_time_factor', f'{self._rtf:.3f}'),
                  ('real_time_factor_aim', f'{self._rtf_aim:g}'),
                  ('physics_step_s', f'{self._physics.timestep_s:g}'),
                  ('steps_per_tick', str(self._steps_per_tick)),
                  ('ticks', str(self._ticks)), ('commands', str(self._commands)),
                  ('bad_commands', str(self._bad_commands)),
                  ('last_bad_command', self._last_bad),
                  ('clipped_targets', str(self._clipped)),
                  ('feet_in_contact', str(int(contacts.contact.sum()))),
                  ('command_publishers', str(self.command_publisher_count())),
                  ('state_subscribers', str(self.state_subscriber_count()))]
        self._diag_pub.publish(diagnostic_array(
            self._stamp(), 'leg_controller: hexapod_sim', self.get_fully_qualified_name(),
            slow, message, values))


def main(args: Optional[List[str]] = None) -> int:
    """Run the simulator node until SIGINT/SIGTERM; exit 1 naming an invalid parameter."""
    return run_node('hexapod_sim', HexapodSimNode, args)


if __name__ == '__main__':
    sys.exit(main())
