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

"""The bookkeeping of the ``hexapod_bridge`` node, without rclpy: when to compute, with what.

- ``lockstep``: a command is computed for each tick of which all six leg states are in
  (states may arrive in any order and early). A bridge started after the legs begins at
  the first tick that every leg can still provide. The control period is the difference
  of the header stamps of consecutive ticks (the legs stamp tick k with ``k * dt_s``).
  A leg that stops publishing stalls the bridge, as it stalls the lockstep legs
  themselves; it is reported missing after ``leg_timeout_s``.
- ``realtime``: :meth:`BridgeCore.tick` (from the node's timer) computes a command from the
  newest state of every leg; a leg not heard from for ``leg_timeout_s`` is absent and
  keeps its last foot target (:class:`~leg_controller.runtime.scheduling.NeighbourWatch`).

Times are seconds on the node's clock. Latency (what the node reports): from the header
stamp of the newest state used to the publication in ``realtime``; in ``lockstep``, where
stamps are model time, from the arrival of the state that completed the tick.
"""

from collections import deque
from dataclasses import dataclass
import math
from typing import Deque, Dict, List, Optional, Tuple

import numpy as np

from leg_controller.kinematics.description import RobotDescription
from leg_controller.kinematics.joints import JointCommand, JointCommander
from leg_controller.model.controller import LegSnapshot
from leg_controller.model.topology import LEGS
from leg_controller.runtime.modes import MODES
from leg_controller.runtime.scheduling import NeighbourWatch, realtime_tick_s


@dataclass(frozen=True)
class BridgeTick:
    """One computed command and what it came from.

    Attributes:
        command: the joint targets and what was clamped, limited or held.
        period_s: the control period it stands for (s): ``time_from_start`` of a
            trajectory point.
        tick: the model tick of the states (lockstep), or the count of realtime ticks.
        reference_s: the time latency is measured from (node clock, s; see the module).

    """

    command: JointCommand
    period_s: float
    tick: int
    reference_s: float


@dataclass
class _Heard:
    snapshot: LegSnapshot
    received_s: float
    stamp_s: float


