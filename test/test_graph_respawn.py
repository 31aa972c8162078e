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

from rosbags.rosbag2 import Reader

from leg_controller.bringup import next_bag_dir, run_graph, RunOptions
from leg_controller.model import LEGS

DURATION_S = 14.0
KILL_LEG_AT_S = 2.0
"""After the graph is ready (every leg heard): SIGKILL L2 ..."""
KILL_RECORDER_AT_S = 6.0
"""... and then the recorder."""
DELAY_S = 0.5


def _rosbags_counts(bag_dir):
    """Return the message count per topic as ``rosbags`` reads the bag (it must open)."""
    counts = {}
    with Reader(bag_dir) as reader:
        for connection, _timestamp, _raw in reader.messages():
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
    return counts


def test_respawn_a_killed_leg_and_a_killed_recorder(tmp_path):
    out = tmp_path / 'walk'
    timers = []
    killed = {}

    def kill(name):
        def go():
            killed[name] = graph_ref[0].pids()[name]
            os.kill(killed[name], signal.SIGKILL)
        return go

    graph_ref = []

    def on_ready(graph):
        graph_ref.append(graph)
        for name, at in (('leg_L2', KILL_LEG_AT_S), ('recorder', KILL_RECORDER_AT_S)):
            timer = threading.Timer(at, kill(name))
            timer.start()
            timers.append(timer)

    stream = io.StringIO()
    opts = RunOptions(mode='realtime', duration_s=DURATION_S, out_dir=out, respawn=True,
                      respawn_delay_s=DELAY_S, domain_id=int(os.environ['ROS_DOMAIN_ID']))
    try:
        result = run_graph(opts, stream=stream, on_ready=on_ready)
    finally:
        for timer in timers:
            timer.cancel()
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
    for counts in (first, second):
        for leg in LEGS:
            assert counts.get(f'/legs/{leg}/state', 0) > 0, (leg, counts)
    # The restarted L2 walks: the second bag (begun after its restart) holds states of it
    # at the rate of the others (within a third: discovery of the new bag's recorder).
    l2, l1 = second['/legs/L2/state'], second['/legs/L1/state']
    assert l2 > 0.66 * l1, second
    # The first bag was recovered in place (the killed file kept next to it).
    assert list(out.glob('*.mcap.damaged'))
