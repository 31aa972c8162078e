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

"""A simulated hexapod in MuJoCo, built from a robot description (pure Python, no rclpy).

- :mod:`~leg_controller.sim.mjcf`: the MJCF model (body, 18 hinge joints, position servos,
  feet, floor, chase camera) generated from a
  :class:`~leg_controller.kinematics.description.RobotDescription`;
- :mod:`~leg_controller.sim.physics`: :class:`HexapodPhysics`, joint targets in, joint
  states, body odometry and foot contacts out;
- :mod:`~leg_controller.sim.render`: headless rendering of a recorded state sequence.
- :mod:`~leg_controller.experiments.closedloop`: walks with the leg controllers in the loop: foot
  contacts back to the legs, optionally a body velocity command and the heading hold on
  the odometry yaw.

``mujoco`` is imported by ``physics`` and ``render`` only, so ``mjcf`` works without it.
"""
