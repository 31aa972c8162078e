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


"""What a leg node decides without ROS: run-time parameter rules, foot contacts, reports.

:class:`~leg_controller.nodes.leg_node.LegControllerNode` is wiring: it declares the
parameters, takes the messages and publishes; the rules live here and are unit-tested
without rclpy. The parameter tables (:mod:`leg_controller.tables`) sit above this layer and
are passed in where a rule needs them.
"""

from dataclasses import dataclass
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

from leg_controller.model.contact import ContactWatch, own_contact
from leg_controller.model.controller import LegSnapshot
from leg_controller.model.params import Params, SPECS
from leg_controller.runtime.realtime import RealtimeDriver, RealtimeTick
from leg_controller.schema import check_value, ParameterError, Spec

REJECTIONS = ('state_invalid', 'state_wrong_leg', 'state_stale_tick', 'state_tick_jump',
              'cmd_vel_invalid', 'foot_contacts_invalid')
"""Kinds of rejected messages, each counted on ``/diagnostics`` as ``rejected_<kind>``:
a ``LegState`` that fails validation (a non-finite field, a phase other than STANCE or
SWING, an unknown leg, a speed <= 0, a negative retracted distance, a position beyond
:data:`~leg_controller.model.controller.POSITION_LIMIT_MM`, a tick beyond
:data:`~leg_controller.model.controller.MAX_TICK`), one of another leg than the topic's,
in lockstep one of a tick passed before the last one used, one more than one tick ahead; a
``Twist`` whose ``linear.x`` or ``angular.z`` is not finite; a ``FootContacts`` whose arrays
differ in length, that names an unknown leg or one twice, carries a non-finite or negative
force, or has no entry for this leg. In realtime, old, repeated and far-ahead ticks are not
refused. A second copy of a held or just used tick is not a rejection: it stops a lockstep
leg (see :mod:`leg_controller.nodes.leg_node`)."""

LogLine = Tuple[str, str]
"""``(level, text)`` for the node's logger: level ``'info'`` or ``'warning'``."""


def speed_ratios(low: float, high: float) -> Tuple[float, float]:
    """Return the ``cmd_vel`` speed-ratio limits ``(min, max)``; refuse ``min > max``."""
    low, high = float(low), float(high)
    if low > high:
        raise ParameterError(f"parameter 'min_speed_ratio' = {low!r} must not exceed "
                             f"'max_speed_ratio' = {high!r}")
    return low, high


def cmd_vel_description(path: str, old: str, old_name: str) -> Tuple[str, Optional[str]]:
    """Return the robot description file of ``cmd_vel`` and a deprecation warning (or None).

    ``path`` is ``cmd_vel_description_file``, ``old`` the deprecated ``old_name``.

    Raises:
        ParameterError: both are given and differ.

    """
    if not old:
        return path, None
    if path and path != old:
        raise ParameterError(f"parameters 'cmd_vel_description_file' = {path!r} and "
                             f"'{old_name}' = {old!r} differ; give only "
                             "'cmd_vel_description_file'")
    return old, (f"parameter '{old_name}' of a leg is deprecated (removed in the release "
                 "after 0.3.0): call it 'cmd_vel_description_file' (for the bridge and the "
                 "simulator 'description_file' is the robot, '' the built-in one)")


def changed_parameters(params: Params, ratios: Tuple[float, float],
                       changes: Iterable[Tuple[str, Any]], specs: Mapping[str, Spec]
                       ) -> Tuple[Params, Tuple[float, float]]:
    """Return the model parameters and speed ratios that a run-time change would give.

    ``changes``: ``(name, value)`` pairs; names not in ``specs`` (the leg node's table) are
    rclpy's own (``use_sim_time``) and ignored. ``params`` is returned itself when no
    model parameter changes.

    Raises:
        ParameterError: a value outside its range or a broken cross-parameter rule.

    """
    model: Dict[str, Any] = {}
    limits = {'min_speed_ratio': ratios[0], 'max_speed_ratio': ratios[1]}
    for name, raw in changes:
        spec = specs.get(name)
        if spec is None:
            continue
        value = check_value(name, spec, raw)
        if name in SPECS:
            model[name] = value
        elif name in limits:
            limits[name] = float(value)  # type: ignore[arg-type]
    return (params.replace(**model) if model else params,
            speed_ratios(limits['min_speed_ratio'], limits['max_speed_ratio']))


