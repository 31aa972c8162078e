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

"""Two graphs never mix silently: a leg, the bag tools and ``hexapod run`` say so.

In-process (``context`` fixture): a leg node reports a second publisher on a neighbour's
state topic on ``/diagnostics`` and in its log, when it comes and when it goes; a lockstep
leg that gets a neighbour's tick twice (identical or not) stops with an error naming the
neighbour, the tick and what differed. Bags written here with the project's writer: a
lockstep bag holding a tick twice makes ``hexapod run`` exit 5 and ``hexapod analyze``
exit 2 with the same line (and ``duplicate_ticks`` in its JSON). The pre-start check's
rules are tested on given graph listings; the multi-process test of the refusal is in
test/test_graph_isolation.py.
"""

import json

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import pytest
from rcl_interfaces.msg import Log
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message

from coordinator_msgs.msg import LegState
from leg_controller import topics
from leg_controller.app.graph_check import (
    claim_graph, claim_mask, claim_name, conflicts, GraphOccupied, parse_claim)
from leg_controller.bag.qos_yaml import default_offer
from leg_controller.bag.reader import duplicate_ticks
from leg_controller.bag.writer import BagWriter
from leg_controller.model.topology import LEGS
from leg_controller.nodes.main import spin_until
from leg_controller.nodes.qos import DIAGNOSTICS_QOS, LEG_STATE_QOS
from leg_rig import leg_with_neighbour_peer  # noqa: I100,I201 - a helper of the tests

pytestmark = pytest.mark.node

LEG = 'L1'
ROLES = {'caudal': 'L2', 'contra': 'R1'}
"""The neighbours of L1 (docs/MODEL.md, the topology)."""


class Rig:
    """Leg L1 in-process and a peer publishing on its neighbours' topics, listening to it."""

    def __init__(self, context, mode='lockstep'):
        self.node, self.peer, self.ex, self.pubs = leg_with_neighbour_peer(
            context, LEG, 'isolation_peer', mode, realtime_rate_hz=50.0)
        assert set(self.pubs) == set(ROLES)
        self.states, self.diagnostics, self.logs = [], [], []
        own = topics.state_topic(LEG)
        # a lockstep leg starts once its topic has as many subscribers as it has neighbours
        self.subs = [self.peer.create_subscription(LegState, own, self.states.append,
                                                   LEG_STATE_QOS),
                     self.peer.create_subscription(LegState, own, lambda _m: None,
                                                   LEG_STATE_QOS),
                     self.peer.create_subscription(DiagnosticArray, topics.DIAGNOSTICS,
                                                   self.diagnostics.append, DIAGNOSTICS_QOS),
                     self.peer.create_subscription(
                         Log, '/rosout', self.logs.append,
                         QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                                    durability=DurabilityPolicy.TRANSIENT_LOCAL))]
        assert spin_until(self.ex, lambda: all(p.get_subscription_count() > 0
                                               for p in self.pubs.values()))

    def close(self):
        self.ex.shutdown()
        self.node.destroy_node()
        self.peer.destroy_node()

    def state(self, role, tick, position=1.0):
        return LegState(leg=ROLES[role], tick=tick, position=position,
                        retraction_velocity=50.0, protraction_velocity=100.0)

    def status(self, where):
        """Return the leg's newest status satisfying ``where(status)``, or None."""
        for arr in reversed(self.diagnostics):
            for s in arr.status:
                if s.hardware_id == f'/leg_{LEG}' and where(s):
                    return s
        return None

    def log_lines(self, text, level=None):
        return [m for m in self.logs if m.name == f'leg_{LEG}' and text in m.msg
                and (level is None or m.level == level)]


@pytest.fixture
def rig(context):
    r = Rig(context)
    yield r
    r.close()


def values(status):
    return {kv.key: kv.value for kv in status.values}


