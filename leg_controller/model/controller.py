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

"""The per-leg controller: one relaxation oscillator that a leg node steps once per tick.

A :class:`LegController` knows only its own leg, the model parameters and the latest states
of its neighbours, handed in by the caller; it computes with exactly the functions the
batch simulator uses (:func:`leg_controller.model.coordination.coordinate`,
:func:`~leg_controller.model.mechanisms.transition` and
:func:`~leg_controller.model.mechanisms.move`),
so a graph of six controllers fed each other's previous states equals
:func:`leg_controller.model.simulate` with the ``synchronous`` order bit for bit.
"""

from dataclasses import dataclass, replace
import math
from typing import Mapping, Optional

from leg_controller.model import mechanisms as mech
from leg_controller.model.coordination import coordinate, Influences, receiver_constants, Senders
from leg_controller.model.params import ParameterError, Params
from leg_controller.model.topology import leg_index, neighbours, ROLES, segment

POSITION_LIMIT_MM = 1000.0
"""Largest magnitude of a leg position (mm) that a received state may carry.

A leg starts within it (the leg node's ``initial_position`` range) and the oscillator keeps
it there: a stance leg lifts off at ``pep_limit_mm`` at the latest, a swing leg touches
down past its AEP target, which is at most ``target_fixed_mm`` (MODEL.md). A state beyond
it is not a leg's: it would move a receiver's AEP target (targeting follows the sender's
position) arbitrarily far.
"""

MAX_TICK = 2 ** 62
"""Largest tick a received state may carry: no run gets there (at 5 kHz it takes 29 million
years), and a tick beyond it could not be counted on from (``LegState.tick`` is uint64)."""


@dataclass(frozen=True)
class LegSnapshot:
    """One leg's state at one tick: what it publishes and what its neighbours need.

    Attributes:
        leg: leg name (L1..R3).
        tick: model tick (0 = initial state).
        swing: True in swing, False in stance.
        position_mm: position in the leg's own frame, forward positive (mm).
        retracted_mm: distance retracted since the last touch-down (mm; 0 in swing).
        retraction_velocity_mm_s: the leg's stance speed input vr (mm/s, > 0).
        protraction_velocity_mm_s: the leg's swing speed input vp (mm/s, > 0).
        pep_threshold_mm: effective PEP used in the update that produced this tick (mm).
        aep_threshold_mm: effective AEP used in that update (mm).

    """

    leg: str
    tick: int
    swing: bool
    position_mm: float
    retracted_mm: float
    retraction_velocity_mm_s: float
    protraction_velocity_mm_s: float
    pep_threshold_mm: float
    aep_threshold_mm: float

    @property
    def velocity_mm_s(self) -> float:
        """Return the signed velocity: ``-vr`` in stance, ``+vp`` in swing (mm/s)."""
        return self.protraction_velocity_mm_s if self.swing else -self.retraction_velocity_mm_s

    def validate(self) -> None:
        """Raise ``ValueError`` naming the field when a received state is unusable."""
        leg_index(self.leg)
        if not 0 <= self.tick <= MAX_TICK:
            raise ValueError(f'state of {self.leg}: tick = {self.tick} is beyond {MAX_TICK}')
        for name in ('position_mm', 'retracted_mm', 'retraction_velocity_mm_s',
                     'protraction_velocity_mm_s'):
            v = getattr(self, name)
            if not math.isfinite(v):
                raise ValueError(f'state of {self.leg}: {name} = {v!r} is not finite')
        if self.retraction_velocity_mm_s <= 0.0 or self.protraction_velocity_mm_s <= 0.0:
            raise ValueError(f'state of {self.leg}: speeds must be > 0, got vr = '
                             f'{self.retraction_velocity_mm_s!r}, vp = '
                             f'{self.protraction_velocity_mm_s!r}')
        if self.retracted_mm < 0.0:
            raise ValueError(f'state of {self.leg}: retracted_mm = {self.retracted_mm!r} < 0')
        if abs(self.position_mm) > POSITION_LIMIT_MM:
            raise ValueError(f'state of {self.leg}: position_mm = {self.position_mm!r} is '
                             f'beyond +-{POSITION_LIMIT_MM} mm')


