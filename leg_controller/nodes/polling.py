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

"""Subscriptions that the node reads when it needs them instead of being woken for each message.

A realtime leg ticks from a timer and only needs its neighbours' newest states at each tick.
With ordinary subscriptions rclpy's SingleThreadedExecutor wakes the process for every
neighbour message (2-3 per tick) and, when a timer and messages are ready together, runs the
timer first, so the tick used states one wake-up old. Subscriptions in a
:class:`PolledCallbackGroup` are never put in an executor's wait set; the tick takes what has
arrived with :func:`take_pending` first (measurements: bench/README.md).

rclpy's C++ EventsExecutor ignores callback groups: it registers a "new message" callback
with every subscription a node lists and takes and runs each message itself. A node that
polls therefore derives from :class:`PollingNode`, which does not list its polled
subscriptions to any executor, so that under either executor they cost no wake-up.
"""

from typing import Any, Iterator, List, Tuple

from rclpy.callback_groups import CallbackGroup
from rclpy.exceptions import InvalidHandle
from rclpy.node import Node
from rclpy.subscription import Subscription


class PolledCallbackGroup(CallbackGroup):
    """A callback group whose entities no executor waits on or runs: their owner polls them."""

    def can_execute(self, entity: Any) -> bool:
        """Return False: an executor never waits on or runs these entities."""
        return False

    def beginning_execution(self, entity: Any) -> bool:
        """Return False: an executor never runs these entities."""
        return False

    def ending_execution(self, entity: Any) -> None:
        """Do nothing (nothing ever starts)."""


class PollingNode(Node):
    """A node whose subscriptions in a :class:`PolledCallbackGroup` no executor sees.

    Executors (the SingleThreadedExecutor's wait set, the EventsExecutor's callbacks) find a
    node's subscriptions through :attr:`subscriptions`; the polled ones are left out there.
    The node still owns and destroys them as usual.
    """

    @property
    def subscriptions(self) -> Iterator[Subscription]:
        """Return the subscriptions an executor is to serve (not the polled ones)."""
        return (s for s in super().subscriptions
                if not isinstance(s.callback_group, PolledCallbackGroup))


def take_pending(subscription: Subscription, limit: int = 10_000) -> List[Tuple[Any, Any]]:
    """Return ``(message, info)`` of what arrived on ``subscription`` since the last take.

    Oldest first; ``message`` is the message object, or its serialized bytes for a raw
    subscription; ``info`` is rmw's message info (a dict with ``source_timestamp`` and
    ``received_timestamp`` in ns). Takes at most ``limit`` messages (the QoS history holds
    at most its depth); an already destroyed subscription gives an empty list.
    """
    if limit < 1:
        raise ValueError(f'limit = {limit} must be at least 1')
    messages: List[Tuple[Any, Any]] = []
    try:
        with subscription.handle:
            while len(messages) < limit:
                taken = subscription.handle.take_message(subscription.msg_type,
                                                         subscription.raw)
                if taken is None:
                    break
                messages.append((taken[0], taken[1]))
    except InvalidHandle:
        return messages
    return messages
