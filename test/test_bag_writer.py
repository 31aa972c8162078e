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

"""BagWriter: bags that the independent ``rosbags`` reader and our reader read back exactly.

Also: QoS in metadata.yaml and in the MCAP channel agree, chunks respect their duration,
and a writer killed with SIGKILL leaves every closed chunk readable (and recoverable).
"""

import os
from pathlib import Path
import signal
import subprocess
import sys
import textwrap
import time

from mcap.reader import make_reader, NonSeekingReader
import numpy as np
import pytest
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader
from rosbags.typesys import get_types_from_msg, get_typestore, Stores
from std_msgs.msg import String
import yaml

from coordinator_msgs.msg import LegState
from leg_controller.bag import msgdefs, qos_yaml
from leg_controller.bag.qos_yaml import default_offer, dump_qos_string, parse_qos_string
from leg_controller.bag.reader import read_bag
from leg_controller.bag.repair import recover
from leg_controller.bag.writer import BagWriter
from leg_controller.model.topology import LEGS

pytestmark = pytest.mark.unit

DT_NS = 5_000_000
T0_NS = 1_700_000_000_000_000_000


def make_state(leg: str, tick: int, rng: np.random.Generator) -> LegState:
    msg = LegState()
    stamp = tick * DT_NS
    msg.header.stamp.sec = stamp // 1_000_000_000
    msg.header.stamp.nanosec = stamp % 1_000_000_000
    msg.header.frame_id = f'leg_{leg}'
    msg.leg = leg
    msg.tick = tick
    msg.phase = int(rng.integers(0, 2))
    for name in ('position', 'velocity', 'retraction_velocity', 'protraction_velocity',
                 'retracted_distance', 'pep_threshold', 'aep_threshold'):
        setattr(msg, name, float(rng.normal(0.0, 10.0)))
    return msg


FIELDS = ('leg', 'tick', 'phase', 'position', 'velocity', 'retraction_velocity',
          'protraction_velocity', 'retracted_distance', 'pep_threshold', 'aep_threshold')


def write_leg_bag(directory: Path, ticks: int, custom=None):
    rng = np.random.default_rng(7)
    sent = {leg: [] for leg in LEGS}
    with BagWriter(directory, custom_data=custom or {'mode': 'lockstep', 'dt_s': '0.005'}) as w:
        for leg in LEGS:
            w.add_topic(f'/legs/{leg}/state', 'coordinator_msgs/msg/LegState',
                        dump_qos_string([default_offer(depth=1000)]))
        w.add_topic('/chatter', 'std_msgs/msg/String', [default_offer(depth=7)])
        for tick in range(ticks):
            for leg in LEGS:
                msg = make_state(leg, tick, rng)
                sent[leg].append(msg)
                w.write(f'/legs/{leg}/state', serialize_message(msg), T0_NS + tick * DT_NS,
                        T0_NS + tick * DT_NS - 1000)
            if tick % 10 == 0:
                w.write('/chatter', serialize_message(String(data=f'tick {tick}')),
                        T0_NS + tick * DT_NS)
    return sent


