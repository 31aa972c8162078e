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

"""An observer of a realtime graph that costs it little: legs, their presence, a bare timer.

:class:`Collector` reads the six leg state topics and the bare timer node's topic
(``bench/timer_peer.py``) every :data:`POLL_PERIOD_S` (polled subscriptions, one wake-up per
period rather than one per message: on a 2-core machine an observer woken 1 200 times a
second competes with the legs it observes) and listens to ``/diagnostics``, where legs
report a neighbour's absence or return at once. The realtime graph tests and
``bench_transport.py`` use it.
"""

import time
from typing import Dict, List, Optional, Tuple

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
from std_msgs.msg import UInt64
from timer_peer import TIMER_QOS, TIMER_TOPIC

from coordinator_msgs.msg import LegState
from leg_controller.model import LEGS
from leg_controller.nodes.polling import PolledCallbackGroup, take_pending
from leg_controller.nodes.qos import DIAGNOSTICS_QOS, LEG_STATE_QOS
from leg_controller.topics import DIAGNOSTICS, state_topic

POLL_PERIOD_S = 0.05
"""How often the observer takes the states that arrived (s)."""


def stamp_s(msg) -> float:  # noqa: ANN001
    """Return a message's header stamp in s: when the leg computed it (system clock).

    The observer reads in batches and may itself be starved on a loaded machine, so the
    timeline is the legs' own, not the observer's receive times.
    """
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def now_s() -> float:
    """Return the system clock in s (what the legs stamp with)."""
    return time.time()


class Collector:
    """Stamps and phases of every leg, the presence each leg reports, the bare timer.

    Args:
        node: the rclpy node to subscribe with (its namespace is the graph's).

    """

    def __init__(self, node) -> None:  # noqa: ANN001
        self.states: Dict[str, List[Tuple[float, int, int]]] = {leg: [] for leg in LEGS}
        self.presence: Dict[str, List[Tuple[float, Dict[str, bool]]]] = {
            leg: [] for leg in LEGS}
        self.bare: List[Tuple[float, int]] = []
        self.recorder: Optional[Dict[str, str]] = None
        ns = node.get_namespace().rstrip('/')
        self._leg_ids = {f'{ns}/leg_{leg}': leg for leg in LEGS}
        self._recorder_id = f'{ns}/recorder'
        polled = PolledCallbackGroup()
        self._subs = [node.create_subscription(LegState, state_topic(leg), lambda _m: None,
                                               LEG_STATE_QOS, callback_group=polled)
                      for leg in LEGS]
        self._bare_sub = node.create_subscription(UInt64, TIMER_TOPIC, lambda _m: None,
                                                  TIMER_QOS, callback_group=polled)
        self._diag = node.create_subscription(DiagnosticArray, DIAGNOSTICS,
                                              self._on_diagnostics, DIAGNOSTICS_QOS)
        self._timer = node.create_timer(POLL_PERIOD_S, self.poll)

    def poll(self) -> None:
        """Take what arrived on the state topics and from the bare timer node."""
        for sub in self._subs:
            for msg, _info in take_pending(sub, LEG_STATE_QOS.depth):
                if msg.leg in self.states:
                    self.states[msg.leg].append((stamp_s(msg), int(msg.tick), int(msg.phase)))
        for msg, info in take_pending(self._bare_sub, TIMER_QOS.depth):
            self.bare.append((info['source_timestamp'] * 1e-9, int(msg.data)))

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            if status.hardware_id == self._recorder_id:
                self.recorder = values
            leg = self._leg_ids.get(status.hardware_id)
            if leg is None:
                continue  # another graph's leg on this domain, or not a leg
            flags = {role: values[f'{role}_present'] == 'true'
                     for role in ('rostral', 'caudal', 'contra')
                     if f'{role}_present' in values}
            self.presence[leg].append((stamp_s(msg), flags))

    def phases_on_grid(self, t0: float, t1: float, step: float) -> np.ndarray:
        """Latest phase of each leg at each grid time, shape (K, 6)."""
        grid = np.arange(t0, t1, step)
        out = np.zeros((grid.size, 6), dtype=np.uint8)
        for i, leg in enumerate(LEGS):
            data = np.array(self.states[leg])
            if data.size == 0:
                continue
            idx = np.searchsorted(data[:, 0], grid, side='right') - 1
            ok = idx >= 0
            out[ok, i] = data[idx[ok], 2].astype(np.uint8)
        return out

    def ticks_per_s(self, t0: float, t1: float) -> Dict[str, float]:
        """Return the ticks each leg advanced per second of its stamps in ``[t0, t1]``."""
        out = {}
        for leg, data in self.states.items():
            inside = [k for t, k, _ph in data if t0 <= t <= t1]
            out[leg] = round((max(inside) - min(inside)) / (t1 - t0), 1) if inside else 0.0
        return out

    def bare_per_s(self, t0: float, t1: float) -> float:
        """Return the timer callbacks per second of the bare node in ``[t0, t1]``."""
        inside = [n for t, n in self.bare if t0 <= t <= t1]
        return round((max(inside) - min(inside)) / (t1 - t0), 1) if inside else 0.0

    def published_within(self, leg: str, t0: float, t1: float) -> bool:
        """Return True if ``leg`` stamped a state in ``[t0, t1]`` (as far as received)."""
        return any(t0 <= t <= t1 for t, _k, _ph in reversed(self.states[leg]))

    def swing_onsets(self, leg: str, after: float) -> List[float]:
        data = self.states[leg]
        return [t for (t, _k, ph), (_t0, _k0, ph0) in zip(data[1:], data[:-1])
                if ph == 1 and ph0 == 0 and t >= after]
