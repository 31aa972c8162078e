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

"""The robot body: description, leg kinematics and foot trajectories (pure numpy, no rclpy).

- :mod:`~leg_controller.kinematics.description`: :class:`RobotDescription` read from
  ``config/hexapod.yaml`` (legs, joints, limits, stance, simulation constants), validated;
- :mod:`~leg_controller.kinematics.leg`: forward and closed-form inverse kinematics of a
  coxa-yaw, femur-pitch, tibia-pitch leg; targets clamped to the nearest reachable pose;
- :mod:`~leg_controller.kinematics.foot`: a leg's foot target from its model state
  (stance on the ground line, swing on a smooth lift);
- :mod:`~leg_controller.kinematics.joints`: the 18 joint targets of the whole robot from
  the six leg states, with joint position and velocity limits;
- :mod:`~leg_controller.runtime.bridge`: when the ``hexapod_bridge`` node computes a
  command and from which states (lockstep ticks, realtime timer, missing legs, latency).
- :mod:`~leg_controller.kinematics.body_twist`: a robot's body velocity on ``cmd_vel`` as
  each leg's stance-speed geometry (neutral foot ``y``, ``stride_scale``);
- :mod:`~leg_controller.kinematics.heading`: the heading hold (odometry yaw fed back into
  the turning rate).
"""
