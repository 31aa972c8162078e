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

"""The hexapod bridge: leg states to ros2_control commands (pure parts, then in-process)."""

import contextlib
import math
from typing import List

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter

from coordinator_msgs.msg import LegState
from leg_controller import topics
from leg_controller.kinematics.description import default_description, description_from_mapping
from leg_controller.kinematics.leg import solve_ik
from leg_controller.model import LEGS, Params, simulate, Trajectory
from leg_controller.model.controller import LegSnapshot
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM, ParameterError
from leg_controller.nodes.conversions import msg_to_snapshot, snapshot_to_msg, stamp_from_ns
from leg_controller.nodes.hexapod_bridge import (
    group_command_msg, HexapodBridgeNode, trajectory_msg)
from leg_controller.nodes.main import spin_until
from leg_controller.runtime.bridge import BridgeCore

pytestmark = pytest.mark.node

DT = 0.005
# Fast joints: the speed limit never binds, so commands are the IK of the foot targets.
FAST = description_from_mapping({'leg_defaults': {'joints': {
    k: {'max_velocity_rad_s': 1000.0} for k in ('coxa', 'femur', 'tibia')}}})


def _run(steps: int = 400) -> Trajectory:
    return simulate(Params(), steps=steps, initial_positions=DEFAULT_INITIAL_POSITIONS_MM)


def _recorded(tr: Trajectory) -> List[List[LegState]]:
    """Return the LegState messages per tick as six lockstep legs publish them (stamp k dt)."""
    out = []
    for k in range(tr.ticks):
        stamp = stamp_from_ns(int(round(k * DT * 1e9)))
        out.append([snapshot_to_msg(LegSnapshot(
            leg, k, bool(tr.phase[k, i]), float(tr.position[k, i]), 0.0, 50.0, 100.0,
            float(tr.pep_threshold[k, i]), float(tr.aep_threshold[k, i])), stamp)
            for i, leg in enumerate(LEGS)])
    return out


def _offer_all(core: BridgeCore, msgs: List[LegState], now_s: float = 0.0) -> list:
    ticks = []
    for m in msgs:
        ticks += core.offer(msg_to_snapshot(m), now_s, m.header.stamp.sec
                            + m.header.stamp.nanosec * 1e-9)
    return ticks


def test_recorded_states_become_the_expected_commands() -> None:
    tr = _run(200)
    core = BridgeCore(FAST, 'lockstep', DT, 0.25)
    names = FAST.joint_names
    checked = 0
    for k, msgs in enumerate(_recorded(tr)):
        ticks = _offer_all(core, msgs)
        assert len(ticks) == 1 and ticks[0].tick == k
        tick = ticks[0]
        group = group_command_msg(tick.command.positions_rad)
        traj = trajectory_msg(names, tick.command.positions_rad, tick.period_s)
        assert len(group.data) == 18 and group.layout.dim[0].size == 18
        assert traj.joint_names == list(names) and names[0] == 'L1_coxa_joint'
        assert names[17] == 'R3_tibia_joint'
        assert len(traj.points) == 1 and len(traj.points[0].positions) == 18
        assert list(traj.points[0].positions) == list(group.data)
        tfs = traj.points[0].time_from_start
        assert tfs.sec == 0 and tfs.nanosec == 5_000_000   # one period (dt 5 ms) ahead
        assert (traj.header.stamp.sec, traj.header.stamp.nanosec) == (0, 0)
        assert len(traj.points[0].velocities) == 0
        assert len(traj.points[0].accelerations) == 0
        # Stance legs: the IK of neutral + stride_scale * position on the ground line.
        for i, leg in enumerate(LEGS):
            if tr.phase[k, i]:
                continue
            g = FAST.leg(leg)
            foot = (g.neutral_foot_m[0] + 3e-3 * tr.position[k, i], g.neutral_foot_m[1],
                    -0.09)
            assert list(group.data[3 * i:3 * i + 3]) == pytest.approx(
                solve_ik(g, foot).q_rad, abs=1e-12)
            checked += 1
    assert checked > 600
    with pytest.raises(ValueError, match='18 positions'):
        trajectory_msg(names[:17], [0.0] * 18, DT)