def test_identical_copy_of_a_held_neighbour_tick_stops_the_lockstep_leg(rig):
    assert spin_until(rig.ex, lambda: len(rig.states) == 1), 'the leg did not publish tick 0'
    rig.pubs['caudal'].publish(rig.state('caudal', 0))   # held: R1's tick 0 is not in
    rig.pubs['caudal'].publish(rig.state('caudal', 0))   # a second graph's L2, same tick
    assert spin_until(rig.ex, lambda: rig.node.failure is not None)
    assert 'caudal neighbour L2 sent tick 0 twice (an identical duplicate)' in rig.node.failure
    assert 'stopped at tick 0' in rig.node.failure
    assert spin_until(rig.ex, lambda: rig.status(
        lambda s: s.level == DiagnosticStatus.ERROR) is not None, 5.0)
    error = rig.status(lambda s: s.level == DiagnosticStatus.ERROR)
    assert 'L2 sent tick 0 twice' in error.message
    assert spin_until(rig.ex, lambda: rig.log_lines('sent tick 0 twice', Log.ERROR), 5.0)
    # stopped: R1's tick 0 (which completes tick 0) computes nothing, the leg stays there
    rig.pubs['contra'].publish(rig.state('contra', 0))
    marker = rig.state('contra', 0)
    marker.phase = 7  # rejected as invalid: handled after the state before it (same writer)
    rig.pubs['contra'].publish(marker)
    assert spin_until(rig.ex, lambda: rig.node.rejected['state_invalid'] == 1)
    rig.ex.spin_once(timeout_sec=0.05)
    assert len(rig.states) == 1 and rig.node.controller.state.tick == 0


def test_conflicting_copy_of_a_just_used_neighbour_tick_stops_the_leg_naming_the_field(rig):
    assert spin_until(rig.ex, lambda: len(rig.states) == 1)
    for role in ROLES:
        rig.pubs[role].publish(rig.state(role, 0))
    assert spin_until(rig.ex, lambda: len(rig.states) == 2), 'the leg did not compute tick 1'
    # the other graph's R1 of tick 0 arrives after this leg used its own
    rig.pubs['contra'].publish(rig.state('contra', 0, position=-3.0))
    assert spin_until(rig.ex, lambda: rig.node.failure is not None)
    assert ('contra neighbour R1 sent tick 0 twice (conflicting with the first copy in '
            'position_mm)') in rig.node.failure
    assert 'stopped at tick 1' in rig.node.failure
    assert spin_until(rig.ex, lambda: rig.log_lines('conflicting', Log.ERROR), 5.0)
    assert rig.node.rejected == {k: 0 for k in rig.node.rejected}   # not a mere rejection


@pytest.mark.parametrize('mode', ['lockstep', 'realtime'])
def test_a_second_publisher_on_a_neighbour_topic_is_reported_when_it_comes_and_goes(
        context, mode):
    rig = Rig(context, mode)
    try:
        def publishers(n):
            return rig.status(lambda s: values(s).get('caudal_publishers') == str(n))

        assert spin_until(rig.ex, lambda: publishers(1) is not None), 'no status with 1'
        assert publishers(1).level == DiagnosticStatus.OK or mode == 'realtime'
        intruder = rig.peer.create_publisher(LegState, topics.state_topic('L2'), LEG_STATE_QOS)
        assert spin_until(rig.ex, lambda: publishers(2) is not None), 'second one not reported'
        status = publishers(2)
        assert status.level == DiagnosticStatus.WARN
        assert 'more than one publisher on the state topic of L2 (caudal)' in status.message
        assert values(status)['contra_publishers'] == '1'
        assert spin_until(rig.ex, lambda: rig.log_lines('2 publishers on /legs/L2/state'), 5.0)
        line = rig.log_lines('2 publishers on /legs/L2/state')[0]
        assert line.level == Log.WARN and '/isolation_peer' in line.msg
        rig.peer.destroy_publisher(intruder)
        assert spin_until(rig.ex, lambda: rig.log_lines('/legs/L2/state has 1 publisher(s) '
                                                        'again'), 5.0)
        # once when it started, once when it ended (checked every second, logged on change)
        assert len(rig.log_lines('publishers on /legs/L2/state')) == 1
        assert len(rig.log_lines('has 1 publisher(s) again')) == 1
        assert rig.node.failure is None
    finally:
        rig.close()


