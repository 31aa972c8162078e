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

"""Hostile input from files and the command line: one clear line, a non-zero exit, no loss.

Params files (not YAML, wrong structure, unknown keys, wrong types, out of range, a section
for another node) through ``Params.from_yaml``, ``hexapod run --params`` and ``leg_node
--params-file``; bag paths that exist, cannot be created, are read-only or on a full disk
(a small tmpfs, mounted by the test where the machine allows it) for the recorder and
``hexapod run --out``; truncated, damaged, foreign and non-MCAP files, empty directories
and missing paths for ``hexapod analyze``, ``plot`` and ``recover``.
"""

import contextlib
import os
from pathlib import Path
import shutil
import subprocess
import sys
import time

import pytest

from leg_controller import cli
from leg_controller.model import ParameterError, Params
from leg_controller.model.topology import LEGS

pytestmark = pytest.mark.unit

RUN = [sys.executable, '-m', 'leg_controller.cli']
LEG_NODE = [sys.executable, '-m', 'leg_controller.nodes.leg_node']
RECORDER = [sys.executable, '-m', 'leg_controller.nodes.recorder']

GOOD = '/**:\n  ros__parameters:\n    m1_shift_mm: 8.0\n'
PARAMS_CASES = {
    # name: (file content or None for no file, from_yaml / hexapod run says, leg_node says)
    'not_yaml': ('{{{ not: yaml: [', 'is not valid YAML', "Couldn't parse params file"),
    'binary': (b'\x00\x01\x02\xff', 'is not valid YAML', "Couldn't parse params file"),
    'list': ('- a\n- b\n', 'must map node names', "Couldn't parse params file"),
    'empty': ('', 'must map node names', 'has no section for /leg_L1'),
    'section_not_mapping': ('/**:\n  ros__parameters: 5\n',
                            'must hold a ros__parameters mapping', None),
    'unknown_key': ('/**:\n  ros__parameters:\n    bogus_key: 1.0\n',
                    "unknown parameter(s) 'bogus_key'", 'unknown parameter(s) bogus_key'),
    'wrong_type': ('/**:\n  ros__parameters:\n    m1_shift_mm: eight\n',
                   "'m1_shift_mm' = 'eight' is invalid", "'m1_shift_mm' has the wrong type"),
    'out_of_range': ('/**:\n  ros__parameters:\n    m1_shift_mm: -5.0\n',
                     'below the allowed range', 'm1_shift_mm out of range'),
    'nan': ('/**:\n  ros__parameters:\n    m1_shift_mm: .nan\n', 'not finite',
            'm1_shift_mm out of range'),
    'short_list': ('/**:\n  ros__parameters:\n    retraction_scale: [1.0, 2.0]\n',
                   'expected 6 values', 'expected 6 values'),
    'wrong_node': ('recorder:\n  ros__parameters:\n    output: x\n', "has no '/**' section",
                   'has no section for /leg_L1'),
    'missing': (None, 'cannot read params file', "Couldn't parse params file"),
}
LEG_SECTION_UNKNOWN = GOOD + 'leg_L1:\n  ros__parameters:\n    initial_position: 1.0\n' \
    '    bogus: 2.0\n'


def params_file(tmp_path, name):
    text = PARAMS_CASES[name][0]
    path = tmp_path / f'{name}.yaml'
    if isinstance(text, bytes):
        path.write_bytes(text)
    elif text is not None:
        path.write_text(text, encoding='utf-8')
    return path


def one_error_line(err, prefix):
    """Return the only line of ``err`` that starts with ``prefix`` (there must be one)."""
    assert 'Traceback' not in err, err
    lines = [line for line in err.splitlines() if line.startswith(prefix)]
    assert len(lines) == 1, err
    return lines[0]


@pytest.mark.parametrize('name', sorted(PARAMS_CASES))
def test_params_from_yaml_names_the_problem(tmp_path, name):
    with pytest.raises(ParameterError) as info:
        Params.from_yaml(params_file(tmp_path, name))
    message = str(info.value)
    assert PARAMS_CASES[name][1] in message
    assert '\n' not in message


@pytest.mark.parametrize('name', sorted(PARAMS_CASES))
def test_hexapod_run_refuses_a_bad_params_file_before_starting(tmp_path, name, capsys):
    out = tmp_path / 'bag'
    code = cli.main(['run', '--params', str(params_file(tmp_path, name)), '--ticks', '10',
                     '--out', str(out), '--no-summary'])
    assert code == 2
    err = capsys.readouterr().err
    assert PARAMS_CASES[name][1] in one_error_line(err, 'hexapod run:')
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()  # nothing started, nothing created