class BridgeCore:
    """Schedules the bridge's commands (see the module docstring).

    Args:
        description: the robot.
        mode: ``'lockstep'`` or ``'realtime'``.
        period_s: realtime: the timer period ``1 / rate_hz``; lockstep: the period used
            until two consecutive ticks give one from their stamps (s, > 0).
        leg_timeout_s: a leg silent for longer is missing (s, > 0).
        max_tick_s: realtime: the velocity limit integrates the time since the previous
            tick, but at most this long (s).
        max_buffered: lockstep: most ticks held per leg; older ones are dropped (counted).
        latency_window: how many recent latencies the percentiles cover.

    """

    def __init__(self, description: RobotDescription, mode: str, period_s: float,
                 leg_timeout_s: float, max_tick_s: float = 0.05, max_buffered: int = 1000,
                 latency_window: int = 2000) -> None:
        if mode not in MODES:
            raise ValueError(f'mode {mode!r} is not one of {", ".join(MODES)}')
        if not (math.isfinite(period_s) and period_s > 0.0):
            raise ValueError(f'period_s = {period_s!r} must be a positive number of s')
        self._mode = mode
        self._period_s = float(period_s)
        self._max_tick_s = float(max_tick_s)
        self._max_buffered = int(max_buffered)
        self.commander = JointCommander(description)
        self._watch = NeighbourWatch({leg: leg for leg in LEGS}, leg_timeout_s)
        self._boxes: Dict[str, Dict[int, _Heard]] = {leg: {} for leg in LEGS}
        self._stamps: Dict[str, float] = {}
        self._next_tick: Optional[int] = None
        self._last_stamp_s: Optional[float] = None
        self._last_tick_s: Optional[float] = None
        self._ticks = 0
        self._latencies: Deque[float] = deque(maxlen=latency_window)
        self.bad_states = 0
        self.stale_states = 0
        self.dropped_states = 0

    @property
    def mode(self) -> str:
        """Return ``'lockstep'`` or ``'realtime'``."""
        return self._mode

    @property
    def ticks(self) -> int:
        """Return the number of commands computed."""
        return self._ticks

    def reject(self) -> None:
        """Count a state the node could not use (malformed, NaN, wrong topic)."""
        self.bad_states += 1

    def offer(self, snapshot: LegSnapshot, received_s: float,
              stamp_s: float) -> List[BridgeTick]:
        """Take a leg's state; return the commands it completes (lockstep), else ``[]``.

        Args:
            snapshot: a validated state (``LegSnapshot.validate`` passed).
            received_s: when it arrived (node clock, s).
            stamp_s: its header stamp (s).

        """
        self._watch.heard(snapshot.leg, snapshot, received_s, stamp_s)
        self._stamps[snapshot.leg] = stamp_s
        if self._mode == 'realtime':
            return []
        if self._next_tick is not None and snapshot.tick < self._next_tick:
            self.stale_states += 1
            return []
        box = self._boxes[snapshot.leg]
        if snapshot.tick in box:
            self.stale_states += 1
            return []
        box[snapshot.tick] = _Heard(snapshot, received_s, stamp_s)
        if len(box) > self._max_buffered:
            del box[min(box)]
            self.dropped_states += 1
        if self._next_tick is None:
            if any(not b for b in self._boxes.values()):
                return []
            self._next_tick = max(min(b) for b in self._boxes.values())
            for b in self._boxes.values():
                for t in [t for t in b if t < self._next_tick]:
                    del b[t]
        out: List[BridgeTick] = []
        while all(self._next_tick in b for b in self._boxes.values()):
            heard = {leg: b.pop(self._next_tick) for leg, b in self._boxes.items()}
            stamp = max(h.stamp_s for h in heard.values())
            period = self._period_s
            if self._last_stamp_s is not None and stamp > self._last_stamp_s:
                period = stamp - self._last_stamp_s
            self._last_stamp_s = stamp
            command = self.commander.update({leg: h.snapshot for leg, h in heard.items()},
                                            period)
            out.append(BridgeTick(command, period, self._next_tick,
                                  max(h.received_s for h in heard.values())))
            self._ticks += 1
            self._next_tick += 1
        return out

    def tick(self, now_s: float) -> BridgeTick:
        """Realtime: return the command from the newest state of every present leg."""
        if self._mode != 'realtime':
            raise ValueError('BridgeCore.tick() is for realtime mode; lockstep commands come '
                             'from offer()')
        self._watch.update(now_s)
        dt = realtime_tick_s(now_s, self._last_tick_s, self._period_s, self._max_tick_s)
        if not dt > 0.0:
            dt = self._period_s
        self._last_tick_s = now_s
        states = self._watch.states()
        command = self.commander.update(states, dt)
        stamps = [self._stamps[leg] for leg, s in states.items() if s is not None]
        reference = max(stamps) if stamps else now_s
        self._ticks += 1
        return BridgeTick(command, self._period_s, self._ticks, reference)

    def missing(self, now_s: float) -> Tuple[str, ...]:
        """Return the legs not heard from for longer than ``leg_timeout_s`` (or never)."""
        self._watch.update(now_s)
        absent = set(self._watch.absent())
        return tuple(leg for leg in LEGS if leg in absent)

    def ever_heard(self, leg: str) -> bool:
        """Return True once a state of ``leg`` has been taken."""
        return leg in self._stamps

    def record_latency(self, latency_s: float) -> None:
        """Keep one command latency (s) for :meth:`latency_percentiles_ms`."""
        if math.isfinite(latency_s):
            self._latencies.append(latency_s)

    def latency_percentiles_ms(self, *percentiles: float) -> List[float]:
        """Return percentiles (0..100) of the recent command latencies in ms (NaN if none)."""
        if not self._latencies:
            return [math.nan] * len(percentiles)
        values = np.asarray(self._latencies, dtype=np.float64) * 1e3
        return [float(v) for v in np.percentile(values, percentiles)]
