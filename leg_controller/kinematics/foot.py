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

"""A leg's foot target from its model state: the ground line in stance, a smooth lift in swing.

The model gives one number per leg, its position along the body axis (mm, forward
positive), and a phase. The foot follows it along the body ``x`` axis in both phases::

    x = neutral_x + stride_scale * position_mm / 1000,   y = neutral_y

so the horizontal target is as continuous as the model's position. In stance the foot is
on the ground (``z = -stance_height_m``). In swing it is lifted by
``lift * sin(pi * s) ** 2``: zero vertical speed at lift-off and touch-down, peak at
mid-swing. The swing progress ``s`` runs from 0 at the lift-off position to 1 at the leg's
AEP threshold (so AEP targeting moves the touch-down point). The threshold can jump during
a swing (targeting switches to its fixed target when the rostral leg lifts off), so ``s``
is advanced, not recomputed: each state covers the remaining ``1 - s`` in proportion to
the remaining distance to the current threshold (:func:`advance_swing_progress`). With a
constant threshold that is exactly ``(x - lift-off) / (AEP - lift-off)``; when it jumps,
``s`` and the foot do not. The lift is ``step_height_m``, limited to ``max_lift_ratio``
times the swing length planned at lift-off, so that a short swing does not raise the
foot steeply. The memory this needs (lift-off, progress, lift) is kept by
:class:`FootTrajectory`.
"""

import math
from typing import Optional, Tuple

from leg_controller.kinematics.description import RobotDescription
from leg_controller.kinematics.geometry import LegGeometry

Vec3 = Tuple[float, float, float]


def swing_lift_m(progress: float, peak_m: float) -> float:
    """Return the foot lift (m) at swing ``progress`` in [0, 1]: ``peak_m * sin(pi * s) ** 2``.

    Zero with zero slope at both ends, ``peak_m`` at mid-swing; progress outside [0, 1] is
    clipped.
    """
    s = min(1.0, max(0.0, progress))
    return peak_m * math.sin(math.pi * s) ** 2


def swing_peak_m(swing_length_m: float, step_height_m: float, max_lift_ratio: float) -> float:
    """Return the peak lift (m) of a swing ``swing_length_m`` long (m; <= 0 gives no lift)."""
    return min(step_height_m, max_lift_ratio * max(0.0, swing_length_m))


def advance_swing_progress(progress: float, previous_mm: float, position_mm: float,
                           aep_mm: float) -> float:
    """Return the swing progress after the leg moved from ``previous_mm`` to ``position_mm``.

    The remaining ``1 - progress`` shrinks in proportion to the remaining distance to
    ``aep_mm`` (the current AEP threshold): ``1 - s' = (1 - s) * (aep - x') / (aep - x)``,
    clipped so that the progress never decreases and stays at most 1. A threshold not
    ahead of ``previous_mm`` ends the swing (1).
    """
    remaining = aep_mm - previous_mm
    if not remaining > 0.0:
        return 1.0
    s = 1.0 - (1.0 - progress) * max(0.0, aep_mm - position_mm) / remaining
    return min(1.0, max(progress, s))


class FootTrajectory:
    """The foot target of one leg, one model state at a time (see the module docstring).

    Args:
        geometry: the leg (its neutral foot position).
        description: the robot (stride scale, stance and step height, lift ratio).

    """

    def __init__(self, geometry: LegGeometry, description: RobotDescription) -> None:
        self._neutral = geometry.neutral_foot_m
        self._scale_m_per_mm = description.stride_scale * 1e-3
        self._ground_z = -description.stance_height_m
        self._step_height = description.step_height_m
        self._ratio = description.max_lift_ratio
        self._last_swing: Optional[bool] = None
        self._last_position_mm = 0.0
        self._lift_off_mm = 0.0
        self._progress = 0.0
        self._peak_m = 0.0
        self._foot: Vec3 = (self._neutral[0], self._neutral[1], self._ground_z)

    @property
    def foot_m(self) -> Vec3:
        """Return the latest foot target (body frame, m): neutral stance before any state."""
        return self._foot

    @property
    def progress(self) -> float:
        """Return the progress of the current or last swing (0 at lift-off, 1 at the AEP)."""
        return self._progress

    @property
    def lift_off_mm(self) -> float:
        """Return the position (mm, model) where the current or last swing began."""
        return self._lift_off_mm

    def update(self, swing: bool, position_mm: float, aep_threshold_mm: float) -> Vec3:
        """Return the foot target (x, y, z) in the body frame (m) for the leg's new state.

        Args:
            swing: the leg swings.
            position_mm: its model position (mm, leg frame, forward positive).
            aep_threshold_mm: the effective AEP of its state (mm, leg frame).

        Raises:
            ValueError: ``position_mm`` or ``aep_threshold_mm`` is not finite.

        """
        if not (math.isfinite(position_mm) and math.isfinite(aep_threshold_mm)):
            raise ValueError(f'foot trajectory: position_mm = {position_mm!r} and '
                             f'aep_threshold_mm = {aep_threshold_mm!r} must be finite')
        if swing and self._last_swing is not True:
            # Lift-off: the last stance position (the state before the first swing state),
            # or this one when the leg starts in swing.
            self._lift_off_mm = (self._last_position_mm if self._last_swing is False
                                 else position_mm)
            self._last_position_mm = self._lift_off_mm
            self._progress = 0.0
            self._peak_m = swing_peak_m(
                (aep_threshold_mm - self._lift_off_mm) * self._scale_m_per_mm,
                self._step_height, self._ratio)
        z = self._ground_z
        if swing:
            self._progress = advance_swing_progress(
                self._progress, self._last_position_mm, position_mm, aep_threshold_mm)
            z += swing_lift_m(self._progress, self._peak_m)
        self._last_swing = bool(swing)
        self._last_position_mm = position_mm
        self._foot = (self._neutral[0] + self._scale_m_per_mm * position_mm,
                      self._neutral[1], z)
        return self._foot
