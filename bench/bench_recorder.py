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

1. ``BagWriter.write`` alone, in-process: microseconds per LegState message.
2. The recorder node as a process, fed by this process with the six ``/legs/<ID>/state``
   and six ``/legs/<ID>/influence`` topics (12 messages per tick) at several tick rates
   for 2 s each: published, recorded (from the closed bag), lost, and how long after the
   last publish the recorder's status reported everything.
"""

import json
import os
from pathlib import Path
import sys
import tempfile
import time
from typing import Any, Dict

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.serialization import serialize_message

from coordinator_msgs.msg import Influence, LegState
from leg_controller.bag.qos_yaml import default_offer
from leg_controller.bag.reader import read_bag
from leg_controller.bag.writer import BagWriter
from leg_controller.bringup import Graph
from leg_controller.model.topology import LEGS
from leg_controller.qos import DIAGNOSTICS_QOS, INFLUENCE_QOS, LEG_STATE_QOS
from leg_controller.topics import DIAGNOSTICS, influence_topic, state_topic

TICK_RATES_HZ = (500, 1000, 2000)
RUN_S = 2.0
SETTLE_S = 10.0


def bench_writer(directory: Path, count: int = 60000) -> float:
    data = serialize_message(LegState(leg='L1', position=1.0))
    with BagWriter(directory) as writer:
        writer.add_topic('/legs/L1/state', 'coordinator_msgs/msg/LegState', [default_offer()])
        start = time.perf_counter()
        for i in range(count):
            writer.write('/legs/L1/state', data, i * 1_000_000)
        elapsed = time.perf_counter() - start
    return elapsed / count * 1e6


def bench_node(directory: Path, rate_hz: float, domain: int) -> Dict[str, Any]:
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
        states = [node.create_publisher(LegState, state_topic(leg), LEG_STATE_QOS)
                  for leg in LEGS]
        influences = [node.create_publisher(Influence, influence_topic(leg),
                                            INFLUENCE_QOS) for leg in LEGS]
        if not graph.spin_until(lambda: all(p.get_subscription_count() > 0
                                            for p in states + influences), 30.0):
            raise RuntimeError('recorder did not subscribe within 30 s')
        ticks = int(rate_hz * RUN_S)
        state, influence = LegState(), Influence()
        start = time.monotonic()
        for tick in range(ticks):
            for leg, s_pub, i_pub in zip(LEGS, states, influences):
                state.leg = influence.leg = leg
                state.tick = influence.tick = tick
                s_pub.publish(state)
                i_pub.publish(influence)
            while time.monotonic() < start + (tick + 1) / rate_hz:
                pass  # pacing of the feeder (a benchmark loop, not a callback)
        published_s = time.monotonic() - start
        sent = ticks * 12
        end = time.monotonic()
        graph.spin_until(lambda: reported.get('total') == str(sent), SETTLE_S)
        caught_up_s = time.monotonic() - end if reported.get('total') == str(sent) else None
        exit_code = graph.stop()['recorder']
    recorded = sum(c for t, c in read_bag(directory).counts.items() if t.startswith('/legs/'))
    return {'tick_rate_hz': rate_hz, 'messages_per_s_target': rate_hz * 12,
            'messages_per_s_published': round(sent / published_s),
            'published': sent, 'recorded': recorded, 'lost': sent - recorded,
            'caught_up_after_s': None if caught_up_s is None else round(caught_up_s, 3),
            'exit_code': exit_code}


def main() -> int:
    domain = 150 + os.getpid() % 80
    with tempfile.TemporaryDirectory() as tmp:
        result: Dict[str, Any] = {
            'writer_us_per_message': round(bench_writer(Path(tmp) / 'writer'), 2),
            'node': [bench_node(Path(tmp) / f'node_{rate}', rate, domain)
                     for rate in TICK_RATES_HZ],
        }
    print(json.dumps(result, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
