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

"""Echo peer of the graph benchmark's ping-pong: every ``/bench/ping`` back on ``/bench/pong``.

A bare rclpy node (``std_msgs/msg/UInt64``, reliable, depth 10) with nothing else in it:
the round-trip rate of this pair is the physical reference for the lockstep tick rate
(one lockstep tick needs one message hop between neighbours). Runs until SIGINT/SIGTERM.
With ``--events`` it spins rclpy's EventsExecutor instead of the SingleThreadedExecutor.
"""

import sys
from typing import List, Optional

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import UInt64

PING_TOPIC = '/bench/ping'
PONG_TOPIC = '/bench/pong'
PINGPONG_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                          reliability=ReliabilityPolicy.RELIABLE)
"""QoS of both directions (reliable like the leg state topics)."""


class EchoPeer(Node):
    """Publish every ping's value back as a pong."""

    def __init__(self) -> None:
        super().__init__('bench_pingpong_peer')
        self._pub = self.create_publisher(UInt64, PONG_TOPIC, PINGPONG_QOS)
        self._sub = self.create_subscription(UInt64, PING_TOPIC, self._pub.publish,
                                             PINGPONG_QOS)


def main(args: Optional[List[str]] = None) -> int:
    """Echo pings until interrupted."""
    argv = list(sys.argv if args is None else args)
    rclpy.init(args=args)
    node = None
    try:
        node = EchoPeer()
        if '--events' in argv:
            from rclpy.experimental import EventsExecutor
            executor = EventsExecutor()
            executor.add_node(node)
            while rclpy.ok():  # EventsExecutor.spin() busy-loops and never echoes here
                executor.spin_once(timeout_sec=0.1)
        else:
            rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