def test_lockstep_assembles_ticks_in_any_order_and_joins_late() -> None:
    recorded = _recorded(_run(100))
    core = BridgeCore(default_description(), 'lockstep', 0.01, 0.25)
    # Joins at tick 57: L1's tick 57 arrives first, the others from 56 on.
    assert _offer_all(core, recorded[57][:1]) == []
    assert _offer_all(core, recorded[56][1:]) == []
    ticks = _offer_all(core, recorded[57][1:])
    assert [t.tick for t in ticks] == [57]
    assert ticks[0].period_s == 0.01          # no previous stamp yet: the given period
    # Ticks 59 before 58, reversed leg order: two ticks once 58 is complete.
    assert _offer_all(core, recorded[59][::-1]) == []
    ticks = _offer_all(core, recorded[58])
    assert [t.tick for t in ticks] == [58, 59]
    assert ticks[0].period_s == pytest.approx(DT)   # from the stamps
    # A duplicate and an old tick are counted, not used.
    assert _offer_all(core, recorded[59][:1] + recorded[40][:1]) == []
    assert core.stale_states == 2
    # A tick missing one leg is not commanded.
    assert _offer_all(core, recorded[60][:5]) == []
    assert core.ticks == 3


def test_realtime_holds_a_missing_leg_and_reports_it() -> None:
    recorded = _recorded(_run(50))
    core = BridgeCore(default_description(), 'realtime', DT, 0.05)
    for k in range(10):
        _offer_all(core, recorded[k], now_s=k * DT)
        core.tick(k * DT + 0.001)
    last = core.tick(0.05)
    assert last.command.held_legs == ()
    for k in range(10, 40):   # R3 goes silent
        _offer_all(core, recorded[k][:5], now_s=k * DT)
        tick = core.tick(k * DT + 0.001)
    assert tick.command.held_legs == ('R3',)
    assert core.missing(40 * DT) == ('R3',)
    # Its joints kept their targets from when it was last heard.
    np.testing.assert_array_equal(tick.command.positions_rad[15:18],
                                  last.command.positions_rad[15:18])
    assert not np.array_equal(tick.command.positions_rad[:3], last.command.positions_rad[:3])
    # Latency reference: the newest stamp used.
    assert tick.reference_s == pytest.approx(39 * DT)
    core.record_latency(0.002)
    core.record_latency(0.004)
    p50, p99 = core.latency_percentiles_ms(50.0, 99.0)
    assert p50 == pytest.approx(3.0) and 3.0 < p99 <= 4.0
    with pytest.raises(ValueError, match='realtime'):
        BridgeCore(default_description(), 'lockstep', DT, 0.05).tick(0.0)


# ---------------------------------------------------------------- in-process graph
def _make(context, **overrides) -> HexapodBridgeNode:
    return HexapodBridgeNode(parameter_overrides=[Parameter(k, value=v)
                                                  for k, v in overrides.items()],
                             context=context)


@contextlib.contextmanager
def _graph(context, legs, **overrides):
    """Yield a bridge, a stand-in node, their executor and stand-in state publishers."""
    from leg_controller.nodes.qos import LEG_STATE_QOS
    bridge = _make(context, **overrides)
    peer = rclpy.create_node('stand_ins', context=context)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(bridge)
    ex.add_node(peer)
    try:
        pubs = {leg: peer.create_publisher(LegState, topics.state_topic(leg), LEG_STATE_QOS)
                for leg in legs}
        yield bridge, peer, ex, pubs
    finally:
        ex.shutdown()
        bridge.destroy_node()
        peer.destroy_node()


