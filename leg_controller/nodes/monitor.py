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

"""The monitor of ``hexapod run``: watches the graph, never takes part in it.

It listens to ``/diagnostics`` (the legs' and the recorder's status) and answers the
bring-up's questions: has every leg started, how far is the slowest leg, what is the recent
swing pattern, has the recorder stored what was published. Where the legs' progress comes
from:

- ``from_recorder`` (what ``hexapod run`` uses when it records): from the recorder's status,
  which carries each leg's newest tick and its recent phase changes
  (:mod:`leg_controller.runtime.progress`), twice a second. The monitor then subscribes to no
  state topic at all: six more reliable readers of every state would cost the legs a send
  each and this process about a quarter of a core in lockstep;
- otherwise from every leg's state topic (polled every :data:`POLL_PERIOD_S`, see
  :mod:`leg_controller.nodes.polling`, so that it costs one wake-up per period rather than
  one per message).

Topic names are relative: a monitor in namespace ``/robot1`` watches the legs of
``/robot1``. ``/diagnostics`` is absolute and shared by every graph on the domain, so only
statuses whose ``hardware_id`` is a node of this namespace (the recorder ``recorder_name``,
the legs ``leg_<ID>``) count.
"""

import time
from typing import Any, Dict, List, Optional, Sequence, Set, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import numpy as np
import numpy.typing as npt

from coordinator_msgs.msg import LegState
from leg_controller.model.topology import LEGS
from leg_controller.nodes.polling import PolledCallbackGroup, PollingNode, take_pending
from leg_controller.nodes.qos import DIAGNOSTICS_QOS, LEG_STATE_QOS
from leg_controller.runtime.progress import decode_samples, STATUS_KEY_PREFIX
from leg_controller.topics import DIAGNOSTICS, resolve, state_topic

POLL_PERIOD_S = 0.05
"""How often the state topics are read (s): up to 1000 states per leg can wait."""

RECENT_TICKS = 1000
"""How many recent states per leg are kept for the live gait label (5 s at 200 Hz)."""


