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

"""The simulated body's side of ``hexapod run --sim``: watch the simulator, drive, gate.

:class:`SimWatch` (node ``hexapod_sim_watch``, in the bring-up's process) does three things:

- it reads the simulator's status on ``/diagnostics`` (the status whose ``hardware_id`` is
  the ``hexapod_sim`` node of this namespace): how many command publishers its command
  subscriptions are matched with (the bridge), how many subscribers its state topics have
  (the recorder), how many ticks it made;
- it publishes the body velocity on ``cmd_vel`` (``geometry_msgs/Twist``) once every leg
  subscribes, and again every :data:`CMD_VEL_PERIOD_S` in realtime (a restarted leg hears it);
- it is the *start gate* of lockstep legs: a lockstep leg waits for ``start_subscribers``
  subscribers of its state topic before tick 0, and the gate is one of them. It subscribes
  (polled, so never woken by a message) only once the simulator, the bridge and the speed
  are ready, so that tick 0 cannot come before the simulator hears the bridge; it unsubscribes
  once every leg has started.
"""

from typing import Any, Dict, List, Optional, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from rclpy.duration import Duration
from rclpy.node import Node

from coordinator_msgs.msg import LegState
from leg_controller.model.topology import LEGS
from leg_controller.nodes.polling import PolledCallbackGroup
from leg_controller.nodes.qos import COMMAND_QOS, DIAGNOSTICS_QOS, REALTIME_NEIGHBOUR_QOS
from leg_controller.topics import CMD_VEL, DIAGNOSTICS, resolve, state_topic

CMD_VEL_PERIOD_S = 1.0
"""Realtime: how often the body velocity is published again (s)."""


class SimWatch(Node):
    """Watcher of the simulator, publisher of ``cmd_vel``, start gate of the legs.

    Args:
        cmd_vel: ``(linear.x m/s, angular.z rad/s)`` to publish, or None (publish nothing).
        repeat: publish ``cmd_vel`` again every :data:`CMD_VEL_PERIOD_S` once sent.
        sim_name: node name of the simulator whose status counts (same namespace).
        **kwargs: passed to ``rclpy.node.Node`` (e.g. ``namespace``, ``context``).

    """

    def __init__(self, cmd_vel: Optional[Tuple[float, float]] = None, repeat: bool = False,
                 sim_name: str = 'hexapod_sim', **kwargs: Any) -> None:
        super().__init__('hexapod_sim_watch', **kwargs)
        self._sim_id = resolve(sim_name, self.get_namespace())
        self._status: Optional[Dict[str, str]] = None
        self._twist: Optional[Twist] = None
        if cmd_vel is not None:
            self._twist = Twist()
            self._twist.linear.x = float(cmd_vel[0])
            self._twist.angular.z = float(cmd_vel[1])
        self._sent = False
        self._repeat = repeat
        self._cmd_pub = self.create_publisher(Twist, CMD_VEL, COMMAND_QOS)
        self._diag = self.create_subscription(DiagnosticArray, DIAGNOSTICS,
                                              self._on_diagnostics, DIAGNOSTICS_QOS)
        self._gate: List[Any] = []
        self._gate_group = PolledCallbackGroup()
        self._timer = self.create_timer(CMD_VEL_PERIOD_S, self._republish)

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.hardware_id == self._sim_id:
                self._status = {kv.key: kv.value for kv in status.values}

    def _value(self, key: str) -> int:
        text = (self._status or {}).get(key, '')
        return int(text) if text.isdigit() else -1

    # ------------------------------------------------------------------ the simulator
    def sim_ready(self, state_subscribers: int, command_publishers: int = 1) -> bool:
        """Return True once the simulator reports at least these matched peers."""
        return (self._value('state_subscribers') >= state_subscribers
                and self._value('command_publishers') >= command_publishers)

    def sim_ticks(self) -> int:
        """Return the simulator's tick count from its latest status (-1 before one)."""
        return self._value('ticks')

    def sim_status(self) -> Dict[str, str]:
        """Return the key/values of the simulator's latest status ({} before one)."""
        return dict(self._status or {})

    # ------------------------------------------------------------------ cmd_vel
    def cmd_vel_subscribers(self) -> int:
        """Return how many subscriptions the ``cmd_vel`` publisher is matched with."""
        return self._cmd_pub.get_subscription_count()

    def send_cmd_vel(self, ack_timeout_s: float = 5.0) -> bool:
        """Publish the body velocity (if any) and wait until every subscriber acknowledged.

        Returns True when there is nothing to send or everything was acknowledged.
        """
        if self._twist is None:
            return True
        self._cmd_pub.publish(self._twist)
        self._sent = True
        return bool(self._cmd_pub.wait_for_all_acked(Duration(seconds=ack_timeout_s)))

    def _republish(self) -> None:
        if self._repeat and self._sent and self._twist is not None:
            self._cmd_pub.publish(self._twist)

    # ------------------------------------------------------------------ the start gate
    def open_gate(self) -> None:
        """Subscribe to every leg's state topic (counted by lockstep legs before tick 0)."""
        if self._gate:
            return
        self._gate = [self.create_subscription(LegState, state_topic(leg), _ignore,
                                               REALTIME_NEIGHBOUR_QOS, raw=True,
                                               callback_group=self._gate_group)
                      for leg in LEGS]

    def close_gate(self) -> None:
        """Unsubscribe again (the legs have started; they look no more)."""
        for sub in self._gate:
            self.destroy_subscription(sub)
        self._gate = []


def _ignore(_msg: Any) -> None:
    """Never called: the gate's subscriptions are polled, and never polled."""
