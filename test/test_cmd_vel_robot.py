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

"""In-process tests of ``cmd_vel`` as a robot's body velocity.

The leg's ``description_file``, and the bridge's heading hold (topic flow, correction, bad
messages, off by default).

Expected speeds: the formula of README "Driving a robot" (``vr = 1000 * (linear.x -
angular.z * y) / stride_scale``; config/hexapod.yaml: stride_scale 3, feet at y = +-0.16 m).
"""

import math
from pathlib import Path

from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter

from leg_controller import topics
from leg_controller.kinematics.description import DescriptionError
from leg_controller.model.params import ParameterError
from leg_controller.nodes.hexapod_bridge import HexapodBridgeNode
from leg_controller.nodes.leg_node import LegControllerNode
from leg_controller.nodes.main import spin_until
from leg_controller.nodes.qos import COMMAND_QOS, SIM_STATE_QOS

pytestmark = pytest.mark.node

CONFIG = Path(__file__).resolve().parent.parent / 'config' / 'hexapod.yaml'


def _leg(context, leg, **overrides):
    return LegControllerNode(leg, context=context, parameter_overrides=[
        Parameter(k, value=v) for k, v in overrides.items()])


def test_leg_with_a_description_takes_cmd_vel_as_the_body_velocity(context):
    legs = {leg: _leg(context, leg, mode='realtime', rate_hz=50.0,
                      cmd_vel_description_file=str(CONFIG)) for leg in ('L1', 'R1')}
    plain = _leg(context, 'L2', mode='realtime', rate_hz=50.0)   # model units, as before
    peer = rclpy.create_node('cmd_peer', context=context)
    ex = SingleThreadedExecutor(context=context)
    for n in (*legs.values(), plain, peer):
        ex.add_node(n)
    try:
        pub = peer.create_publisher(Twist, topics.CMD_VEL, COMMAND_QOS)
        assert spin_until(ex, lambda: pub.get_subscription_count() >= 3)
        t = Twist()
        t.linear.x = 0.15            # 150 mm/s of body: 50 model mm/s at stride_scale 3
        pub.publish(t)
        assert spin_until(ex, lambda: all(
            n.controller.state.retraction_velocity_mm_s == 50.0 for n in legs.values()))
        assert spin_until(ex, lambda: plain.controller.state.retraction_velocity_mm_s == 100.0)
        t.angular.z = 0.3            # left turn: L1 at 150 - 48, R1 at 150 + 48 mm/s of body
        pub.publish(t)
        assert spin_until(ex, lambda: legs['L1'].controller.state.retraction_velocity_mm_s
                          == pytest.approx(1000 * (0.15 - 0.3 * 0.16) / 3.0))
        assert spin_until(ex, lambda: legs['R1'].controller.state.retraction_velocity_mm_s
                          == pytest.approx(1000 * (0.15 + 0.3 * 0.16) / 3.0))
        assert legs['L1'].get_parameter('cmd_vel_description_file').value == str(CONFIG)
    finally:
        ex.shutdown()
        for n in (*legs.values(), plain, peer):
            n.destroy_node()


def test_leg_with_a_bad_description_file_refuses_to_start(context, tmp_path):
    with pytest.raises(DescriptionError, match='cannot read robot description'):
        _leg(context, 'L1', cmd_vel_description_file=str(tmp_path / 'missing.yaml'))
    bad = tmp_path / 'bad.yaml'
    bad.write_text('stride_scale: -1\n', encoding='utf-8')
    with pytest.raises(DescriptionError, match='stride_scale'):
        _leg(context, 'L1', cmd_vel_description_file=str(bad))


def test_the_old_name_description_file_still_works_with_a_warning(context, tmp_path, capfd):
    """``description_file`` of a leg (deprecated, one release): used, and logged as such."""
    old = _leg(context, 'L1', description_file=str(CONFIG))
    try:
        assert old._twist_geometry is not None  # what the old name set up
    finally:
        old.destroy_node()
    err = capfd.readouterr().err
    assert "parameter 'description_file' of a leg is deprecated" in err
    assert "'cmd_vel_description_file'" in err
    with pytest.raises(ParameterError, match='differ'):
        _leg(context, 'L2', description_file=str(CONFIG),
             cmd_vel_description_file=str(tmp_path / 'other.yaml'))
    capfd.readouterr()
    new = _leg(context, 'L3', cmd_vel_description_file=str(CONFIG))  # no warning
    new.destroy_node()
    assert 'deprecated' not in capfd.readouterr().err


