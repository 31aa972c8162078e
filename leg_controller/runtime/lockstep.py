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

"""The lockstep driver of a leg: tick k as soon as the neighbours' states of k-1 are in.

No clock: a leg starts (publishes tick 0) once every neighbour and extra subscriber is
matched, and then computes each tick the moment the inbox holds every neighbour's state of
the tick before (:class:`~leg_controller.runtime.scheduling.LockstepInbox`). Six such legs
equal :func:`leg_controller.model.simulate` (``synchronous`` order) bit for bit, because
each tick is the model's step on exactly the states ``simulate`` uses. A second copy of a
neighbour's tick (two publishers on its topic) stops the driver for good
(:attr:`LockstepDriver.conflict`).

Pure: the node converts and publishes what the driver returns; the driver never touches
ROS. Unit-tested without rclpy.
"""

from dataclasses import dataclass, field
from typing import Callable, List, Mapping, Optional, Set, Tuple

from leg_controller.model.controller import LegController, LegSnapshot, StepResult
from leg_controller.runtime.scheduling import LockstepInbox, TickConflict

Step = Callable[[Mapping[str, Optional[LegSnapshot]]], StepResult]
"""One model tick with the neighbours' states (the node adds its foot contact)."""

TICK_REFUSALS = {'stale': 'state_stale_tick', 'ahead': 'state_tick_jump'}
"""Rejection kind (the node's ``rejected_<kind>`` counter) per refusal of the inbox."""


@dataclass
class Offered:
    """What a neighbour's state did to a lockstep leg."""

    rejected: Optional[Tuple[str, str]] = None
    """``(kind, detail)`` of a refused state (counted, not used), or None."""
    conflict: Optional[TickConflict] = None
    """The second copy that stopped the driver just now, or None."""
    steps: List[StepResult] = field(default_factory=list)
    """The ticks it made possible, in order (to publish)."""


class LockstepDriver:
    """The lockstep ticks of one leg (see the module docstring).

    Args:
        controller: the leg's model-core controller (stepped here only through ``step``).
        roles: ``{role: neighbour leg}`` of the roles with a neighbour.
        max_ticks: stop computing after this tick (0: never).
        step: computes one tick (:data:`Step`).

    """

    def __init__(self, controller: LegController, roles: Mapping[str, str], max_ticks: int,
                 step: Step) -> None:
        self._controller = controller
        self._roles = dict(roles)
        self._max_ticks = int(max_ticks)
        self._step = step
        self._inbox = LockstepInbox(self._roles, max_ahead=1)
        self.started = False
        self.stopped = False
        self.conflict: Optional[TickConflict] = None
        self._progress_tick = -1

    @property
    def finished(self) -> bool:
        """Return True once the last tick (``max_ticks``) is computed."""
        return bool(self._max_ticks) and self._controller.state.tick >= self._max_ticks

    def start(self) -> List[StepResult]:
        """Start (tick 0 is the current state, published by the caller first); return steps."""
        self.started = True
        return self.advance()

    def stop(self) -> None:
        """Compute nothing more (states are still judged)."""
        self.stopped = True

    def offer(self, role: str, snapshot: LegSnapshot) -> Offered:
        """Take a neighbour's (valid, right-leg) state; return what it did."""
        if self.conflict is not None:
            return Offered()
        needed = self._controller.state.tick
        refusal = self._inbox.refusal(role, snapshot, needed)
        if refusal in TICK_REFUSALS:
            return Offered(rejected=(TICK_REFUSALS[refusal], f'{self._roles[role]} sent tick '
                                     f'{snapshot.tick} while tick {needed} is needed '
                                     f'({refusal})'))
        try:
            self._inbox.offer(role, snapshot, needed)
        except TickConflict as exc:
            self.conflict = exc
            self.stop()
            return Offered(conflict=exc)
        except OverflowError as exc:
            return Offered(rejected=('state_tick_jump', str(exc)))
        return Offered(steps=self.advance())

    def advance(self) -> List[StepResult]:
        """Compute every tick whose neighbour states are all in; return them in order."""
        out: List[StepResult] = []
        if not self.started or self.stopped:
            return out
        while not self.finished:
            states = self._inbox.take(self._controller.state.tick)
            if states is None:
                break
            out.append(self._step(states))
        return out

    def stalled(self) -> Optional[Set[str]]:
        """Return what a leg without progress since the last call waits for, else None.

        None: it advanced since the last call, it is stopped or finished. Else the roles
        whose state of the needed tick is missing (empty before the start: it waits for
        its subscribers).
        """
        tick = self._controller.state.tick
        if self.stopped or self.finished:
            return None
        if self.started and tick != self._progress_tick:
            self._progress_tick = tick  # it advanced during the last period
            return None
        return set(self._inbox.missing(tick)) if self.started else set()