class Monitor(PollingNode):
    """Passive observer of the six legs and the recorder (node ``hexapod_monitor``).

    Args:
        recorder_name: node name of the recorder whose status counts (same namespace).
        legs: the legs whose state topics it subscribes to and answers for (default all
            six; on a host that runs some legs of a graph spread over several computers,
            those: see :mod:`leg_controller.runtime.multihost`).
        from_recorder: take the legs' progress from the recorder's status instead of
            subscribing to their states (see the module docstring).
        **kwargs: passed to ``rclpy.node.Node`` (e.g. ``namespace``, ``context``).

    """

    def __init__(self, recorder_name: str = 'recorder', legs: Sequence[str] = LEGS,
                 from_recorder: bool = False, node_name: str = 'hexapod_monitor',
                 **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        ns = self.get_namespace()
        self._legs = tuple(leg for leg in LEGS if leg in legs)
        self._last_state_s = 0.0
        self._state_topics = {leg: resolve(state_topic(leg), ns) for leg in LEGS}
        self._recorder_id = resolve(recorder_name, ns)
        self._leg_ids = {resolve(f'leg_{leg}', ns): leg for leg in LEGS}
        self._last_tick: Dict[str, int] = {}
        self._phase: Dict[str, int] = {}
        self._history: Dict[str, List[Tuple[int, int, int]]] = {leg: [] for leg in LEGS}
        self._first_stamp_ns: Dict[str, int] = {}
        self._counts: Dict[str, int] = {}
        self._recorder: Optional[Dict[str, str]] = None
        self._recorder_changed = time.monotonic()
        self._absent: Dict[str, str] = {}
        self._from_recorder = from_recorder
        self._progress_topics = {STATUS_KEY_PREFIX + t: leg
                                 for leg, t in self._state_topics.items()}
        polled = PolledCallbackGroup()
        self._subs = [] if from_recorder else [
            self.create_subscription(LegState, state_topic(leg), self._on_state,
                                     LEG_STATE_QOS, callback_group=polled)
            for leg in self._legs]
        self._poll_timer = None if from_recorder else self.create_timer(POLL_PERIOD_S,
                                                                        self.poll)
        self._diag = self.create_subscription(DiagnosticArray, DIAGNOSTICS,
                                              self._on_diagnostics, DIAGNOSTICS_QOS)

    def _count(self, topic: str) -> None:
        self._counts[topic] = self._counts.get(topic, 0) + 1

    def _on_state(self, msg: LegState) -> None:
        leg = msg.leg
        if leg not in self._legs:
            return
        self._last_state_s = time.monotonic()
        self._count(self._state_topics[leg])
        tick = int(msg.tick)
        self._last_tick[leg] = max(tick, self._last_tick.get(leg, -1))
        self._phase[leg] = int(msg.phase)
        stamp_ns = int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)
        self._first_stamp_ns.setdefault(leg, stamp_ns)
        history = self._history[leg]
        history.append((tick, stamp_ns, int(msg.phase)))
        if len(history) > 2 * RECENT_TICKS:
            del history[:len(history) - RECENT_TICKS]

    def poll(self) -> None:
        """Take the leg states that arrived since the last poll."""
        for sub in self._subs:
            for msg, _info in take_pending(sub, LEG_STATE_QOS.depth):
                self._on_state(msg)

    def _on_recorder_progress(self, values: Dict[str, str]) -> None:
        """Take the legs' newest ticks and recent phase changes from the recorder's status."""
        for key, leg in self._progress_topics.items():
            if key not in values:
                continue
            try:
                samples = decode_samples(values[key])
            except ValueError:
                continue  # not this recorder's format: no progress from it
            if not samples or leg not in self._legs:
                continue
            if samples[-1].tick > self._last_tick.get(leg, -1):
                self._last_state_s = time.monotonic()
                self._last_tick[leg] = samples[-1].tick
            self._phase[leg] = samples[-1].phase
            self._first_stamp_ns.setdefault(leg, samples[0].stamp_ns)
            self._history[leg] = [tuple(s) for s in samples]

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.hardware_id == self._recorder_id:
                values = {kv.key: kv.value for kv in status.values}
                if values != self._recorder:
                    self._recorder_changed = time.monotonic()
                self._recorder = values
                if self._from_recorder:
                    self._on_recorder_progress(values)
            elif status.hardware_id in self._leg_ids:
                leg = self._leg_ids[status.hardware_id]
                self._on_leg_tick(leg, status)
                if status.level == DiagnosticStatus.OK:
                    self._absent.pop(leg, None)
                else:
                    self._absent[leg] = status.message

    def _on_leg_tick(self, leg: str, status: DiagnosticStatus) -> None:
        """Advance a heard leg's tick from its own status (about 1 Hz).

        So that the legs' progress is known even while the recorder, whose status carries it
        otherwise, is stalled: a lockstep graph walks on without its recorder (the writers
        keep what it has not acknowledged), and must not be taken for stalled.
        """
        if leg not in self._last_tick:
            return  # heard first from its states or the recorder
        for kv in status.values:
            if kv.key == 'tick':
                try:
                    tick = int(kv.value)
                except ValueError:
                    return
                if tick > self._last_tick[leg]:
                    self._last_tick[leg] = tick
                    self._last_state_s = time.monotonic()
                return

    # ------------------------------------------------------------------ answers
    def heard(self) -> Set[str]:
        """Return the legs heard from."""
        return set(self._last_tick)

    @property
    def legs(self) -> Tuple[str, ...]:
        """Return the legs this monitor follows (:data:`LEGS` order)."""
        return self._legs

    def all_connected(self) -> bool:
        """Return True once every leg followed has published."""
        return len(self._last_tick) == len(self._legs)

    def silent_s(self) -> float:
        """Return the seconds since the last state of a followed leg (inf before the first)."""
        return time.monotonic() - self._last_state_s if self._last_state_s else float('inf')

    def publishers_of(self, leg: str) -> int:
        """Return how many publishers of ``leg``'s state topic are discovered (any host)."""
        return self.count_publishers(self._state_topics[leg])

    def recorder_subscriptions(self, leg: str) -> int:
        """Return the discovered subscriptions of the recorder to ``leg``'s state topic."""
        return sum(1 for i in self.get_subscriptions_info_by_topic(self._state_topics[leg])
                   if resolve(i.node_name, i.node_namespace) == self._recorder_id)

    def min_tick(self) -> int:
        """Return the newest tick every leg followed has reached (-1 before all started)."""
        return min(self._last_tick.values()) if self.all_connected() else -1

    def ticks(self) -> Dict[str, int]:
        """Return the newest tick of each leg heard from."""
        return dict(self._last_tick)

    def phase_history(self, by_tick: bool) -> Tuple[int, List[npt.NDArray[np.int64]],
                                                    List[npt.NDArray[np.uint8]]]:
        """Return the recent states of each leg as ``(origin, times, phases)`` (LEGS order).

        ``times`` are ticks (``by_tick``, lockstep; ``origin`` 0) or header stamps in ns
        (realtime; ``origin`` the latest first stamp of the six legs, where a bag's time
        grid starts), sorted; ``phases`` 1 = swing. See
        :func:`leg_controller.model.metrics.live_gait_window`.
        """
        times, phases = [], []
        for leg in LEGS:
            rows = np.array(self._history[leg], dtype=np.int64).reshape(-1, 3)
            rows = rows[np.argsort(rows[:, 0 if by_tick else 1], kind='stable')]
            times.append(rows[:, 0 if by_tick else 1].copy())
            phases.append(rows[:, 2].astype(np.uint8))
        origin = 0 if by_tick or len(self._first_stamp_ns) < len(LEGS) else max(
            self._first_stamp_ns.values())
        return origin, times, phases

    def recorder_restarted(self) -> None:
        """Forget the old recorder's status and counts: a new recorder writes a new bag.

        From here :meth:`expected_counts` counts what the legs published for the new bag
        (the messages before its recorder subscribed are in no bag).
        """
        self._recorder = None
        self._recorder_changed = time.monotonic()
        self._counts = {}

    def recorder_ready(self) -> bool:
        """Return True once the recorder has reported its status."""
        return self._recorder is not None

    def topic(self, leg: str) -> str:
        """Return the absolute state topic of ``leg`` in this namespace."""
        return self._state_topics[leg]

    def recorder_counts(self) -> Dict[str, int]:
        """Return the recorder's message count per topic (from its latest status)."""
        out = {}
        for k, v in (self._recorder or {}).items():
            if k.startswith('/') and v.isdigit():
                out[k] = int(v)
        return out

    def expected_counts(self) -> Dict[str, int]:
        """Return how many messages the legs published per topic, as far as seen here.

        ``from_recorder``: the recorder's own state counts are all there is to go by.
        """
        if self._from_recorder:
            return {t: n for t, n in self.recorder_counts().items()
                    if t in self._state_topics.values()}
        return dict(self._counts)

    def recorder_has(self, expected: Dict[str, int], settle_s: float = 3.0,
                     quiet_s: float = 1.2) -> bool:
        """Return True when the recorder holds ``expected`` and its counts stopped moving.

        Reaching ``expected`` is not enough (the monitor may lag the recorder), so the
        counts must also be unchanged for ``quiet_s`` (the recorder reports every 0.5 s).
        If ``expected`` is never reached (in realtime the recorder may have subscribed to a
        topic a few messages after the monitor), counts unchanged for ``settle_s`` do.
        """
        if self._recorder is None:
            return False
        quiet = time.monotonic() - self._recorder_changed
        counts = self.recorder_counts()
        if all(counts.get(t, 0) >= n for t, n in expected.items()):
            return quiet > quiet_s
        return quiet > settle_s

    def absent_summary(self) -> str:
        """Return which legs report absent neighbours (empty when none)."""
        return '; '.join(f'{leg}: {m}' for leg, m in sorted(self._absent.items()))
