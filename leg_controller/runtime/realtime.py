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

"""The realtime driver of a leg: ticks by the clock, paced against the neighbours.

Each timer callback takes the latest neighbour states (:class:`NeighbourWatch`: who is
present), and once the start gate is open (:class:`StartGate`: coupled both ways) computes
the ticks the clock says are due (:class:`TickClock`), at most ``max_lead`` ahead of any
present neighbour and joining them when far behind (:func:`realtime_steps`). Ticks are all
``1 / rate_hz`` long (:func:`realtime_dt_s`), so a tick number is a model time every leg
shares. A waiting leg repeats its state every ``neighbour_timeout_s / 5`` (a heartbeat), so
that its own neighbours do not take it for absent.

Pure: the node takes the messages, logs and publishes what :meth:`RealtimeDriver.tick`
returns; the driver never touches ROS. Unit-tested without rclpy.
"""

from dataclasses import dataclass, field
import math
from typing import Callable, List, Mapping, Optional, Tuple

from leg_controller.model.controller import LegController, LegSnapshot, StepResult
from leg_controller.model.params import ParameterError
from leg_controller.runtime.scheduling import (
    GateDecision, NeighbourWatch, realtime_steps, StartGate, TickClock)

Step = Callable[[Mapping[str, Optional[LegSnapshot]]], StepResult]
"""One model tick with the neighbours' states (the node adds its foot contact)."""

DT_REL_TOL = 1e-6
"""How closely a given ``dt_s`` must equal ``1 / rate_hz`` (relative) for a realtime leg."""


def realtime_dt_s(rate_hz: float, dt_s: Optional[float] = None) -> float:
    """Return the tick of a realtime leg, ``1 / rate_hz``; refuse a ``dt_s`` that differs.

    ``dt_s``: the model's ``dt_s`` where one was given (a params file, ``-p``), else None.

    Raises:
        ParameterError: ``dt_s`` differs from ``1 / rate_hz`` (naming both and what to do).

    """
    tick = 1.0 / float(rate_hz)
    if dt_s is not None and not math.isclose(float(dt_s), tick, rel_tol=DT_REL_TOL):
        raise ParameterError(
            f"parameter 'dt_s' = {float(dt_s)!r} differs from 1 / rate_hz = {tick!r} "
            f'(rate_hz = {float(rate_hz)!r}): a realtime leg ticks every 1 / rate_hz; '
            f'remove dt_s from the params file (or set it to {tick!r}), or set rate_hz to '
            f'{1.0 / float(dt_s)!r}')
    return tick


@dataclass
class RealtimeTick:
    """What one timer callback of a realtime leg does (the node logs and publishes it)."""

    first: bool = False
    """Publish the initial state (tick 0) first: the leg's first callback."""
    changes: List[Tuple[str, bool]] = field(default_factory=list)
    """Presence changes ``(role, now_present)`` of the neighbours."""
    opened: Optional[GateDecision] = None
    """The start gate opened in this callback (with how), or None."""
    joined: Optional[Tuple[int, int]] = None
    """``(from tick, to tick)`` when the leg joined its neighbours' numbering."""
    steps: List[StepResult] = field(default_factory=list)
    """The ticks computed, in order (to publish)."""
    heartbeat: bool = False
    """Publish the current state again (waiting: "still at this tick")."""


class RealtimeDriver:
    """The realtime ticks of one leg (see the module docstring).

    Args:
        controller: the leg's model-core controller (stepped here only through ``step``).
        roles: ``{role: neighbour leg}`` of the roles with a neighbour.
        rate_hz: tick rate.
        max_lead: most ticks ahead of a present neighbour.
        max_steps: most ticks computed in one callback.
        join_after_s: model time behind that makes a neighbour joining (and a leg join).
        neighbour_timeout_s: silence that makes a neighbour absent (s).
        start_wait_s: longest wait of the start gate (s).
        step: computes one tick (:data:`Step`).

    """

    def __init__(self, controller: LegController, roles: Mapping[str, str], *,
                 rate_hz: float, max_lead: int, max_steps: int, join_after_s: float,
                 neighbour_timeout_s: float, start_wait_s: float, step: Step) -> None:
        self._controller = controller
        self._roles = dict(roles)
        self._max_lead, self._max_steps = int(max_lead), int(max_steps)
        self._step = step
        # a neighbour more than join_after_s of ticks behind is joining (not waited for);
        # at most that many ticks are caught up after a pause
        self._join_after = max(1, int(math.ceil(join_after_s * rate_hz)))
        self.clock = TickClock(1.0 / rate_hz, self._join_after)
        self.heartbeat_s = neighbour_timeout_s / 5.0
        self.watch = NeighbourWatch(self._roles, neighbour_timeout_s)
        self.gate = StartGate(list(self._roles), start_wait_s)
        self.started = False
        self.joins = 0
        self.ticks_skipped = 0
        self.waiting_for: List[str] = []
        """Legs that hold this one back (or that it is not coupled to yet)."""
        self._last_publish_s = 0.0

    def heard(self, role: str, snapshot: LegSnapshot, now_s: float,
              sent_s: Optional[float] = None) -> None:
        """Record a neighbour's (valid, right-leg) state received at ``now_s``."""
        self.watch.heard(role, snapshot, now_s, sent_s)

    def _heartbeat(self, out: RealtimeTick, now_s: float) -> None:
        if now_s - self._last_publish_s >= self.heartbeat_s:
            out.heartbeat = True
            self._last_publish_s = now_s

    def tick(self, now_s: float, hears_me: Callable[[], Mapping[str, bool]]) -> RealtimeTick:
        """Do one timer callback at ``now_s``, after :meth:`heard` for what arrived.

        ``hears_me()``: per role, whether that neighbour's node subscribes to this leg's
        state (asked by the start gate only, see :class:`StartGate`).
        """
        out = RealtimeTick()
        if not self.started:
            self.started = out.first = True
            self._last_publish_s = now_s
        out.changes = self.watch.update(now_s)
        if not self.gate.is_open:
            heard = {role: snap is not None for role, snap in self.watch.states().items()}
            decision = self.gate.check(now_s, heard, hears_me)
            if not decision.open:
                self.waiting_for = [self._roles[r] for r in decision.missing]
                self._heartbeat(out, now_s)
                return out
            self.waiting_for = []
            self.clock.start(self._controller.state.tick, now_s)
            out.opened = decision
        states = self.watch.states(now_s)
        present = [(role, snap) for role, snap in states.items() if snap is not None]
        own = self._controller.state.tick
        pacing = realtime_steps(own, self.clock.due(own, now_s),
                                [snap.tick for _, snap in present], max_lead=self._max_lead,
                                max_steps=self._max_steps, join_after=self._join_after)
        if pacing.join_tick is not None:
            self.joins += 1
            self.ticks_skipped += pacing.join_tick - own
            out.joined = (own, pacing.join_tick)
            self._controller.join_tick(pacing.join_tick)
            self.clock.start(pacing.join_tick, now_s)
        self.waiting_for = [self._roles[present[i][0]] for i in pacing.waiting_for]
        for _ in range(pacing.steps):
            out.steps.append(self._step(states))
            self._last_publish_s = now_s
        if pacing.steps == 0:
            self._heartbeat(out, now_s)
        return out
