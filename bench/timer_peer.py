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

"""The CPU baseline of a realtime leg: a bare rclpy node that wakes on a timer and publishes.

One ``std_msgs/msg/UInt64`` (its tick count) on ``/bench/timer`` per timer callback, reliable
depth 10, spun like ``leg_node`` spins (SingleThreadedExecutor, ``spin_once`` loop), with
``leg_node``'s transport (``leg_controller.nodes.transport``): the least any timer-driven
rclpy node of this machine costs per tick. ``bench_realtime.py`` runs it next to the realtime
legs, in the same window, and reports the legs' CPU as a ratio to it. With ``--events`` it
spins rclpy's C++ EventsExecutor instead (the same ``spin_once`` loop): what the executor
alone saves.

    python bench/timer_peer.py RATE_HZ [--events]
"""

import sys
from typing import List, Optional

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import UInt64

from leg_controller.nodes.transport import use_transport

TIMER_TOPIC = '/bench/timer'
TIMER_EVENTS_TOPIC = '/bench/timer_events'
"""Where the ``--events`` variant publishes (both may run in one graph)."""
TIMER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                       reliability=ReliabilityPolicy.RELIABLE)


def main(args: Optional[List[str]] = None) -> int:
    """Tick at ``argv[1]`` Hz until interrupted."""
    argv = list(sys.argv if args is None else args)
    events = '--events' in argv
    argv = [a for a in argv if a != '--events']
    rate_hz = float(argv[1]) if len(argv) > 1 else 200.0
    if not rate_hz > 0.0:
        print(f'timer_peer: rate {rate_hz} Hz must be > 0', file=sys.stderr)
        return 1
    use_transport('udp')
    rclpy.init(args=argv)
    node = rclpy.create_node('bench_timer_peer_events' if events else 'bench_timer_peer')
    pub = node.create_publisher(UInt64, TIMER_EVENTS_TOPIC if events else TIMER_TOPIC,
                                TIMER_QOS)
    count = [0]

    def tick() -> None:
        count[0] += 1
        pub.publish(UInt64(data=count[0]))

    node.create_timer(1.0 / rate_hz, tick)
    if events:
        from rclpy.experimental import EventsExecutor
        executor = EventsExecutor()
    else:
        executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
