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
:class:`leg_controller.kinematics.bridge.BridgeCore`; this node converts and publishes.
``mode`` ``lockstep`` computes a command for each complete set of six states of one tick;
``realtime`` at ``rate_hz`` from the newest states (a leg silent for ``leg_timeout_s``
keeps its last foot target). ``/diagnostics`` reports missing legs, clamped targets,
speed-limited joints, ignored states and the command latency p50/p99.
"""

import math
import sys
from typing import Any, Dict, List, Optional, Sequence, Tuple

from builtin_interfaces.msg import Duration as DurationMsg
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import (
    FloatingPointRange, ParameterDescriptor, ParameterType, SetParametersResult)
import rclpy
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Float64MultiArray, MultiArrayDimension
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from coordinator_msgs.msg import LegState
from leg_controller import topics
from leg_controller.kinematics.bridge import BRIDGE_MODES, BridgeCore, BridgeTick
from leg_controller.kinematics.description import (
    default_description, DescriptionError, load_description)
from leg_controller.model.params import ParameterError, Spec
from leg_controller.model.topology import LEGS
from leg_controller.nodes.conversions import msg_to_snapshot, stamp_to_s
from leg_controller.qos import COMMAND_QOS, DIAGNOSTICS_QOS, LEG_STATE_QOS

NODE_NAME = 'hexapod_bridge'

BRIDGE_SPECS: Dict[str, Spec] = {
    'description_file': Spec('str', '', 'robot description YAML (config/hexapod.yaml format); '
                             'empty: the built-in default hexapod'),
    'mode': Spec('str', 'lockstep', 'lockstep (a command per complete tick of the six legs) '
                 'or realtime (a timer at rate_hz)', choices=BRIDGE_MODES),
    'rate_hz': Spec('float', 200.0, 'realtime command rate in Hz', 1.0, 5000.0),
    'dt_s': Spec('float', 0.005, 'lockstep: control period (s) until two ticks give it from '
                 'their stamps', 0.0, 1.0, low_open=True),
    'leg_timeout_s': Spec('float', 0.25, 'a leg silent for longer is missing (s)', 0.001, 60.0),
    'max_tick_s': Spec('float', 0.05, 'realtime: the joint speed limit integrates the time '
                       'since the previous command, but at most this long (s)', 0.0001, 1.0),
    'publish_group_commands': Spec('bool', True, 'publish std_msgs/Float64MultiArray on '
                                   + topics.JOINT_GROUP_COMMANDS),
    'publish_trajectory': Spec('bool', False, 'publish trajectory_msgs/JointTrajectory on '
                               + topics.JOINT_TRAJECTORY),
}
"""Every parameter of the bridge: kind, default, description, allowed range."""

BRIDGE_READ_ONLY = frozenset({'description_file', 'mode', 'rate_hz', 'dt_s', 'leg_timeout_s',
                              'max_tick_s'})
"""Parameters fixed at start; the two ``publish_*`` switches may change at run time."""

_TYPES = {'float': ParameterType.PARAMETER_DOUBLE, 'bool': ParameterType.PARAMETER_BOOL,
          'str': ParameterType.PARAMETER_STRING}


def _allowed(spec: Spec) -> str:
    if spec.kind == 'str' and not spec.choices:
        return 'a path, or empty'
    return spec.allowed()


def check_bridge_value(name: str, value: Any) -> Any:
    """Return ``value`` of bridge parameter ``name`` if allowed; raise ``ParameterError``."""
    if name not in BRIDGE_SPECS:
        raise ParameterError(f'unknown parameter {name!r}; known: {", ".join(BRIDGE_SPECS)}')
    spec = BRIDGE_SPECS[name]

    def bad(why: str) -> ParameterError:
        return ParameterError(
            f'parameter {name!r} = {value!r} is invalid: {why}; allowed: {_allowed(spec)}')

    if spec.kind == 'bool':
        if not isinstance(value, bool):
            raise bad(f'expected true or false, got {type(value).__name__}')
        return value
    if spec.kind == 'str':
        if not isinstance(value, str):
            raise bad(f'expected a string, got {type(value).__name__}')
        if spec.choices and value not in spec.choices:
            raise bad('not an allowed choice')
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise bad(f'expected a number, got {type(value).__name__}')
    f = float(value)
    if not math.isfinite(f):
        raise bad('not finite')
    if spec.low is not None and (f < spec.low or (spec.low_open and f == spec.low)):
        raise bad('below the allowed range')
    if spec.high is not None and (f > spec.high or (spec.high_open and f == spec.high)):
        raise bad('above the allowed range')
    return f


def _descriptor(name: str, spec: Spec) -> ParameterDescriptor:
    d = ParameterDescriptor(description=spec.description, type=_TYPES[spec.kind],
                            read_only=name in BRIDGE_READ_ONLY,
                            additional_constraints=f'allowed: {_allowed(spec)}')
    if spec.kind == 'float' and spec.low is not None and spec.high is not None:
        d.floating_point_range = [FloatingPointRange(
            from_value=float(spec.low), to_value=float(spec.high), step=0.0)]
    return d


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
        values = self._declare_table()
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

        self._group_pub = self.create_publisher(Float64MultiArray, topics.JOINT_GROUP_COMMANDS,
                                                COMMAND_QOS)
        self._trajectory_pub = self.create_publisher(JointTrajectory, topics.JOINT_TRAJECTORY,
                                                     COMMAND_QOS)
        self._diag_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS,
                                               DIAGNOSTICS_QOS)
        self._subs = [
            self.create_subscription(LegState, topics.state_topic(leg),
                                     lambda msg, leg=leg: self._on_state(leg, msg),
                                     LEG_STATE_QOS)
            for leg in LEGS]
        self._tick_timer = (self.create_timer(1.0 / self._rate_hz, self._on_tick)
                            if self._mode == 'realtime' else None)
        self._diag_timer = self.create_timer(1.0, self._publish_diagnostics)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.get_logger().info(
            f'{self._mode} bridge for {len(self._description.joint_names)} joints '
            f'({self._description.joint_names[0]} .. {self._description.joint_names[-1]}), '
            f'group commands {"on" if self._publish_group else "off"}, trajectory '
            f'{"on" if self._publish_trajectory else "off"}')

    # ------------------------------------------------------------------ parameters
    def _declare_table(self) -> Dict[str, Any]:
        out: Dict[str, Any] = {}
        for name, spec in BRIDGE_SPECS.items():
            try:
                value = self.declare_parameter(name, spec.default,
                                               _descriptor(name, spec)).value
            except InvalidParameterValueException as exc:
                raise ParameterError(f'parameter {name!r}: {exc}; allowed: {_allowed(spec)}'
                                     ) from None
            except InvalidParameterTypeException as exc:
                raise ParameterError(
                    f'parameter {name!r} has the wrong type ({exc}); allowed: '
                    f'{_allowed(spec)}' + (' (write e.g. 10.0, not 10)'
                                           if spec.kind == 'float' else '')) from None
            out[name] = check_bridge_value(name, value)
        return out

    def _check_parameters(self, params: List[Parameter]) -> SetParametersResult:
        for p in params:
            if p.name not in BRIDGE_SPECS:
                continue
            if p.name in BRIDGE_READ_ONLY:
                return SetParametersResult(
                    successful=False, reason=f'parameter {p.name!r} cannot change at run time')
            try:
                check_bridge_value(p.name, p.value)
            except ParameterError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, params: List[Parameter]) -> None:
        for p in params:
            if p.name == 'publish_group_commands':
                self._publish_group = bool(p.value)
            elif p.name == 'publish_trajectory':
                self._publish_trajectory = bool(p.value)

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
        status = DiagnosticStatus()
        status.name = f'leg_controller: {NODE_NAME}'
        status.hardware_id = self.get_fully_qualified_name()
        problems = []
        if missing:
            problems.append(f'missing leg(s) {", ".join(missing)} ('
                            + ('last foot target kept)' if self._mode == 'realtime'
                               else 'lockstep commands wait)'))
        if clamped_new:
            problems.append(f'{clamped_new} foot target(s) out of reach clamped')
        status.level = DiagnosticStatus.WARN if problems else DiagnosticStatus.OK
        status.message = '; '.join(problems) if problems else (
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
                  ('publish_trajectory', str(self._publish_trajectory).lower())]
        status.values = [KeyValue(key=k, value=v) for k, v in values]
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        arr.status = [status]
        self._diag_pub.publish(arr)


def main(args: Optional[List[str]] = None) -> int:
    """Run the bridge until Ctrl-C; exit 1 with a message on an invalid parameter."""
    rclpy.init(args=args)
    node = None
    try:
        node = HexapodBridgeNode()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        executor.spin()
    except (ParameterError, DescriptionError) as exc:
        print(f'{NODE_NAME}: {exc}', file=sys.stderr)
        return 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
