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

A body moving forward at ``v`` (``linear.x``) while turning at ``w`` (``angular.z``,
positive counter-clockwise, to the left) moves a point fixed on the ground, seen from the
body at ``(x, y)`` (``x`` forward, ``y`` left), at ``-(v - w * y, w * x)`` in the body
frame. A stance foot moves backward along the body axis only (the model has one position
per leg; the foot keeps its lateral place ``y``), so each leg is given the backward speed
of that ground point's forward component::

    vr = (1000 * linear.x - angular.z * y_mm) / body_mm_per_model_mm * retraction_scale

with ``y_mm`` the lateral place of the leg's stance foot (left positive) in body mm and
``body_mm_per_model_mm`` how far the body moves per model mm of stance travel
(:class:`TwistGeometry`). Turning left slows the left legs and speeds up the right ones;
the speed ratio of a right and a left leg is ``(v + w * y) / (v - w * y)`` for feet at
``+-y``. The sideways component ``w * x`` of a front or rear foot is not produced: those
feet scrub sideways while the body turns (the middle legs, at ``x`` near 0, do not).

Two meanings of the units (:func:`retraction_from_twist`):

- **model units** (no robot description, the default): the kinematic model's own body,
  ``body_mm_per_model_mm = 1`` and ``y_mm = +-foot_lateral_mm`` of the leg's segment, so
  ``vr = 1000 * linear.x -/+ angular.z * foot_lateral_mm`` (left -, right +);
- **a robot** (a :class:`~leg_controller.kinematics.description.RobotDescription`): the
  robot's body velocity, ``body_mm_per_model_mm = stride_scale`` and ``y_mm`` the neutral
  foot's ``y`` (:func:`leg_controller.kinematics.body_twist.twist_geometry`), so straight
  ahead ``vr = 1000 * linear.x / stride_scale``.

The result is limited to ``[min_ratio, max_ratio] * vp``; a command outside is clamped, and
the caller is told.
"""

from dataclasses import dataclass
import math
from typing import Optional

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


@dataclass(frozen=True)
class TwistGeometry:
    """Where one leg's stance foot is, and what a model mm is on the body (see module doc).

    Attributes:
        foot_y_mm: lateral place of the stance foot in the body frame (body mm, left
            positive).
        body_mm_per_model_mm: body travel per model mm of stance travel (> 0; 1 in model
            units, ``stride_scale`` on a robot).

    """

    foot_y_mm: float
    body_mm_per_model_mm: float

    def __post_init__(self) -> None:
        """Reject a non-finite place or a scale that is not a positive number."""
        if not math.isfinite(self.foot_y_mm):
            raise ParameterError(f'foot_y_mm = {self.foot_y_mm!r} is invalid; allowed: a '
                                 'finite number (mm)')
        if not (math.isfinite(self.body_mm_per_model_mm) and self.body_mm_per_model_mm > 0.0):
            raise ParameterError(f'body_mm_per_model_mm = {self.body_mm_per_model_mm!r} is '
                                 'invalid; allowed: a finite number > 0')


def model_twist_geometry(params: Params, leg: str) -> TwistGeometry:
    """Return the model-unit geometry of ``leg``: ``y = +-foot_lateral_mm``, scale 1."""
    lateral = params.foot_lateral_mm[segment(leg)]
    return TwistGeometry(lateral if side(leg) == 'L' else -lateral, 1.0)


def retraction_from_twist(params: Params, leg: str, linear_x_m_s: float,
                          angular_z_rad_s: float, min_ratio: float = MIN_RATIO,
                          max_ratio: float = MAX_RATIO,
                          geometry: Optional[TwistGeometry] = None) -> SpeedCommand:
    """Return the stance speed of ``leg`` for a body velocity command (see module doc).

    Args:
        params: the model parameters (``vp``, ``retraction_scale``, ``foot_lateral_mm``).
        leg: the leg (L1..R3).
        linear_x_m_s: forward body speed (m/s).
        angular_z_rad_s: turning rate (rad/s, positive to the left).
        min_ratio: smallest ``vr / vp`` produced (> 0).
        max_ratio: largest ``vr / vp`` produced (>= ``min_ratio``).
        geometry: the leg's :class:`TwistGeometry`; default model units
            (:func:`model_twist_geometry`).

    Raises:
        ParameterError: a command that is not a finite number, or limits out of order.
        ValueError: an unknown leg.

    """
    for name, v in (('linear.x', linear_x_m_s), ('angular.z', angular_z_rad_s)):
        if not (isinstance(v, (int, float)) and v == v and abs(v) != float('inf')):
            raise ParameterError(f'cmd_vel {name} = {v!r} is not a finite number')
    if not 0.0 < min_ratio <= max_ratio:
        raise ParameterError(f'speed limits must satisfy 0 < min_ratio <= max_ratio, got '
                             f'{min_ratio!r}, {max_ratio!r}')
    i = leg_index(leg)
    g = model_twist_geometry(params, leg) if geometry is None else geometry
    requested = ((1000.0 * linear_x_m_s - angular_z_rad_s * g.foot_y_mm)
                 / g.body_mm_per_model_mm) * params.retraction_scale[i]
    lo = min_ratio * params.protraction_velocity_mm_s
    hi = max_ratio * params.protraction_velocity_mm_s
    used = min(max(requested, lo), hi)
    return SpeedCommand(used, requested, used != requested)
