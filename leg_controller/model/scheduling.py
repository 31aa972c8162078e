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

"""Pure bookkeeping of a leg node: the lockstep inbox and neighbour liveness.

No rclpy here, so the rules a leg node follows are unit-tested without a ROS graph:

- :class:`LockstepInbox`: in ``lockstep`` mode a node computes tick k as soon as it holds
  the states of tick k-1 of all its neighbours; states arrive in any order and early.
- :class:`NeighbourWatch`: in ``realtime`` mode a neighbour not heard from for
  ``timeout_s`` is absent (its influences neutral) until it is heard from again.
"""

from collections import deque
from dataclasses import dataclass
from typing import Deque, Dict, List, Mapping, Optional, Tuple

from leg_controller.model.controller import LegSnapshot


def realtime_tick_s(now_s: float, last_tick_s: Optional[float], nominal_s: float,
                    max_tick_s: float) -> float:
    """Return the length of a realtime tick: the time that really elapsed, limited.

    A late timer callback moves the leg by the wall (or ROS) time that passed, but by at
    most ``max(max_tick_s, nominal_s)``; a clock that went backwards gives 0; the first
    tick (``last_tick_s`` None) is nominal. The limit bounds how far a leg moves between
    two looks at its neighbours: after a stall it resumes where it stopped instead of
    jumping ahead unheard, at the price of walking slower than the clock while a process
    cannot keep its rate (measurements behind the default: bench/README.md).
    """
    if last_tick_s is None:
        return nominal_s
    return min(max(now_s - last_tick_s, 0.0), max(max_tick_s, nominal_s))


class LockstepInbox:
    """Neighbour states of a lockstep leg, buffered by tick until all of one tick are in.

    Args:
        roles: ``{role: neighbour leg}`` of the roles the receiver has a neighbour in.
        max_buffered: most ticks held per role; more means a neighbour ran impossibly far
            ahead (lockstep keeps neighbours within a few ticks), so :meth:`offer` refuses.

    """

    def __init__(self, roles: Mapping[str, str], max_buffered: int = 10_000) -> None:
        self._roles = dict(roles)
        self._by_role: Dict[str, Dict[int, LegSnapshot]] = {r: {} for r in self._roles}
        self._max = max_buffered
        self.duplicates = 0
        self.stale = 0

    def offer(self, role: str, snapshot: LegSnapshot, next_needed_tick: int) -> bool:
        """Store a neighbour's state; return False (and count it) when it is not needed.

        ``next_needed_tick`` is the tick the receiver needs next; older states are stale.
        """
        if role not in self._roles:
            raise ValueError(f'no neighbour in role {role!r}; roles: {sorted(self._roles)}')
        if snapshot.leg != self._roles[role]:
            raise ValueError(f'state of {snapshot.leg} offered as {role}, expected '
                             f'{self._roles[role]}')
        box = self._by_role[role]
        if snapshot.tick < next_needed_tick:
            self.stale += 1
            return False
        if snapshot.tick in box:
            self.duplicates += 1
            return False
        if len(box) >= self._max:
            raise OverflowError(f'{role} neighbour {snapshot.leg} is more than {self._max} '
                                f'ticks ahead')
        box[snapshot.tick] = snapshot
        return True

    def take(self, tick: int) -> Optional[Dict[str, LegSnapshot]]:
        """Return and remove ``{role: state of tick}`` if every neighbour's is in, else None."""
        if any(tick not in box for box in self._by_role.values()):
            return None
        return {role: box.pop(tick) for role, box in self._by_role.items()}

    def buffered(self) -> Dict[str, int]:
        """Return the number of buffered states per role."""
        return {role: len(box) for role, box in self._by_role.items()}


@dataclass
class _Seen:
    last_s: Optional[float] = None
    sent_s: Optional[float] = None
    present: bool = False
    snapshot: Optional[LegSnapshot] = None


class NeighbourWatch:
    """Latest states of a realtime leg's neighbours, and who counts as absent.

    Args:
        roles: ``{role: neighbour leg}``.
        timeout_s: a neighbour not heard from for longer than this is absent.

    """

    def __init__(self, roles: Mapping[str, str], timeout_s: float,
                 age_window: int = 2000) -> None:
        if not timeout_s > 0.0:
            raise ValueError(f'neighbour timeout {timeout_s!r} s must be > 0')
        self._roles = dict(roles)
        self._timeout = float(timeout_s)
        self._seen = {role: _Seen() for role in self._roles}
        self._ages: Deque[float] = deque(maxlen=age_window)

    @property
    def timeout_s(self) -> float:
        """Return the timeout in s."""
        return self._timeout

    def heard(self, role: str, snapshot: LegSnapshot, now_s: float,
              sent_s: Optional[float] = None) -> None:
        """Record a state received at ``now_s`` (s, node clock).

        ``sent_s``: when the sender computed it (its header stamp, same clock), from which
        the age of the state at use is measured; presence is judged by ``now_s`` alone, so
        that a sender whose clock is off is still heard.
        """
        seen = self._seen[role]
        seen.last_s = now_s
        seen.sent_s = now_s if sent_s is None else sent_s
        seen.snapshot = snapshot

    def update(self, now_s: float) -> List[Tuple[str, bool]]:
        """Re-evaluate presence at ``now_s``; return ``[(role, now_present)]`` that changed."""
        changes = []
        for role, seen in self._seen.items():
            present = seen.last_s is not None and now_s - seen.last_s <= self._timeout
            if present != seen.present:
                seen.present = present
                changes.append((role, present))
        return changes

    def states(self, now_s: Optional[float] = None) -> Dict[str, Optional[LegSnapshot]]:
        """Return ``{role: latest state, or None while absent}`` (after :meth:`update`).

        With ``now_s``, the ages of the states handed out (``now_s`` minus when the sender
        computed them) are kept for :meth:`age_percentiles_ms`: how old neighbour
        information is when it is used.
        """
        out = {role: (s.snapshot if s.present else None) for role, s in self._seen.items()}
        if now_s is not None:
            for s in self._seen.values():
                if s.present and s.sent_s is not None:
                    self._ages.append(now_s - s.sent_s)
        return out

    def age_percentiles_ms(self, *percentiles: float) -> List[float]:
        """Return percentiles (0..100) of the ages of the states used recently, in ms."""
        if not self._ages:
            return [float('nan')] * len(percentiles)
        ordered = sorted(self._ages)
        n = len(ordered)
        return [ordered[min(n - 1, int(round(p / 100.0 * (n - 1))))] * 1e3 for p in percentiles]

    def age_s(self, role: str, now_s: float) -> Optional[float]:
        """Return how old the latest state of ``role`` is (s), or None if never heard."""
        last = self._seen[role].last_s
        return None if last is None else now_s - last

    def absent(self) -> List[str]:
        """Return the roles currently absent."""
        return [role for role, s in self._seen.items() if not s.present]