@pytest.mark.timeout(120)
def test_graph_every_tick_gives_18_finite_targets_within_limits(context) -> None:
    from std_msgs.msg import Float64MultiArray
    from trajectory_msgs.msg import JointTrajectory

    from leg_controller.nodes.qos import COMMAND_QOS
    ticks = 120
    recorded = _recorded(_run(ticks - 1))
    with _graph(context, LEGS, publish_trajectory=True) as (bridge, peer, ex, pubs):
        groups: List[Float64MultiArray] = []
        trajs: List[JointTrajectory] = []
        subs = [peer.create_subscription(Float64MultiArray, topics.JOINT_GROUP_COMMANDS,
                                         groups.append, COMMAND_QOS),
                peer.create_subscription(JointTrajectory, topics.JOINT_TRAJECTORY,
                                         trajs.append, COMMAND_QOS)]
        assert spin_until(ex, lambda: all(p.get_subscription_count() >= 1
                                          for p in pubs.values())
                          and all(s.get_publisher_count() >= 1 for s in subs))
        bad = LegState()
        bad.leg = 'L1'
        bad.position = math.nan
        pubs['L1'].publish(bad)
        for msgs in recorded:
            for m in msgs:
                pubs[m.leg].publish(m)
            # Keep the queues short: let the bridge take this tick before the next.
            spin_until(ex, lambda: bridge.core.ticks >= msgs[0].tick + 1, 5.0)
        assert spin_until(ex, lambda: len(groups) >= ticks and len(trajs) >= ticks)
        assert len(groups) == ticks and len(trajs) == ticks
        desc = default_description()
        lo = np.array([j.min_rad for g in desc.legs for j in g.joints])
        hi = np.array([j.max_rad for g in desc.legs for j in g.joints])
        for g, t in zip(groups, trajs):
            q = np.array(g.data)
            assert q.shape == (18,) and np.all(np.isfinite(q))
            assert np.all((lo <= q) & (q <= hi))
            assert list(t.points[0].positions) == list(g.data)
            assert t.joint_names == list(desc.joint_names)
            assert t.points[0].time_from_start.nanosec > 0
        assert bridge.core.bad_states == 1
        assert bridge.core.commander.clamped_targets == 0


@pytest.mark.timeout(60)
def test_realtime_diagnostics_report_a_missing_leg_and_latency(context) -> None:
    from diagnostic_msgs.msg import DiagnosticArray

    from leg_controller.nodes.qos import DIAGNOSTICS_QOS
    with _graph(context, LEGS[:5], mode='realtime', rate_hz=100.0,  # no R3
                leg_timeout_s=0.1) as (bridge, peer, ex, pubs):
        diags: List[DiagnosticArray] = []
        peer.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, diags.append,
                                 DIAGNOSTICS_QOS)
        assert spin_until(ex, lambda: all(p.get_subscription_count() >= 1
                                          for p in pubs.values()))
        recorded = _recorded(_run(10))

        def feed() -> None:
            now = bridge.get_clock().now().to_msg()
            for m in recorded[5][:5]:
                m.header.stamp = now
                pubs[m.leg].publish(m)
        peer.create_timer(0.01, feed)

        def reported() -> bool:
            for arr in diags:
                for s in arr.status:
                    v = {kv.key: kv.value for kv in s.values}
                    if (s.name.endswith('hexapod_bridge') and v.get('missing_legs') == 'R3'
                            and v.get('latency_p99_ms') not in (None, 'nan')):
                        return True
            return False
        assert spin_until(ex, reported, 10.0)
        status = [s for arr in diags for s in arr.status
                  if s.name.endswith('hexapod_bridge')][-1]
        values = {kv.key: kv.value for kv in status.values}
        assert 'R3' in status.message and status.level == status.WARN
        assert int(values['held_leg_updates']) > 0
        assert 0.0 <= float(values['latency_p50_ms']) <= float(values['latency_p99_ms'])


def test_parameters_are_checked_and_switches_change_at_run_time(context) -> None:
    with pytest.raises(ParameterError, match="'rate_hz'"):
        _make(context, rate_hz=0.5)
    with pytest.raises(ParameterError, match="'mode'"):
        _make(context, mode='fast')
    bridge = _make(context)
    try:
        d = bridge.describe_parameter('rate_hz')
        assert d.read_only and d.floating_point_range[0].from_value == 1.0
        assert not bridge.describe_parameter('publish_trajectory').read_only
        res = bridge.set_parameters([Parameter('mode', value='realtime')])[0]
        assert not res.successful
        assert bridge.set_parameters([Parameter('publish_trajectory', value=True)])[0].successful
        assert bridge.publish_trajectory is True
    finally:
        bridge.destroy_node()


def test_a_bad_description_file_names_the_key(context, tmp_path) -> None:
    from leg_controller.kinematics.description import DescriptionError
    f = tmp_path / 'robot.yaml'
    f.write_text('stride_scale: -1\n', encoding='utf-8')
    with pytest.raises(DescriptionError, match="'stride_scale' = -1"):
        _make(context, description_file=str(f))


