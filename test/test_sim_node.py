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

"""In-process tests of the hexapod_sim node: commands in, joint states/odometry/contacts out."""

import math

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from coordinator_msgs.msg import FootContacts
from leg_controller import topics
from leg_controller.kinematics.description import default_description
from leg_controller.model.params import ParameterError
from leg_controller.model.topology import LEGS
from leg_controller.nodes.hexapod_sim import HexapodSimNode
from leg_controller.nodes.main import spin_until
from leg_controller.nodes.qos import CLOCK_QOS, COMMAND_QOS, DIAGNOSTICS_QOS, SIM_STATE_QOS
from leg_controller.sim.mjcf import start_height_m
from leg_controller.tables import HEXAPOD_SIM_SPECS

pytestmark = pytest.mark.node


class Probe:
    """A second node on the same context: publishes commands, keeps what the sim sends."""

    def __init__(self, context, executor):
        from rclpy.node import Node
        self.node = Node('sim_probe', context=context)
        self.got = {'joints': [], 'odom': [], 'contacts': [], 'clock': [], 'diag': []}
        n = self.node
        n.create_subscription(JointState, topics.JOINT_STATES,
                              self.got['joints'].append, SIM_STATE_QOS)
        n.create_subscription(Odometry, topics.ODOM, self.got['odom'].append, SIM_STATE_QOS)
        n.create_subscription(FootContacts, topics.FOOT_CONTACTS,
                              self.got['contacts'].append, SIM_STATE_QOS)
        n.create_subscription(Clock, topics.CLOCK, self.got['clock'].append, CLOCK_QOS)
        n.create_subscription(DiagnosticArray, topics.DIAGNOSTICS,
                              self.got['diag'].append, DIAGNOSTICS_QOS)
        self.group = n.create_publisher(Float64MultiArray, topics.JOINT_GROUP_COMMANDS,
                                        COMMAND_QOS)
        self.trajectory = n.create_publisher(JointTrajectory, topics.JOINT_TRAJECTORY,
                                             COMMAND_QOS)
        self.executor = executor
        executor.add_node(n)

    def spin_until(self, condition, timeout_s=10.0):
        return spin_until(self.executor, condition, timeout_s)


@pytest.fixture
def graph(context):
    """Yield a function making (sim node, probe) with parameter overrides, then clean up."""
    made = []

    def make(**overrides):
        executor = SingleThreadedExecutor(context=context)
        params = [Parameter(k, value=v) for k, v in overrides.items()]
        sim = HexapodSimNode(parameter_overrides=params, context=context)
        executor.add_node(sim)
        probe = Probe(context, executor)
        made.append((executor, sim, probe))
        assert probe.spin_until(lambda: probe.group.get_subscription_count() >= 1
                                and probe.trajectory.get_subscription_count() >= 1)
        return sim, probe

    yield make
    for executor, sim, probe in made:
        executor.shutdown()
        sim.destroy_node()
        probe.node.destroy_node()


def test_publishes_joint_states_odometry_and_contacts(graph) -> None:
    sim, probe = graph()
    desc = default_description()
    assert probe.spin_until(lambda: len(probe.got['contacts']) >= 3)
    js = probe.got['joints'][-1]
    assert list(js.name) == list(desc.joint_names)
    assert len(js.position) == len(js.velocity) == len(js.effort) == 18
    odom = probe.got['odom'][-1]
    assert (odom.header.frame_id, odom.child_frame_id) == ('odom', 'base_link')
    assert odom.pose.pose.position.z == pytest.approx(start_height_m(desc), abs=0.005)
    assert odom.pose.pose.orientation.w == pytest.approx(1.0, abs=1e-3)
    fc = probe.got['contacts'][-1]
    assert list(fc.legs) == list(LEGS)
    assert all(fc.contact)
    weight = desc.total_mass_kg * 9.81
    assert 0.5 * weight < sum(fc.normal_force_n) < 1.5 * weight    # settling: bounces a bit
    assert not probe.got['clock']                                   # publish_clock off


def test_a_group_command_moves_the_joints(graph) -> None:
    sim, probe = graph()
    targets = sim.physics.joint_targets_rad()
    femur = default_description().joint_names.index('R2_femur_joint')
    targets[femur] += 0.4
    probe.group.publish(Float64MultiArray(data=targets.tolist()))
    assert probe.spin_until(lambda: sim.commands == 1)

    def lifted():
        js = probe.got['joints']
        return bool(js) and abs(js[-1].position[femur] - targets[femur]) < 0.05
    assert probe.spin_until(lifted)
    assert probe.spin_until(lambda: probe.got['contacts']
                            and not probe.got['contacts'][-1].contact[LEGS.index('R2')])
    assert sim.bad_commands == 0


