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

"""The bag reader: a recorded bag back into the Trajectory, and clear errors for bad bags.

Expected values are the messages the test wrote (tick alignment) or a direct loop over
them (time alignment: the last state stamped at or before each grid time).
"""

from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import serialize_message
from std_msgs.msg import String

from coordinator_msgs.msg import LegState
from leg_controller.bag.qos_yaml import default_offer
from leg_controller.bag.reader import BagError, INFLUENCE_FIELDS, influences_from_bag, read_bag
from leg_controller.bag.reader import trajectory_from_bag
from leg_controller.bag.writer import BagWriter
from leg_controller.model.topology import LEGS
from leg_controller.topics import legacy_influence_topic, resolve, state_topic

pytestmark = pytest.mark.unit

DT_NS = 5_000_000
T0_NS = 1_000_000_000_000


def state(leg, tick, stamp_ns, rng):
    msg = LegState(leg=leg, tick=tick, phase=int(rng.integers(0, 2)),
                   position=float(rng.normal(0, 10)), pep_threshold=float(rng.normal(-10, 1)),
                   aep_threshold=float(rng.normal(10, 1)))
    msg.header.stamp.sec = stamp_ns // 1_000_000_000
    msg.header.stamp.nanosec = stamp_ns % 1_000_000_000
    return msg


def write_states(writer, ticks_per_leg, rng, *, namespace='', stamp=None, skip=(),
                 types=None, influences=False):
    """Add the leg topics of ``namespace`` and write their messages; return what was sent."""
    stamp = stamp or (lambda leg, tick: tick * DT_NS)
    types = types or {}
    sent = {leg: {} for leg in LEGS}
    for leg in LEGS:
        if leg in skip:
            continue
        writer.add_topic(resolve(state_topic(leg), namespace),
                         types.get(leg, 'coordinator_msgs/msg/LegState'), [default_offer()])
    for leg in LEGS:
        if leg in skip:
            continue
        for tick in ticks_per_leg[leg]:
            stamp_ns = stamp(leg, tick)
            if leg in types:
                data = serialize_message(String(data='not a leg state'))
            else:
                msg = state(leg, tick, stamp_ns, rng)
                if influences and tick > 0 and tick not in sent[leg]:  # made by a tick
                    msg.stepped = True
                    msg.m1_caudal_mm = -8.0 * (tick % 2)
                    msg.m2_contra_mm = 0.5 * tick
                    msg.caudal_present = bool(tick % 3)
                    msg.pep_unclamped_mm = -10.0 - 8.0 * (tick % 2) + 0.5 * tick
                sent[leg].setdefault(tick, []).append(msg)
                data = serialize_message(msg)
            writer.write(resolve(state_topic(leg), namespace), data, T0_NS + stamp_ns)
    return sent


def write_bag(directory: Path, ticks_per_leg, *, custom=None, seed=3, namespaces=('',),
              **options):
    """Write LegStates; ticks_per_leg: leg -> list of ticks; stamp(leg, tick) -> ns.

    Return what was sent (leg -> tick -> messages), per namespace if there are several.
    """
    rng = np.random.default_rng(seed)
    with BagWriter(directory, custom_data=custom if custom is not None else {}) as writer:
        sent = {ns: write_states(writer, ticks_per_leg, rng, namespace=ns, **options)
                for ns in namespaces}
    return sent[namespaces[0]] if len(namespaces) == 1 else sent


def all_ticks(n):
    return {leg: list(range(n)) for leg in LEGS}


def assert_trajectory_is(traj, sent, ticks):
    assert traj.position.shape == (ticks, 6)
    for i, leg in enumerate(LEGS):
        for tick in range(ticks):
            msg = sent[leg][tick][0]
            assert traj.position[tick, i] == msg.position
            assert traj.phase[tick, i] == msg.phase
            assert traj.pep_threshold[tick, i] == msg.pep_threshold
            assert traj.aep_threshold[tick, i] == msg.aep_threshold


def test_lockstep_bag_gives_the_recorded_trajectory(tmp_path):
    sent = write_bag(tmp_path / 'b', all_ticks(120), custom={'mode': 'lockstep', 'dt_s': '0.005'})
    traj = trajectory_from_bag(tmp_path / 'b')
    assert traj.dt == 0.005
    assert_trajectory_is(traj, sent, 120)
    assert traj.phase.dtype == np.uint8


