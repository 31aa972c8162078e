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

"""The pure rules of a graph over several hosts (leg_controller/runtime/multihost.py), options.

The graph itself over three network namespaces is test_graph_multihost.py.
"""

import subprocess
import sys

import pytest

from leg_controller.app.bringup import check_hosts, leg_parameters
from leg_controller.app.options import RunError, RunOptions
from leg_controller.nodes.transport import profile_path, transport_environment
from leg_controller.runtime.multihost import (
    discovery_environment, lockstep_waiting_message, monitor_name, parse_discovery, parse_legs,
    start_subscribers, waiting_description, watched_legs)

pytestmark = pytest.mark.unit


def test_parse_legs_orders_and_checks_names():
    assert parse_legs('r3, l1,R1') == ('L1', 'R1', 'R3')
    with pytest.raises(ValueError, match='unknown leg.*X1.*allowed: L1 L2 L3 R1 R2 R3'):
        parse_legs('L1,X1')
    with pytest.raises(ValueError, match='named twice: L2'):
        parse_legs('L2,L2')
    with pytest.raises(ValueError, match='expected leg names'):
        parse_legs(' , ')


def test_each_host_of_a_graph_names_its_monitor_apart():
    from leg_controller.model.topology import LEGS
    assert monitor_name(LEGS, True) == 'hexapod_monitor'  # one host: the usual name
    names = {monitor_name(['L1', 'L2', 'L3'], False), monitor_name(['R3', 'R1', 'R2'], True),
             monitor_name([], True), monitor_name(LEGS, False)}
    assert names == {'hexapod_monitor_L1_L2_L3', 'hexapod_monitor_R1_R2_R3_recorder',
                     'hexapod_monitor_recorder', 'hexapod_monitor_L1_L2_L3_R1_R2_R3'}


def test_discovery_settings_become_ros_variables():
    assert parse_discovery('subnet') == ('subnet', ())
    assert parse_discovery('LOCALHOST') == ('localhost', ())
    assert parse_discovery('peers=10.0.0.2;robot-b.local,10.0.0.3') == (
        'peers', ('10.0.0.2', 'robot-b.local', '10.0.0.3'))
    # the ROS 2 documented meaning: this host automatically, the peers by unicast
    assert discovery_environment('peers', ('10.0.0.2', 'b')) == {
        'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST', 'ROS_STATIC_PEERS': '10.0.0.2;b'}
    # an explicit localhost or subnet drops peers the caller's environment may name
    assert discovery_environment('subnet') == {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET',
                                               'ROS_STATIC_PEERS': None}
    assert discovery_environment('localhost')['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    for bad, words in (('wan', 'allowed: localhost, subnet, peers='), ('peers=', 'names no host'),
                       ('peers=a b', 'not a host name'), ('subnet=x', 'allowed')):
        with pytest.raises(ValueError, match=words):
            parse_discovery(bad)


def test_leg_waits_for_the_recorder_where_it_runs():
    # own recorder (the monitor reads its status), own monitor, or own monitor + the
    # recording host's recorder (that host's monitor reads its status)
    assert start_subscribers(True, False) == 1
    assert start_subscribers(False, False) == 1
    assert start_subscribers(False, True) == 2
    with pytest.raises(ValueError, match='one recorder'):
        start_subscribers(True, True)
    assert watched_legs(('L1',), record_here=True) == ('L1', 'L2', 'L3', 'R1', 'R2', 'R3')
    assert watched_legs(('L1', 'L2'), record_here=False) == ('L1', 'L2')
    params = leg_parameters('R2', RunOptions(legs=('R2',), record=False, remote_recorder=True))
    assert params['start_subscribers'] == 2


@pytest.mark.parametrize('opts, words', [
    (RunOptions(legs=('L1', 'Q9')), 'each one of L1 L2 L3 R1 R2 R3'),
    (RunOptions(legs=(), record=False), 'nothing to run'),
    (RunOptions(remote_recorder=True), 'must not'),
    (RunOptions(legs=(), single_process=True), '--single-process'),
])
def test_bad_host_plans_are_refused(opts, words):
    with pytest.raises(RunError, match=words):
        check_hosts(opts)


