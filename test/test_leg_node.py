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

"""In-process tests of one leg node: parameters, run-time changes, cmd_vel, bad messages."""

import subprocess
import sys

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter

from coordinator_msgs.msg import LegState
from leg_controller.model import ParameterError
from leg_controller.nodes.leg_node import leg_from_arguments, LegControllerNode
from leg_controller.nodes.main import spin_for, spin_until
from leg_controller.topics import CLOCK, CMD_VEL, state_topic

pytestmark = pytest.mark.node


def make_node(context, leg='L2', **overrides):
    params = [Parameter(k, value=v) for k, v in overrides.items()]
    return LegControllerNode(leg, parameter_overrides=params, context=context)


def test_declares_every_model_parameter_with_description_and_range(context):
    node = make_node(context)
    try:
        from leg_controller.model import SPECS
        for name, spec in SPECS.items():
            assert node.has_parameter(name), name
            desc = node.describe_parameter(name)
            assert desc.description, name
            if spec.kind == 'float' and spec.low is not None:
                assert desc.floating_point_range[0].from_value == spec.low, name
        assert node.get_name() == 'leg_L2'
        assert node.get_parameter('m1_shift_mm').type_ == Parameter.Type.DOUBLE
    finally:
        node.destroy_node()


def test_bad_runtime_change_is_refused_and_old_value_kept(context):
    node = make_node(context)
    try:
        res = node.set_parameters([Parameter('m1_shift_mm', value=-3.0)])[0]
        assert not res.successful
        assert 'm1_shift_mm' in res.reason
        assert node.get_parameter('m1_shift_mm').value == 8.0
        assert node.controller.params.m1_shift_mm == 8.0
        # a cross-parameter rule of the model: PEP must stay behind AEP
        res = node.set_parameters([Parameter('pep_mm', value=11.0)])[0]
        assert not res.successful and 'aep_mm' in res.reason
        assert node.controller.params.pep_mm == -10.0
        # read-only at run time
        res = node.set_parameters([Parameter('leg', value='R1')])[0]
        assert not res.successful and 'read-only' in res.reason
        # a good change is applied to the controller
        assert node.set_parameters([Parameter('m2_shift_mm', value=3.0)])[0].successful
        assert node.controller.params.m2_shift_mm == 3.0
        assert node.set_parameters([Parameter('retraction_ratio', value=0.3)])[0].successful
        assert node.controller.state.retraction_velocity_mm_s == pytest.approx(30.0)
    finally:
        node.destroy_node()


def test_invalid_value_at_start_names_the_parameter(context):
    with pytest.raises(ParameterError, match='m3_width'):
        make_node(context, m3_width=0.0)
    with pytest.raises(ParameterError, match="'mode'"):
        make_node(context, mode='fast')