# --------------------------------------------------------------------- the pre-start check
def test_the_check_finds_legs_recorder_publishers_and_an_earlier_starting_run_only():
    everything = claim_mask(LEGS, True)
    own = (everything, 2_000, 7)
    assert parse_claim(claim_name(*own)) == own
    assert parse_claim('hexapod_claim_x_1_2') is None and parse_claim('leg_L1') is None
    nodes = [('leg_L1', '/'), ('recorder', '/'), ('hexapod_monitor', '/'),
             ('leg_L2', '/robot2'), ('talker', '/')]
    assert conflicts('', own, nodes, {}) == ['/leg_L1', '/recorder']
    # a graph in another namespace, a monitor, other nodes: no conflict
    assert conflicts('/robot1', own, nodes, {}) == []
    # any publisher on a state topic of a leg to be started (not named twice)
    assert conflicts('', own, nodes, {'/legs/L1/state': ['/leg_L1']}) == ['/leg_L1', '/recorder']
    found = conflicts('/robot1', own, [], {'/robot1/legs/R2/state': ['/robot1/forger']})
    assert found == ['publishers on /robot1/legs/R2/state: /robot1/forger']
    # two runs starting at once: only the one that began later refuses
    earlier = claim_name(everything, 1_000, 99)
    later = claim_name(everything, 3_000, 5)
    found = conflicts('', own, [(earlier, '/'), (later, '/')], {})
    assert found == [f'/{earlier} (another hexapod run, pid 99, starting legs L1, L2, L3, '
                     'R1, R2, R3 and the recorder)']
    # a run starting other legs (another host of one robot) does not conflict
    left = claim_mask(['L1', 'L2', 'L3'], False)
    right = (claim_mask(['R1', 'R2', 'R3'], True), 2_000, 7)
    assert conflicts('', right, [(claim_name(left, 1_000, 99), '/'), ('leg_L1', '/')],
                     {}) == []


def test_a_publisher_not_named_yet_is_said_so():
    own = (claim_mask(LEGS, True), 2_000, 7)
    found = conflicts('', own, [], {'/legs/L1/state': [None], '/legs/L2/state': [None, '/x']})
    assert found == ['publishers on /legs/L1/state: 1 node(s) discovery has not named yet',
                     'publishers on /legs/L2/state: /x, 1 node(s) discovery has not named yet']


class _Endpoint:
    def __init__(self, name, namespace):
        self.node_name, self.node_namespace = name, namespace


class _DiscoveringNode:
    """A claim node whose graph shows a leg's publisher unnamed for ``unnamed_looks`` looks.

    rmw lists a participant's endpoints before the message naming its nodes arrives (seen in
    CI: ``_NODE_NAMESPACE_UNKNOWN_/_NODE_NAME_UNKNOWN_`` on every state topic).
    """

    def __init__(self, unnamed_looks):
        self.looks = 0
        self.unnamed_looks = unnamed_looks

    def get_name(self):
        return 'hexapod_claim_self'

    def get_namespace(self):
        return '/'

    def get_node_names_and_namespaces(self):
        self.looks += 1
        return [] if self.looks <= self.unnamed_looks else [('leg_L1', '/')]

    def get_publishers_info_by_topic(self, topic):
        if topic != '/legs/L1/state':
            return []
        if self.looks <= self.unnamed_looks:
            return [_Endpoint('_NODE_NAME_UNKNOWN_', '_NODE_NAMESPACE_UNKNOWN_')]
        return [_Endpoint('leg_L1', '/')]


class _FakeGraph:
    namespace = ''

    def __init__(self, node):
        self.node = node
        self.spins = 0

        class _Context:
            def get_domain_id(self):
                return 55
        self.context = _Context()

    def create_node(self, name):
        return self.node

    def spin_until(self, condition, timeout_s, what='', check=True):
        # one look per spin, as if each spin brought one more discovery message
        self.spins += 1
        return condition()


@pytest.mark.parametrize('unnamed_looks', [1, 5])
def test_the_check_waits_for_the_names_of_the_publishers_it_found(unnamed_looks):
    node = _DiscoveringNode(unnamed_looks)
    with pytest.raises(GraphOccupied) as refused:
        claim_graph(_FakeGraph(node), wait_s=30.0)
    message = str(refused.value)
    assert 'found /leg_L1.' in message, message
    assert 'not named yet' not in message and '_UNKNOWN_' not in message
    assert node.looks > unnamed_looks