@pytest.mark.parametrize('section, message', [
    ('    initial_position: 1.0\n    bogus: 2.0\n', "unknown parameter(s) 'bogus'"),
    ('    initial_position: abc\n', "'initial_position' = 'abc' is invalid"),
    ('    initial_phase: 3\n', "'initial_phase' = 3 is invalid"),
])
def test_hexapod_run_checks_the_legs_own_sections_before_starting(tmp_path, capsys, section,
                                                                  message):
    path = tmp_path / 'legs.yaml'
    path.write_text(GOOD + 'leg_L1:\n  ros__parameters:\n' + section, encoding='utf-8')
    out = tmp_path / 'bag'
    assert cli.main(['run', '--params', str(path), '--ticks', '10', '--out', str(out)]) == 2
    assert message in one_error_line(capsys.readouterr().err, 'hexapod run:')
    assert not out.exists()


@pytest.mark.graph
@pytest.mark.parametrize('name', sorted(PARAMS_CASES) + ['leg_section_unknown'])
def test_leg_node_exits_1_with_one_line_on_a_bad_params_file(tmp_path, name):
    if name == 'leg_section_unknown':
        path, expected = tmp_path / 'legs.yaml', 'unknown parameter(s) bogus'
        path.write_text(LEG_SECTION_UNKNOWN, encoding='utf-8')
    else:
        path, expected = params_file(tmp_path, name), PARAMS_CASES[name][2]
    proc = subprocess.run(LEG_NODE + ['--ros-args', '-p', 'leg:=L1', '-p', 'max_ticks:=1',
                                      '--params-file', str(path)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1, proc.stderr
    line = one_error_line(proc.stderr, 'leg_node:')
    if expected is not None:
        assert expected in line


@pytest.mark.graph
def test_leg_node_accepts_the_shipped_params_file_and_a_leg_section(
        repo_root, tmp_path, context):
    """The checks above do not refuse what is right: the leg walks (realtime, alone)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from coordinator_msgs.msg import LegState
    from leg_controller.nodes.qos import LEG_STATE_QOS
    path = tmp_path / 'legs.yaml'
    path.write_text((repo_root / 'config' / 'stick_insect.yaml').read_text(encoding='utf-8')
                    + 'leg_L1:\n  ros__parameters:\n    initial_position: 1.0\n',
                    encoding='utf-8')
    node = rclpy.create_node('listener', context=context)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    heard = []
    node.create_subscription(LegState, '/legs/L1/state', heard.append, LEG_STATE_QOS)
    log = open(tmp_path / 'leg.log', 'w+', encoding='utf-8')
    proc = subprocess.Popen(LEG_NODE + ['--ros-args', '-p', 'leg:=L1', '-p', 'mode:=realtime',
                                        '--params-file', str(path)], stderr=log)
    try:
        deadline = time.monotonic() + 60.0
        while len(heard) < 5 and proc.poll() is None and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        assert len(heard) >= 5, f'no states from the leg (exit code {proc.poll()})'
        log.seek(0)
        assert 'start at 1.000 mm' in log.read()  # its own section applied
    finally:
        proc.terminate()
        proc.wait(timeout=30)
        log.close()
        ex.shutdown()
        node.destroy_node()


# ---------------------------------------------------------------- bag paths
@contextlib.contextmanager
def tmpfs(path: Path, size: str, read_only: bool = False):
    """Mount a tmpfs of ``size`` at ``path`` for the block; skip (saying why) if not allowed."""
    path.mkdir(parents=True, exist_ok=True)
    options = f'size={size}' + (',ro' if read_only else '')
    proc = subprocess.run(['mount', '-t', 'tmpfs', '-o', options, 'tmpfs', str(path)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.skip(f'cannot mount a tmpfs here (mount: {proc.stderr.strip()}): needs root '
                    'and mount rights')
    try:
        yield path
    finally:
        subprocess.run(['umount', '-l', str(path)], check=False)


def test_hexapod_run_out_that_exists_or_cannot_be_created(tmp_path, capsys):
    full = tmp_path / 'full'
    full.mkdir()
    (full / 'x').write_text('x', encoding='utf-8')
    a_file = tmp_path / 'a_file'
    a_file.write_text('x', encoding='utf-8')
    for out, message in ((full, 'exists already'), (a_file, 'exists already'),
                         (a_file / 'bag', 'cannot create the bag directory')):
        assert cli.main(['run', '--ticks', '10', '--out', str(out)]) == 2
        assert message in one_error_line(capsys.readouterr().err, 'hexapod run:')
    assert (full / 'x').read_text(encoding='utf-8') == 'x'  # nothing overwritten


@pytest.mark.graph
def test_hexapod_run_and_recorder_refuse_a_read_only_place(tmp_path, capsys):
    ro = tmp_path / 'ro'
    if os.geteuid() != 0:  # a read-only directory stops anyone but root
        ro.mkdir()
        ro.chmod(0o555)
        place = contextlib.nullcontext(ro)
    else:
        place = tmpfs(ro, '1m', read_only=True)
    with place:
        assert cli.main(['run', '--ticks', '10', '--out', str(ro / 'bag')]) == 2
        line = one_error_line(capsys.readouterr().err, 'hexapod run:')
        assert 'cannot create the bag directory' in line
        proc = subprocess.run(RECORDER + ['--ros-args', '-p', f'output:={ro / "bag"}'],
                              capture_output=True, text=True, timeout=60)
        assert proc.returncode == 2
        assert 'cannot create the bag' in one_error_line(proc.stderr, 'recorder:')


@pytest.mark.graph
def test_recorder_refuses_a_bag_directory_that_is_not_empty(tmp_path):
    out = tmp_path / 'bag'
    out.mkdir()
    (out / 'keep.txt').write_text('mine', encoding='utf-8')
    proc = subprocess.run(RECORDER + ['--ros-args', '-p', f'output:={out}'],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert 'exists and is not empty' in one_error_line(proc.stderr, 'recorder:')
    assert sorted(p.name for p in out.iterdir()) == ['keep.txt']


def read_with_rosbags(bag):
    """Return {topic: [decoded message, ...]} in log-time order, read by ``rosbags``."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import get_types_from_msg, get_typestore, Stores

    store = get_typestore(Stores.ROS2_JAZZY)
    with Reader(bag) as reader:
        for c in reader.connections:
            if c.msgtype not in store.fielddefs:
                store.register(get_types_from_msg(c.msgdef.data, c.msgtype))
        out = {}
        for c, _t, raw in reader.messages():
            out.setdefault(c.topic, []).append(store.deserialize_cdr(raw, c.msgtype))
        return out, reader.message_count


def test_writer_on_a_full_disk_keeps_its_complete_chunks_readable(tmp_path):
    """Two topics, log times not in file order: readers need the summary it writes."""
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String

    from leg_controller.bag.qos_yaml import default_offer
    from leg_controller.bag.writer import BagWriter
    with tmpfs(tmp_path / 'small', '600k') as small:
        writer = BagWriter(small / 'bag', chunk_duration_s=0.01)
        for topic in ('/a', '/b'):
            writer.add_topic(topic, 'std_msgs/msg/String', [default_offer()])
        written = 0
        with pytest.raises(OSError) as info:
            for i in range(100_000):
                log_ns = (i + (5 if i % 2 else 0)) * 1_000_000  # odd ones 5 ms late
                writer.write('/a' if i % 3 else '/b',
                             serialize_message(String(data=f'{i:08d} ' + os.urandom(400).hex())),
                             log_ns)
                written += 1
        assert info.value.errno == 28  # ENOSPC
        kept = writer.close_after_error()
        assert 0 < kept <= written and writer.closed
        topics, count = read_with_rosbags(small / 'bag')
        numbers = sorted(int(m.data.split()[0]) for msgs in topics.values() for m in msgs)
        assert count == kept and numbers == list(range(kept))
        from leg_controller.bag.reader import read_bag
        assert read_bag(small / 'bag').message_count == kept


@pytest.mark.graph
def test_recorder_on_a_full_disk_closes_the_bag_with_what_it_has(context, tmp_path):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from std_msgs.msg import String

    from leg_controller.nodes.qos import RECORDER_QOS
    with tmpfs(tmp_path / 'small', '1m') as small:
        out = small / 'bag'
        proc = subprocess.Popen(RECORDER + ['--ros-args', '-p', f'output:={out}', '-p',
                                            'topics:=[/fill]', '-p', 'chunk_duration_s:=0.05'],
                                stderr=subprocess.PIPE, text=True)
        node = rclpy.create_node('filler', context=context)
        ex = SingleThreadedExecutor(context=context)
        ex.add_node(node)
        pub = node.create_publisher(String, '/fill', RECORDER_QOS)
        sent = 0
        try:
            deadline = time.monotonic() + 60.0
            while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
                ex.spin_once(timeout_sec=0.05)
            assert pub.get_subscription_count() > 0, 'the recorder did not subscribe'
            while proc.poll() is None and time.monotonic() < deadline:
                for _ in range(20):  # 20 messages of 2 kB per 10 ms: the disk fills in ~1 s
                    pub.publish(String(data=f'{sent:08d} ' + os.urandom(1000).hex()))
                    sent += 1
                ex.spin_once(timeout_sec=0.01)
            code = proc.wait(timeout=30)
            err = proc.stderr.read()
        finally:
            if proc.poll() is None:
                proc.kill()
            ex.shutdown()
            node.destroy_node()
        assert code == 1, err
        line = one_error_line(err, 'recorder:')
        assert 'No space left on device' in line and 'closed it with the' in line
        kept = int(line.split('closed it with the ')[1].split()[0])
        assert 0 < kept < sent
        topics, count = read_with_rosbags(out)
        numbers = [int(m.data.split()[0]) for m in topics['/fill']]
        assert count == kept and numbers == list(range(kept))  # the first `kept`, none lost
        assert sorted(p.name for p in out.iterdir()) == ['bag_0.mcap', 'metadata.yaml']
        shutil.copytree(out, tmp_path / 'copy')  # this package's reader reads it too
        from leg_controller.bag.reader import read_bag
        assert read_bag(tmp_path / 'copy').counts == {'/fill': kept}


@pytest.mark.graph
def test_hexapod_run_on_a_full_disk_stops_and_keeps_the_walk_so_far(tmp_path):
    with tmpfs(tmp_path / 'small', '600k') as small:
        out = small / 'bag'
        proc = subprocess.run(RUN + ['run', '--ticks', '20000', '--out', str(out),
                                     '--no-summary'],
                              capture_output=True, text=True, timeout=300)
        assert proc.returncode == 2, proc.stderr
        assert 'No space left on device' in one_error_line(proc.stderr, 'recorder:')
        assert 'recorder exited early with exit code 1' in one_error_line(
            proc.stderr, 'hexapod run:')
        topics, _count = read_with_rosbags(out)
        for leg in LEGS:
            ticks = sorted(m.tick for m in topics[f'/legs/{leg}/state'])
            assert ticks and ticks == list(range(len(ticks))), leg  # a prefix, no holes
        assert len(ticks) < 20000


# -------------------------------------------------------------- bad bags
@pytest.fixture
def good_bag(tmp_path):
    import coordinator_msgs.msg  # noqa: F401  (built by the bootstrap: a failure is a bug)
    from bag_rig import write_trajectory_bag  # the bag writer of the CLI tests

    from leg_controller.analysis import summary
    traj = summary.simulate_run(Params(), steps=600, seed=3)
    bag = tmp_path / 'good'
    write_trajectory_bag(bag, traj, 0.5)  # chunks of 1 s of log time: 3 full, 1 partial
    return bag


def copy_cut(bag, dest, keep_bytes):
    shutil.copytree(bag, dest)
    mcap = next(dest.glob('*.mcap'))
    data = mcap.read_bytes()
    mcap.write_bytes(data[:keep_bytes] if keep_bytes >= 0 else data[:len(data) + keep_bytes])
    return dest, mcap


COMPLETE = object()


def analyze_plot_recover(capsys, source, tmp_path):
    """Return {command: (exit code, stderr)} of analyze, plot and recover on ``source``."""
    result = {}
    for argv in (['analyze', str(source)], ['plot', str(source), '-o',
                                            str(tmp_path / 'p.png')],
                 ['recover', str(source)]):
        code = cli.main(argv)
        captured = capsys.readouterr()
        if argv[0] == 'recover' and code == 0:
            assert 'complete already' in captured.out
        result[argv[0]] = (code, captured.err)
    return result


def test_bad_bag_inputs_give_one_line_and_a_non_zero_exit(good_bag, tmp_path, capsys):
    not_mcap = tmp_path / 'not_mcap.mcap'
    not_mcap.write_text('this is not an MCAP file', encoding='utf-8')
    empty = tmp_path / 'empty'
    empty.mkdir()
    foreign = tmp_path / 'foreign'
    foreign.mkdir()
    write_foreign_mcap(foreign / 'foreign_0.mcap')
    damaged_dir = tmp_path / 'damaged'
    shutil.copytree(good_bag, damaged_dir)
    damaged = next(damaged_dir.glob('*.mcap'))
    from mcap.reader import make_reader
    with open(damaged, 'rb') as stream:
        chunk = make_reader(stream).get_summary().chunk_indexes[0]
    data = bytearray(damaged.read_bytes())
    middle = chunk.chunk_start_offset + chunk.chunk_length // 2  # in the compressed data
    data[middle:middle + 64] = b'\xff' * 64
    damaged.write_bytes(bytes(data))
    cases = [  # source, what analyze and plot say, what recover says
        (not_mcap, 'not an MCAP file', 'not an MCAP file'),
        (empty, 'not a bag directory', 'not a bag directory'),
        (tmp_path / 'missing', 'does not exist', 'no such bag'),
        (foreign, 'no state topic for legs', COMPLETE),
        (foreign / 'foreign_0.mcap', 'no state topic for legs', COMPLETE),
        # recover only mends a file that lacks its end; it does not check chunk contents
        (damaged_dir, 'the file is damaged', COMPLETE),
    ]
    for source, message, recover_message in cases:
        result = analyze_plot_recover(capsys, source, tmp_path)
        for command in ('analyze', 'plot'):
            code, err = result[command]
            assert code == 2, (source, command, err)
            assert message in one_error_line(err, f'hexapod {command}:'), (source, err)
        code, err = result['recover']
        if recover_message is COMPLETE:  # a complete file: nothing to recover, said so
            assert code == 0 and 'Traceback' not in err
        else:
            assert code == 1 and recover_message in one_error_line(err, 'hexapod recover:')


def write_foreign_mcap(path):
    """Write a complete MCAP file of another kind (JSON messages, no ROS 2 profile)."""
    from mcap.writer import Writer
    with open(path, 'wb') as stream:
        writer = Writer(stream)
        writer.start(profile='', library='a foreign tool')
        schema = writer.register_schema(name='Foo', encoding='jsonschema', data=b'{}')
        channel = writer.register_channel(topic='/foo', message_encoding='json',
                                          schema_id=schema)
        for i in range(10):
            writer.add_message(channel, log_time=i, data=b'{"a": %d}' % i, publish_time=i)
        writer.finish()


@pytest.mark.parametrize('give', ['directory', 'file'])
def test_truncated_bag_is_refused_then_recovered_without_losing_complete_chunks(
        good_bag, tmp_path, capsys, give):
    from leg_controller.bag.reader import leg_states_from_bag
    from leg_controller.bag.repair import read_complete_records
    original = leg_states_from_bag(good_bag)
    bag, mcap = copy_cut(good_bag, tmp_path / 'cut', -5000)  # footer, summary, last chunk
    source = bag if give == 'directory' else mcap
    _s, _c, complete, _reason = read_complete_records(mcap)
    for command, argv in (('analyze', ['analyze', str(source)]),
                          ('plot', ['plot', str(source), '-o', str(tmp_path / 'p.png')])):
        assert cli.main(argv) == 2
        line = one_error_line(capsys.readouterr().err, f'hexapod {command}:')
        assert 'truncated' in line and 'hexapod recover' in line
    assert cli.main(['recover', str(source)]) == 0
    assert 'recovered' in capsys.readouterr().out
    recovered = leg_states_from_bag(bag)
    n = {leg: recovered[leg]['tick'].size for leg in LEGS}
    # Every message of the complete chunks is kept, and equals the original.
    assert sum(n.values()) == len(complete) > 0
    for leg in LEGS:
        assert list(recovered[leg]['tick']) == list(range(n[leg]))
        assert list(recovered[leg]['position']) == list(original[leg]['position'][:n[leg]])
    assert cli.main(['analyze', str(bag)]) == 0
    capsys.readouterr()


def test_a_bag_cut_before_its_first_chunk_or_without_states_is_refused(
        good_bag, tmp_path, capsys):
    from leg_controller.bag.qos_yaml import default_offer
    from leg_controller.bag.writer import BagWriter
    cut, _mcap = copy_cut(good_bag, tmp_path / 'cut', 3000)
    assert cli.main(['recover', str(cut)]) == 0
    capsys.readouterr()
    no_states = tmp_path / 'no_states'  # the leg topics are there, their messages are not
    with BagWriter(no_states) as writer:
        for leg in LEGS:
            writer.add_topic(f'/legs/{leg}/state', 'coordinator_msgs/msg/LegState',
                             [default_offer()])
    for bag, message in ((cut, 'no state topic for legs'),
                         (no_states, 'no states of leg(s) L1, L2')):
        for argv in (['analyze', str(bag)],
                     ['plot', str(bag), '-o', str(tmp_path / 'p.png')]):
            assert cli.main(argv) == 2
            assert message in one_error_line(capsys.readouterr().err, f'hexapod {argv[0]}:')
