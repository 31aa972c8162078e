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

"""Recorder throughput: messages per second it records without loss (JSON on stdout).

1. ``BagWriter.write`` alone, in-process: microseconds per LegState message (one with the
   coordination fields filled, as a leg's step publishes it).
2. The recorder node as a process, fed by this process with the six ``/legs/<ID>/state``
   topics (6 messages per tick, one per leg: a leg publishes one state per tick, the
   threshold shifts of its step in it) at several tick rates for 2 s each: published,
   recorded (from the closed bag), lost, and how long after the last publish the
   recorder's status reported everything. Tick 0 is a state no tick made (``stepped``
   false, no neighbour, no shift, ``pep_unclamped_mm`` NaN); every later one is a step
   the model computed with every neighbour present, with its shifts. Numbers measured before the
   ``Influence`` topics were removed fed 12 topics (12 messages per tick, a state and an
   influence per leg) at the same tick rates.

Usage: ``python bench/bench_recorder.py [--quick]`` (``--quick``: one tick rate, 500 Hz,
for 1 s, and 10 000 messages for the writer alone).
"""

import argparse
import json
import os
from pathlib import Path
import sys
import tempfile
import time
from typing import Any, Dict, List, Optional, Sequence

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.serialization import serialize_message

from coordinator_msgs.msg import LegState
from leg_controller.app.bringup import Graph
from leg_controller.bag.qos_yaml import default_offer
from leg_controller.bag.reader import read_bag
from leg_controller.bag.writer import BagWriter
from leg_controller.model.controller import LegController
from leg_controller.model.params import Params
from leg_controller.model.topology import LEGS, neighbours
from leg_controller.nodes.conversions import snapshot_to_msg, stamp_from_ns
from leg_controller.nodes.qos import DIAGNOSTICS_QOS, LEG_STATE_QOS
from leg_controller.topics import DIAGNOSTICS, state_topic

TICK_RATES_HZ = (500, 1000, 2000)
RUN_S = 2.0
SETTLE_S = 10.0
WRITER_COUNT = 60000
QUICK_TICK_RATES_HZ = (500,)
QUICK_RUN_S = 1.0
QUICK_WRITER_COUNT = 10000
MESSAGES_PER_TICK = len(LEGS)
"""One ``LegState`` per leg and tick (the shifts are fields of it)."""


def synthetic_state(leg: str, stepped: bool = True) -> LegState:
    """Return a ``LegState`` of ``leg`` as a leg publishes it (tick left to the caller).

    Built by the node's own conversion (:func:`~leg_controller.nodes.conversions.
    snapshot_to_msg`) from the model: ``stepped``, the state after one tick of a leg that
    hears all its neighbours (their tick-0 states), with the shifts of that tick; otherwise
    the initial state (not stepped, no neighbour, no shift, ``pep_unclamped_mm`` NaN).
    """
    params = Params()
    ctrl = LegController(leg, params, 0.0)
    if not stepped:
        return snapshot_to_msg(ctrl.state, stamp_from_ns(0))
    heard = {role: LegController(n, params, 5.0).state
             for role, n in neighbours(leg).items() if n is not None}
    result = ctrl.step(heard)
    return snapshot_to_msg(result.state, stamp_from_ns(0), result=result)


def bench_writer(directory: Path, count: int = WRITER_COUNT) -> float:
    data = serialize_message(synthetic_state('L1'))
    with BagWriter(directory) as writer:
        writer.add_topic('/legs/L1/state', 'coordinator_msgs/msg/LegState', [default_offer()])
        start = time.perf_counter()
        for i in range(count):
            writer.write('/legs/L1/state', data, i * 1_000_000)
        elapsed = time.perf_counter() - start
    return elapsed / count * 1e6


def bench_node(directory: Path, rate_hz: float, domain: int,
               run_s: float = RUN_S) -> Dict[str, Any]:
    reported: Dict[str, str] = {}

    def on_status(msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name == 'recorder':
                reported.update({kv.key: kv.value for kv in status.values})

    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    with Graph(domain_id=domain, env=env, log_dir=directory.parent) as graph:
        graph.start_recorder(directory, {})
        node = graph.create_node('bench_recorder_feeder')
        node.create_subscription(DiagnosticArray, DIAGNOSTICS, on_status, DIAGNOSTICS_QOS)
        publishers = [node.create_publisher(LegState, state_topic(leg), LEG_STATE_QOS)
                      for leg in LEGS]
        if not graph.spin_until(lambda: all(p.get_subscription_count() > 0
                                            for p in publishers), 30.0):
            raise RuntimeError('recorder did not subscribe within 30 s')
        ticks = int(rate_hz * run_s)
        initial = [synthetic_state(leg, stepped=False) for leg in LEGS]
        steps = [synthetic_state(leg) for leg in LEGS]
        start = time.monotonic()
        for tick in range(ticks):
            for state, pub in zip(initial if tick == 0 else steps, publishers):
                state.tick = tick
                pub.publish(state)
            while time.monotonic() < start + (tick + 1) / rate_hz:
                pass  # pacing of the feeder (a benchmark loop, not a callback)
        published_s = time.monotonic() - start
        sent = ticks * MESSAGES_PER_TICK
        end = time.monotonic()
        graph.spin_until(lambda: reported.get('total') == str(sent), SETTLE_S)
        caught_up_s = time.monotonic() - end if reported.get('total') == str(sent) else None
        exit_code = graph.stop()['recorder']
    recorded = sum(c for t, c in read_bag(directory).counts.items() if t.startswith('/legs/'))
    return {'tick_rate_hz': rate_hz, 'messages_per_tick': MESSAGES_PER_TICK,
            'messages_per_s_target': rate_hz * MESSAGES_PER_TICK,
            'messages_per_s_published': round(sent / published_s),
            'published': sent, 'recorded': recorded, 'lost': sent - recorded,
            'caught_up_after_s': None if caught_up_s is None else round(caught_up_s, 3),
            'exit_code': exit_code}


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--quick', action='store_true',
                        help='one tick rate (500 Hz) for 1 s, a shorter writer loop')
    args = parser.parse_args(argv)
    rates: Sequence[int] = QUICK_TICK_RATES_HZ if args.quick else TICK_RATES_HZ
    run_s = QUICK_RUN_S if args.quick else RUN_S
    count = QUICK_WRITER_COUNT if args.quick else WRITER_COUNT
    domain = 150 + os.getpid() % 80
    with tempfile.TemporaryDirectory() as tmp:
        result: Dict[str, Any] = {
            'writer_us_per_message': round(bench_writer(Path(tmp) / 'writer', count), 2),
            'node': [bench_node(Path(tmp) / f'node_{rate}', rate, domain, run_s)
                     for rate in rates],
        }
    print(json.dumps(result, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
