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
signal and checks the exit code, metadata.yaml and what ``rosbags`` reads back.
"""

import contextlib
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import qos_profile_sensor_data
from rosbags.highlevel import AnyReader
from std_msgs.msg import String
import yaml

from coordinator_msgs.msg import LegState
from leg_controller.nodes.recorder import glob_to_regex, parse_custom_data
from leg_controller.qos import DIAGNOSTICS_QOS, LEG_STATE_QOS
from leg_controller.topics import DIAGNOSTICS, state_topic

K = 250
DEADLINE_S = 30.0


def domain_id() -> int:
    # conftest.py gives every pytest run a domain of its own.
    return int(os.environ['ROS_DOMAIN_ID'])


def start_recorder(bag_dir: Path, domain: int, extra=()) -> subprocess.Popen:
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    cmd = [sys.executable, '-m', 'leg_controller.nodes.recorder', '--ros-args',
           '-p', f'output:={bag_dir}', '-p', 'custom_data:=[mode=lockstep,dt_s=0.005]',
           '-p', 'chunk_duration_s:=0.2', *extra]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)


def spin_until(executor, condition, what: str, proc: subprocess.Popen) -> None:
    deadline = time.monotonic() + DEADLINE_S
    while not condition():
        if proc.poll() is not None:
            out = proc.stdout.read().decode(errors='replace')
            pytest.fail(f'recorder exited ({proc.returncode}) while waiting for {what}:\n{out}')
        if time.monotonic() > deadline:
            pytest.fail(f'timed out after {DEADLINE_S} s waiting for {what}')
        executor.spin_once(timeout_sec=0.05)


@contextlib.contextmanager
def recorder_and_publisher(bag_dir: Path, extra=()):
    """Yield (recorder process, executor, publisher node); stop and clean up both after."""
    domain = domain_id()
    proc = start_recorder(bag_dir, domain, extra)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    executor = SingleThreadedExecutor(context=context)
    node = rclpy.create_node('recorder_test_publisher', context=context)
    executor.add_node(node)
    try:
        yield proc, executor, node
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        node.destroy_node()
        executor.shutdown()
        rclpy.try_shutdown(context=context)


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

    with recorder_and_publisher(bag_dir) as (proc, executor, node):
        node.create_subscription(DiagnosticArray, DIAGNOSTICS, on_status, DIAGNOSTICS_QOS)
        state_pub = node.create_publisher(LegState, state_topic('L1'), LEG_STATE_QOS)
        diag_pub = node.create_publisher(DiagnosticArray, DIAGNOSTICS, DIAGNOSTICS_QOS)
        # a best-effort publisher on a nested topic: matched by 'hexapod/**', and recorded
        # because the recorder adapts its request to the offer
        sensor_pub = node.create_publisher(String, 'hexapod/sensors/contact',
                                           qos_profile_sensor_data)
        spin_until(executor, lambda: state_pub.get_subscription_count() > 0 and
                   diag_pub.get_subscription_count() > 1 and
                   sensor_pub.get_subscription_count() > 0, 'the recorder to subscribe', proc)
        for i in range(5):
            sensor_pub.publish(String(data=f'contact {i}'))
        for tick in range(K):
            msg = LegState(leg='L1', tick=tick, position=0.25 * tick, phase=tick % 2)
            msg.header.stamp.nanosec = tick * 5_000_000 % 1_000_000_000
            msg.header.stamp.sec = tick * 5_000_000 // 1_000_000_000
            state_pub.publish(msg)
        # another node's status is recorded; the recorder's own statuses are not
        diag_pub.publish(DiagnosticArray(status=[DiagnosticStatus(name='leg_L1')]))
        spin_until(executor, lambda: reported.get('/legs/L1/state') == str(K) and
                   reported.get('/diagnostics') == '1' and
                   reported.get('/hexapod/sensors/contact') == '5',
                   f'the recorder to report {K}', proc)
        assert reported['bag'] == str(bag_dir)
        assert reported['errors'] == '0'
        proc.send_signal(stop_signal)
        assert proc.wait(timeout=DEADLINE_S) == 0, proc.stdout.read().decode(errors='replace')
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
    with recorder_and_publisher(bag_dir, ['-p', 'poll_period_s:=30.0']) as (
            proc, executor, node):
        state_pub = node.create_publisher(LegState, state_topic('L2'), LEG_STATE_QOS)
        spin_until(executor, lambda: state_pub.get_subscription_count() > 0,
                   'the recorder to subscribe', proc)
        for tick in range(K):
            state_pub.publish(LegState(leg='L2', tick=tick))
        assert state_pub.wait_for_all_acked(rclpy.duration.Duration(seconds=DEADLINE_S))
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=DEADLINE_S) == 0, proc.stdout.read().decode(errors='replace')
    assert bag_counts(bag_dir)[1]['/legs/L2/state'] == K


def test_recorder_exits_with_a_message_for_a_used_output(tmp_path):
    bag_dir = tmp_path / 'used'
    bag_dir.mkdir()
    (bag_dir / 'something').write_text('x')
    proc = start_recorder(bag_dir, domain_id())
    out, _ = proc.communicate(timeout=DEADLINE_S)
    assert proc.returncode == 2
    assert 'is not empty' in out.decode()
    assert 'Traceback' not in out.decode()


def test_topic_globs_and_custom_data():
    state = glob_to_regex('/legs/*/state')
    assert state.match('/legs/L1/state')
    assert not state.match('/legs/L1/x/state')
    assert glob_to_regex('/hexapod/**').match('/hexapod/joints/cmd')
    assert parse_custom_data(['mode=lockstep', 'params=a=1']) == {'mode': 'lockstep',
                                                                  'params': 'a=1'}
    with pytest.raises(ValueError, match='nokey'):
        parse_custom_data(['nokey'])
