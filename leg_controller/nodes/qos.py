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

import math

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

LOCKSTEP_HISTORY_DEPTH = 1000
"""Queue depth of leg state topics: deep enough that a lockstep tick is never lost.

Lockstep writers keep a whole run (:func:`lockstep_publisher_qos`) and the recorder's
queue is as deep (:data:`RECORDER_QOS`): a lost datagram is repaired only at the writer's
next heartbeat (Fast DDS: every 3 s), and a slow recorder can fall far behind; lockstep
neighbours are never more than a tick apart, so their queues need no more than this."""

LOCKSTEP_RUN_HISTORY_LIMIT = 100_000
"""Most messages a lockstep leg's publishers keep for readers that have not acknowledged
them (:func:`lockstep_publisher_qos`), and the recorder's queue depth per topic."""

LEG_STATE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=LOCKSTEP_HISTORY_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""``legs/<ID>/state``: lockstep subscribers (realtime publishers: :func:`realtime_publisher_qos`).

Reliable and deep: a lockstep node waits for every tick, and in both modes the recorder
(:data:`RECORDER_QOS`) must lose none."""


def lockstep_publisher_qos(max_ticks: int) -> QoSProfile:
    """Return the QoS of a lockstep leg's state publisher.

    As :data:`LEG_STATE_QOS`, but the writer keeps every message of a run of ``max_ticks``
    ticks (0: unbounded) until each reliable reader has acknowledged it, up to
    :data:`LOCKSTEP_RUN_HISTORY_LIMIT`. A keep-last writer drops its oldest message when its
    history is full, acknowledged or not, and lockstep legs run as fast as their neighbours
    answer, whatever the recorder does: a recorder that stalls (or is starved of CPU) for
    more ticks than the writer keeps would lose the messages it had not acknowledged. Keep-all
    is no way out: Fast DDS blocks a keep-all writer at its resource limit (5000 messages
    unacknowledged) and then fails the publish. Memory is taken per message kept (about
    0.6 kB), so only while a reader lags.
    """
    depth = LOCKSTEP_RUN_HISTORY_LIMIT if max_ticks <= 0 else min(
        int(max_ticks) + 1, LOCKSTEP_RUN_HISTORY_LIMIT)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST,
                      depth=max(depth, LOCKSTEP_HISTORY_DEPTH),
                      reliability=LEG_STATE_QOS.reliability,
                      durability=LEG_STATE_QOS.durability)


REALTIME_REPLAY_S = 15.0
"""Seconds of its newest messages a realtime leg's writers keep for a late recorder.

Discovery of a new process takes 0.1 s on an idle machine and 2-11 s were measured for a
restarted leg on a loaded one; the recorder subscribes to a topic only once it discovered
it. Messages published before a reader matched are lost to a volatile writer."""


def realtime_publisher_qos(rate_hz: float) -> QoSProfile:
    """Return the QoS of a realtime leg's state publisher.

    As :data:`LEG_STATE_QOS` (reliable, deep), but transient local with a history of the
    last :data:`REALTIME_REPLAY_S` seconds at ``rate_hz`` (at least
    :data:`LOCKSTEP_HISTORY_DEPTH`, at most :data:`LOCKSTEP_RUN_HISTORY_LIMIT` messages): a
    reader that asks for transient local, as the recorder (and ``ros2 bag record``) does when
    every publisher offers it, gets on matching what the leg published before, so that a
    walk's first states and a restarted leg's are in the bag however long discovery took.
    Volatile readers (the neighbours: :data:`REALTIME_NEIGHBOUR_QOS`) get no replay.

    Raises:
        ValueError: ``rate_hz`` is not finite and positive.

    """
    if not (rate_hz > 0.0 and rate_hz < float('inf')):
        raise ValueError(f'rate_hz {rate_hz!r} must be finite and > 0')
    depth = min(max(int(math.ceil(rate_hz * REALTIME_REPLAY_S)), LOCKSTEP_HISTORY_DEPTH),
                LOCKSTEP_RUN_HISTORY_LIMIT)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=LEG_STATE_QOS.reliability,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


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

COMMAND_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""``cmd_vel`` and other commands: the newest value wins."""

LOCKSTEP_BODY_DEPTH = 10000
"""Queue depth between lockstep legs, a lockstep bridge and a simulator stepping once per
command (50 s of walking at 5 ms): the legs do not wait for the body, so on a loaded
machine the bridge and the simulator fall behind them (measured: bench/README.md); a queue
this deep loses nothing meanwhile."""

LOCKSTEP_COMMAND_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=LOCKSTEP_BODY_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""Joint commands of a lockstep bridge, and a simulator stepping once per command: every
command counts (the simulator may lag the bridge by up to ``depth`` commands)."""

LOCKSTEP_BRIDGE_STATE_QOS = LOCKSTEP_COMMAND_QOS
"""What a lockstep bridge subscribes to the leg states with: every tick makes a command,
and the bridge may lag the legs by up to ``depth`` ticks (the legs' own writers keep
:data:`LOCKSTEP_HISTORY_DEPTH`, plenty for a reader that acknowledges on receipt)."""

DIAGNOSTICS_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""``/diagnostics`` (diagnostic_msgs/DiagnosticArray)."""

RECORDER_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=LOCKSTEP_RUN_HISTORY_LIMIT,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""What the recorder subscribes with: reliable and deep so that no accepted message is lost.

A keep-last reader drops its oldest unread message when its history is full (the writer
counts it as delivered), so the depth covers what arrives while the recorder's own thread
is starved; memory is taken per message waiting."""

SIM_STATE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""What the simulator publishes each tick: ``/joint_states``, ``/odom``, foot contacts."""

ODOMETRY_INPUT_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.BEST_EFFORT,
    durability=DurabilityPolicy.VOLATILE,
)
"""What the bridge's heading hold reads ``odom`` with: the newest pose only; best effort, so
that it matches a reliable (the simulator's) and a best-effort (many robots') publisher."""

CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
"""``/clock``: only the newest time matters; reliable so that the recorder matches too
(rclpy's time source subscribes best effort, which a reliable publisher serves)."""

FOOT_CONTACTS_INPUT_QOS = SIM_STATE_QOS
"""What a leg subscribes to ``hexapod/foot_contacts`` with: the simulator's profile, so that
every report is taken, in order (the newest wins), and at most 10 wait behind a busy leg."""

LOCKSTEP_SIM_STATE_QOS = LEG_STATE_QOS
"""What a simulator stepping once per command publishes with: deep, like a lockstep leg's
state, because it steps in bursts when it catches up and the recorder must lose none."""
