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

"""``hexapod_bridge``: the six leg states in, 18 joint position targets out (ros2_control).

Subscribes to ``legs/<ID>/state`` of all six legs and publishes joint targets on the two
standard inputs of ros2_control:

- ``joint_group_position_controller/commands`` (``std_msgs/Float64MultiArray``, for
  ``position_controllers/JointGroupPositionController``): the 18 positions (rad) in the
  robot description's joint order (``RobotDescription.joint_names``: legs L1 L2 L3 R1 R2
  R3, each coxa femur tibia, unless the YAML's ``joint_order`` says otherwise). On by
  default (``publish_group_commands``).
- ``joint_trajectory_controller/joint_trajectory`` (``trajectory_msgs/JointTrajectory``):
  the same positions as one point, ``time_from_start`` one control period ahead, header
  stamp zero ("start now"), no velocities or accelerations. Off by default
  (``publish_trajectory``).

Foot targets, inverse kinematics, joint limits and the joint speed limit are computed by
:class:`leg_controller.runtime.bridge.BridgeCore`; this node converts and publishes.
``mode`` ``lockstep`` computes a command for each complete set of six states of one tick;
``realtime`` at ``rate_hz`` from the newest states (a leg silent for ``leg_timeout_s``
keeps its last foot target). ``/diagnostics`` reports missing legs, clamped targets,
speed-limited joints, ignored states and the command latency p50/p99. Parameters:
:data:`leg_controller.tables.BRIDGE_SPECS`.

Heading hold (``heading_hold:=true``, off by default): the body velocity command comes in on
``hexapod/heading_hold/cmd_vel`` (``geometry_msgs/Twist``); on each ``odom`` message
(``nav_msgs/Odometry``) the bridge feeds the odometry yaw through
:class:`leg_controller.kinematics.heading.HeadingHold` and publishes the command with the
corrected ``angular.z`` on ``cmd_vel``, where the legs take it. Nothing is published before
the first command; the last command stays in force.
"""

import math
import sys
from typing import Any, Dict, List, Optional, Sequence, Tuple

from builtin_interfaces.msg import Duration as DurationMsg
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Float64MultiArray, MultiArrayDimension
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from coordinator_msgs.msg import LegState
from leg_controller import topics
from leg_controller.analysis.body_metrics import roll_pitch_yaw_rad
from leg_controller.kinematics.description import (
    default_description, DescriptionError, load_description)
from leg_controller.kinematics.heading import HeadingHold, HeadingHoldOutput
from leg_controller.model.params import ParameterError
from leg_controller.model.topology import LEGS
from leg_controller.nodes.conversions import diagnostic_array, msg_to_snapshot, stamp_to_s
from leg_controller.nodes.descriptors import check_changes, declare_table
from leg_controller.nodes.main import run_node
from leg_controller.nodes.qos import (
    COMMAND_QOS, DIAGNOSTICS_QOS, LEG_STATE_QOS, LOCKSTEP_BRIDGE_STATE_QOS, LOCKSTEP_COMMAND_QOS,
    ODOMETRY_INPUT_QOS)
from leg_controller.runtime.bridge import BridgeCore, BridgeTick
from leg_controller.tables import BRIDGE_SPECS

NODE_NAME = 'hexapod_bridge'


# ------------------------------------------------------------------ message conversions
def group_command_msg(positions_rad: Sequence[float]) -> Float64MultiArray:
    """Return the JointGroupPositionController command: the positions (rad), in order."""
    msg = Float64MultiArray()
    n = len(positions_rad)
    msg.layout.dim = [MultiArrayDimension(label='joints', size=n, stride=n)]
    msg.data = [float(v) for v in positions_rad]
    return msg


