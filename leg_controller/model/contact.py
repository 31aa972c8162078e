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

"""A leg's foot contact as an input: the wire report, its freshness, stance contact losses.

Pure Python and NumPy, no rclpy. What a leg node does with ``hexapod/foot_contacts``
(``coordinator_msgs/FootContacts``), as rules unit-tested without ROS:

- :func:`own_contact` validates a report (equal lengths, known and distinct leg names,
  finite forces >= 0) and returns this leg's entry; a malformed report raises.
- :class:`ContactWatch` keeps the newest report of one leg. A report older than
  ``timeout_s`` is stale: the contact is then unknown (``None``), and
  :meth:`~leg_controller.model.LegController.step` falls back to the AEP threshold alone,
  as with ``touchdown_from_contact`` off, until a fresh report arrives. It also counts
  stance contact losses (:func:`contact_lost`).
- A stance leg *loses* contact when its foot, having touched the ground since the leg's
  touch-down, reports no contact while the leg is still in stance. A foot that has not
  touched the ground yet is not lost: on the simulated body every leg that touches down at
  its AEP threshold has its foot in the air for a few ticks (the servos lag the target),
  which is no event. An episode is a run of consecutive lost ticks.
"""

import math
from typing import Any, Optional, Sequence, Tuple

import numpy as np

from leg_controller.model.topology import LEGS


def own_contact(leg: str, legs: Sequence[str], contact: Sequence[bool],
                normal_force_n: Sequence[float]) -> Tuple[bool, float]:
    """Return ``(contact, normal force N)`` of ``leg`` from the arrays of a contact report.

    Raises:
        ValueError: naming what is wrong: the arrays differ in length, a leg name is
            unknown or repeated, a force is not finite or negative, or ``leg`` is missing.

    """
    n = len(legs)
    if len(contact) != n or len(normal_force_n) != n:
        raise ValueError(f'foot contacts: {n} legs, {len(contact)} contact flags and '
                         f'{len(normal_force_n)} normal forces; allowed: one of each per leg')
    names = [str(name) for name in legs]
    unknown = [name for name in names if name not in LEGS]
    if unknown:
        raise ValueError(f'foot contacts: unknown leg name(s) {unknown!r}; allowed: '
                         f'{", ".join(LEGS)}')
    if len(set(names)) != n:
        raise ValueError(f'foot contacts: a leg is named twice in {names!r}')
    for name, force in zip(names, normal_force_n):
        f = float(force)
        if not (math.isfinite(f) and f >= 0.0):
            raise ValueError(f'foot contacts: normal force of {name} = {f!r} N; allowed: a '
                             'finite number >= 0')
    if leg not in names:
        raise ValueError(f'foot contacts: no entry for {leg} (legs {names!r})')
    i = names.index(leg)
    return bool(contact[i]), float(normal_force_n[i])


def stance_loaded(swing: Any, contact: Any, loaded: Any) -> Any:
    """Return whether each leg's foot touched the ground since its touch-down (False in swing).

    ``loaded`` is the previous value; bool scalars or arrays.
    """
    return np.logical_and(np.logical_not(swing), np.logical_or(loaded, contact))


def contact_lost(swing: Any, contact: Any, loaded: Any) -> Any:
    """Return True where a stance leg's foot, loaded since touch-down, reports no contact."""
    return np.logical_and(np.logical_and(np.logical_not(swing), np.logical_not(contact)),
                          loaded)


class ContactWatch:
    """The foot contact of one leg as a leg node receives it (see the module docstring).

    Args:
        timeout_s: a report older than this (s, node clock) is stale.

    """

    def __init__(self, timeout_s: float) -> None:
        if not (math.isfinite(timeout_s) and timeout_s > 0.0):
            raise ValueError(f'contact timeout {timeout_s!r} s must be a finite number > 0')
        self._timeout = float(timeout_s)
        self._contact = False
        self._heard_s: Optional[float] = None
        self._loaded = False
        self._lost = False
        self.reports = 0
        """Reports taken (valid ones)."""
        self.losses = 0
        """Episodes of stance contact loss observed."""

    @property
    def timeout_s(self) -> float:
        """Return the staleness limit (s)."""
        return self._timeout

    def heard(self, contact: bool, now_s: float) -> None:
        """Take a valid report of this leg's foot at ``now_s`` (s)."""
        self._contact = bool(contact)
        self._heard_s = float(now_s)
        self.reports += 1

    def age_s(self, now_s: float) -> Optional[float]:
        """Return the age of the newest report (s), or None before the first."""
        return None if self._heard_s is None else now_s - self._heard_s

    def fresh(self, now_s: float) -> bool:
        """Return True when a report is at most ``timeout_s`` old."""
        age = self.age_s(now_s)
        return age is not None and age <= self._timeout

    def contact(self, now_s: float) -> Optional[bool]:
        """Return the foot's contact, or None when unknown (no report, or a stale one)."""
        return self._contact if self.fresh(now_s) else None

    def observe(self, swing: bool, contact: Optional[bool]) -> bool:
        """Follow the leg through a tick in phase ``swing``; return True when a loss begins.

        An unknown contact (``None``) neither loads a foot nor loses it, and ends an
        episode (a later loss counts again).
        """
        if contact is None:
            self._lost = False
            self._loaded = self._loaded and not swing
            return False
        lost = bool(contact_lost(swing, contact, self._loaded))
        self._loaded = bool(stance_loaded(swing, contact, self._loaded))
        began = lost and not self._lost
        self._lost = lost
        if began:
            self.losses += 1
        return began