def test_waiting_messages_name_topics_and_counts():
    before = lockstep_waiting_message(
        False, 0, [('L2', '/legs/L2/state', 1, False), ('R1', '/legs/R1/state', 0, False)],
        [('/legs/L1/state', 2, 5, 'neighbours, monitor(s), recorder'),
         ('/legs/R1/state', 4, 4, 'neighbours, monitor(s), recorder')])
    assert 'no publisher on /legs/R1/state (0 publishers matched)' in before
    assert '/legs/L2/state' not in before  # matched: not waited for
    assert '/legs/L1/state has 2 of 5 subscribers' in before
    assert '/legs/R1/state has' not in before  # has all it waits for
    during = lockstep_waiting_message(
        True, 57, [('L2', '/legs/L2/state', 1, True), ('R1', '/legs/R1/state', 1, False)], [])
    assert during.startswith('at tick 57, waiting for the tick-57 state of R1 on '
                             '/legs/R1/state (1 publisher matched)')
    assert lockstep_waiting_message(True, 3, [('L2', '/legs/L2/state', 1, True)], []) == ''
    host = waiting_description(('L1', 'L2', 'L3'), [], {'L1': 1, 'L2': 1, 'L3': 1, 'R1': 0},
                               0, 'LOCALHOST', '', '7')
    assert 'legs here (L1 L2 L3) wait to start' in host
    assert 'not discovered on any host: R1 R2 R3' in host
    assert 'no recorder subscribed yet' in host and 'domain 7, discovery LOCALHOST' in host


