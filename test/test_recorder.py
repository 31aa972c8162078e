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

"""The recorder as a real process: it records what is published and closes on SIGINT/SIGTERM.

The test process publishes K LegState messages (after the recorder's subscription has
matched), waits until the recorder's own status on /diagnostics reports K, stops it with a
signal and checks the exit code, metadata.yaml and what ``rosbags`` reads back. The
recorder is started by the bring-up's :class:`~leg_controller.app.bringup.Graph`.
"""

import contextlib
import os
from pathlib import Path
import signal

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import pytest
import rclpy
from rclpy.qos import qos_profile_sensor_data
from rosbags.highlevel import AnyReader
from std_msgs.msg import String
import yaml

from coordinator_msgs.msg import LegState
from leg_controller.app.graph import Graph
from leg_controller.nodes.qos import DIAGNOSTICS_QOS, LEG_STATE_QOS
from leg_controller.nodes.recorder import glob_to_regex, parse_custom_data
from leg_controller.runtime.progress import decode_samples, MAX_CHANGES, STATUS_KEY_PREFIX
from leg_controller.topics import DIAGNOSTICS, state_topic

pytestmark = pytest.mark.graph

K = 250
DEADLINE_S = 30.0


def domain_id() -> int:
    # conftest.py gives every pytest run a domain of its own.
    return int(os.environ['ROS_DOMAIN_ID'])


def start_recorder(graph: Graph, bag_dir: Path, **params) -> None:
    graph.start_node('recorder', 'recorder', {
        'output': str(bag_dir), 'custom_data': ['mode=lockstep', 'dt_s=0.005'],
        'chunk_duration_s': 0.2, **params})


def wait_for(graph: Graph, condition, what: str) -> None:
    """Spin until ``condition``; fail naming ``what`` (a dead recorder fails with its log)."""
    if not graph.spin_until(condition, DEADLINE_S):
        pytest.fail(f'timed out after {DEADLINE_S} s waiting for {what}')


@contextlib.contextmanager
def recorder_and_publisher(bag_dir: Path, **params):
    """Yield (graph, publisher node) with the recorder running; stop and clean up after."""
    with Graph(domain_id=domain_id(), log_dir=bag_dir.parent) as graph:
        start_recorder(graph, bag_dir, **params)
        yield graph, graph.create_node('recorder_test_publisher')


