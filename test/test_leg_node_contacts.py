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

"""In-process test of a leg node fed ``hexapod/foot_contacts`` (sensory touch-down).

One lockstep leg (L1: neighbours L2 caudal, R1 contra) and a peer that plays its
neighbours and the foot-contact source. Each tick the peer sends a FootContacts report,
waits until the leg has taken it, then sends the neighbours' states of that tick, so the
leg computes each tick with a known contact. A LegController stepped with the same inputs
(what the node must compute) is the reference, bit for bit.
"""

import pytest
from rcl_interfaces.msg import Log
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from coordinator_msgs.msg import FootContacts, LegState
from leg_controller.model import LegController, LegSnapshot, Params
from leg_controller.model.topology import LEGS
from leg_controller.nodes.conversions import msg_to_snapshot, snapshot_to_msg, stamp_from_ns
from leg_controller.nodes.leg_node import LegControllerNode
from leg_controller.nodes.main import spin_until
from leg_controller.nodes.qos import LEG_STATE_QOS, SIM_STATE_QOS
from leg_controller.topics import FOOT_CONTACTS, state_topic

pytestmark = pytest.mark.node

LEG = 'L1'
ROLES = {'caudal': 'L2', 'contra': 'R1'}
START_MM = -10.0  # L1 starts swinging here: lift-off at -10, AEP 10, half-way at 0
TIMEOUT_S = 0.2


def neighbour(leg, tick):
    """Return a neighbour standing still in mid-stance (its influences are constant)."""
    return LegSnapshot(leg=leg, tick=tick, swing=False, position_mm=0.0, retracted_mm=10.0,
                       retraction_velocity_mm_s=50.0, protraction_velocity_mm_s=100.0,
                       pep_threshold_mm=-10.0, aep_threshold_mm=10.0)


def report(contact_l1):
    msg = FootContacts()
    msg.legs = list(LEGS)
    msg.contact = [contact_l1] + [True] * 5
    msg.normal_force_n = [2.0 if contact_l1 else 0.0] + [2.0] * 5
    return msg


class Rig:
    def __init__(self, context):
        overrides = [Parameter('touchdown_from_contact', value=True),
                     Parameter('initial_position', value=START_MM),
                     Parameter('initial_phase', value=1),
                     Parameter('contact_timeout_s', value=TIMEOUT_S)]
        self.node = LegControllerNode(LEG, parameter_overrides=overrides, context=context)
        self.peer = rclpy.create_node('contact_peer', context=context)
        self.ex = SingleThreadedExecutor(context=context)
        self.ex.add_node(self.node)
        self.ex.add_node(self.peer)
        self.pubs = {role: self.peer.create_publisher(LegState, state_topic(leg), LEG_STATE_QOS)
                     for role, leg in ROLES.items()}
        self.contacts = self.peer.create_publisher(FootContacts, FOOT_CONTACTS, SIM_STATE_QOS)
        self.states = []
        self.logs = []
        self.subs = [self.peer.create_subscription(
            LegState, state_topic(LEG), lambda m: self.states.append(msg_to_snapshot(m)),
            LEG_STATE_QOS)]
        self.subs.append(self.peer.create_subscription(
            LegState, state_topic(LEG), lambda _m: None, LEG_STATE_QOS))
        self.subs.append(self.peer.create_subscription(
            Log, '/rosout', self.logs.append,
            QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)))
        assert spin_until(self.ex, lambda: self.contacts.get_subscription_count() > 0
                          and len(self.states) == 1), 'the leg did not publish tick 0'
        self.reference = LegController(LEG, Params(touchdown_from_contact=True), START_MM, True)

    def tick(self, contact):
        """Advance the leg one tick with ``contact`` (True/False, or None: send nothing)."""
        k = len(self.states) - 1
        if contact is not None:
            heard = self.node.contacts.reports
            self.contacts.publish(report(contact))
            assert spin_until(self.ex, lambda: self.node.contacts.reports == heard + 1)
        snaps = {role: neighbour(leg, k) for role, leg in ROLES.items()}
        for role, pub in self.pubs.items():
            pub.publish(snapshot_to_msg(snaps[role], stamp_from_ns(0)))
        assert spin_until(self.ex, lambda: len(self.states) == k + 2), f'no tick {k + 1}'
        self.reference.step(snaps, contact=contact)
        got = self.states[-1]
        assert got == self.reference.state, (got, self.reference.state)
        return got

    def warnings(self, text):
        return [m for m in self.logs if m.name == f'leg_{LEG}' and text in m.msg]

    def close(self):
        self.ex.shutdown()
        self.node.destroy_node()
        self.peer.destroy_node()


@pytest.fixture
def rig(context):
    r = Rig(context)
    yield r
    r.close()


def test_contact_ends_the_swing_after_half_of_it_and_losses_are_reported(rig):
    # in contact from lift-off on (the foot still on the ground): ignored until half-way
    states = [rig.tick(True)]
    while states[-1].swing:
        states.append(rig.tick(True))
    assert len(states) > 5
    # the last swing state is half-way (0 mm, at 0.5 mm a tick from -10), not at the AEP
    assert states[-2].position_mm == 0.0 and states[-2].aep_threshold_mm == 10.0
    assert rig.node.controller.contact_touchdowns == 1
    # stance, foot loaded: a loss is one episode, however many ticks it lasts
    for _ in range(3):
        rig.tick(True)
    for _ in range(4):
        rig.tick(False)
    assert rig.node.contacts.losses == 1
    rig.tick(True)
    rig.tick(False)
    assert rig.node.contacts.losses == 2
    assert spin_until(rig.ex, lambda: len(rig.warnings('lost ground contact')) == 2)
    # a malformed report is rejected and counted, and changes nothing
    bad = report(True)
    bad.normal_force_n[3] = float('nan')
    rig.contacts.publish(bad)
    assert spin_until(rig.ex, lambda: rig.node.rejected['foot_contacts_invalid'] == 1)
    assert rig.node.contacts.reports == len(states) + 9


def test_stale_contacts_fall_back_to_the_aep_threshold(rig):
    rig.tick(True)
    rig.tick(True)
    # no report for longer than the timeout: the contact is unknown (None) from then on
    assert spin_until(rig.ex, lambda: not rig.node.contacts.fresh(
        rig.node.get_clock().now().nanoseconds * 1e-9), timeout_s=5.0)
    states = [rig.tick(None)]
    while states[-1].swing:
        states.append(rig.tick(None))
    assert states[-1].position_mm > 10.0  # past the AEP threshold: no contact touch-down
    assert rig.node.controller.contact_touchdowns == 0
    assert spin_until(rig.ex, lambda: rig.warnings('no foot contact report'))
    assert rig.node.contacts.losses == 0  # unknown contact is no loss


def test_a_leg_without_touchdown_from_contact_does_not_hear_the_contacts(context):
    def topics_of(node):
        return [sub.topic_name for sub in node.subscriptions]

    off = LegControllerNode(LEG, context=context)
    on = LegControllerNode('R1', parameter_overrides=[
        Parameter('touchdown_from_contact', value=True)], context=context)
    try:
        assert off.get_parameter('touchdown_from_contact').value is False
        assert not any(t.endswith(FOOT_CONTACTS) for t in topics_of(off))
        assert any(t.endswith(FOOT_CONTACTS) for t in topics_of(on))
        # fixed at start, like the subscription
        assert not on.set_parameters([Parameter('touchdown_from_contact', value=False)])[0] \
            .successful
    finally:
        off.destroy_node()
        on.destroy_node()