def test_a_trajectory_command_sets_joints_by_name(graph) -> None:
    sim, probe = graph()
    before = sim.physics.joint_targets_rad()
    msg = JointTrajectory()
    msg.joint_names = ['L1_coxa_joint', 'R3_tibia_joint']
    msg.points = [JointTrajectoryPoint(positions=[0.2, -1.0])]
    probe.trajectory.publish(msg)
    assert probe.spin_until(lambda: sim.commands == 1)
    after = sim.physics.joint_targets_rad()
    names = list(default_description().joint_names)
    assert after[names.index('L1_coxa_joint')] == 0.2
    assert after[names.index('R3_tibia_joint')] == -1.0
    others = [i for i, n in enumerate(names) if n not in msg.joint_names]
    np.testing.assert_array_equal(after[others], before[others])


def test_bad_commands_are_counted_and_ignored(graph) -> None:
    sim, probe = graph()
    before = sim.physics.joint_targets_rad()
    probe.group.publish(Float64MultiArray(data=[0.0] * 17))
    nan = [0.0] * 18
    nan[3] = math.nan
    probe.group.publish(Float64MultiArray(data=nan))
    unknown = JointTrajectory(joint_names=['no_such_joint'],
                              points=[JointTrajectoryPoint(positions=[0.1])])
    probe.trajectory.publish(unknown)
    probe.trajectory.publish(JointTrajectory(joint_names=['L1_coxa_joint'], points=[]))
    mismatch = JointTrajectory(joint_names=['L1_coxa_joint', 'L2_coxa_joint'],
                               points=[JointTrajectoryPoint(positions=[0.1])])
    probe.trajectory.publish(mismatch)
    assert probe.spin_until(lambda: sim.bad_commands == 5)
    np.testing.assert_array_equal(sim.physics.joint_targets_rad(), before)
    assert sim.commands == 0
    # Still running, and reporting the count.
    n = len(probe.got['joints'])
    assert probe.spin_until(lambda: len(probe.got['joints']) > n + 2)

    def reported():
        for arr in probe.got['diag']:
            values = {kv.key: kv.value for kv in arr.status[0].values}
            if values.get('bad_commands') == '5':
                return True
        return False
    assert probe.spin_until(reported, timeout_s=5.0)


def test_simulated_time_on_clock(graph) -> None:
    sim, probe = graph(publish_clock=True, control_period_s=0.004, diagnostics_period_s=0.2)
    assert probe.spin_until(lambda: len(probe.got['clock']) >= 5)
    ns = [c.clock.sec * 10**9 + c.clock.nanosec for c in probe.got['clock']]
    steps = np.diff(ns)
    assert (steps > 0).all() and (steps % 4_000_000 == 0).all()   # whole ticks of 4 ms
    # Stamps of the states are the same simulated time: on the clock's grid of whole ticks,
    # and a time the clock reaches too (its message may come just after the state's).
    js = probe.got['joints'][-1].header.stamp
    stamp_ns = js.sec * 10**9 + js.nanosec
    assert stamp_ns > 0 and stamp_ns % 4_000_000 == 0

    def clock_reached() -> bool:
        return max(c.clock.sec * 10**9 + c.clock.nanosec for c in probe.got['clock']) >= stamp_ns
    assert probe.spin_until(clock_reached)

    def rtf_reported():
        for arr in probe.got['diag']:
            values = {kv.key: kv.value for kv in arr.status[0].values}
            if values.get('real_time_factor', 'nan') != 'nan':
                return float(values['real_time_factor']) > 0.0
        return False
    assert probe.spin_until(rtf_reported, timeout_s=5.0)


def test_step_on_command_stamps_simulated_time_and_reports_its_peers(graph) -> None:
    """One tick per command, stamped (k + 1) control periods; peers on /diagnostics.

    The probe has two command publishers and one subscription on each state topic; a
    bring-up waits on these two counts before the legs start.
    """
    sim, probe = graph(step_on_command=True, diagnostics_period_s=0.2)
    targets = sim.physics.joint_targets_rad().tolist()
    for _ in range(3):
        probe.group.publish(Float64MultiArray(data=targets))
    assert probe.spin_until(lambda: all(len(probe.got[k]) >= 3
                                        for k in ('odom', 'joints', 'contacts')))
    period_ns = int(round(HEXAPOD_SIM_SPECS['control_period_s'].default * 1e9))
    for got in ('odom', 'joints', 'contacts'):
        stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in probe.got[got]]
        assert stamps == [k * period_ns for k in (1, 2, 3)], got
    assert not probe.got['clock']

    def peers_reported():
        for arr in probe.got['diag']:
            values = {kv.key: kv.value for kv in arr.status[0].values}
            if (values.get('command_publishers'), values.get('state_subscribers')) == ('2', '1'):
                return True
        return False
    assert probe.spin_until(peers_reported, timeout_s=5.0)