def bag_counts(bag_dir: Path):
    """Return metadata.yaml's bag information and its message count per topic."""
    info = yaml.safe_load((bag_dir / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    return info, {t['topic_metadata']['name']: t['message_count']
                  for t in info['topics_with_message_count']}


@pytest.mark.parametrize('stop_signal', [signal.SIGINT, signal.SIGTERM])
def test_recorder_records_everything_and_closes_on_signal(tmp_path, stop_signal):
    bag_dir = tmp_path / 'rec'
    reported = {}

    def on_status(msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name == 'recorder':
                reported.update({kv.key: kv.value for kv in status.values})

    with recorder_and_publisher(bag_dir) as (graph, node):
        node.create_subscription(DiagnosticArray, DIAGNOSTICS, on_status, DIAGNOSTICS_QOS)
        state_pub = node.create_publisher(LegState, state_topic('L1'), LEG_STATE_QOS)
        diag_pub = node.create_publisher(DiagnosticArray, DIAGNOSTICS, DIAGNOSTICS_QOS)
        # a best-effort publisher on a nested topic: matched by 'hexapod/**', and recorded
        # because the recorder adapts its request to the offer
        sensor_pub = node.create_publisher(String, 'hexapod/sensors/contact',
                                           qos_profile_sensor_data)
        wait_for(graph, lambda: state_pub.get_subscription_count() > 0 and
                 diag_pub.get_subscription_count() > 1 and
                 sensor_pub.get_subscription_count() > 0, 'the recorder to subscribe')
        for i in range(5):
            sensor_pub.publish(String(data=f'contact {i}'))
        for tick in range(K):
            msg = LegState(leg='L1', tick=tick, position=0.25 * tick, phase=tick % 2)
            msg.header.stamp.nanosec = tick * 5_000_000 % 1_000_000_000
            msg.header.stamp.sec = tick * 5_000_000 // 1_000_000_000
            state_pub.publish(msg)
        # another node's status is recorded; the recorder's own statuses are not
        diag_pub.publish(DiagnosticArray(status=[DiagnosticStatus(name='leg_L1')]))
        wait_for(graph, lambda: reported.get('/legs/L1/state') == str(K) and
                 reported.get('/diagnostics') == '1' and
                 reported.get('/hexapod/sensors/contact') == '5', f'the recorder to report {K}')
        assert reported['bag'] == str(bag_dir)
        assert reported['errors'] == '0'
        # the live progress of the LegState topic: its phase changes (here every state),
        # the newest MAX_CHANGES of them, with tick, stamp and phase as published
        assert decode_samples(reported[STATUS_KEY_PREFIX + '/legs/L1/state']) == [
            (t, t * 5_000_000, t % 2) for t in range(K - MAX_CHANGES, K)]
        assert not any(k.startswith(STATUS_KEY_PREFIX) and 'L1/state' not in k
                       for k in reported)  # none for topics of other types
        assert graph.kill('recorder', stop_signal) == 0, graph.tail('recorder')
    info, counts = bag_counts(bag_dir)
    assert counts['/legs/L1/state'] == K
    assert counts['/diagnostics'] == 1
    assert info['custom_data'] == {'mode': 'lockstep', 'dt_s': '0.005'}
    offers = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
              for t in info['topics_with_message_count']}
    assert offers['/legs/L1/state'][0]['reliability'] == 'reliable'
    assert offers['/hexapod/sensors/contact'][0]['reliability'] == 'best_effort'
    assert counts['/hexapod/sensors/contact'] == 5
    ticks = []
    with AnyReader([bag_dir]) as reader:
        for connection, _, raw in reader.messages():
            if connection.topic == '/legs/L1/state':
                msg = reader.deserialize(raw, connection.msgtype)
                ticks.append(msg.tick)
                assert msg.position == 0.25 * msg.tick
    assert sorted(ticks) == list(range(K))


def test_messages_received_but_not_yet_polled_are_recorded_at_the_stop(tmp_path):
    """The recorder takes what arrived since its last poll before it closes the bag.

    It polls only every 30 s here; the publisher waits until the recorder acknowledged every
    message (reliable QoS: it is in the recorder's queue), then stops it at once.
    """
    bag_dir = tmp_path / 'rec'
    with recorder_and_publisher(bag_dir, poll_period_s=30.0) as (graph, node):
        state_pub = node.create_publisher(LegState, state_topic('L2'), LEG_STATE_QOS)
        wait_for(graph, lambda: state_pub.get_subscription_count() > 0,
                 'the recorder to subscribe')
        for tick in range(K):
            state_pub.publish(LegState(leg='L2', tick=tick))
        assert state_pub.wait_for_all_acked(rclpy.duration.Duration(seconds=DEADLINE_S))
        assert graph.kill('recorder', signal.SIGINT) == 0, graph.tail('recorder')
    assert bag_counts(bag_dir)[1]['/legs/L2/state'] == K


def test_recorder_exits_with_a_message_for_a_used_output(tmp_path):
    bag_dir = tmp_path / 'used'
    bag_dir.mkdir()
    (bag_dir / 'something').write_text('x')
    with Graph(domain_id=domain_id(), log_dir=tmp_path) as graph:
        start_recorder(graph, bag_dir)
        assert graph.spin_until(lambda: 'recorder' in graph.exited(), DEADLINE_S, check=False)
        assert graph.exited()['recorder'] == 2
        out = graph.tail('recorder')
    assert 'is not empty' in out
    assert 'Traceback' not in out


def test_topic_globs_and_custom_data():
    state = glob_to_regex('/legs/*/state')
    assert state.match('/legs/L1/state')
    assert not state.match('/legs/L1/x/state')
    assert glob_to_regex('/hexapod/**').match('/hexapod/joints/cmd')
    assert parse_custom_data(['mode=lockstep', 'params=a=1']) == {'mode': 'lockstep',
                                                                  'params': 'a=1'}
    with pytest.raises(ValueError, match='nokey'):
        parse_custom_data(['nokey'])


@pytest.mark.parametrize('frame_id,leg', [('leg_L2', 'L2'), ('', 'R3'), ('x' * 13, 'L1'),
                                          ('ab', ''), ('leg_R1', 'R1' * 5)])
def test_leg_state_progress_reads_what_serialization_wrote(frame_id, leg):
    """The recorder's in-place read of tick, stamp and phase agrees with rclpy's CDR.

    The string lengths vary the offsets and the padding before the tick.
    """
    from rclpy.serialization import serialize_message

    from leg_controller.nodes.conversions import leg_state_progress

    for tick, phase, sec, nanosec in ((0, 0, 0, 0), (2**64 - 1, 1, 2**31 - 1, 999_999_999),
                                      (123_456, 1, 1_700_000_000, 5)):
        msg = LegState(leg=leg, tick=tick, phase=phase, position=-3.5)
        msg.header.frame_id = frame_id
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        data = serialize_message(msg)
        assert leg_state_progress(data) == (tick, sec * 1_000_000_000 + nanosec, phase)
        with pytest.raises(ValueError, match='too short'):
            leg_state_progress(data[:20])
    with pytest.raises(ValueError, match='plain CDR'):
        leg_state_progress(b'\x00\x07' + data[2:])