def test_example_controller_config_lists_the_bridge_joints(repo_root) -> None:
    import yaml
    doc = yaml.safe_load((repo_root / 'config' / 'ros2_controllers.yaml').read_text())
    names = list(default_description().joint_names)
    manager = doc['controller_manager']['ros__parameters']
    assert manager['joint_group_position_controller']['type'] == \
        'position_controllers/JointGroupPositionController'
    assert manager['joint_trajectory_controller']['type'] == \
        'joint_trajectory_controller/JointTrajectoryController'
    for controller in ('joint_group_position_controller', 'joint_trajectory_controller'):
        assert doc[controller]['ros__parameters']['joints'] == names, controller
    # The bridge's topics are these controllers' inputs (names relative to the namespace).
    assert topics.JOINT_GROUP_COMMANDS == 'joint_group_position_controller/commands'
    assert topics.JOINT_TRAJECTORY == 'joint_trajectory_controller/joint_trajectory'


@pytest.mark.timeout(180)
def test_lockstep_legs_and_bridge_equal_the_offline_pipeline(context) -> None:
    """Six real lockstep leg nodes + the bridge give the commands of simulate() -> core."""
    from std_msgs.msg import Float64MultiArray

    from leg_controller.nodes.leg_node import LegControllerNode
    from leg_controller.nodes.qos import COMMAND_QOS
    ticks = 300
    with _graph(context, ()) as (bridge, peer, ex, _pubs):
        got: List[Float64MultiArray] = []
        sub = peer.create_subscription(Float64MultiArray, topics.JOINT_GROUP_COMMANDS,
                                       got.append, COMMAND_QOS)
        assert spin_until(ex, lambda: sub.get_publisher_count() >= 1)
        legs = [LegControllerNode(leg, context=context, parameter_overrides=[
            Parameter('initial_position', value=x), Parameter('max_ticks', value=ticks),
            Parameter('start_subscribers', value=1)])   # the bridge
            for leg, x in zip(LEGS, DEFAULT_INITIAL_POSITIONS_MM)]
        try:
            for node in legs:
                ex.add_node(node)
            assert spin_until(ex, lambda: len(got) >= ticks + 1, 120.0)
        finally:
            for node in legs:
                ex.remove_node(node)
                node.destroy_node()
    expected = BridgeCore(default_description(), 'lockstep', DT, 0.25)
    offline = [t for msgs in _recorded(_run(ticks)) for t in _offer_all(expected, msgs)]
    assert len(got) == len(offline) == ticks + 1
    for k, (msg, tick) in enumerate(zip(got, offline)):
        # Bit for bit: the lockstep graph equals simulate(), and the bridge is deterministic.
        np.testing.assert_array_equal(msg.data, tick.command.positions_rad, err_msg=f'tick {k}')
    assert bridge.core.stale_states == 0 and bridge.core.bad_states == 0


@pytest.mark.graph
def test_bad_parameters_exit_1_naming_them(tmp_path) -> None:
    import subprocess
    import sys
    robot = tmp_path / 'robot.yaml'
    robot.write_text('legs: {L1: {joints: {coxa: {min_rad: 1.0}}}}\n', encoding='utf-8')
    for args, words in ((['-p', 'rate_hz:=0.5'], ["'rate_hz'", 'allowed']),
                        (['-p', 'rate_hz:=100'], ["'rate_hz'", 'wrong type', '10.0, not 10']),
                        (['-p', f'description_file:={robot}'],
                         ["'legs.L1.joints.coxa.min_rad' = 1.0", "'max_rad' = 0.9"])):
        proc = subprocess.run([sys.executable, '-m', 'leg_controller.nodes.hexapod_bridge',
                               '--ros-args', *args], capture_output=True, text=True,
                              timeout=60)
        assert proc.returncode == 1, proc.stderr
        assert 'Traceback' not in proc.stderr
        for w in words:
            assert w in proc.stderr, (w, proc.stderr)


def test_check_changes_refuses_the_first_bad_value() -> None:
    from leg_controller.tables import LEG_NODE_SPECS
    from leg_controller.nodes.descriptors import check_changes
    bad = check_changes(LEG_NODE_SPECS, [Parameter('m2_shift_mm', value=3.0),
                                         Parameter('m1_shift_mm', value=-1.0)])
    assert not bad.successful and "'m1_shift_mm' = -1.0" in bad.reason
    assert check_changes(LEG_NODE_SPECS, [Parameter('m1_shift_mm', value=6.0),
                                          Parameter('use_sim_time', value=True)]).successful
