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

"""Heading hold: the body's odometry yaw fed back into the turning rate of ``cmd_vel``.

The gait of the model is not perfectly symmetric on a physical body: the simulated hexapod
yaws by a few degrees over a straight walk. The hold keeps a reference heading that
follows the commanded turning rate, and adds a proportional correction of the yaw error
to that rate::

    yaw_ref(t) = yaw(t0) + integral of w_cmd dt           (from the first update on)
    e = wrap(yaw_ref - yaw),  |e| <= max_error_rad         (the reference is dragged along
                                                            when the body cannot follow)
    angular.z = w_cmd + clip(gain_per_s * e, -max_correction_rad_s, +max_correction_rad_s)

``w_cmd`` of the interval between two updates is the one given at the earlier update (the
command that was in force). The forward speed is passed through unchanged. Pure Python,
no rclpy: the ``hexapod_bridge`` node (parameter ``heading_hold``) and the closed-loop
simulation (:mod:`leg_controller.experiments.closedloop`) use it alike.
"""

from dataclasses import dataclass
import math
from typing import Optional

DEFAULT_GAIN_PER_S = 8.0
"""Default proportional gain: rad/s of turning per rad of heading error (1/s)."""
DEFAULT_MAX_CORRECTION_RAD_S = 0.3
"""Default largest correction of the turning rate (rad/s)."""
DEFAULT_MAX_ERROR_RAD = 0.5
"""Default largest heading error kept (rad): beyond it the reference follows the body."""


def wrap_angle_rad(angle_rad: float) -> float:
    """Return ``angle_rad`` wrapped into ``[-pi, pi)``."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def heading_correction_rad_s(error_rad: float, gain_per_s: float,
                             max_correction_rad_s: float) -> float:
    """Return ``clip(gain_per_s * error_rad, -max, +max)``: the turning rate added (rad/s)."""
    return max(-max_correction_rad_s, min(max_correction_rad_s, gain_per_s * error_rad))


def _check(name: str, value: float, low: float, low_open: bool) -> float:
    v = float(value)
    ok = math.isfinite(v) and (v > low if low_open else v >= low)
    if not ok:
        raise ValueError(f'{name} = {value!r} is invalid; allowed: a finite number '
                         f'{">" if low_open else ">="} {low:g}')
    return v


@dataclass(frozen=True)
class HeadingHoldOutput:
    """One update of the hold.

    Attributes:
        angular_z_rad_s: the corrected turning rate to command (rad/s).
        error_rad: heading error ``wrap(yaw_ref - yaw)`` after the windup limit (rad).
        correction_rad_s: what was added to the commanded rate (rad/s).
        limited: the correction was cut to ``max_correction_rad_s``, or the error to
            ``max_error_rad``.

    """

    angular_z_rad_s: float
    error_rad: float
    correction_rad_s: float
    limited: bool


class HeadingHold:
    """The heading hold's state (reference heading) and control law (module docstring).

    Args:
        gain_per_s: proportional gain (1/s, >= 0; 0 passes the command through).
        max_correction_rad_s: largest correction (rad/s, > 0).
        max_error_rad: largest heading error kept (rad, > 0).

    Raises:
        ValueError: a constant out of its range (named, with what is allowed).

    """

    def __init__(self, gain_per_s: float = DEFAULT_GAIN_PER_S,
                 max_correction_rad_s: float = DEFAULT_MAX_CORRECTION_RAD_S,
                 max_error_rad: float = DEFAULT_MAX_ERROR_RAD) -> None:
        self.set_gains(gain_per_s, max_correction_rad_s)
        self._max_error = _check('max_error_rad', max_error_rad, 0.0, True)
        self._reference: Optional[float] = None
        self._last_time_s = 0.0
        self._last_command = 0.0

    def set_gains(self, gain_per_s: float, max_correction_rad_s: float) -> None:
        """Change the gain and the correction limit (validated; the reference is kept)."""
        gain = _check('gain_per_s', gain_per_s, 0.0, False)
        limit = _check('max_correction_rad_s', max_correction_rad_s, 0.0, True)
        self._gain, self._max_correction = gain, limit

    @property
    def reference_rad(self) -> Optional[float]:
        """Return the reference heading (rad, wrapped), or None before the first update."""
        return None if self._reference is None else wrap_angle_rad(self._reference)

    def reset(self) -> None:
        """Forget the reference: the next update takes the body's yaw as the heading."""
        self._reference = None

    def update(self, yaw_rad: float, time_s: float,
               angular_z_rad_s: float) -> HeadingHoldOutput:
        """Return the corrected turning rate for the body's ``yaw_rad`` at ``time_s``.

        Args:
            yaw_rad: measured heading of the body (rad, odometry yaw).
            time_s: time of the measurement (s); a time not after the previous one
                advances the reference by nothing.
            angular_z_rad_s: the turning rate asked for from now on (rad/s).

        Raises:
            ValueError: an argument that is not a finite number.

        """
        for name, v in (('yaw_rad', yaw_rad), ('time_s', time_s),
                        ('angular_z_rad_s', angular_z_rad_s)):
            if not math.isfinite(v):
                raise ValueError(f'heading hold: {name} = {v!r} is not a finite number')
        if self._reference is None:
            self._reference = float(yaw_rad)
        elif time_s > self._last_time_s:
            self._reference = wrap_angle_rad(
                self._reference + self._last_command * (time_s - self._last_time_s))
        self._last_time_s = float(time_s)
        self._last_command = float(angular_z_rad_s)
        error = wrap_angle_rad(self._reference - yaw_rad)
        limited = abs(error) > self._max_error
        if limited:
            error = math.copysign(self._max_error, error)
            self._reference = yaw_rad + error
        correction = heading_correction_rad_s(error, self._gain, self._max_correction)
        limited = limited or abs(correction) < abs(self._gain * error)
        return HeadingHoldOutput(angular_z_rad_s + correction, error, correction, limited)
