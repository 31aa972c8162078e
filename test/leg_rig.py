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

"""A leg node in this process with a peer that plays its neighbours (shared by rig tests)."""

from typing import Any, Dict, Sequence, Tuple

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter

from coordinator_msgs.msg import LegState
from leg_controller import topics
from leg_controller.model.topology import neighbours
from leg_controller.nodes.leg_node import LegControllerNode
from leg_controller.nodes.qos import LEG_STATE_QOS


def leg_with_neighbour_peer(context: Any, leg: str, peer_name: str, mode: str,
                            realtime_rate_hz: float,
                            overrides: Sequence[Parameter] = ()) -> Tuple[
                                Any, Any, Any, Dict[str, Any]]:
    """Return ``(node, peer, executor, publishers)``: leg ``leg`` in ``mode`` and a peer.

    The peer has a LegState publisher on the state topic of each neighbour, by role
    (``publishers[role]``); both nodes are in one SingleThreadedExecutor. ``overrides``
    add to ``mode`` (and ``rate_hz`` = ``realtime_rate_hz`` in realtime, with
    ``start_wait_s`` 0: the peer is no neighbour's node, so the leg steps at once).
    """
    params = [Parameter('mode', value=mode), *overrides]
    if mode == 'realtime':
        params.append(Parameter('rate_hz', value=realtime_rate_hz))
        if not any(p.name == 'start_wait_s' for p in overrides):
            params.append(Parameter('start_wait_s', value=0.0))
    node = LegControllerNode(leg, parameter_overrides=params, context=context)
    peer = rclpy.create_node(peer_name, context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    executor.add_node(peer)
    publishers = {role: peer.create_publisher(LegState, topics.state_topic(n), LEG_STATE_QOS)
                  for role, n in neighbours(leg).items() if n is not None}
    return node, peer, executor, publishers
