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

"""In-process tests of polled subscriptions (leg_controller/nodes/polling.py).

A polled subscription of a ``PollingNode`` is never run by an executor, the classic
SingleThreadedExecutor or rclpy's C++ EventsExecutor (which ignores callback groups); a
realtime leg takes its neighbours' states from it at its own tick.
"""


import pytest
import rclpy
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import UInt64

from coordinator_msgs.msg import LegState
from leg_controller.nodes.leg_node import LegControllerNode
from leg_controller.nodes.main import make_executor, spin_for, spin_until
from leg_controller.nodes.polling import PolledCallbackGroup, PollingNode, take_pending
from leg_controller.nodes.qos import LEG_STATE_QOS
from leg_controller.topics import CLOCK, state_topic

pytestmark = pytest.mark.node


@pytest.mark.parametrize('kind', ['single', 'events'])
def test_polled_subscription_is_never_run_by_the_executor_and_take_returns_all(context, kind):
    node = PollingNode('polled', context=context)
    ex = make_executor(kind, context)
    ex.add_node(node)
    called = []
    served = []
    try:
        sub = node.create_subscription(UInt64, '/polled', called.append, LEG_STATE_QOS,
                                       callback_group=PolledCallbackGroup())
        node.create_subscription(UInt64, '/polled', served.append, LEG_STATE_QOS)
        assert list(node.subscriptions) != [] and sub not in list(node.subscriptions)
        pub = node.create_publisher(UInt64, '/polled', LEG_STATE_QOS)
        assert spin_until(ex, lambda: pub.get_subscription_count() > 1)
        for i in range(5):
            pub.publish(UInt64(data=i))
        assert spin_until(ex, lambda: len(served) == 5)  # the ordinary one is served
        spin_for(ex, 0.2)
        assert called == []  # the executor did not run the polled callback
        got = take_pending(sub, limit=2)
        got += take_pending(sub)
        assert [m.data for m, _info in got] == [0, 1, 2, 3, 4]  # all, in publish order, no more
        assert all(info['source_timestamp'] > 0 for _m, info in got)
        assert take_pending(sub) == []
        with pytest.raises(ValueError, match='limit'):
            take_pending(sub, limit=0)
        node.destroy_subscription(sub)
        assert take_pending(sub) == []  # destroyed: nothing, no exception
    finally:
        ex.shutdown()
        node.destroy_node()


def test_events_executor_runs_a_polled_subscription_of_a_plain_node(context):
    """Why PollingNode exists: the EventsExecutor ignores callback groups."""
    node = rclpy.create_node('plain', context=context)
    ex = make_executor('events', context)
    ex.add_node(node)
    called = []
    try:
        node.create_subscription(UInt64, '/plain', called.append, LEG_STATE_QOS,
                                 callback_group=PolledCallbackGroup())
        pub = node.create_publisher(UInt64, '/plain', LEG_STATE_QOS)
        assert spin_until(ex, lambda: pub.get_subscription_count() > 0)
        pub.publish(UInt64(data=7))
        assert spin_until(ex, lambda: len(called) == 1)
    finally:
        ex.shutdown()
        node.destroy_node()


@pytest.mark.parametrize('kind', ['single', 'events'])
def test_realtime_leg_reads_neighbour_states_at_its_tick(context, kind):
    """The polled neighbour subscription feeds the leg's next tick (use_sim_time).

    The executor never runs that subscription (previous test), so without the tick's own
    take the neighbour would stay absent for ever.
    """
    leg = LegControllerNode('L1', parameter_overrides=[
        Parameter('mode', value='realtime'), Parameter('rate_hz', value=100.0),
        Parameter('use_sim_time', value=True), Parameter('start_wait_s', value=0.0)],
        context=context)
    peer = rclpy.create_node('peer', context=context)
    ex = make_executor(kind, context)
    ex.add_node(leg)
    ex.add_node(peer)
    influences = []  # the states L1 stepped to, with the shifts it applied
    try:
        clock = peer.create_publisher(Clock, CLOCK, QoSProfile(
            depth=10, reliability=ReliabilityPolicy.RELIABLE))
        l2 = peer.create_publisher(LegState, state_topic('L2'), LEG_STATE_QOS)
        peer.create_subscription(LegState, state_topic('L1'),
                                 lambda m: m.stepped and influences.append(m), LEG_STATE_QOS)
        assert spin_until(ex, lambda: clock.get_subscription_count() > 0
                          and l2.get_subscription_count() > 0)
        sim_ns = [1_000_000_000]

        def advance(ticks):
            for _ in range(ticks):
                sim_ns[0] += 10_000_000
                msg = Clock()
                msg.clock.sec, msg.clock.nanosec = divmod(sim_ns[0], 1_000_000_000)
                clock.publish(msg)
                for _ in range(5):
                    ex.spin_once(timeout_sec=0.01)

        advance(3)
        assert spin_until(ex, lambda: len(influences) > 0)
        assert not influences[-1].caudal_present  # L2 not heard from yet
        state = LegState()
        state.leg = 'L2'
        state.tick = influences[-1].tick  # level with L1, so that L1 does not wait for it
        state.phase = LegState.SWING  # a swinging caudal leg inhibits L1 (mechanism 1)
        state.position = -5.0
        state.retraction_velocity = 20.0
        state.protraction_velocity = 100.0
        state.pep_threshold = 0.0
        state.aep_threshold = 10.0
        l2.publish(state)
        spin_for(ex, 0.3)  # simulated time stands still: no tick, nothing published
        before = len(influences)
        advance(1)
        assert spin_until(ex, lambda: len(influences) > before)
        used = influences[before]
        assert used.caudal_present
        assert used.m1_caudal_mm < 0.0  # the swinging caudal neighbour inhibits
    finally:
        ex.shutdown()
        leg.destroy_node()
        peer.destroy_node()
