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

"""``hexapod run --respawn`` (through :func:`run_graph`) survives a leg and its recorder.

One realtime run with the product's default settings: a middle leg (L2) is SIGKILLed, then
the recorder. The run must report both deaths at once and in its result, restart both, the
recorder into the next bag, and leave only bags that the independent ``rosbags`` reader
opens (the first one, written by the killed recorder, recovered).
"""

import io
import os
import signal
import threading

import numpy as np
import pytest
from rosbags.rosbag2 import Reader

from leg_controller.app.bringup import next_bag_dir, run_graph
from leg_controller.app.options import RunOptions
from leg_controller.bag.reader import leg_states_from_bag
from leg_controller.model import LEGS

pytestmark = [pytest.mark.graph, pytest.mark.alone]

DURATION_S = 18.0
KILL_LEG_AT_S = 2.0
"""After the graph is ready (every leg heard): SIGKILL L2; once the monitor hears the new
L2 (a new process takes 1 to 5 s to start on a loaded machine), SIGKILL the recorder."""
DELAY_S = 0.5
RECORDER_KILL_AFTER_S = 2.0
"""The recorder is killed this long after it holds 20 states of the new L2: longer than the
last chunk and flush period (1 s + 0.5 s) that a recovered bag can lose."""


def _rosbags_counts(bag_dir):
    """Return the message count per topic as ``rosbags`` reads the bag (it must open)."""
    counts = {}
    with Reader(bag_dir) as reader:
        for connection, _timestamp, _raw in reader.messages():
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
    return counts


def test_respawn_a_killed_leg_and_a_killed_recorder(tmp_path):
    out = tmp_path / 'walk'
    killed = {}
    heard_new_l2 = threading.Event()
    stop = threading.Event()

    def scenario(graph):
        monitor = graph.node('hexapod_monitor')
        topic = monitor.topic('L2')
        if stop.wait(KILL_LEG_AT_S):
            return
        killed['leg_L2'] = graph.pids()['leg_L2']
        os.kill(killed['leg_L2'], signal.SIGKILL)
        while not any(e.kind == 'restarted' for e in list(graph.events)):
            if stop.wait(0.05):
                return
        count = monitor.expected_counts().get(topic, 0)
        while monitor.expected_counts().get(topic, 0) <= count + 20:
            if stop.wait(0.05):
                return
        heard_new_l2.set()
        if stop.wait(RECORDER_KILL_AFTER_S):
            return
        killed['recorder'] = graph.pids()['recorder']
        os.kill(killed['recorder'], signal.SIGKILL)

    threads = []

    def on_ready(graph):
        threads.append(threading.Thread(target=scenario, args=(graph,), daemon=True))
        threads[0].start()

    stream = io.StringIO()
    opts = RunOptions(mode='realtime', duration_s=DURATION_S, out_dir=out, respawn=True,
                      respawn_delay_s=DELAY_S, domain_id=int(os.environ['ROS_DOMAIN_ID']))
    try:
        result = run_graph(opts, stream=stream, on_ready=on_ready)
    finally:
        stop.set()
        for thread in threads:
            thread.join()
    assert heard_new_l2.is_set(), 'the restarted L2 was never heard'
    assert set(killed) == {'leg_L2', 'recorder'}, 'a kill did not happen'
    events = [(e.name, e.kind) for e in result.events]
    assert events == [('leg_L2', 'died'), ('leg_L2', 'restarted'),
                      ('recorder', 'died'), ('recorder', 'restarted')], events
    died = [e for e in result.events if e.kind == 'died']
    assert all(e.code == -signal.SIGKILL for e in died)
    leg_died, leg_back = result.events[0], result.events[1]
    assert leg_back.time_s - leg_died.time_s >= DELAY_S
    assert leg_back.pid != killed['leg_L2']
    text = stream.getvalue()  # said at once, one line each, naming who and how
    assert 'hexapod run: leg_L2 died at' in text and 'killed by SIGKILL' in text
    assert 'hexapod run: recorder died at' in text
    assert 'hexapod run: leg_L2 restarted at' in text

    # The next bag of the run, and both open in rosbags.
    assert result.bags == [out, next_bag_dir(out, 1)]
    first, second = (_rosbags_counts(bag) for bag in result.bags)
    for leg in LEGS:
        assert first.get(f'/legs/{leg}/state', 0) > 0, ('first bag', leg, first)
    for leg in LEGS:
        if leg != 'L2':  # (a new recorder may take seconds to hear a new leg: see README)
            assert second.get(f'/legs/{leg}/state', 0) > 0, ('second bag', leg, second)
    # The first bag was recovered in place (the killed file kept next to it).
    assert list(out.glob('*.mcap.damaged'))
    # It holds the restarted L2 from its first state on (tick 0 at the start of each
    # process: two runs of tick-0 states, a leg repeats tick 0 until it is coupled to its
    # neighbours), however long the recorder took to discover the new process: a realtime
    # leg's writers replay their last seconds to the recorder when it matches
    # (qos.realtime_publisher_qos).
    ticks = leg_states_from_bag(result.bags[0])['L2']['tick']
    at_zero = ticks == 0
    starts = np.flatnonzero(at_zero & ~np.concatenate([[False], at_zero[:-1]]))
    assert starts.size == 2 and starts[0] == 0, (starts, ticks[:5])
