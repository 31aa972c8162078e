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

"""Walking speed commands: the ``geometry_msgs/Twist`` on ``/cmd_vel`` as stance speeds.

In this kinematic model a leg in stance moves backward relative to the body at its
retraction speed ``vr``, so the body moves forward at ``vr``: ``linear.x`` (m/s) is the
body speed and sets ``vr = 1000 * linear.x`` mm/s. Turning with ``angular.z`` (rad/s,
positive = counter-clockwise, to the left) makes the outer side faster: a side whose feet
are ``y`` mm from the body axis gets ``vr = 1000 * linear.x -/+ angular.z * y`` (left -,
right +). Each leg's ``retraction_scale`` factor applies on top. The result is limited to
``[min_ratio, max_ratio] * vp``; a command outside is clamped, and the caller is told.
"""

from dataclasses import dataclass

from leg_controller.model.params import ParameterError, Params
from leg_controller.model.topology import leg_index, segment, side

MIN_RATIO = 0.05
"""Smallest commanded ``vr / vp`` (a standing insect is not modelled: see the README)."""
MAX_RATIO = 1.0
"""Largest commanded ``vr / vp`` (the paper's range ends at the tripod, 1.0)."""


@dataclass(frozen=True)
class SpeedCommand:
    """One leg's stance speed from a Twist: the value used and whether it was limited."""

    retraction_velocity_mm_s: float
    requested_mm_s: float
    clamped: bool


def retraction_from_twist(params: Params, leg: str, linear_x_m_s: float,
                          angular_z_rad_s: float, min_ratio: float = MIN_RATIO,
                          max_ratio: float = MAX_RATIO) -> SpeedCommand:
    """Return the stance speed of ``leg`` for a body velocity command (see module doc)."""
    for name, v in (('linear.x', linear_x_m_s), ('angular.z', angular_z_rad_s)):
        if not (isinstance(v, (int, float)) and v == v and abs(v) != float('inf')):
            raise ParameterError(f'cmd_vel {name} = {v!r} is not a finite number')
    if not 0.0 < min_ratio <= max_ratio:
        raise ParameterError(f'speed limits must satisfy 0 < min_ratio <= max_ratio, got '
                             f'{min_ratio!r}, {max_ratio!r}')
    i = leg_index(leg)
    lateral = params.foot_lateral_mm[segment(leg)]
    sign = -1.0 if side(leg) == 'L' else 1.0
    requested = (1000.0 * linear_x_m_s + sign * angular_z_rad_s * lateral) \
        * params.retraction_scale[i]
    lo = min_ratio * params.protraction_velocity_mm_s
    hi = max_ratio * params.protraction_velocity_mm_s
    used = min(max(requested, lo), hi)
    return SpeedCommand(used, requested, used != requested)