@pytest.mark.parametrize('namespace', ['', '/robot1', '/lab/robot_2'])
def test_leg_topics_are_found_in_the_one_namespace_of_the_bag(tmp_path, namespace):
    sent = write_bag(tmp_path / 'b', all_ticks(30), custom={'mode': 'lockstep', 'dt_s': '0.005'},
                     namespaces=(namespace,), influences=True)
    bag = read_bag(tmp_path / 'b')
    assert f'{namespace}/legs/L1/state' in bag.topics
    assert bag.leg_namespaces() == [namespace]
    assert bag.leg_namespace() == namespace
    assert_trajectory_is(trajectory_from_bag(bag), sent, 30)
    inf = influences_from_bag(bag)
    np.testing.assert_array_equal(inf['R3']['m2_contra_mm'], 0.5 * np.arange(1, 30))
    # naming the namespace, with or without the leading '/', reads the same topics
    assert_trajectory_is(trajectory_from_bag(bag, namespace=namespace.lstrip('/')), sent, 30)


@pytest.mark.parametrize('namespaces, listed', [
    (('/robot1', '/robot2'), '/robot1, /robot2'), (('', '/robot1'), '/, /robot1')])
def test_several_namespaces_need_a_choice_and_the_choice_is_read(tmp_path, namespaces, listed):
    sent = write_bag(tmp_path / 'b', all_ticks(20), custom={'mode': 'lockstep', 'dt_s': '0.005'},
                     namespaces=namespaces)
    bag = read_bag(tmp_path / 'b')
    assert bag.leg_namespaces() == list(namespaces)
    with pytest.raises(BagError, match=rf'leg topics in 2 namespaces \({listed}\)'):
        trajectory_from_bag(bag)
    with pytest.raises(BagError, match=listed):
        bag.leg_namespace()
    for namespace in namespaces:
        assert bag.leg_namespace(namespace) == namespace
        assert_trajectory_is(trajectory_from_bag(bag, namespace=namespace), sent[namespace], 20)
    assert bag.leg_namespace('/') == ''  # the root, as ROS writes it
    # the two namespaces hold different messages, so reading the wrong one would show
    first, second = namespaces
    assert sent[first]['L1'][0][0].position != sent[second]['L1'][0][0].position
    with pytest.raises(BagError, match='no state topic for legs L1, L2') as info:
        trajectory_from_bag(bag, namespace='/robot3')
    assert '/robot3/legs/L1/state' in str(info.value)
    assert f'leg topics exist in {listed}' in str(info.value)
    with pytest.raises(BagError, match='namespace .*invalid'):
        trajectory_from_bag(bag, namespace='/1robot')


def test_tick_alignment_without_custom_data_takes_dt_from_stamps(tmp_path):
    write_bag(tmp_path / 'b', all_ticks(50), stamp=lambda leg, tick: tick * 10_000_000)
    traj = trajectory_from_bag(tmp_path / 'b')  # auto: identical tick sets from 0 -> ticks
    assert traj.ticks == 50
    assert traj.dt == pytest.approx(0.01, abs=1e-12)


def test_interrupted_lockstep_run_stops_at_the_last_common_tick(tmp_path):
    ticks = all_ticks(30)
    ticks['R3'] = list(range(28))
    write_bag(tmp_path / 'b', ticks, custom={'mode': 'lockstep', 'dt_s': '0.005'})
    assert trajectory_from_bag(tmp_path / 'b').ticks == 28


def test_duplicate_and_missing_ticks_name_leg_and_tick(tmp_path):
    ticks = all_ticks(20)
    ticks['L2'] = list(range(20)) + [7]
    write_bag(tmp_path / 'dup', ticks, custom={'mode': 'lockstep', 'dt_s': '0.005'})
    with pytest.raises(BagError, match=r'leg L2: tick 7 appears more than once'):
        trajectory_from_bag(tmp_path / 'dup')
    ticks = all_ticks(20)
    ticks['R1'] = [t for t in range(20) if t != 12]
    write_bag(tmp_path / 'gap', ticks, custom={'mode': 'lockstep', 'dt_s': '0.005'})
    with pytest.raises(BagError, match=r'leg R1: tick 12 is missing'):
        trajectory_from_bag(tmp_path / 'gap')