def _odom(yaw_rad: float, t_s: float) -> Odometry:
    msg = Odometry()
    msg.header.stamp.sec = int(t_s)
    msg.header.stamp.nanosec = int(round((t_s - int(t_s)) * 1e9))
    msg.pose.pose.orientation.w = math.cos(yaw_rad / 2.0)
    msg.pose.pose.orientation.z = math.sin(yaw_rad / 2.0)
    return msg


def test_bridge_heading_hold_corrects_the_turning_rate(context):
    bridge = HexapodBridgeNode(context=context, parameter_overrides=[
        Parameter('heading_hold', value=True), Parameter('heading_hold_gain_per_s', value=8.0),
        Parameter('heading_hold_max_rad_s', value=0.3)])
    peer = rclpy.create_node('hold_peer', context=context)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(bridge)
    ex.add_node(peer)
    got = []
    try:
        request = peer.create_publisher(Twist, topics.HEADING_HOLD_CMD_VEL, COMMAND_QOS)
        odom = peer.create_publisher(Odometry, topics.ODOM, SIM_STATE_QOS)
        peer.create_subscription(Twist, topics.CMD_VEL, got.append, COMMAND_QOS)
        assert spin_until(ex, lambda: request.get_subscription_count() >= 1
                          and odom.get_subscription_count() >= 1
                          and len(peer.get_publishers_info_by_topic(
                              '/' + topics.CMD_VEL)) >= 1)
        odom.publish(_odom(0.0, 1.0))         # no command yet: nothing is published
        assert spin_until(ex, lambda: bridge.heading_hold_counts['odometry'] == 1)
        t = Twist()
        t.linear.x, t.angular.z = 0.15, 0.05
        request.publish(t)
        assert spin_until(ex, lambda: bridge.heading_hold_counts['commands'] == 1)
        assert got == []
        odom.publish(_odom(0.2, 2.0))         # first pose with a command: the heading
        assert spin_until(ex, lambda: len(got) >= 1)
        assert got[0].linear.x == 0.15 and got[0].angular.z == pytest.approx(0.05)
        # 0.5 s later the reference is 0.2 + 0.025; the body is at 0.2 - 0.01: error 0.035
        odom.publish(_odom(0.19, 2.5))
        assert spin_until(ex, lambda: len(got) >= 2)
        assert got[1].angular.z == pytest.approx(0.05 + 8.0 * 0.035)
        assert bridge.set_parameters([Parameter('heading_hold_gain_per_s', value=2.0)])[0] \
            .successful
        assert not bridge.set_parameters(
            [Parameter('heading_hold_max_rad_s', value=0.0)])[0].successful
        odom.publish(_odom(0.19, 2.5))        # same time: same reference, new gain
        assert spin_until(ex, lambda: len(got) >= 3)
        assert got[2].angular.z == pytest.approx(0.05 + 2.0 * 0.035)
        bad = Twist()
        bad.angular.z = math.nan               # ignored: the last good command stays
        request.publish(bad)
        broken = _odom(0.0, 3.0)
        broken.pose.pose.orientation.w = 0.0   # not a rotation: ignored
        odom.publish(broken)   # (the odometry history holds one message: wait for each)
        assert spin_until(ex, lambda: bridge.heading_hold_counts['bad_odometry'] == 1)
        assert spin_until(ex, lambda: bridge.heading_hold_counts['bad_commands'] == 1)
        odom.publish(_odom(0.19, 2.5))
        assert spin_until(ex, lambda: len(got) >= 4)
        assert got[3].linear.x == 0.15 and got[3].angular.z == pytest.approx(got[2].angular.z)
        assert len(got) == 4   # nothing for the ignored messages
    finally:
        ex.shutdown()
        bridge.destroy_node()
        peer.destroy_node()


def test_bridge_without_heading_hold_does_not_publish_cmd_vel(context):
    bridge = HexapodBridgeNode(context=context)
    try:
        assert bridge.heading_hold is None
        names = [name for name, _types in bridge.get_publisher_names_and_types_by_node(
            bridge.get_name(), bridge.get_namespace())]
        assert '/' + topics.CMD_VEL not in names
        assert '/' + topics.JOINT_GROUP_COMMANDS in names
    finally:
        bridge.destroy_node()