@dataclass(frozen=True)
class StepResult:
    """The outcome of one :meth:`LegController.step`: the new state and why."""

    state: LegSnapshot
    influences: Influences
    present: Mapping[str, bool]


class LegController:
    """The oscillator of one leg (Box 2): thresholds, transition, movement.

    Args:
        leg: which leg (L1..R3).
        params: the model parameters.
        initial_position_mm: position at tick 0 (mm, leg frame).
        initial_swing: phase at tick 0 (default stance).
        retraction_velocity_mm_s: stance speed; default from ``params`` for this leg.

    """

    def __init__(self, leg: str, params: Params, initial_position_mm: float,
                 initial_swing: bool = False,
                 retraction_velocity_mm_s: Optional[float] = None) -> None:
        self.leg = leg
        self._index = leg_index(leg)
        self._segment = segment(leg)
        self._neighbours = neighbours(leg)
        if not math.isfinite(initial_position_mm):
            raise ParameterError(
                f'initial position of {leg} = {initial_position_mm!r} is not finite')
        self._set_constants(params)
        vr = (params.retraction_velocity_mm_s(leg) if retraction_velocity_mm_s is None
              else float(retraction_velocity_mm_s))
        self._check_speed(vr)
        x0 = float(initial_position_mm)
        swing0 = bool(initial_swing)
        self._state = LegSnapshot(
            leg=leg, tick=0, swing=swing0, position_mm=x0,
            retracted_mm=float(mech.initial_retracted(swing0, x0, params.aep_mm)),
            retraction_velocity_mm_s=vr,
            protraction_velocity_mm_s=params.protraction_velocity_mm_s,
            pep_threshold_mm=params.pep_mm, aep_threshold_mm=params.aep_mm)
        self._lift_off_mm = x0  # where the current or last swing began (mm)
        self.contact_touchdowns = 0
        """Swings ended by ground contact before the AEP threshold (sensory touch-down)."""

    @staticmethod
    def _check_speed(vr: float) -> None:
        if not (math.isfinite(vr) and vr > 0.0):
            raise ParameterError(f'retraction velocity = {vr!r} mm/s must be finite and > 0')

    @property
    def params(self) -> Params:
        """Return the parameters in use."""
        return self._params

    @property
    def state(self) -> LegSnapshot:
        """Return the newest snapshot of this leg, i.e. the last computed tick."""
        return self._state

    def neighbour(self, role: str) -> Optional[str]:
        """Return the name of the neighbour in ``role`` (or None)."""
        return self._neighbours[role]

    def _set_constants(self, params: Params) -> None:
        """Take ``params`` and what follows from them alone (per tick, only looked up)."""
        self._params = params
        self._receiver = receiver_constants(params, self._segment)
        # each role's frame origin, and the neutral sender that stands for an absent one
        self._origins = {role: float(params.segment_origin_mm[segment(n)])
                         for role, n in self._neighbours.items() if n is not None}
        self._absent = Senders(present=False, swing=False, position_mm=params.pep_mm,
                               retracted_mm=0.0, speed_ratio=params.retraction_ratio,
                               origin_mm=0.0)

    def set_params(self, params: Params) -> None:
        """Use new (already validated) parameters from the next tick on; keep the state."""
        self._set_constants(params)
        self._state = replace(self._state,
                              protraction_velocity_mm_s=params.protraction_velocity_mm_s)

    def set_retraction_velocity(self, vr_mm_s: float) -> None:
        """Change this leg's stance speed input from the next tick on (mm/s, > 0)."""
        vr = float(vr_mm_s)
        self._check_speed(vr)
        self._state = replace(self._state, retraction_velocity_mm_s=vr)

    def join_tick(self, tick: int) -> None:
        """Move the tick counter forward to ``tick`` without moving the leg (realtime join).

        A realtime leg that (re)starts while its neighbours are walking takes over their
        tick numbering (see :func:`leg_controller.runtime.scheduling.realtime_steps`); its
        position and phase stay as they are.
        """
        if tick < self._state.tick:
            raise ValueError(f'{self.leg}: cannot move tick {self._state.tick} back to {tick}')
        self._state = replace(self._state, tick=int(tick))

    def _senders(self, role: str, snap: Optional[LegSnapshot]) -> Senders:
        if snap is None:
            return self._absent
        expected = self._neighbours[role]
        if snap.leg != expected:
            raise ValueError(f'{self.leg}: state of {snap.leg} given as its {role} neighbour, '
                             f'expected {expected}')
        return Senders(present=True, swing=snap.swing, position_mm=snap.position_mm,
                       retracted_mm=snap.retracted_mm,
                       speed_ratio=(snap.retraction_velocity_mm_s
                                    / self._params.protraction_velocity_mm_s),
                       origin_mm=self._origins[role])

    @property
    def lift_off_mm(self) -> float:
        """Return the position (mm) where the current or last swing began (tick 0: start)."""
        return self._lift_off_mm

    def step(self, neighbour_states: Mapping[str, Optional[LegSnapshot]],
             dt_s: Optional[float] = None, contact: Optional[bool] = None) -> StepResult:
        """Compute the next tick from the neighbours' states of the current tick.

        Args:
            neighbour_states: ``{role: LegSnapshot or None}`` for the roles ``rostral``,
                ``caudal``, ``contra``; a missing role or ``None`` means absent (neutral).
                Roles the leg has no neighbour in are ignored.
            dt_s: length of this tick in s; default ``params.dt_s`` (what the reference
                simulator uses). A realtime node passes the time that really elapsed, so
                that a late timer moves the leg as far as the wall clock says.
            contact: this leg's foot touches the ground (as last reported), or ``None``
                (unknown: no report, or a stale one). Used only with
                ``params.touchdown_from_contact``: a swinging leg in contact touches down
                once ``min_swing_progress`` of its swing is done
                (:func:`~leg_controller.model.mechanisms.contact_touchdown`); unknown or
                False is the AEP threshold alone.

        """
        if dt_s is not None and not (math.isfinite(dt_s) and dt_s >= 0.0):
            raise ValueError(f'dt_s = {dt_s!r} must be a finite number of s >= 0')
        unknown = set(neighbour_states) - set(ROLES)
        if unknown:
            raise ValueError(f'unknown neighbour role(s) {sorted(unknown)}; allowed: {ROLES}')
        p = self._params
        snaps = {role: (neighbour_states.get(role) if self._neighbours[role] else None)
                 for role in ROLES}
        inf = coordinate(p, self._receiver, self._senders('rostral', snaps['rostral']),
                         self._senders('caudal', snaps['caudal']),
                         self._senders('contra', snaps['contra']))
        s = self._state
        touchdown = None
        if p.touchdown_from_contact and contact:
            touchdown = mech.contact_touchdown(True, s.position_mm, self._lift_off_mm,
                                               inf.aep_threshold_mm, p.min_swing_progress)
        swing = bool(mech.transition(s.swing, s.position_mm, s.retracted_mm,
                                     inf.pep_threshold_mm, inf.aep_threshold_mm,
                                     p.min_stroke_mm, p.pep_limit_mm, touchdown=touchdown))
        self._lift_off_mm = mech.lift_off_position(s.swing, swing, s.position_mm,
                                                   self._lift_off_mm)
        if touchdown is not None and s.swing and not swing and not (
                s.position_mm > inf.aep_threshold_mm):
            self.contact_touchdowns += 1  # the threshold alone would have kept it swinging
        dt = p.dt_s if dt_s is None else float(dt_s)
        x, r = mech.move(swing, s.position_mm, s.retracted_mm,
                         s.retraction_velocity_mm_s * dt,
                         p.protraction_velocity_mm_s * dt)
        values = Influences(
            float(inf.m1_caudal_mm), float(inf.m2_caudal_mm), float(inf.m3_rostral_mm),
            float(inf.m1_contra_mm), float(inf.m2_contra_mm), float(inf.m4_contra_mm),
            float(inf.pep_unclamped_mm), float(inf.pep_threshold_mm),
            float(inf.aep_threshold_mm))
        self._state = LegSnapshot(
            s.leg, s.tick + 1, swing, float(x), float(r), s.retraction_velocity_mm_s,
            s.protraction_velocity_mm_s, values.pep_threshold_mm, values.aep_threshold_mm)
        present = {role: snaps[role] is not None for role in ROLES}
        return StepResult(self._state, values, present)