def test_leg_transport_with_static_peers_listens_beyond_loopback(tmp_path):
    base = str(tmp_path / 'localhost.xml')
    env = transport_environment('udp', {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
                                        'ROS_STATIC_PEERS': '10.0.0.2'}, base)
    peers = env['FASTRTPS_DEFAULT_PROFILES_FILE']
    assert peers == profile_path(str(tmp_path), 'udp_peers') != base
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SUBNET'
    assert transport_environment('udp', {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'},
                                 base)['FASTRTPS_DEFAULT_PROFILES_FILE'] == base


@pytest.mark.parametrize('args, words', [
    (['--legs', 'L1,X1'], ['--legs', 'unknown leg(s) X1', 'L1 L2 L3 R1 R2 R3']),
    (['--discovery', 'wan'], ['--discovery', 'allowed: localhost, subnet, peers=HOST;HOST']),
    (['--only-recorder', '--legs', 'L1'], ['--only-recorder starts no legs']),
    (['--remote-recorder', '--only-recorder'], ['drop --no-recorder/--remote-recorder']),
])
@pytest.mark.graph
def test_run_rejects_bad_host_options(tmp_path, args, words):
    proc = subprocess.run([sys.executable, '-m', 'leg_controller.cli', 'run', *args,
                           '--ticks', '5', '--out', str(tmp_path / 'b')], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert 'Traceback' not in proc.stderr
    for w in words:
        assert w in proc.stderr
    assert not (tmp_path / 'b').exists()


def test_no_record_is_an_alias_of_no_recorder():
    import argparse

    from leg_controller.cli import run as run_cli
    parser = argparse.ArgumentParser()
    run_cli.register(parser.add_subparsers())
    for flag in ('--no-recorder', '--no-record'):
        assert parser.parse_args(['run', flag]).no_record is True
    assert parser.parse_args(['run']).no_record is False
    args = parser.parse_args(['run', '--legs', 'R1,L1', '--discovery', 'peers=h1;h2'])
    assert args.legs == ('L1', 'R1') and args.discovery == ('peers', ('h1', 'h2'))


@pytest.mark.node
@pytest.mark.timeout(120)
def test_started_lockstep_leg_logs_the_neighbour_it_waits_for(context, capfd, monkeypatch):
    """L1 starts, gets L2's tick 0 but never R1's: its wait-log timer names R1 and its topic.

    The timer's period is shortened from 5 s to 0.5 s (read when the node is made): what is
    logged does not depend on it.
    """
    import rclpy

    from coordinator_msgs.msg import LegState
    from leg_controller.model import Params
    from leg_controller.model.controller import LegController
    from leg_controller.nodes.conversions import snapshot_to_msg, stamp_from_ns
    from leg_controller.nodes import leg_node
    from leg_controller.nodes.leg_node import LegControllerNode
    from leg_controller.nodes.main import spin_until
    from leg_controller.nodes.qos import LEG_STATE_QOS
    from leg_controller.topics import state_topic
    from rclpy.executors import SingleThreadedExecutor

    monkeypatch.setattr(leg_node, 'WAIT_LOG_PERIOD_S', 0.5)
    node = LegControllerNode('L1', context=context)
    peer = rclpy.create_node('fake_neighbours', context=context)
    pubs = {leg: peer.create_publisher(LegState, state_topic(leg), LEG_STATE_QOS)
            for leg in ('L2', 'R1')}
    heard = []  # L1's states; two subscriptions stand for its two neighbours
    subs = [peer.create_subscription(LegState, state_topic('L1'), heard.append, LEG_STATE_QOS)
            for _ in range(2)]
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(peer)
    text = ['']

    def logged(words: str) -> bool:
        text[0] += capfd.readouterr().err
        return words in text[0]

    try:
        # the leg starts (publishes tick 0) once its neighbours' topics are matched
        assert spin_until(ex, lambda: len(heard) >= 2, 20.0) and len(subs) == 2
        l2 = LegController('L2', Params(), -1.0, False).state
        pubs['L2'].publish(snapshot_to_msg(l2, stamp_from_ns(0)))
        wanted = ('at tick 0, waiting for the tick-0 state of R1 on /legs/R1/state '
                  '(1 publisher matched)')
        assert spin_until(ex, lambda: logged(wanted), 4 * leg_node.WAIT_LOG_PERIOD_S), \
            text[0][-2000:]
        assert 'L2 on /legs/L2/state' not in text[0]  # its state is in: not waited for
    finally:
        ex.shutdown()
        node.destroy_node()
        peer.destroy_node()


@pytest.mark.node
def test_monitor_counts_only_the_recorders_subscriptions_to_a_leg_state(context):
    """What a host that runs legs but records elsewhere waits for (``waiting_description``).

    The recorder subscribes to the state topics (the shifts are in the states): the node
    named ``recorder`` counts, a neighbour's or another observer's subscription does not.
    """
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from coordinator_msgs.msg import LegState
    from leg_controller.nodes.main import spin_until
    from leg_controller.nodes.monitor import Monitor
    from leg_controller.nodes.qos import LEG_STATE_QOS
    from leg_controller.topics import state_topic

    monitor = Monitor(from_recorder=True, context=context)
    recorder = rclpy.create_node('recorder', context=context)
    other = rclpy.create_node('leg_L2', context=context)
    ex = SingleThreadedExecutor(context=context)
    for n in (monitor, recorder, other):
        ex.add_node(n)
    try:
        other.create_subscription(LegState, state_topic('L1'), lambda m: None, LEG_STATE_QOS)
        assert spin_until(ex, lambda: monitor.count_subscribers('/legs/L1/state') == 1, 10.0)
        assert monitor.recorder_subscriptions('L1') == 0
        recorder.create_subscription(LegState, state_topic('L1'), lambda m: None,
                                     LEG_STATE_QOS)
        assert spin_until(ex, lambda: monitor.recorder_subscriptions('L1') == 1, 10.0)
        assert monitor.recorder_subscriptions('R1') == 0
    finally:
        ex.shutdown()
        for n in (monitor, recorder, other):
            n.destroy_node()