@pytest.mark.graph
def test_out_of_range_params_file_exits_nonzero_naming_it(tmp_path):
    f = tmp_path / 'bad.yaml'
    f.write_text('/**:\n  ros__parameters:\n    m2_shift_mm: -4.0\n')
    proc = subprocess.run(
        [sys.executable, '-m', 'leg_controller.nodes.leg_node', '--ros-args', '-p',
         'leg:=L1', '--params-file', str(f)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1
    assert 'm2_shift_mm' in proc.stderr and 'Traceback' not in proc.stderr
    f.write_text('/**:\n  ros__parameters:\n    aep_mm: 10\n')  # int for a double
    proc = subprocess.run(
        [sys.executable, '-m', 'leg_controller.nodes.leg_node', '--ros-args', '-p',
         'leg:=L1', '--params-file', str(f)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1
    assert 'aep_mm' in proc.stderr and '10.0' in proc.stderr


def test_leg_from_arguments():
    assert leg_from_arguments(['x', '--ros-args', '-p', 'leg:=R3']) == 'R3'
    assert leg_from_arguments(['--ros-args', '--param', 'leg:=L1', '-p', 'mode:=x']) == 'L1'
    assert leg_from_arguments(['--ros-args', '-p', 'mode:=realtime']) is None


def test_cmd_vel_sets_speed_with_limits_and_bad_messages_do_not_crash(context):
    from geometry_msgs.msg import Twist

    from leg_controller.nodes.qos import COMMAND_QOS, LEG_STATE_QOS
    node = make_node(context, 'L1', mode='realtime', rate_hz=100.0,
                     start_wait_s=0.0)
    peer = rclpy.create_node('peer', context=context)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(peer)
    try:
        cmd = peer.create_publisher(Twist, CMD_VEL, COMMAND_QOS)
        fake = peer.create_publisher(LegState, state_topic('L2'), LEG_STATE_QOS)
        assert spin_until(ex, lambda: cmd.get_subscription_count() > 0
                          and fake.get_subscription_count() > 0)
        t = Twist()
        t.linear.x = 0.03  # 30 mm/s body speed -> vr = 30 mm/s
        cmd.publish(t)
        assert spin_until(ex, lambda: node.controller.state.retraction_velocity_mm_s == 30.0)
        t.angular.z = 0.5  # turning left: the left legs slow down by 0.5 rad/s * 20 mm
        cmd.publish(t)
        assert spin_until(ex, lambda: node.controller.state.retraction_velocity_mm_s == 20.0)
        t.linear.x, t.angular.z = 5.0, 0.0  # far too fast: limited to vr/vp = 1
        cmd.publish(t)
        assert spin_until(ex, lambda: node.controller.state.retraction_velocity_mm_s == 100.0)
        # the limits change at run time (applied after validation) ...
        assert node.set_parameters([Parameter('max_speed_ratio', value=0.6)])[0].successful
        cmd.publish(t)
        assert spin_until(ex, lambda: node.controller.state.retraction_velocity_mm_s == 60.0)
        # ... but never so that the lower exceeds the upper
        res = node.set_parameters([Parameter('min_speed_ratio', value=0.7)])[0]
        assert not res.successful and 'max_speed_ratio' in res.reason
        t.linear.x = float('nan')  # ignored, node keeps the last good speed
        cmd.publish(t)
        bad = LegState()
        bad.leg = 'L2'
        bad.phase = 7  # not STANCE or SWING
        fake.publish(bad)
        assert spin_until(ex, lambda: node.bad_messages >= 2)
        assert node.controller.state.retraction_velocity_mm_s == 60.0
        tick = node.controller.state.tick
        assert spin_until(ex, lambda: node.controller.state.tick > tick + 5)  # still ticking
    finally:
        ex.shutdown()
        node.destroy_node()
        peer.destroy_node()


def test_realtime_ticks_follow_the_ros_clock_with_use_sim_time(context):
    from rosgraph_msgs.msg import Clock
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    node = make_node(context, 'R2', mode='realtime', rate_hz=100.0,
                     start_wait_s=0.0, use_sim_time=True)
    peer = rclpy.create_node('clock_peer', context=context)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(peer)
    try:
        clock = peer.create_publisher(Clock, CLOCK, QoSProfile(
            depth=10, reliability=ReliabilityPolicy.RELIABLE))
        assert spin_until(ex, lambda: clock.get_subscription_count() > 0)
        start = node.controller.state.tick
        spin_for(ex, 0.5)  # wall time passes, simulated time does not
        assert node.controller.state.tick == start
        sim_ns = 1_000_000_000
        for _ in range(50):  # 50 steps of 10 ms simulated time: about 50 ticks at 100 Hz
            sim_ns += 10_000_000
            msg = Clock()
            msg.clock.sec, msg.clock.nanosec = divmod(sim_ns, 1_000_000_000)
            clock.publish(msg)
            for _ in range(5):
                ex.spin_once(timeout_sec=0.01)
        ticks = node.controller.state.tick - start
        # Simulated time advanced 50 periods of the 100 Hz timer (and jumped once from 0 to
        # the first clock message): a timer on the ROS clock fires at most once per period
        # crossed, so at most 51 ticks; a timer on wall time would tick at 100 Hz of the
        # loop's wall time (up to 2.5 s) instead. At least 30: clock messages that arrive
        # together (a loaded machine) let several periods pass in one wake-up, which the
        # timer fires for only once.
        assert 30 <= ticks <= 51, ticks
    finally:
        ex.shutdown()
        node.destroy_node()
        peer.destroy_node()


def test_published_counts_equal_what_a_subscriber_received(context):
    """``published`` and its /diagnostics entries count every state (and step) sent."""
    from diagnostic_msgs.msg import DiagnosticArray

    from leg_controller.nodes.qos import DIAGNOSTICS_QOS, LEG_STATE_QOS
    from leg_controller.topics import DIAGNOSTICS

    peer = rclpy.create_node('count_peer', context=context)
    got = {'states': 0, 'steps': 0}
    reported = []

    def count(msg):  # noqa: ANN001, ANN202
        got['states'] += 1
        got['steps'] += int(msg.stepped)

    peer.create_subscription(LegState, state_topic('L1'), count, LEG_STATE_QOS)
    peer.create_subscription(DiagnosticArray, DIAGNOSTICS, lambda m: reported.extend(
        {kv.key: kv.value for kv in s.values} for s in m.status), DIAGNOSTICS_QOS)
    # alone, L1 hears no neighbour and walks on its own clock (realtime)
    node = make_node(context, 'L1', mode='realtime', rate_hz=100.0,
                     start_wait_s=0.0)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(peer)
    try:
        assert spin_until(ex, lambda: len(reported) >= 2, 10.0)
        node.stop()
        sent = node.published
        assert sent['states'] > 50 and sent['steps'] == sent['states'] - 1, sent
        assert spin_until(ex, lambda: got == sent, 5.0), (got, sent)
        last = reported[-1]
        assert 0 < int(last['states_published']) <= sent['states'], last
        assert int(last['steps_published']) == int(last['states_published']) - 1, last
    finally:
        ex.shutdown()
        node.destroy_node()
        peer.destroy_node()


def test_stamp_conversions_round_trip():
    from leg_controller.nodes.conversions import stamp_from_ns, stamp_to_s
    t = stamp_from_ns(12_345_678_901)
    assert (t.sec, t.nanosec) == (12, 345_678_901)
    assert stamp_to_s(t) == pytest.approx(12.345678901, abs=1e-9)


def test_realtime_writers_replay_the_walk_to_a_late_recorder_only(context):
    """A late reader asking for transient local gets the states from the start.

    The recorder asks for it when every publisher offers it; a neighbour's best-effort
    volatile reader gets no backlog (its first state is a recent one).
    """
    from rclpy.qos import DurabilityPolicy

    from leg_controller.nodes.recorder import adapt_request_to_offers
    from leg_controller.nodes.qos import (
        LOCKSTEP_HISTORY_DEPTH, LOCKSTEP_RUN_HISTORY_LIMIT, REALTIME_NEIGHBOUR_QOS,
        REALTIME_REPLAY_S, realtime_publisher_qos)

    # the depth: REALTIME_REPLAY_S of ticks, bounded both ways (discovery does not carry it)
    assert realtime_publisher_qos(200.0).depth == int(200 * REALTIME_REPLAY_S)
    assert realtime_publisher_qos(1.0).depth == LOCKSTEP_HISTORY_DEPTH
    assert realtime_publisher_qos(5000.0).depth == min(5000 * REALTIME_REPLAY_S,
                                                       LOCKSTEP_RUN_HISTORY_LIMIT)
    for bad in (0.0, -1.0, float('nan'), float('inf')):
        with pytest.raises(ValueError, match='rate_hz'):
            realtime_publisher_qos(bad)

    node = make_node(context, 'L1', mode='realtime', rate_hz=100.0,
                     start_wait_s=0.0)
    peer = rclpy.create_node('late_peer', context=context)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(peer)
    try:
        topic = '/' + state_topic('L1')
        assert spin_until(ex, lambda: node.controller.state.tick >= 50)
        offers = [i.qos_profile for i in peer.get_publishers_info_by_topic(topic)]
        assert [o.durability for o in offers] == [DurabilityPolicy.TRANSIENT_LOCAL]
        request = adapt_request_to_offers(offers)
        assert request.durability == DurabilityPolicy.TRANSIENT_LOCAL
        late, neighbour = [], []
        peer.create_subscription(LegState, topic, late.append, request)
        peer.create_subscription(LegState, topic, neighbour.append, REALTIME_NEIGHBOUR_QOS)
        tick_at_subscribe = node.controller.state.tick
        assert spin_until(ex, lambda: len(late) > tick_at_subscribe + 5 and neighbour)
        assert [m.tick for m in late[:tick_at_subscribe]] == list(range(tick_at_subscribe))
        # with the shifts of each tick from tick 1 on (tick 0 was made by no tick)
        assert [m.stepped for m in late[:tick_at_subscribe]] == [False] + [True] * (
            tick_at_subscribe - 1)
        assert neighbour[0].tick >= tick_at_subscribe
    finally:
        ex.shutdown()
        node.destroy_node()
        peer.destroy_node()


def _neighbour_peer(context, leg, listens_to):
    """Return a node named as leg ``leg``'s node that publishes its tick-0 state at 100 Hz.

    With ``listens_to`` it also subscribes to that leg's state, as a neighbour does.
    """
    from leg_controller.model import LegController, Params
    from leg_controller.nodes.conversions import snapshot_to_cdr
    from leg_controller.nodes.qos import LEG_STATE_QOS, REALTIME_NEIGHBOUR_QOS

    peer = rclpy.create_node(f'leg_{leg}', context=context)
    pub = peer.create_publisher(LegState, state_topic(leg), LEG_STATE_QOS)
    data = snapshot_to_cdr(LegController(leg, Params(), 0.0).state, 0)
    peer.create_timer(0.01, lambda: pub.publish(data))
    if listens_to:
        peer.create_subscription(LegState, state_topic(listens_to), lambda m: None,
                                 REALTIME_NEIGHBOUR_QOS)
    return peer


def test_realtime_leg_steps_only_once_coupled_both_ways(context):
    """At start a realtime leg holds tick 0 until it hears and is heard by every neighbour.

    L1's neighbours are L2 (caudal) and R1 (contra). A node ``leg_L2`` that publishes and
    listens, and a ``leg_R1`` that only publishes, do not open the gate; once ``leg_R1``
    listens too, L1 steps (and says so in its diagnostics before).
    """
    from diagnostic_msgs.msg import DiagnosticArray

    from leg_controller.nodes.qos import DIAGNOSTICS_QOS, REALTIME_NEIGHBOUR_QOS
    from leg_controller.topics import DIAGNOSTICS

    node = make_node(context, 'L1', mode='realtime', rate_hz=100.0, start_wait_s=60.0)
    l2 = _neighbour_peer(context, 'L2', 'L1')
    r1 = _neighbour_peer(context, 'R1', None)
    reported = []
    l2.create_subscription(DiagnosticArray, DIAGNOSTICS, lambda m: reported.extend(
        ({kv.key: kv.value for kv in s.values}, s.message) for s in m.status
        if s.hardware_id.endswith('leg_L1')), DIAGNOSTICS_QOS)
    ex = SingleThreadedExecutor(context=context)
    for n in (node, l2, r1):
        ex.add_node(n)
    try:
        # both neighbours heard, L1's state heard by leg_L2: still at tick 0, waiting for R1
        assert spin_until(ex, lambda: any(
            v['caudal_present'] == 'true' and v['contra_present'] == 'true'
            for v, _ in reported), 10.0), reported
        spin_for(ex, 1.0)
        assert node.controller.state.tick == 0
        values, message = reported[-1]
        assert values['waiting_for'] == 'R1' and 'waiting to couple' in message, reported[-1]
        assert node.published['states'] >= 2  # it says "at tick 0" meanwhile
        r1.create_subscription(LegState, state_topic('L1'), lambda m: None,
                               REALTIME_NEIGHBOUR_QOS)
        assert spin_until(ex, lambda: node.controller.state.tick > 0, 10.0)
    finally:
        ex.shutdown()
        for n in (node, l2, r1):
            n.destroy_node()


def test_realtime_leg_steps_alone_after_start_wait_s(context, capfd):
    got = []
    node = make_node(context, 'L1', mode='realtime', rate_hz=100.0, start_wait_s=0.5)
    peer = rclpy.create_node('observer', context=context)
    from leg_controller.nodes.qos import LEG_STATE_QOS
    peer.create_subscription(LegState, state_topic('L1'), got.append, LEG_STATE_QOS)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(peer)
    try:
        assert spin_until(ex, lambda: any(m.tick > 0 for m in got), 10.0)
        first = got[0].header.stamp
        stepped = next(m for m in got if m.tick > 0).header.stamp
        waited = (stepped.sec - first.sec) + (stepped.nanosec - first.nanosec) * 1e-9
        # the first step came no earlier than start_wait_s after tick 0 was published
        assert 0.5 <= waited < 5.0, waited
        assert all(m.tick == 0 for m in got[:got.index(next(m for m in got if m.tick > 0))])
        # and it says whom it did not couple to, and why (each neighbour: both)
        err = capfd.readouterr().err
        assert 'without coupling to L2 (caudal: not heard, does not subscribe), R1 (contra: ' \
            'not heard, does not subscribe)' in err, err[-2000:]
    finally:
        ex.shutdown()
        node.destroy_node()
        peer.destroy_node()