class LegContacts:
    """A leg's own foot contact from ``hexapod/foot_contacts``, fresh or stale, per tick."""

    def __init__(self, leg: str, timeout_s: float) -> None:
        self.leg = leg
        self.watch = ContactWatch(timeout_s)
        self._fresh = False

    def heard(self, legs: Sequence[str], contact: Sequence[bool],
              normal_force_n: Sequence[float], now_s: float) -> None:
        """Take a report; raise ValueError for a malformed one (see :data:`REJECTIONS`)."""
        own, _force = own_contact(self.leg, legs, contact, normal_force_n)
        self.watch.heard(own, now_s)

    def for_tick(self, state: LegSnapshot, now_s: float) -> Tuple[Optional[bool], List[LogLine]]:
        """Return the contact for the tick from ``state`` (None: no or a stale report).

        The log lines say when reports start or stop arriving, and a contact lost in
        stance (counted in :attr:`watch`).
        """
        lines: List[LogLine] = []
        if self.watch.reports == 0:
            return None, lines  # no contact source at all: nothing to check, nothing to say
        contact = self.watch.contact(now_s)
        fresh = contact is not None
        if fresh != self._fresh:
            self._fresh = fresh
            lines.append(('info', 'foot contacts arriving') if fresh else (
                'warning', f'no foot contact report for more than {self.watch.timeout_s:g} '
                's: touch-down at the AEP threshold alone until one arrives'))
        if self.watch.observe(state.swing, contact):
            lines.append(('warning', f'{self.leg} lost ground contact in stance at tick '
                          f'{state.tick} (position {state.position_mm:.2f} mm); counted on '
                          '/diagnostics as stance_contact_losses'))
        return contact, lines

    def describe(self, now_s: float) -> str:
        """Return ``none``, ``fresh`` or ``stale`` for the diagnostics."""
        if self.watch.reports == 0:
            return 'none'
        return 'fresh' if self.watch.fresh(now_s) else 'stale'


def tick_log(tick: RealtimeTick, roles: Mapping[str, str], driver: RealtimeDriver,
             now_s: float) -> List[LogLine]:
    """Return what a realtime leg logs for one timer callback of its driver."""
    lines: List[LogLine] = []
    for role, present in tick.changes:
        if present:
            lines.append(('info', f'{role} neighbour {roles[role]} is back'))
        elif driver.watch.age_s(role, now_s) is not None:
            lines.append(('warning', f'{role} neighbour {roles[role]} not heard from for more '
                          f'than {driver.watch.timeout_s:.3f} s: treated as absent (neutral)'))
    if tick.opened is not None and tick.opened.missing:  # opened on the time limit
        lines.append(('warning', f'stepping after waiting {tick.opened.waited_s:.3f} s '
                      f'(start_wait_s) without coupling to {tick.opened.describe(roles)}'))
    elif tick.opened is not None:
        lines.append(('info', f'coupled to all neighbours after {tick.opened.waited_s:.3f} s: '
                      'stepping'))
    if tick.joined is not None:
        lines.append(('info', f'joining the neighbours at tick {tick.joined[1]} (was at '
                      f'{tick.joined[0]})'))
    return lines


@dataclass(frozen=True)
class LegReport:
    """The ``/diagnostics`` status of a leg: level, message and key/value pairs."""

    warn: bool
    error: bool
    message: str
    values: List[Tuple[str, str]]


def leg_report(*, mode: str, state: LegSnapshot, roles: Mapping[str, str],
               started: bool, realtime: Optional[RealtimeDriver], failure: Optional[str],
               crowded: Sequence[str], publishers: Mapping[str, int], speed_limited: bool,
               touchdown_from_contact: bool, contacts: LegContacts, contact_touchdowns: int,
               published: Mapping[str, int], rejected: Mapping[str, int],
               now_s: float) -> LegReport:
    """Return a leg's diagnostics (the node publishes them once a second and on changes)."""
    rt = realtime
    absent = rt.watch.absent() if rt is not None else []
    if failure is not None:
        message = failure
    elif crowded:
        message = 'more than one publisher on the state topic of ' + ', '.join(
            f'{roles[r]} ({r})' for r in crowded)
    elif absent:
        message = 'absent neighbour(s): ' + ', '.join(f'{roles[r]} ({r})' for r in absent)
    else:
        message = ('waiting to start' if not started
                   else 'all neighbours present' if rt is None or rt.gate.is_open
                   else 'waiting to couple to every neighbour')
    values = [('mode', mode), ('tick', str(state.tick)),
              ('retraction_velocity_mm_s', f'{state.retraction_velocity_mm_s:.3f}'),
              ('speed_limited', str(speed_limited).lower()),
              ('bad_messages', str(sum(rejected.values()))),
              ('touchdown_from_contact', str(touchdown_from_contact).lower()),
              ('foot_contacts', contacts.describe(now_s)),
              ('contact_touchdowns', str(contact_touchdowns)),
              ('stance_contact_losses', str(contacts.watch.losses))]
    values += [(f'{kind}_published', str(n)) for kind, n in published.items()]
    values += [(f'rejected_{kind}', str(n)) for kind, n in rejected.items()]
    if rt is not None:
        p50, p99 = rt.watch.age_percentiles_ms(50.0, 99.0)
        values += [('waiting_for', ' '.join(rt.waiting_for)), ('joins', str(rt.joins)),
                   ('ticks_skipped_by_joins', str(rt.ticks_skipped)),
                   ('neighbour_age_p50_ms', f'{p50:.3f}'),
                   ('neighbour_age_p99_ms', f'{p99:.3f}')]
    for role, leg in roles.items():
        age = rt.watch.age_s(role, now_s) if rt is not None else None
        values.append((f'{role}', leg))
        values.append((f'{role}_present', str(role not in absent).lower()))
        values.append((f'{role}_publishers', str(publishers[role])))
        if age is not None:
            values.append((f'{role}_age_ms', f'{age * 1e3:.1f}'))
    return LegReport(warn=bool(absent or crowded), error=failure is not None,
                     message=message, values=values)
