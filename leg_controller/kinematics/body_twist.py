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

"""A robot's body velocity on ``cmd_vel``: the leg geometry that turns a Twist into stance speeds.

With a robot description the Twist on ``cmd_vel`` is the robot's body velocity (m/s,
rad/s). The bridge puts a stance foot at ``neutral_foot_m + stride_scale * position`` along
the body axis (:mod:`leg_controller.kinematics.foot`), so a model mm of stance travel is
``stride_scale`` robot mm and the foot stays at its neutral ``y``: the conversion of
:func:`leg_controller.model.command.retraction_from_twist` with

    ``y_mm = 1000 * neutral_foot_m[1]``,  ``body_mm_per_model_mm = stride_scale``,

that is ``vr = 1000 * (linear.x - angular.z * y) / stride_scale`` mm/s of model speed for a
leg whose neutral foot is at ``y`` m (left positive). Pure Python, no rclpy.
"""

from typing import Dict

from leg_controller.kinematics.description import RobotDescription
from leg_controller.model.command import TwistGeometry
from leg_controller.model.topology import LEGS


def twist_geometry(description: RobotDescription, leg: str) -> TwistGeometry:
    """Return the :class:`TwistGeometry` of ``leg`` on the robot of ``description``.

    Raises:
        DescriptionError: an unknown leg.

    """
    g = description.leg(leg)
    return TwistGeometry(1000.0 * g.neutral_foot_m[1], description.stride_scale)


def twist_geometries(description: RobotDescription) -> Dict[str, TwistGeometry]:
    """Return :func:`twist_geometry` of every leg, in leg order ``L1 .. R3``."""
    return {leg: twist_geometry(description, leg) for leg in LEGS}