def duration_msg(seconds: float) -> DurationMsg:
    """Return ``builtin_interfaces/Duration`` of ``seconds`` (>= 0)."""
    ns = int(round(seconds * 1e9))
    return DurationMsg(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def trajectory_msg(joint_names: Sequence[str], positions_rad: Sequence[float],
                   period_s: float) -> JointTrajectory:
    """Return a one-point JointTrajectory reaching ``positions_rad`` in ``period_s``.

    Header stamp zero: the controller starts the trajectory on receipt. Velocities and
    accelerations stay empty (joint_trajectory_controller refuses a non-zero end velocity
    by default, and interpolates positions alone).
    """
    if len(joint_names) != len(positions_rad):
        raise ValueError(f'{len(joint_names)} joint names for {len(positions_rad)} positions')
    msg = JointTrajectory()
    msg.joint_names = list(joint_names)
    point = JointTrajectoryPoint()
    point.positions = [float(v) for v in positions_rad]
    point.time_from_start = duration_msg(period_s)
    msg.points = [point]
    return msg


class HexapodBridgeNode(Node):
    """The bridge node (see the module docstring).

    Args:
        **kwargs: passed to ``rclpy.node.Node`` (e.g. ``parameter_overrides``, ``context``).

    Raises:
        ParameterError: a parameter value is invalid, or the description file is (names
            the key, the value and what is allowed).

    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        values = declare_table(self, BRIDGE_SPECS)
        path = values['description_file']
        self._description = load_description(path) if path else default_description()
        self._mode = values['mode']
        self._rate_hz = values['rate_hz']
        period = 1.0 / self._rate_hz if self._mode == 'realtime' else values['dt_s']
        self._leg_timeout_s = values['leg_timeout_s']
        self._core = BridgeCore(self._description, self._mode, period,
                                self._leg_timeout_s, values['max_tick_s'])
        self._publish_group = values['publish_group_commands']
        self._publish_trajectory = values['publish_trajectory']
        self._missing: Tuple[str, ...] = ()
        self._clamped_reported = 0

        command_qos = LOCKSTEP_COMMAND_QOS if self._mode == 'lockstep' else COMMAND_QOS
        self._group_pub = self.create_publisher(Float64MultiArray, topics.JOINT_GROUP_COMMANDS,
                                                command_qos)
        self._trajectory_pub = self.create_publisher(JointTrajectory, topics.JOINT_TRAJECTORY,
                                                     command_qos)
        self._diag_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS,
                                               DIAGNOSTICS_QOS)
        state_qos = LOCKSTEP_BRIDGE_STATE_QOS if self._mode == 'lockstep' else LEG_STATE_QOS
        self._subs = [
            self.create_subscription(LegState, topics.state_topic(leg),
                                     lambda msg, leg=leg: self._on_state(leg, msg),
                                     state_qos)
            for leg in LEGS]
        self._tick_timer = (self.create_timer(1.0 / self._rate_hz, self._on_tick)
                            if self._mode == 'realtime' else None)
        self._hold: Optional[HeadingHold] = None
        self._hold_request: Optional[Twist] = None
        self._hold_last: Optional[HeadingHoldOutput] = None
        self._hold_counts = {'commands': 0, 'odometry': 0, 'bad_commands': 0,
                             'bad_odometry': 0, 'limited': 0}
        if values['heading_hold']:
            self._hold = HeadingHold(values['heading_hold_gain_per_s'],
                                     values['heading_hold_max_rad_s'])
            self._cmd_vel_pub = self.create_publisher(Twist, topics.CMD_VEL, COMMAND_QOS)
            self._hold_subs = [
                self.create_subscription(Twist, topics.HEADING_HOLD_CMD_VEL,
                                         self._on_hold_command, COMMAND_QOS),
                self.create_subscription(Odometry, topics.ODOM, self._on_odometry,
                                         ODOMETRY_INPUT_QOS)]
        self._diag_timer = self.create_timer(1.0, self._publish_diagnostics)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.get_logger().info(
            f'{self._mode} bridge for {len(self._description.joint_names)} joints '
            f'({self._description.joint_names[0]} .. {self._description.joint_names[-1]}), '
            f'group commands {"on" if self._publish_group else "off"}, trajectory '
            f'{"on" if self._publish_trajectory else "off"}')

    # ------------------------------------------------------------------ parameters
    def _check_parameters(self, params: List[Parameter]) -> SetParametersResult:
        """Validate a run-time change (rclpy has refused read-only ones already)."""
        return check_changes(BRIDGE_SPECS, params)

    def _apply_parameters(self, params: List[Parameter]) -> None:
        for p in params:
            if p.name == 'publish_group_commands':
                self._publish_group = bool(p.value)
            elif p.name == 'publish_trajectory':
                self._publish_trajectory = bool(p.value)
        if self._hold is not None and {p.name for p in params} & {
                'heading_hold_gain_per_s', 'heading_hold_max_rad_s'}:
            self._hold.set_gains(self.get_parameter('heading_hold_gain_per_s').value,
                                 self.get_parameter('heading_hold_max_rad_s').value)

    # ------------------------------------------------------------------ properties
    @property
    def core(self) -> BridgeCore:
        """Return the model-side bookkeeping (commands, counters)."""
        return self._core

    @property
    def mode(self) -> str:
        """Return ``lockstep`` or ``realtime``."""
        return self._mode

    @property
    def publish_group_commands(self) -> bool:
        """Return whether Float64MultiArray commands are published now."""
        return self._publish_group

    @property
    def publish_trajectory(self) -> bool:
        """Return whether JointTrajectory commands are published now."""
        return self._publish_trajectory

    def stop(self) -> None:
        """Stop computing (the node stays valid until it is destroyed)."""
        for timer in (self._tick_timer, self._diag_timer):
            if timer is not None:
                timer.cancel()

    # ------------------------------------------------------------------ callbacks
    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_state(self, leg: str, msg: LegState) -> None:
        try:
            snap = msg_to_snapshot(msg)
            if snap.leg != leg:
                raise ValueError(f'LegState of {snap.leg} on the topic of {leg}')
        except ValueError as exc:
            self._core.reject()
            self.get_logger().warning(f'ignored a bad leg state: {exc}',
                                      throttle_duration_sec=5.0)
            return
        for tick in self._core.offer(snap, self._now_s(), stamp_to_s(msg.header.stamp)):
            self._publish(tick)

    def _on_tick(self) -> None:
        self._publish(self._core.tick(self._now_s()))

    @property
    def heading_hold(self) -> Optional[HeadingHold]:
        """Return the heading hold (None when ``heading_hold`` is off)."""
        return self._hold

    @property
    def heading_hold_counts(self) -> Dict[str, int]:
        """Return the heading hold's message counts.

        ``commands`` and ``odometry`` taken, bad ones ignored (``bad_commands``,
        ``bad_odometry``), and ``limited``: updates whose correction was limited.
        """
        return dict(self._hold_counts)

    def _on_hold_command(self, msg: Twist) -> None:
        values = (msg.linear.x, msg.linear.y, msg.linear.z, msg.angular.x, msg.angular.y,
                  msg.angular.z)
        if not all(math.isfinite(v) for v in values):
            self._hold_counts['bad_commands'] += 1
            self.get_logger().warning(f'ignored a {topics.HEADING_HOLD_CMD_VEL} command that '
                                      'is not finite', throttle_duration_sec=5.0)
            return
        self._hold_request = msg
        self._hold_counts['commands'] += 1

    def _on_odometry(self, msg: Odometry) -> None:
        if self._hold is None:
            return
        self._hold_counts['odometry'] += 1
        if self._hold_request is None:
            return
        q = msg.pose.pose.orientation
        wxyz = [q.w, q.x, q.y, q.z]
        try:
            if not (all(math.isfinite(v) for v in wxyz) and any(v != 0.0 for v in wxyz)):
                raise ValueError(f'orientation {wxyz} is not a finite non-zero quaternion')
            yaw = float(roll_pitch_yaw_rad(wxyz)[2])
            out = self._hold.update(yaw, stamp_to_s(msg.header.stamp),
                                    float(self._hold_request.angular.z))
        except ValueError as exc:  # a non-finite or zero orientation, a non-finite stamp
            self._hold_counts['bad_odometry'] += 1
            self.get_logger().warning(f'ignored odometry: {exc}', throttle_duration_sec=5.0)
            return
        self._hold_last = out
        self._hold_counts['limited'] += int(out.limited)
        cmd = Twist()
        cmd.linear = self._hold_request.linear
        cmd.angular.x = self._hold_request.angular.x
        cmd.angular.y = self._hold_request.angular.y
        cmd.angular.z = out.angular_z_rad_s
        self._cmd_vel_pub.publish(cmd)

    def _publish(self, tick: BridgeTick) -> None:
        q = tick.command.positions_rad
        if self._publish_group:
            self._group_pub.publish(group_command_msg(q))
        if self._publish_trajectory:
            self._trajectory_pub.publish(
                trajectory_msg(self._description.joint_names, q, tick.period_s))
        self._core.record_latency(self._now_s() - tick.reference_s)
        if self._mode == 'realtime' and tick.command.held_legs != self._missing:
            self._publish_diagnostics()  # a change is reported at once, not within 1 s

    def _note_missing(self, missing: Tuple[str, ...]) -> None:
        # Legs never heard are waiting, not lost: they are reported on /diagnostics only.
        gone = [leg for leg in missing
                if leg not in self._missing and self._core.ever_heard(leg)]
        back = [leg for leg in self._missing if leg not in missing]
        if gone:
            self.get_logger().warning(
                f'leg(s) {", ".join(gone)} not heard from for more than '
                f'{self._leg_timeout_s:.3f} s: '
                + ('keeping their last foot targets' if self._mode == 'realtime'
                   else 'lockstep commands wait for them'))
        if back:
            self.get_logger().info(f'leg(s) {", ".join(back)} heard')
        self._missing = missing

    def _publish_diagnostics(self) -> None:
        missing = self._core.missing(self._now_s())
        self._note_missing(missing)
        c = self._core.commander
        clamped_new = c.clamped_targets - self._clamped_reported
        self._clamped_reported = c.clamped_targets
        problems = []
        if missing:
            problems.append(f'missing leg(s) {", ".join(missing)} ('
                            + ('last foot target kept)' if self._mode == 'realtime'
                               else 'lockstep commands wait)'))
        if clamped_new:
            problems.append(f'{clamped_new} foot target(s) out of reach clamped')
        message = '; '.join(problems) if problems else (
            'commanding' if self._core.ticks else 'waiting for leg states')
        p50, p99 = self._core.latency_percentiles_ms(50.0, 99.0)
        values = [('mode', self._mode), ('commands', str(self._core.ticks)),
                  ('missing_legs', ' '.join(missing)),
                  ('clamped_targets', str(c.clamped_targets)),
                  ('velocity_limited_joints', str(c.velocity_limited_joints)),
                  ('held_leg_updates', str(c.held_leg_updates)),
                  ('bad_states', str(self._core.bad_states)),
                  ('stale_states', str(self._core.stale_states)),
                  ('latency_p50_ms', f'{p50:.3f}'), ('latency_p99_ms', f'{p99:.3f}'),
                  ('publish_group_commands', str(self._publish_group).lower()),
                  ('publish_trajectory', str(self._publish_trajectory).lower()),
                  ('heading_hold', str(self._hold is not None).lower())]
        if self._hold is not None:
            last = self._hold_last
            values += [('heading_error_deg',
                        f'{math.degrees(last.error_rad):.3f}' if last else 'nan'),
                       ('heading_correction_rad_s',
                        f'{last.correction_rad_s:.4f}' if last else 'nan')]
            values += [(f'heading_hold_{k}', str(n)) for k, n in self._hold_counts.items()]
        self._diag_pub.publish(diagnostic_array(
            self.get_clock().now().to_msg(), f'leg_controller: {NODE_NAME}',
            self.get_fully_qualified_name(), bool(problems), message, values))


def main(args: Optional[List[str]] = None) -> int:
    """Run the bridge until SIGINT/SIGTERM; exit 1 with a message on an invalid parameter."""
    return run_node(NODE_NAME, HexapodBridgeNode, args, errors=(ParameterError, DescriptionError))


if __name__ == '__main__':
    sys.exit(main())