# --------------------------------------------------------------------- bags with a tick twice
def write_bag(directory, ticks_per_leg, mode='lockstep'):
    """Write LegStates of ``{leg: [ticks]}`` (positions = tick) with the project's writer."""
    with BagWriter(directory, custom_data={'mode': mode, 'dt_s': '0.005'}) as writer:
        for leg in LEGS:
            writer.add_topic(topics.resolve(topics.state_topic(leg)),
                             'coordinator_msgs/msg/LegState', [default_offer()])
        for leg in LEGS:
            for i, tick in enumerate(ticks_per_leg[leg]):
                msg = LegState(leg=leg, tick=tick, position=float(tick))
                msg.header.stamp.nanosec = 5_000_000 * tick
                writer.write(topics.resolve(topics.state_topic(leg)), serialize_message(msg),
                             10**12 + 1000 * i)
    return directory


def mixed(n):
    """Ticks 0..n-1 of every leg; L2 and R3 hold ticks of a second graph too."""
    ticks = {leg: list(range(n)) for leg in LEGS}
    ticks['L2'] = ticks['L2'] + [3, 4]
    ticks['R3'] = ticks['R3'] + [0]
    return ticks


def test_duplicate_ticks_are_counted_per_leg_in_lockstep_bags_only(tmp_path):
    clean = write_bag(tmp_path / 'clean', {leg: list(range(40)) for leg in LEGS})
    assert duplicate_ticks(clean) == {}
    assert duplicate_ticks(write_bag(tmp_path / 'mixed', mixed(40))) == {
        'L2': (2, 3), 'R3': (1, 0)}
    # a leg without any state: nothing repeated (loading the bag says what is missing)
    assert duplicate_ticks(write_bag(tmp_path / 'none', {**mixed(40), 'R1': []})) == {
        'L2': (2, 3), 'R3': (1, 0)}
    # realtime: a waiting leg repeats its tick, a restarted one starts at 0 again
    assert duplicate_ticks(write_bag(tmp_path / 'rt', mixed(40), 'realtime')) == {}


def test_hexapod_run_exits_5_when_its_lockstep_bag_holds_a_tick_twice(tmp_path, monkeypatch,
                                                                      capsys):
    import leg_controller.app.bringup as bringup
    from leg_controller.cli import main

    bag = write_bag(tmp_path / 'bag', mixed(400))
    result = bringup.RunResult(bag, {leg: 399 for leg in LEGS}, False, bags=[bag])
    monkeypatch.setattr(bringup, 'run_graph', lambda opts: result)
    assert main(['run', '--ticks', '399', '--out', str(bag)]) == 5
    err = capsys.readouterr().err
    assert (f'hexapod run: error: {bag}: the bag holds states of a tick more than once: L2 2 '
            '(first tick 3), R3 1 (first tick 0)') in err
    assert 'another graph on the same ROS domain and namespace' in err
    clean = write_bag(tmp_path / 'clean', {leg: list(range(400)) for leg in LEGS})
    result = bringup.RunResult(clean, {leg: 399 for leg in LEGS}, False, bags=[clean])
    assert main(['run', '--ticks', '399', '--out', str(clean)]) == 0
    assert 'more than once' not in capsys.readouterr().err


def test_hexapod_analyze_reports_duplicate_ticks_with_exit_2_and_in_its_json(tmp_path, capsys):
    from leg_controller.cli import main

    bag = write_bag(tmp_path / 'bag', mixed(400))
    assert main(['analyze', str(bag), '--json', str(tmp_path / 'mixed.json')]) == 2
    assert 'the bag holds states of a tick more than once: L2 2' in capsys.readouterr().err
    doc = json.loads((tmp_path / 'mixed.json').read_text())
    assert doc['duplicate_ticks'] == {'L2': [2, 3], 'R3': [1, 0]}
    assert 'another graph' in doc['error'] and doc['source'] == str(bag)
    clean = write_bag(tmp_path / 'clean', {leg: list(range(400)) for leg in LEGS})
    assert main(['analyze', str(clean), '--json', str(tmp_path / 'clean.json')]) == 0
    doc = json.loads((tmp_path / 'clean.json').read_text())
    assert doc['duplicate_ticks'] == {} and 'steps' in doc