def test_rosbags_and_our_reader_read_every_field(tmp_path):
    ticks = 300
    bag_dir = tmp_path / 'run'
    sent = write_leg_bag(bag_dir, ticks, {'mode': 'lockstep', 'dt_s': '0.005',
                                          'params': 'a: 1\nb: "two"\n'})
    assert sorted(p.name for p in bag_dir.iterdir()) == ['metadata.yaml', 'run_0.mcap']
    # rosbags: an independent implementation of the rosbag2 format
    got = {leg: [] for leg in LEGS}
    chatter = []
    with AnyReader([bag_dir]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        for connection, timestamp, raw in reader.messages():
            msg = reader.deserialize(raw, connection.msgtype)
            if connection.topic == '/chatter':
                chatter.append(msg.data)
            else:
                got[msg.leg].append((timestamp, msg))
    assert counts == {**{f'/legs/{leg}/state': ticks for leg in LEGS}, '/chatter': 30}
    assert chatter == [f'tick {t}' for t in range(0, ticks, 10)]
    for leg in LEGS:
        assert len(got[leg]) == ticks
        for tick, (timestamp, msg) in enumerate(got[leg]):
            assert timestamp == T0_NS + tick * DT_NS
            for name in FIELDS:
                assert getattr(msg, name) == getattr(sent[leg][tick], name), (leg, tick, name)
            assert msg.header.frame_id == f'leg_{leg}'
            stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            assert stamp == tick * DT_NS
    # our reader
    bag = read_bag(bag_dir)
    assert bag.counts == counts
    assert bag.custom_data == {'mode': 'lockstep', 'dt_s': '0.005', 'params': 'a: 1\nb: "two"\n'}
    assert bag.topics['/legs/L1/state'] == 'coordinator_msgs/msg/LegState'
    ours = {leg: [] for leg in LEGS}
    for item in bag.messages(topics=[f'/legs/{leg}/state' for leg in LEGS]):
        ours[item.message.leg].append(item)
    for leg in LEGS:
        for tick, item in enumerate(ours[leg]):
            assert item.log_time_ns == T0_NS + tick * DT_NS
            assert item.publish_time_ns == T0_NS + tick * DT_NS - 1000
            for name in FIELDS:
                assert getattr(item.message, name) == getattr(sent[leg][tick], name)


def test_metadata_yaml_is_rosbag2_jazzy_layout(tmp_path):
    bag_dir = tmp_path / 'meta'
    write_leg_bag(bag_dir, 40)
    info = yaml.safe_load((bag_dir / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['version'] == 9
    assert info['storage_identifier'] == 'mcap'
    assert info['ros_distro'] == 'jazzy'
    assert info['relative_file_paths'] == ['meta_0.mcap']
    assert info['compression_format'] == '' and info['compression_mode'] == ''
    assert info['message_count'] == 40 * 6 + 4
    assert info['starting_time']['nanoseconds_since_epoch'] == T0_NS
    assert info['duration']['nanoseconds'] == 39 * DT_NS
    assert info['files'] == [{'path': 'meta_0.mcap',
                              'starting_time': {'nanoseconds_since_epoch': T0_NS},
                              'duration': {'nanoseconds': 39 * DT_NS},
                              'message_count': 40 * 6 + 4}]
    assert info['custom_data'] == {'mode': 'lockstep', 'dt_s': '0.005'}
    topics = {t['topic_metadata']['name']: t for t in info['topics_with_message_count']}
    state = topics['/legs/R2/state']
    assert state['message_count'] == 40
    assert state['topic_metadata']['type'] == 'coordinator_msgs/msg/LegState'
    assert state['topic_metadata']['serialization_format'] == 'cdr'
    assert state['topic_metadata']['type_description_hash'].startswith('RIHS01_')
    assert state['topic_metadata']['type_description_hash'] == \
        msgdefs.type_description_hash('coordinator_msgs/msg/LegState')


def test_offered_qos_is_the_same_in_metadata_and_channel(tmp_path):
    bag_dir = tmp_path / 'qos'
    write_leg_bag(bag_dir, 5)
    info = yaml.safe_load((bag_dir / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    in_metadata = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
                   for t in info['topics_with_message_count']}
    with open(bag_dir / 'qos_0.mcap', 'rb') as stream:
        summary = make_reader(stream).get_summary()
    in_channels = {c.topic: parse_qos_string(c.metadata['offered_qos_profiles'])
                   for c in summary.channels.values()}
    assert in_metadata == in_channels
    assert in_metadata['/chatter'][0]['depth'] == 7
    assert in_metadata['/legs/L1/state'][0]['depth'] == 1000
    assert in_metadata['/legs/L1/state'][0]['deadline'] == {'sec': 9223372036,
                                                            'nsec': 854775807}
    # rosbags compares both sources; equal profiles on both sides give one connection per topic
    with AnyReader([bag_dir]) as reader:
        assert sorted(c.topic for c in reader.connections) == sorted(in_metadata)
        assert sum(1 for _ in reader.messages()) == 5 * 6 + 1


def test_schema_is_full_ros2msg_text_with_dependencies(tmp_path):
    bag_dir = tmp_path / 'schema'
    write_leg_bag(bag_dir, 2)
    with open(bag_dir / 'schema_0.mcap', 'rb') as stream:
        reader = make_reader(stream)
        header = reader.get_header()
        summary = reader.get_summary()
    assert header.profile == 'ros2'
    schemas = {s.name: s for s in summary.schemas.values()}
    state = schemas['coordinator_msgs/msg/LegState']
    assert state.encoding == 'ros2msg'
    text = state.data.decode()
    sep = '=' * 80
    # main text first, then std_msgs/Header, then (inside it) builtin_interfaces/Time
    assert text.startswith((msgdefs.find_msg_file('coordinator_msgs', 'LegState')).read_text())
    parts = text.split('\n' + sep + '\n')
    assert [p.splitlines()[0] for p in parts[1:]] == ['MSG: std_msgs/Header',
                                                      'MSG: builtin_interfaces/Time']
    assert all(c.message_encoding == 'cdr' for c in summary.channels.values())


def test_chunks_hold_at_most_chunk_duration_of_log_time(tmp_path):
    bag_dir = tmp_path / 'chunks'
    with BagWriter(bag_dir, chunk_duration_s=1.0) as writer:
        writer.add_topic('/chatter', 'std_msgs/msg/String', [default_offer()])
        data = serialize_message(String(data='x' * 20))
        for i in range(500):  # 10 ms apart: log times 0 .. 4.99 s
            writer.write('/chatter', data, T0_NS + i * 10_000_000)
    with open(bag_dir / 'chunks_0.mcap', 'rb') as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    # 5 s of log time at 1 s per chunk: 5 chunks, each spanning less than 1 s
    assert len(chunks) == 5
    for chunk in chunks:
        assert chunk.message_end_time - chunk.message_start_time < 1_000_000_000
        assert chunk.compression == 'zstd'


def test_poll_closes_a_quiet_chunk_and_updates_metadata(tmp_path):
    bag_dir = tmp_path / 'poll'
    writer = BagWriter(bag_dir, chunk_duration_s=1.0, custom_data={'mode': 'realtime'})
    try:
        writer.add_topic('/chatter', 'std_msgs/msg/String', [default_offer()])
        early = yaml.safe_load((bag_dir / 'metadata.yaml').read_text())
        assert early['rosbag2_bagfile_information']['custom_data'] == {'mode': 'realtime'}
        writer.write('/chatter', serialize_message(String(data='a')), T0_NS)
        assert not writer.poll(T0_NS + 500_000_000)
        assert writer.poll(T0_NS + 1_000_000_000)
        info = yaml.safe_load((bag_dir / 'metadata.yaml').read_text())
        assert info['rosbag2_bagfile_information']['message_count'] == 1
        assert count_readable(bag_dir / 'poll_0.mcap') == 1
    finally:
        writer.close()
    writer.close()  # idempotent


def test_writer_refuses_bad_arguments(tmp_path):
    with pytest.raises(ValueError, match='chunk_duration_s'):
        BagWriter(tmp_path / 'a', chunk_duration_s=0.0)
    (tmp_path / 'b').mkdir()
    (tmp_path / 'b' / 'x').write_text('x')
    with pytest.raises(ValueError, match='not empty'):
        BagWriter(tmp_path / 'b')
    with BagWriter(tmp_path / 'c') as writer:
        writer.add_topic('/t', 'std_msgs/msg/String', '')
        with pytest.raises(ValueError, match='already recorded as std_msgs/msg/String'):
            writer.add_topic('/t', 'std_msgs/msg/Header', '')
        with pytest.raises(KeyError, match='/u'):
            writer.write('/u', b'', 0)


KILLED_WRITER = textwrap.dedent("""
    import sys
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String
    from leg_controller.bag.qos_yaml import default_offer
    from leg_controller.bag.writer import BagWriter
    writer = BagWriter(sys.argv[1], chunk_duration_s=0.05, custom_data={'mode': 'killed'})
    writer.add_topic('/chatter', 'std_msgs/msg/String', [default_offer()])
    i = 0
    while True:  # 1 ms of log time per message: a chunk every 50 messages
        writer.write('/chatter', serialize_message(String(data=f'm{i}')), i * 1_000_000)
        i += 1
""")


def count_readable(path: Path) -> int:
    count = 0
    try:
        with open(path, 'rb') as stream:
            for _ in NonSeekingReader(stream).iter_messages(log_time_order=False):
                count += 1
    except Exception:  # noqa: B902 - the tail of a file being written is incomplete
        pass
    return count


def test_sigkilled_writer_leaves_closed_chunks_readable(tmp_path):
    bag_dir = tmp_path / 'killed'
    proc = subprocess.Popen([sys.executable, '-c', KILLED_WRITER, str(bag_dir)],
                            env=dict(os.environ))
    try:
        mcap_path = bag_dir / 'killed_0.mcap'
        deadline = time.monotonic() + 30.0
        seen = 0
        while seen < 500:  # at least 10 closed chunks
            assert proc.poll() is None, 'writer process died'
            assert time.monotonic() < deadline, f'only {seen} messages readable after 30 s'
            if mcap_path.exists():
                seen = count_readable(mcap_path)
            try:  # poll interval that also notices at once if the writer dies
                proc.wait(timeout=0.05)
            except subprocess.TimeoutExpired:
                pass
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL
    after = count_readable(mcap_path)
    assert after >= seen
    assert after % 50 == 0  # only whole chunks
    with pytest.raises(ValueError, match='truncated'):
        read_bag(bag_dir)
    report = recover(bag_dir)
    assert not report.was_complete
    assert report.message_count == after
    bag = read_bag(bag_dir)
    assert bag.counts == {'/chatter': after}
    assert bag.custom_data == {'mode': 'killed'}
    with AnyReader([bag_dir]) as reader:
        data = [reader.deserialize(raw, c.msgtype).data for c, _, raw in reader.messages()]
    assert data == [f'm{i}' for i in range(after)]
    assert (bag_dir / 'killed_0.mcap.damaged').exists()
    assert recover(bag_dir).was_complete  # a second recover has nothing to do


def test_message_definition_follows_rosbag2_order():
    # rosbag2: dependencies of each file in sorted order, depth first, each type once.
    text = msgdefs.message_definition('diagnostic_msgs/msg/DiagnosticArray')
    headers = [line for line in text.splitlines() if line.startswith('MSG: ')]
    assert headers == ['MSG: diagnostic_msgs/DiagnosticStatus', 'MSG: diagnostic_msgs/KeyValue',
                       'MSG: std_msgs/Header', 'MSG: builtin_interfaces/Time']
    assert text.count('=' * 80) == 4
    types = msgdefs.field_types(
        'uint8 A=1  # constant\nHeader h\nPoint[] pts\nstring<=5 s\n'
        'geometry_msgs/Vector3[3] v\nint32[<=4] i\n# Foo comment\n', 'pkg')
    assert types == {'std_msgs/Header', 'pkg/Point', 'geometry_msgs/Vector3'}
    with pytest.raises(msgdefs.MessageDefinitionError, match='no_such_pkg/msg/Nope'):
        msgdefs.message_definition('no_such_pkg/msg/Nope')
    with pytest.raises(msgdefs.MessageDefinitionError, match='not of the form'):
        msgdefs.message_definition('bad name')


def test_custom_data_strings_read_back_exactly_with_rosbags(tmp_path):
    # values a hand-made YAML emitter gets wrong: YAML keywords, numbers, quotes, newlines,
    # empty strings, non-ASCII, and a line longer than PyYAML's default folding width
    custom = {'yes': 'no', 'number': '1.5', 'null': '~', 'quotes': 'a "b" \'c\'',
              'params': 'a: 1\nb: "two"\n', 'empty': '', 'unit': 'µm', 'long': 'x ' * 100,
              '# not a comment': ': [not, a, list]'}
    bag_dir = tmp_path / 'custom'
    with BagWriter(bag_dir, custom_data=custom) as writer:
        writer.add_topic('/chatter', 'std_msgs/msg/String', [default_offer()])
        writer.write('/chatter', serialize_message(String(data='a')), T0_NS)
    text = (bag_dir / 'metadata.yaml').read_text(encoding='utf-8')
    info = yaml.safe_load(text)['rosbag2_bagfile_information']
    assert info['custom_data'] == custom
    # no anchors or aliases (PyYAML writes them for a map used twice)
    assert all(getattr(event, 'anchor', None) is None for event in yaml.parse(text))
    with Reader(bag_dir) as reader:
        assert reader.storage.metadata.custom == custom
        assert reader.message_count == 1
        assert reader.ros_distro == 'jazzy'
    # without custom data the key is there and null, as rosbag2 writes it (`~`)
    with BagWriter(tmp_path / 'plain'):
        pass
    info = yaml.safe_load((tmp_path / 'plain' / 'metadata.yaml').read_text())
    assert info['rosbag2_bagfile_information']['custom_data'] is None


def test_qos_of_rclpy_profiles_and_clear_errors_for_bad_ones():
    from rclpy.duration import Duration
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    profile = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL,
                         deadline=Duration(seconds=1, nanoseconds=500_000_000))
    # rosbag2 version-9 names: lower-case policies, {sec, nsec} durations
    expected = {'history': 'keep_last', 'depth': 5, 'reliability': 'best_effort',
                'durability': 'transient_local', 'deadline': {'sec': 1, 'nsec': 500_000_000},
                'lifespan': {'sec': 0, 'nsec': 0}, 'liveliness': 'system_default',
                'liveliness_lease_duration': {'sec': 0, 'nsec': 0},
                'avoid_ros_namespace_conventions': False}
    assert qos_yaml.profile_to_dict(profile) == expected
    assert parse_qos_string(dump_qos_string([profile])) == [expected]
    assert dump_qos_string([]) == ''
    with pytest.raises(ValueError, match='lacks the keys lifespan'):
        qos_yaml.to_qos({k: v for k, v in expected.items() if k != 'lifespan'})
    with pytest.raises(ValueError, match="unknown reliability policy 'relaible'.*best_effort"):
        qos_yaml.to_qos({**expected, 'reliability': 'relaible'})
    with pytest.raises(ValueError, match='durations must be >= 0 ns'):
        qos_yaml.to_qos({**expected, 'deadline': -1})
    with pytest.raises(ValueError, match='offered_qos_profiles is not a list of QoS maps'):
        qos_yaml.offered_profiles('- history: [unclosed')


def test_type_hash_agrees_with_rosbags_hash_of_the_msg_files():
    # rosbags computes RIHS01 from the parsed definitions; ours is rosidl's installed value
    store = get_typestore(Stores.ROS2_JAZZY)
    for base in ('LegState', 'FootContacts'):
        name = f'coordinator_msgs/msg/{base}'
        text = msgdefs.find_msg_file('coordinator_msgs', base).read_text()
        store.register(get_types_from_msg(text, name))
    for name in ('coordinator_msgs/msg/LegState', 'coordinator_msgs/msg/FootContacts',
                 'diagnostic_msgs/msg/DiagnosticArray', 'geometry_msgs/msg/Twist'):
        ours = msgdefs.type_description_hash(name)
        assert ours.startswith('RIHS01_')
        assert ours == store.hash_rihs01(name), name
