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


"""The geometry of one leg: its joints and links, as data (frames: :mod:`.description`).

The leaf of :mod:`leg_controller.kinematics`: :mod:`~leg_controller.kinematics.leg` solves
the kinematics of a :class:`LegGeometry`, :mod:`~leg_controller.kinematics.description`
reads and validates a whole robot of them; neither needs the other for the types.
"""

from dataclasses import dataclass
from typing import Tuple

JOINTS: Tuple[str, ...] = ('coxa', 'femur', 'tibia')
"""Joint kinds of a leg, from body to foot."""

COXA_AXIS: Tuple[float, float, float] = (0.0, 0.0, 1.0)
"""Coxa hinge axis in the mount frame (yaw; positive turns the leg counter-clockwise)."""
FEMUR_AXIS: Tuple[float, float, float] = (0.0, -1.0, 0.0)
"""Femur hinge axis in the coxa frame (pitch; positive raises the femur)."""
TIBIA_AXIS: Tuple[float, float, float] = (0.0, -1.0, 0.0)
"""Tibia hinge axis in the femur frame (pitch; positive raises the tibia)."""


@dataclass(frozen=True)
class JointSpec:
    """One joint of a leg.

    Attributes:
        name: the joint name on the robot (e.g. ``L1_coxa_joint`` or ``l_front_coxa_joint``).
        min_rad: lower position limit (rad).
        max_rad: upper position limit (rad), above ``min_rad``.
        max_velocity_rad_s: largest speed the bridge commands (rad/s, > 0).

    """

    name: str
    min_rad: float
    max_rad: float
    max_velocity_rad_s: float

    def contains(self, q_rad: float) -> bool:
        """Return True if ``q_rad`` lies within ``[min_rad, max_rad]``."""
        return self.min_rad <= q_rad <= self.max_rad


@dataclass(frozen=True)
class LegGeometry:
    """Geometry and joints of one leg (see the module docstring for the frames).

    Attributes:
        leg: leg ID, one of ``L1 L2 L3 R1 R2 R3``.
        mount_m: coxa joint position (x, y, z) in the body frame (m).
        mount_yaw_rad: yaw of the mount frame about the body ``z`` (rad).
        coxa_m: coxa link length (m).
        femur_m: femur link length (m).
        tibia_m: tibia link length (m).
        joints: the coxa, femur and tibia joints, in that order.
        neutral_foot_m: foot position (x, y) in the body frame (m) when the model position is
            0; the foot stands at ``z = -stance_height_m``.

    """

    leg: str
    mount_m: Tuple[float, float, float]
    mount_yaw_rad: float
    coxa_m: float
    femur_m: float
    tibia_m: float
    joints: Tuple[JointSpec, JointSpec, JointSpec]
    neutral_foot_m: Tuple[float, float]

    @property
    def joint_names(self) -> Tuple[str, str, str]:
        """Return the coxa, femur and tibia joint names."""
        return (self.joints[0].name, self.joints[1].name, self.joints[2].name)
