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

"""Bag rigs shared by test files: write a trajectory as a lockstep bag, check a recorded bag.

``write_trajectory_bag`` was in test_cli_analysis.py, ``read_states_with_rosbags`` and
``assert_bag_equals_simulation`` in test_graph_lockstep.py; test files import this module,
never each other (test_architecture.py checks it).
"""

from pathlib import Path
from typing import Any, Sequence

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from leg_controller.model import LEGS, Params, simulate
from leg_controller.topics import resolve, state_topic


def write_trajectory_bag(directory: Path, traj: Any, ratio: float,
                         namespaces: Sequence[str] = ('',), others: Sequence[Any] = ()) -> None:
    """Write ``traj`` as the six ``legs/<ID>/state`` topics of a lockstep bag.

    One graph per namespace: ``traj`` in ``namespaces[0]``, then one trajectory of
    ``others`` in each further namespace.
    """
    from coordinator_msgs.msg import LegState
    from rclpy.serialization import serialize_message

    from leg_controller.bag.qos_yaml import default_offer, dump_qos_string
    from leg_controller.bag.writer import BagWriter
    from leg_controller.model.topology import LEGS
    from leg_controller.topics import resolve, state_topic
    dt_ns = int(round(traj.dt * 1e9))
    custom = {'mode': 'lockstep', 'dt_s': repr(traj.dt), 'retraction_ratio': repr(ratio)}
    graphs = list(zip(namespaces, (traj,) + tuple(others)))
    with BagWriter(directory, custom_data=custom) as writer:
        for ns, _ in graphs:
            for leg in LEGS:
                writer.add_topic(resolve(state_topic(leg), ns), 'coordinator_msgs/msg/LegState',
                                 dump_qos_string([default_offer(depth=1000)]))
        for ns, run in graphs:
            for tick in range(run.ticks):
                for j, leg in enumerate(LEGS):
                    msg = LegState()
                    stamp = tick * dt_ns
                    msg.header.stamp.sec = stamp // 1_000_000_000
                    msg.header.stamp.nanosec = stamp % 1_000_000_000
                    msg.leg = leg
                    msg.tick = tick
                    msg.phase = int(run.phase[tick, j])
                    msg.position = float(run.position[tick, j])
                    msg.pep_threshold = float(run.pep_threshold[tick, j])
                    msg.aep_threshold = float(run.aep_threshold[tick, j])
                    writer.write(resolve(state_topic(leg), ns), serialize_message(msg), stamp,
                                 stamp)


def read_states_with_rosbags(bag: Path, namespace: str = '') -> dict:
    """Return ``{leg: {tick: message}}`` of every ``<namespace>/legs/<ID>/state`` in the bag."""
    out = {leg: {} for leg in LEGS}
    with AnyReader([bag]) as reader:
        topics = {c.topic for c in reader.connections}
        legs_topics = {t for t in topics if '/legs/' in t}
        assert legs_topics == {resolve(state_topic(leg), namespace) for leg in LEGS}, \
            sorted(topics)
        conns = [c for c in reader.connections if c.topic.endswith('/state')]
        assert len(conns) == 6, [c.topic for c in reader.connections]
        for conn, _t, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            assert msg.tick not in out[msg.leg], f'duplicate tick {msg.tick} of {msg.leg}'
            out[msg.leg][msg.tick] = msg
    return out


def assert_bag_equals_simulation(bag: Path, x0: np.ndarray, steps: int = 2000,
                                 namespace: str = '') -> None:
    """Assert that every LegState of ``bag`` equals ``simulate()`` from ``x0``, bit for bit."""
    states = read_states_with_rosbags(bag, namespace)
    ref = simulate(Params(), steps=steps, initial_positions=x0)
    for i, leg in enumerate(LEGS):
        ticks = sorted(states[leg])
        assert ticks == list(range(steps + 1)), f'{leg}: ticks missing or extra'
        msgs = [states[leg][k] for k in ticks]
        pos = np.array([m.position for m in msgs])
        phase = np.array([m.phase for m in msgs])
        pep = np.array([m.pep_threshold for m in msgs])
        aep = np.array([m.aep_threshold for m in msgs])
        for name, got, want in (('position', pos, ref.position[:, i]),
                                ('phase', phase, ref.phase[:, i]),
                                ('pep_threshold', pep, ref.pep_threshold[:, i]),
                                ('aep_threshold', aep, ref.aep_threshold[:, i])):
            bad = np.flatnonzero(got != want)
            assert bad.size == 0, f'{leg} {name} differs first at tick {bad[:1]}'
        # the other fields follow the model too
        assert all(m.header.frame_id == f'leg_{leg}' for m in msgs[:3])
        assert msgs[5].protraction_velocity == Params().protraction_velocity_mm_s
        assert msgs[5].velocity == (msgs[5].protraction_velocity if msgs[5].phase
                                    else -msgs[5].retraction_velocity)
        # every state but tick 0 was made by a tick and carries the shifts it applied: the
        # PEP before the clamp is the intrinsic PEP plus the six shifts (MODEL.md)
        assert [m.stepped for m in msgs] == [False] + [True] * steps
        p = Params()
        for m in msgs[1::97]:
            total = (m.m1_caudal_mm + m.m2_caudal_mm + m.m3_rostral_mm + m.m1_contra_mm
                     + m.m2_contra_mm + m.m4_contra_mm)
            assert m.pep_unclamped_mm == pytest.approx(p.pep_mm + total, abs=1e-9), m.tick
        assert any(m.m1_caudal_mm < 0.0 for m in msgs) or leg in ('L3', 'R3')