def test_parameters_from_the_table(graph, context) -> None:
    sim, _probe = graph()
    for name, spec in HEXAPOD_SIM_SPECS.items():
        d = sim.describe_parameter(name)
        assert d.description == spec.description
        assert d.read_only == spec.read_only
    assert not HEXAPOD_SIM_SPECS['contact_force_threshold_n'].read_only
    res = sim.set_parameters([Parameter('contact_force_threshold_n', value=-1.0)])[0]
    assert not res.successful
    res = sim.set_parameters([Parameter('control_period_s', value=0.01)])[0]
    assert not res.successful                                    # read-only
    # A threshold above the weight: no foot counts as touching.
    assert sim.set_parameters([Parameter('contact_force_threshold_n', value=1000.0)])[0] \
        .successful
    got = []
    sub = _probe.node.create_subscription(FootContacts, topics.FOOT_CONTACTS, got.append,
                                          SIM_STATE_QOS)
    assert _probe.spin_until(lambda: len(got) >= 2)
    assert not any(got[-1].contact)
    _probe.node.destroy_subscription(sub)
    with pytest.raises(ParameterError, match='description_file'):
        HexapodSimNode(parameter_overrides=[Parameter('description_file',
                                                      value='/no/such/file.yaml')],
                       context=context)
    with pytest.raises(ParameterError, match='use_sim_time'):
        HexapodSimNode(parameter_overrides=[Parameter('publish_clock', value=True),
                                            Parameter('use_sim_time', value=True)],
                       context=context)


@pytest.mark.timeout(180)
def test_lockstep_legs_bridge_and_sim_equal_the_open_loop_walk(context) -> None:
    """Lockstep legs, bridge and a sim stepping per command walk exactly as run_open_loop().

    Same joint targets (the bridge equals the offline joint path) and the same physics
    steps per command, so the final MuJoCo state is bit-identical.
    """
    from leg_controller.model import Params, simulate
    from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM
    from leg_controller.nodes.hexapod_bridge import HexapodBridgeNode
    from leg_controller.nodes.leg_node import LegControllerNode
    from leg_controller.experiments.openloop import run_open_loop
    from leg_controller.sim.physics import HexapodPhysics

    ticks = 200
    executor = SingleThreadedExecutor(context=context)
    sim = HexapodSimNode(context=context,
                         parameter_overrides=[Parameter('step_on_command', value=True)])
    bridge = HexapodBridgeNode(context=context)
    probe = Probe(context, executor)
    legs = []
    try:
        executor.add_node(sim)
        executor.add_node(bridge)
        # The probe's two command publishers and the bridge's one.
        assert probe.spin_until(lambda: sim.command_publisher_count() >= 3)
        legs = [LegControllerNode(leg, context=context, parameter_overrides=[
            Parameter('initial_position', value=x), Parameter('max_ticks', value=ticks),
            Parameter('start_subscribers', value=1)])   # the bridge
            for leg, x in zip(LEGS, DEFAULT_INITIAL_POSITIONS_MM)]
        for node in legs:
            executor.add_node(node)
        assert probe.spin_until(lambda: sim.commands >= ticks + 1, 120.0), sim.commands

        def final_odometry():
            if not probe.got['odom']:
                return False
            p = probe.got['odom'][-1].pose.pose.position
            return (p.x, p.y, p.z) == tuple(sim.physics.body_state().position_m)
        assert probe.spin_until(final_odometry, 10.0)
    finally:
        for node in legs:
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown()
        bridge.destroy_node()
        probe.node.destroy_node()
        sim.destroy_node()
    assert sim.commands == ticks + 1 and sim.bad_commands == 0
    params = Params()
    reference = HexapodPhysics(default_description())
    record = run_open_loop(reference, simulate(params, steps=ticks,
                                               initial_positions=DEFAULT_INITIAL_POSITIONS_MM),
                           params, settle_s=0.0)
    np.testing.assert_array_equal(sim.physics.data.qpos, reference.data.qpos)
    np.testing.assert_array_equal(sim.physics.data.qvel, reference.data.qvel)
    assert record.body_position_m[-1, 0] - record.body_position_m[0, 0] > 0.05   # it walked
    last = probe.got['odom'][-1].pose.pose.position
    assert (last.x, last.y, last.z) == tuple(reference.body_state().position_m)


@pytest.mark.graph
def test_bad_parameters_exit_1_naming_them() -> None:
    import subprocess
    import sys
    for args, words in ((['-p', 'control_period_s:=5.0'], ["'control_period_s'", '1.0']),
                        (['-p', 'control_period_s:=1'], ["'control_period_s'", '10.0, not 10']),
                        (['-p', 'description_file:=/no/such.yaml'],
                         ["'description_file'", 'No such file'])):
        proc = subprocess.run([sys.executable, '-m', 'leg_controller.nodes.hexapod_sim',
                               '--ros-args', *args], capture_output=True, text=True,
                              timeout=60)
        assert proc.returncode == 1, proc.stderr
        assert 'Traceback' not in proc.stderr
        for w in words:
            assert w in proc.stderr, (w, proc.stderr)
