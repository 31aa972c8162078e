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
- :class:`PublisherWatch`: a neighbour's state topic with more than one publisher.
- :func:`realtime_steps` and :class:`TickClock`: in ``realtime`` mode, how many ticks a
  leg computes at a timer callback (due by the clock, but never more than a few ahead of a
  present neighbour; a leg far behind joins its neighbours' tick numbering).
- :class:`StartGate`: in ``realtime`` mode, when a (re)started leg begins to step: once it
  hears every neighbour and every neighbour subscribes to it, or after a longest wait.
"""

from collections import deque
from dataclasses import dataclass, fields
from typing import Callable, Deque, Dict, List, Mapping, Optional, Sequence, Tuple

from leg_controller.model.controller import LegSnapshot


def realtime_tick_s(now_s: float, last_tick_s: Optional[float], nominal_s: float,
                    max_tick_s: float) -> float:
    """Return the time a realtime step integrates: the time that really elapsed, limited.

    Used by the hexapod bridge for its joint speed limit (realtime legs step in nominal
    ticks, see :class:`TickClock`). A late timer callback integrates the time that passed,
    but at most ``max(max_tick_s, nominal_s)``; a clock that went backwards gives 0; the
    first call (``last_tick_s`` None) is nominal.
    """
    if last_tick_s is None:
        return nominal_s
    return min(max(now_s - last_tick_s, 0.0), max(max_tick_s, nominal_s))


class TickClock:
    """Which tick the clock says a realtime leg should have reached.

    Counts nominal ticks of ``dt_s`` from a start (tick, time). A leg that fell behind
    (it waited for a neighbour, or its process stalled) may owe at most ``max_debt`` ticks:
    beyond that the clock's count is moved forward, so that after a long pause the graph
    does not race to catch up with all of it. A clock that goes backwards owes nothing.
    """

    def __init__(self, dt_s: float, max_debt: int) -> None:
        if not dt_s > 0.0:
            raise ValueError(f'dt_s = {dt_s!r} must be > 0')
        if max_debt < 1:
            raise ValueError(f'max_debt = {max_debt} must be at least 1')
        self._dt = float(dt_s)
        self._max_debt = int(max_debt)
        self._tick0: Optional[int] = None
        self._t0 = 0.0

    def start(self, tick: int, now_s: float) -> None:
        """Count from ``tick`` at ``now_s`` (at the first tick, and when a leg joins)."""
        self._tick0, self._t0 = int(tick), float(now_s)

    def due(self, own_tick: int, now_s: float) -> int:
        """Return how many ticks ``own_tick`` is behind the clock at ``now_s`` (>= 0)."""
        tick0 = self._tick0
        if tick0 is None:
            tick0, self._t0 = int(own_tick), float(now_s)
        behind = tick0 + int((now_s - self._t0) / self._dt + 1e-9) - own_tick
        if behind > self._max_debt:
            tick0 -= behind - self._max_debt
            behind = self._max_debt
        self._tick0 = tick0
        return max(0, behind)


@dataclass(frozen=True)
class Pacing:
    """What a realtime leg does at one timer callback (:func:`realtime_steps`).

    Attributes:
        join_tick: the tick to move the counter to first (a leg far behind all its present
            neighbours joins their numbering), or ``None``.
        steps: how many model ticks to compute now (0 = wait).
        waiting_for: indices (into the ``neighbour_ticks`` given) of the neighbours that
            hold this leg back.

    """

    join_tick: Optional[int]
    steps: int
    waiting_for: Tuple[int, ...]


def realtime_steps(own_tick: int, due_ticks: int, neighbour_ticks: Sequence[int], *,
                   max_lead: int, max_steps: int, join_after: int) -> Pacing:
    """Return how a realtime leg paces itself against the clock and its neighbours.

    Realtime ticks are all one nominal ``dt`` long, so a tick number is a model time that
    every leg shares. A leg computes the ticks the clock says are due (``due_ticks``, at
    most ``max_steps`` per callback), but never gets more than ``max_lead`` ticks ahead of
    a present neighbour (the latest tick heard from it): it waits for a neighbour that is
    slower or stalled, and the neighbour, when it goes on, catches up. So a stall of one
    process shifts no leg against its neighbours by more than ``max_lead`` ticks; the
    graph as a whole goes at the pace of its slowest leg (``bench/bench_stall.py`` measures
    how the model itself answers a shift of one leg against its neighbours).

    A neighbour more than ``join_after`` ticks behind is not waited for (it is joining: a
    restarted leg begins at tick 0); a leg more than ``join_after`` behind every present
    neighbour joins them at the slowest one's tick. ``neighbour_ticks`` are those of the
    present neighbours only (absent ones, silent for longer than the timeout, never hold
    a leg back).
    """
    for name, value in (('max_lead', max_lead), ('max_steps', max_steps),
                        ('join_after', join_after)):
        if value < 1:
            raise ValueError(f'{name} = {value} must be at least 1')
    join: Optional[int] = None
    if neighbour_ticks and min(neighbour_ticks) > own_tick + join_after:
        join = min(neighbour_ticks)
        own_tick = join
        due_ticks = min(due_ticks, 1)
    allowed = max_steps
    waiting: List[int] = []
    for i, tick in enumerate(neighbour_ticks):
        if own_tick - tick > join_after:
            continue  # joining: not waited for
        room = tick + max_lead - own_tick
        if room < 1:
            waiting.append(i)
        allowed = min(allowed, room)
    return Pacing(join, max(0, min(due_ticks, allowed)), tuple(waiting))


class TickConflict(ValueError):
    """A lockstep neighbour's tick arrived a second time: two publishers on its topic.

    In lockstep every leg publishes each tick exactly once on a reliable topic, so a second
    state of a tick the receiver holds or has just used can only come from a second
    publisher (another graph with the same domain and namespace, or a forger). Using either
    copy would walk on another robot's messages, so the receiver stops.

    Attributes:
        role: the receiver's role of the neighbour (``caudal``, ...).
        leg: the neighbour's leg.
        tick: the tick that came twice.
        differing: names of the :class:`LegSnapshot` fields in which the two copies differ
            (empty: an identical duplicate).

    """

    def __init__(self, role: str, leg: str, tick: int, differing: Sequence[str]) -> None:
        self.role, self.leg, self.tick = role, leg, int(tick)
        self.differing = tuple(differing)
        what = (f'conflicting with the first copy in {", ".join(self.differing)}'
                if self.differing else 'an identical duplicate')
        super().__init__(f'{role} neighbour {leg} sent tick {self.tick} twice ({what}): a '
                         'second publisher on its state topic (another graph on this ROS '
                         'domain and namespace?)')


def differing_fields(first: LegSnapshot, second: LegSnapshot) -> List[str]:
    """Return the names of the fields in which two snapshots differ (in field order)."""
    return [f.name for f in fields(LegSnapshot)
            if getattr(first, f.name) != getattr(second, f.name)]


class LockstepInbox:
    """Neighbour states of a lockstep leg, buffered by tick until all of one tick are in.

    A state of a tick the inbox holds already, or of the tick it handed out last for that
    role (:meth:`take`), is a second copy: :meth:`refusal` calls it ``'duplicate'`` (equal
    to the first) or ``'conflicting'``, and :meth:`offer` raises :class:`TickConflict`.
    Older ticks are ``'stale'`` and only counted: they cannot be compared any more (and a
    copy that old disturbs nothing).

    Args:
        roles: ``{role: neighbour leg}`` of the roles the receiver has a neighbour in.
        max_buffered: most ticks held per role; more means a neighbour ran impossibly far
            ahead (lockstep keeps neighbours within a few ticks), so :meth:`offer` refuses.
        max_ahead: a state more than this many ticks beyond the one needed next is refused
            (counted in ``ahead``); None: no limit. In lockstep a neighbour is at most one
            tick ahead (it needs the receiver's tick k to compute its own k + 1), so a leg
            node uses 1.

    """

    def __init__(self, roles: Mapping[str, str], max_buffered: int = 10_000,
                 max_ahead: Optional[int] = None) -> None:
        if max_ahead is not None and max_ahead < 0:
            raise ValueError(f'max_ahead = {max_ahead} must be >= 0 (or None)')
        self._roles = dict(roles)
        self._by_role: Dict[str, Dict[int, LegSnapshot]] = {r: {} for r in self._roles}
        self._last_taken: Dict[str, LegSnapshot] = {}
        self._max = max_buffered
        self._max_ahead = max_ahead
        self.stale = 0
        self.ahead = 0

    def _first_copy(self, role: str, tick: int) -> Optional[LegSnapshot]:
        """Return the state of ``tick`` of ``role`` held or handed out last, if any."""
        held = self._by_role[role].get(tick)
        if held is not None:
            return held
        last = self._last_taken.get(role)
        return last if last is not None and last.tick == tick else None

    def refusal(self, role: str, snapshot: LegSnapshot, next_needed_tick: int) -> Optional[str]:
        """Return why :meth:`offer` would refuse the state, or None if it would keep it.

        Reasons: ``'duplicate'`` / ``'conflicting'`` (a second copy of a tick held or just
        used, equal to / different from the first), ``'stale'`` (older than
        ``next_needed_tick`` otherwise), ``'ahead'`` (beyond ``max_ahead``).

        Raises:
            ValueError: unknown role, or the state is of another leg than the role's.

        """
        return self._judge(role, snapshot, next_needed_tick)[0]

    def _judge(self, role: str, snapshot: LegSnapshot, next_needed_tick: int
               ) -> Tuple[Optional[str], Optional[LegSnapshot]]:
        """Return (the reason of :meth:`refusal`, the first copy of a second one)."""
        if role not in self._roles:
            raise ValueError(f'no neighbour in role {role!r}; roles: {sorted(self._roles)}')
        if snapshot.leg != self._roles[role]:
            raise ValueError(f'state of {snapshot.leg} offered as {role}, expected '
                             f'{self._roles[role]}')
        first = self._first_copy(role, snapshot.tick)
        if first is not None:
            return ('conflicting' if differing_fields(first, snapshot) else 'duplicate'), first
        if snapshot.tick < next_needed_tick:
            return 'stale', None
        if self._max_ahead is not None and snapshot.tick > next_needed_tick + self._max_ahead:
            return 'ahead', None
        return None, None

    def offer(self, role: str, snapshot: LegSnapshot, next_needed_tick: int) -> bool:
        """Store a neighbour's state; return False (and count it) when it is not needed.

        ``next_needed_tick`` is the tick the receiver needs next; older states are stale.

        Raises:
            TickConflict: a second copy of a tick held or just used (see the class).
            OverflowError: more than ``max_buffered`` ticks held for the role.

        """
        reason, first = self._judge(role, snapshot, next_needed_tick)
        if first is not None:
            raise TickConflict(role, snapshot.leg, snapshot.tick,
                               differing_fields(first, snapshot))
        if reason == 'stale':
            self.stale += 1
            return False
        if reason == 'ahead':
            self.ahead += 1
            return False
        box = self._by_role[role]
        if len(box) >= self._max:
            raise OverflowError(f'{role} neighbour {snapshot.leg} is more than {self._max} '
                                f'ticks ahead')
        box[snapshot.tick] = snapshot
        return True

    def take(self, tick: int) -> Optional[Dict[str, LegSnapshot]]:
        """Return and remove ``{role: state of tick}`` if every neighbour's is in, else None.

        The states handed out are kept (one per role) until the next take, so that a second
        copy of them is still recognised.
        """
        if any(tick not in box for box in self._by_role.values()):
            return None
        out = {role: box.pop(tick) for role, box in self._by_role.items()}
        self._last_taken.update(out)
        return out

    def missing(self, tick: int) -> List[str]:
        """Return the roles whose state of ``tick`` is not in yet (empty: :meth:`take` can)."""
        return [role for role, box in self._by_role.items() if tick not in box]

    def buffered(self) -> Dict[str, int]:
        """Return the number of buffered states per role."""
        return {role: len(box) for role, box in self._by_role.items()}


class PublisherWatch:
    """Which neighbour state topics have more than one publisher, and when that changes.

    Each neighbour's state topic has one publisher, the neighbour. A second one is another
    graph on the same domain and namespace (or a forger): its states mix with the real ones.
    A leg node counts the publishers of each neighbour topic at a low rate and reports the
    starts and ends of such episodes (:meth:`update`).
    """

    def __init__(self, roles: Sequence[str]) -> None:
        self._counts: Dict[str, int] = {role: 0 for role in roles}

    def update(self, counts: Mapping[str, int]) -> List[Tuple[str, int, bool]]:
        """Record the publisher counts ``{role: n}``; return the changes as (role, n, many).

        A change is a role whose topic now has more than one publisher (``many`` True) or
        has gone back to at most one (``many`` False); roles not in ``counts`` keep theirs.
        """
        changes = []
        for role, n in counts.items():
            before = self._counts[role]
            self._counts[role] = int(n)
            if (n > 1) != (before > 1):
                changes.append((role, int(n), n > 1))
        return changes

    def counts(self) -> Dict[str, int]:
        """Return the latest publisher count per role."""
        return dict(self._counts)

    def crowded(self) -> List[str]:
        """Return the roles whose topic has more than one publisher now."""
        return [role for role, n in self._counts.items() if n > 1]


@dataclass
class _Seen:
    last_s: Optional[float] = None
    sent_s: Optional[float] = None
    present: bool = False
    snapshot: Optional[LegSnapshot] = None


class NeighbourWatch:
    """Latest states of a realtime leg's neighbours, and who counts as absent.

    Silence is counted only while this leg listens: when two :meth:`update` calls are more
    than ``deaf_after_s`` apart, this leg itself was stalled (stopped with SIGSTOP, starved
    of CPU), heard nothing in between for that reason, and that time does not count toward
    its neighbours' silence. Otherwise a leg that resumes after a freeze longer than
    ``timeout_s`` would take every live neighbour for absent before it had a chance to hear
    from it. A neighbour that died meanwhile is found ``timeout_s`` of listening later.

    Args:
        roles: ``{role: neighbour leg}``.
        timeout_s: a neighbour not heard from for longer than this (while listening) is
            absent.
        age_window: how many ages of used states :meth:`age_percentiles_ms` looks at.
        deaf_after_s: a gap between updates longer than this is a stall of this leg;
            default ``timeout_s / 5``.

    """

    def __init__(self, roles: Mapping[str, str], timeout_s: float,
                 age_window: int = 2000, deaf_after_s: Optional[float] = None) -> None:
        if not timeout_s > 0.0:
            raise ValueError(f'neighbour timeout {timeout_s!r} s must be > 0')
        deaf = timeout_s / 5.0 if deaf_after_s is None else float(deaf_after_s)
        if not 0.0 < deaf <= timeout_s:
            raise ValueError(f'deaf_after_s = {deaf_after_s!r} s must be > 0 and at most the '
                             f'timeout {timeout_s!r} s')
        self._roles = dict(roles)
        self._timeout = float(timeout_s)
        self._deaf_after = deaf
        self._last_update_s: Optional[float] = None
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
        """Re-evaluate presence at ``now_s``; return ``[(role, now_present)]`` that changed.

        Call it at every tick, after :meth:`heard` for what arrived since the last one.
        """
        last = self._last_update_s
        self._last_update_s = now_s
        if last is not None and now_s - last > self._deaf_after:
            # This leg did not listen for that long: nobody's silence. Also what it heard
            # just before it stopped (after the last update) counts as heard now.
            deaf = now_s - last
            for seen in self._seen.values():
                if seen.last_s is not None:
                    seen.last_s = min(now_s, seen.last_s + deaf)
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


@dataclass(frozen=True)
class GateDecision:
    """What :meth:`StartGate.check` decided (``open`` False: keep waiting)."""

    open: bool
    unheard: Tuple[str, ...] = ()
    """Roles not heard from (when the gate opened on the time limit, or while waiting)."""
    not_hearing: Tuple[str, ...] = ()
    """Roles whose leg does not subscribe to this leg's state (asked only once every
    neighbour is heard, or at the time limit; () before that)."""
    waited_s: float = 0.0

    @property
    def missing(self) -> Tuple[str, ...]:
        """Return the roles this leg is not coupled to (either way), in role order."""
        return tuple(dict.fromkeys(self.unheard + self.not_hearing))

    def describe(self, legs: Mapping[str, str]) -> str:
        """Return ``L2 (caudal: not heard, does not subscribe), ...`` for the missing roles.

        ``legs``: ``{role: neighbour leg}``.
        """
        parts = []
        for role in self.missing:
            why = [w for w, bad in (('not heard', role in self.unheard),
                                    ('does not subscribe', role in self.not_hearing)) if bad]
            parts.append(f'{legs[role]} ({role}: {", ".join(why)})')
        return ', '.join(parts)


class StartGate:
    """Realtime: a leg steps only once it is coupled both ways to its neighbours.

    A leg that starts (or is restarted into a walking graph) publishes its initial state at
    once, but computes its first tick only when it has heard a state from every neighbour
    and every neighbour subscribes to its own state, or after ``wait_s``, whichever is
    first. Discovering a new process can take seconds, and not the same time in both
    directions; a leg that stepped meanwhile would walk uncoupled and be coupled at an
    arbitrary phase when the discovery completes. From random phases the model itself
    overlaps ipsilateral swings for a few steps in some runs (measured with
    :func:`~leg_controller.model.simulate`), while a leg coupled from its first tick does
    not. A neighbour that is absent for good (a leg of another host not started yet) costs
    ``wait_s`` once; ``wait_s`` 0 steps at once.

    Args:
        roles: the roles of this leg's neighbours.
        wait_s: longest wait (s, node clock), >= 0.

    """

    def __init__(self, roles: Sequence[str], wait_s: float) -> None:
        if not wait_s >= 0.0:
            raise ValueError(f'start wait {wait_s!r} s must be >= 0')
        self._roles = tuple(roles)
        self._wait_s = float(wait_s)
        self._since_s: Optional[float] = None
        self._decision: Optional[GateDecision] = None

    @property
    def wait_s(self) -> float:
        """Return the longest wait in s."""
        return self._wait_s

    @property
    def is_open(self) -> bool:
        """Return whether the gate has opened (it stays open)."""
        return self._decision is not None

    @property
    def decision(self) -> Optional[GateDecision]:
        """Return how the gate opened, or None while it is closed."""
        return self._decision

    def check(self, now_s: float, heard: Mapping[str, bool],
              hears_me: Callable[[], Mapping[str, bool]]) -> GateDecision:
        """Decide at ``now_s`` from who was heard and who subscribes; the first call starts.

        ``heard[role]``: a state of that neighbour is present; ``hears_me()`` returns, per
        role, whether that neighbour's node subscribes to this leg's state (a graph query:
        called only once every neighbour is heard, or at the time limit to say who was
        missing). Missing roles count as False. Once open, the gate stays open and returns
        the decision that opened it.
        """
        if self._decision is not None:
            return self._decision
        if self._since_s is None:
            self._since_s = now_s
        waited = max(0.0, now_s - self._since_s)
        unheard = tuple(r for r in self._roles if not heard.get(r, False))
        timed_out = waited >= self._wait_s
        deaf: Tuple[str, ...] = ()
        if not unheard or timed_out:
            subscribed = hears_me()
            deaf = tuple(r for r in self._roles if not subscribed.get(r, False))
        decision = GateDecision(not unheard and not deaf or timed_out, unheard, deaf, waited)
        if decision.open:
            self._decision = decision
        return decision
