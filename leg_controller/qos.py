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

"""QoS profiles of every topic of the graph, defined once and passed in everywhere.

Import only from ROS code (this module needs rclpy); the model core never imports it.
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

LOCKSTEP_HISTORY_DEPTH = 5000
"""Queue depth of leg state topics: deep enough that a lockstep tick is never lost.

A reliable reader repairs a lost datagram only at the writer's next heartbeat (Fast DDS:
every 3 s) and meanwhile queues what follows it; with 1000 a lockstep graph at 400
ticks/s filled that queue before the repair, and the recorder lost two states mid-run
(bench/README.md, "Lockstep throughput")."""

LEG_STATE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=LOCKSTEP_HISTORY_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""``legs/<ID>/state``: the publisher in both modes, and lockstep subscribers.

Reliable and deep: a lockstep node waits for every tick, and in both modes the recorder
(:data:`RECORDER_QOS`) must lose none."""

REALTIME_NEIGHBOUR_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.BEST_EFFORT,
    durability=DurabilityPolicy.VOLATILE,
)
"""What a realtime leg subscribes to its neighbours' states with: only the newest matters.

Depth 1: a tick takes one state per neighbour, the newest that arrived. Best effort: the
writer never repairs what this reader missed, so after a freeze of either side (SIGSTOP, a
stalled process) no backlog of old states is resent, and none is queued in front of the
newest (a reliable reader hands samples over in order only, so a repair delays the newest
behind it). A lost state is replaced by the next one a tick later. The same writer still
serves the reliable, deep recorder: QoS is per reader."""

INFLUENCE_QOS = LEG_STATE_QOS
"""``legs/<ID>/influence``: same as the state so the recorder never drops a diagnostic."""

COMMAND_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""``cmd_vel`` and other commands: the newest value wins."""

DIAGNOSTICS_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""``/diagnostics`` (diagnostic_msgs/DiagnosticArray)."""

RECORDER_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=LOCKSTEP_HISTORY_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""What the recorder subscribes with: reliable and deep so that no accepted message is lost."""

SIM_STATE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""What the simulator publishes each tick: ``/joint_states``, ``/odom``, foot contacts."""

CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""``/clock``: only the newest time matters; reliable so that the recorder matches too
(rclpy's time source subscribes best effort, which a reliable publisher serves)."""