def test_missing_leg_topics_are_named(tmp_path):
    write_bag(tmp_path / 'b', all_ticks(5), skip=('L3', 'R2'))
    with pytest.raises(BagError, match=r'legs L3, R2') as info:
        trajectory_from_bag(tmp_path / 'b')
    assert '/legs/L3/state' in str(info.value)


def test_wrong_topic_type_names_topic_and_types(tmp_path):
    write_bag(tmp_path / 'b', all_ticks(5), types={'R1': 'std_msgs/msg/String'})
    with pytest.raises(BagError) as info:
        trajectory_from_bag(tmp_path / 'b')
    text = str(info.value)
    assert '/legs/R1/state' in text and 'std_msgs/msg/String' in text
    assert 'coordinator_msgs/msg/LegState' in text


def test_truncated_and_foreign_files_give_clear_errors(tmp_path):
    write_bag(tmp_path / 'b', all_ticks(200))
    mcap = tmp_path / 'b' / 'b_0.mcap'
    data = mcap.read_bytes()
    mcap.write_bytes(data[:len(data) // 2])
    with pytest.raises(BagError, match='truncated') as info:
        read_bag(tmp_path / 'b')
    assert 'hexapod recover' in str(info.value)
    mcap.write_bytes(b'this is not a bag at all')
    with pytest.raises(BagError, match='not an MCAP file'):
        trajectory_from_bag(tmp_path / 'b')
    with pytest.raises(BagError, match='no such bag'):
        read_bag(tmp_path / 'nothing')
    assert issubclass(BagError, ValueError)


def test_realtime_bag_is_aligned_on_a_time_grid(tmp_path):
    rng = np.random.default_rng(11)
    jitter = {(leg, t): int(rng.integers(-2_000_000, 2_000_000)) for leg in LEGS
              for t in range(100)}
    offsets = {leg: i * 700_000 for i, leg in enumerate(LEGS)}

    def stamp(leg, tick):
        return 10_000_000 + tick * DT_NS + offsets[leg] + jitter[(leg, tick)] // 2

    sent = write_bag(tmp_path / 'b', all_ticks(100), stamp=stamp,
                     custom={'mode': 'realtime', 'rate_hz': '200'})
    traj = trajectory_from_bag(tmp_path / 'b')
    assert traj.dt == 0.005
    start = max(stamp(leg, 0) for leg in LEGS)
    end = min(stamp(leg, 99) for leg in LEGS)
    grid = [start + k * DT_NS for k in range((end - start) // DT_NS + 1)]
    assert traj.ticks == len(grid)
    for i, leg in enumerate(LEGS):
        for k, t in enumerate(grid):
            last = max((tick for tick in range(100) if stamp(leg, tick) <= t),
                       key=lambda tick: stamp(leg, tick))
            assert traj.position[k, i] == sent[leg][last][0].position, (leg, k)
            assert traj.phase[k, i] == sent[leg][last][0].phase


def test_influences_are_read_per_leg_from_the_stepped_states(tmp_path):
    # tick 0 and a repeated tick 9 (a waiting leg's "still here") were made by no tick
    ticks = {leg: list(range(10)) + [9] for leg in LEGS}
    write_bag(tmp_path / 'b', ticks, influences=True)
    inf = influences_from_bag(tmp_path / 'b')
    assert sorted(inf) == sorted(LEGS)
    assert sorted(inf['L1']) == sorted(INFLUENCE_FIELDS)
    k = np.arange(1, 10)
    np.testing.assert_array_equal(inf['L1']['tick'], k)
    np.testing.assert_array_equal(inf['R2']['m1_caudal_mm'], -8.0 * (k % 2))
    np.testing.assert_array_equal(inf['R2']['m2_contra_mm'], 0.5 * k)
    np.testing.assert_array_equal(inf['R2']['pep_unclamped_mm'], -10.0 - 8.0 * (k % 2) + 0.5 * k)
    np.testing.assert_array_equal(inf['L3']['caudal_present'], k % 3 != 0)
    np.testing.assert_array_equal(inf['L1']['stamp_ns'], k * DT_NS)
    assert inf['L1']['caudal_present'].dtype == bool


def test_a_leg_topic_without_messages_gives_empty_influences(tmp_path):
    # the recorder subscribed to L1's topic but received nothing (the leg died at once)
    ticks = {leg: ([] if leg == 'L1' else list(range(4))) for leg in LEGS}
    write_bag(tmp_path / 'b', ticks, influences=True)
    inf = influences_from_bag(tmp_path / 'b')
    assert sorted(inf['L1']) == sorted(INFLUENCE_FIELDS)
    assert all(v.size == 0 for v in inf['L1'].values())
    assert inf['L1']['caudal_present'].dtype == bool
    assert inf['L1']['m1_caudal_mm'].dtype == np.float64
    assert inf['L1']['tick'].dtype == inf['L2']['tick'].dtype
    np.testing.assert_array_equal(inf['L2']['tick'], [1, 2, 3])


def test_a_bag_whose_states_carry_no_shifts_is_refused_naming_the_old_topic(tmp_path):
    """A bag of leg_controller 0.1: LegState without the shifts, which were on Influence."""
    from rosbags.typesys import get_types_from_msg, get_typestore, Stores

    from leg_controller.bag.msgdefs import message_definition

    full = message_definition('coordinator_msgs/msg/LegState')
    own, deps = full.split('\n=====', 1)
    old = own[:own.index('# The coordination of the tick')]  # the 0.1 fields
    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(get_types_from_msg(old, 'coordinator_msgs/msg/LegState'))
    cls = store.types['coordinator_msgs/msg/LegState']
    header = store.types['std_msgs/msg/Header']
    stamp = store.types['builtin_interfaces/msg/Time']
    with BagWriter(tmp_path / 'old', custom_data={}) as writer:
        for leg in LEGS:
            topic = resolve(state_topic(leg))
            writer.add_topic(topic, 'coordinator_msgs/msg/LegState', [default_offer()],
                             message_definition=old + '\n=====' + deps,
                             type_description_hash='RIHS01_' + '0' * 64)
            writer.add_topic(resolve(legacy_influence_topic(leg)),
                             'std_msgs/msg/String', [default_offer()])
            for tick in range(3):
                msg = cls(header=header(stamp=stamp(sec=0, nanosec=tick), frame_id=''),
                          leg=leg, tick=tick, phase=0, position=0.0, velocity=0.0,
                          retraction_velocity=20.0, protraction_velocity=100.0,
                          retracted_distance=0.0, pep_threshold=-10.0, aep_threshold=10.0)
                writer.write(topic, store.serialize_cdr(msg, cls.__msgtype__), T0_NS + tick)
    assert trajectory_from_bag(tmp_path / 'old').position.shape == (3, 6)  # states still read
    with pytest.raises(BagError, match=r'carry no threshold shifts .*legs/L1/influence'):
        influences_from_bag(tmp_path / 'old')


def test_recover_cli_repairs_a_truncated_bag(tmp_path, capsys):
    import argparse

    from leg_controller.cli import recover as recover_cli

    parser = argparse.ArgumentParser()
    recover_cli.register(parser.add_subparsers())
    write_bag(tmp_path / 'b', all_ticks(600), custom={'mode': 'lockstep', 'dt_s': '0.005'})
    mcap = tmp_path / 'b' / 'b_0.mcap'
    data = mcap.read_bytes()
    mcap.write_bytes(data[:len(data) * 2 // 3])  # cut inside a later chunk
    args = parser.parse_args(['recover', str(tmp_path / 'b')])
    assert args.func(args) == 0
    bag = read_bag(tmp_path / 'b')
    assert 0 < bag.message_count < 6 * 600  # the complete chunks, not the cut one
    assert bag.custom_data['mode'] == 'lockstep'
    assert f'recovered {bag.message_count} messages' in capsys.readouterr().out
    args = parser.parse_args(['recover', str(tmp_path / 'missing')])
    assert args.func(args) == 1
    assert 'no such bag' in capsys.readouterr().err
