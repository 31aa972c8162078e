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

"""The live gait label of ``hexapod run`` is the summary's label of the same window.

A phase history (the reference simulator's walk) is fed to the monitor as leg states, the
way a realtime graph delivers them: each leg numbers its ticks from its own start and
ticks at its own moments. At several points of the walk the live label is compared with
the last gait window of the summary of a bag holding the same states, both as a monitor that
hears every state computes it and as one fed by the recorder's status (each leg's phase
changes only, :mod:`leg_controller.runtime.progress`) does.
"""

from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
import pytest
from rclpy.serialization import serialize_message

from coordinator_msgs.msg import LegState
from leg_controller.analysis.summary import load_bag
from leg_controller.app.bringup import live_label, summary_after_s
from leg_controller.app.options import RunOptions
from leg_controller.bag.writer import BagWriter
from leg_controller.model import LEGS, Params, simulate
from leg_controller.model.metrics import compute_gait_metrics
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM
from leg_controller.nodes.monitor import Monitor
from leg_controller.runtime.progress import PhaseRecord, STATUS_KEY_PREFIX
from leg_controller.topics import resolve, state_topic

pytestmark = pytest.mark.node

DT_S = 0.005
T0_NS = 1_700_000_000_000_000_000
START_OFFSET_TICKS = (0, 17, 40, 3, 61, 29)
"""Realtime: leg j starts this many grid ticks late and numbers its own ticks from 0."""
PHASE_OFFSET_NS = (0, 1_300_000, 2_100_000, 700_000, 3_900_000, 4_400_000)
"""Realtime: leg j ticks this long after the grid times (less than one tick)."""


def _states(walk, realtime: bool):
    """Return the LegStates of the walk (leg order, each leg's in order)."""
    out = []
    for j, leg in enumerate(LEGS):
        first = START_OFFSET_TICKS[j] if realtime else 0
        for k in range(first, walk.ticks):
            msg = LegState(leg=leg, tick=k - first, phase=int(walk.phase[k, j]),
                           position=float(walk.position[k, j]))
            stamp_ns = (T0_NS + k * 5_000_000 + PHASE_OFFSET_NS[j]) if realtime \
                else k * 5_000_000
            msg.header.stamp.sec = stamp_ns // 1_000_000_000
            msg.header.stamp.nanosec = stamp_ns % 1_000_000_000
            out.append((stamp_ns, msg, serialize_message(msg)))
    return out


def _recorder_status(states, hardware_id: str) -> DiagnosticArray:
    """Return the status a recorder that took ``states`` publishes (its progress part)."""
    records = {leg: PhaseRecord() for leg in LEGS}
    for stamp_ns, msg, _data in states:
        records[msg.leg].add(msg.tick, stamp_ns, msg.phase)
    values = [KeyValue(key=STATUS_KEY_PREFIX + resolve(state_topic(leg)), value=r.encode())
              for leg, r in records.items()]
    return DiagnosticArray(status=[DiagnosticStatus(name='recorder', hardware_id=hardware_id,
                                                    values=values)])


def _summary_last_window(bag_dir: Path, states, custom, after_s):
    with BagWriter(bag_dir, custom_data=custom) as writer:
        for leg in LEGS:
            writer.add_topic('/' + state_topic(leg), 'coordinator_msgs/msg/LegState')
        for stamp_ns, msg, data in sorted(states, key=lambda s: s[0]):
            writer.write('/' + state_topic(msg.leg), data, stamp_ns)
    traj, _ = load_bag(bag_dir)
    gm = compute_gait_metrics(traj, after_s=after_s)
    return gm.gait_windows[-1]


def _check(tmp_path, context, realtime: bool):
    params = Params()
    assert params.dt_s == DT_S
    walk = simulate(params, steps=3000, initial_positions=DEFAULT_INITIAL_POSITIONS_MM)  # 15 s
    opts = RunOptions(mode='realtime' if realtime else 'lockstep', duration_s=15.0,
                      ticks=None if realtime else 3000)
    after_s = summary_after_s(15.0)
    custom = {'mode': opts.mode, 'dt_s': repr(DT_S)}
    states = _states(walk, realtime)
    labels = []
    for cut_s in (5.9, 7.2, 9.9, 14.6):  # inside and at the ends of windows
        cut_ns = (T0_NS if realtime else 0) + int(cut_s * 1e9)
        seen = [state for state in states if state[0] <= cut_ns]
        monitor = Monitor(context=context)
        try:
            for _stamp, msg, _data in seen:
                monitor._on_state(msg)
            live = live_label(monitor, opts, DT_S)
        finally:
            monitor.destroy_node()
        fed = Monitor(from_recorder=True, context=context)
        try:
            fed._on_diagnostics(_recorder_status(seen, resolve('recorder')))
            assert fed.all_connected()
            assert fed.ticks() == monitor.ticks()
            assert live_label(fed, opts, DT_S) == live, cut_s
        finally:
            fed.destroy_node()
        start_s, end_s, label = _summary_last_window(
            tmp_path / f'{opts.mode}_{cut_s}', seen, custom, after_s)
        assert live == f'{label} ({start_s:.1f}-{end_s:.1f} s)', cut_s
        labels.append(label)
    return labels


def test_live_label_equals_summary_window_realtime(tmp_path, context):
    labels = _check(tmp_path, context, realtime=True)
    # The walk is a tetrapod-like gait: pairing legs by tick number (each leg counts from
    # its own start) would have called it irregular.
    assert 'tetrapod' in labels, labels


def test_live_label_equals_summary_window_lockstep(tmp_path, context):
    labels = _check(tmp_path, context, realtime=False)
    assert 'tetrapod' in labels, labels
