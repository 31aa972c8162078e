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

"""Open-loop driving of the simulated hexapod by a model trajectory, and what it records.

:func:`run_open_loop` plays a :class:`~leg_controller.model.Trajectory` (from
:func:`~leg_controller.model.simulate`) through the same joint-command path as the bridge
node (:class:`~leg_controller.kinematics.joints.JointCommander`: foot trajectory, inverse
kinematics, joint limits) into :class:`~leg_controller.sim.physics.HexapodPhysics`, one
model tick per control period, and returns a :class:`SimRecord`: one sample of the body,
joints and feet after each period. No feedback from the body reaches the model.
"""

from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

from leg_controller.kinematics.joints import JointCommander
from leg_controller.model.controller import LegSnapshot
from leg_controller.model.params import Params
from leg_controller.model.topology import LEGS
from leg_controller.model.trajectory import Trajectory
from leg_controller.sim.physics import HexapodPhysics


@dataclass(frozen=True)
class SimRecord:
    """Samples of a simulated run, one per control period (``T`` samples).

    Attributes:
        time_s: simulated time of each sample since the physics started (s), shape (T,).
        joint_names: the 18 joint names (command order).
        joint_positions_rad: measured joint angles (rad), shape (T, 18).
        joint_targets_rad: servo targets in force during the period (rad), shape (T, 18).
        body_position_m: body origin in the world frame (m), shape (T, 3).
        body_quaternion_wxyz: body orientation (w, x, y, z), shape (T, 4).
        contact: foot on the floor, leg order ``L1 .. R3``, shape (T, 6).
        normal_force_n: foot normal force (N), shape (T, 6).
        foot_position_m: foot points in the world frame (m), shape (T, 6, 3).
        clamped_targets: foot targets the inverse kinematics had to clamp (count).
        velocity_limited_joints: joint steps shortened to the velocity limit (count).

    """

    time_s: npt.NDArray[np.float64]
    joint_names: Tuple[str, ...]
    joint_positions_rad: npt.NDArray[np.float64]
    joint_targets_rad: npt.NDArray[np.float64]
    body_position_m: npt.NDArray[np.float64]
    body_quaternion_wxyz: npt.NDArray[np.float64]
    contact: npt.NDArray[np.bool_]
    normal_force_n: npt.NDArray[np.float64]
    foot_position_m: npt.NDArray[np.float64]
    clamped_targets: int = 0
    velocity_limited_joints: int = 0


def trajectory_states(trajectory: Trajectory, params: Params,
                      tick: int) -> Dict[str, LegSnapshot]:
    """Return the six leg states of ``tick`` of an unbatched ``trajectory``.

    ``retracted_mm`` is not part of a trajectory and is given as 0 (the joint path does
    not use it); the speeds are those of ``params``.

    Raises:
        ValueError: ``trajectory`` is batched, or ``tick`` is outside it.

    """
    if trajectory.batched:
        raise ValueError('trajectory_states() needs an unbatched trajectory (T, 6); pick one '
                         'run with Trajectory.run(i)')
    if not 0 <= tick < trajectory.ticks:
        raise ValueError(f'tick {tick} is outside the trajectory (0 .. {trajectory.ticks - 1})')
    vr = params.retraction_velocities_mm_s()
    vp = params.protraction_velocity_mm_s
    return {leg: LegSnapshot(leg=leg, tick=tick, swing=bool(trajectory.phase[tick, i]),
                             position_mm=float(trajectory.position[tick, i]),
                             retracted_mm=0.0, retraction_velocity_mm_s=float(vr[i]),
                             protraction_velocity_mm_s=vp,
                             pep_threshold_mm=float(trajectory.pep_threshold[tick, i]),
                             aep_threshold_mm=float(trajectory.aep_threshold[tick, i]))
            for i, leg in enumerate(LEGS)}


class SampleLog:
    """Growing lists of samples, turned into a :class:`SimRecord` at the end."""

    def __init__(self) -> None:
        self.fields: Dict[str, List[npt.NDArray[np.generic]]] = {
            k: [] for k in ('time_s', 'joint_positions_rad', 'joint_targets_rad',
                            'body_position_m', 'body_quaternion_wxyz', 'contact',
                            'normal_force_n', 'foot_position_m')}

    def take(self, physics: HexapodPhysics) -> None:
        body = physics.body_state()
        feet = physics.foot_contacts()
        f = self.fields
        f['time_s'].append(np.array(physics.time_s, dtype=np.float64))
        f['joint_positions_rad'].append(physics.joint_positions_rad())
        f['joint_targets_rad'].append(physics.joint_targets_rad())
        f['body_position_m'].append(body.position_m)
        f['body_quaternion_wxyz'].append(body.quaternion_wxyz)
        f['contact'].append(feet.contact)
        f['normal_force_n'].append(feet.normal_force_n)
        f['foot_position_m'].append(feet.foot_position_m)

    def record(self, joint_names: Tuple[str, ...], commander: Optional[JointCommander]
               ) -> SimRecord:
        arrays = {k: np.asarray(v) for k, v in self.fields.items()}
        return SimRecord(joint_names=joint_names, **arrays,
                         clamped_targets=commander.clamped_targets if commander else 0,
                         velocity_limited_joints=(commander.velocity_limited_joints
                                                  if commander else 0))


def run_open_loop(physics: HexapodPhysics, trajectory: Trajectory, params: Params,
                  settle_s: float = 0.5) -> SimRecord:
    """Drive ``physics`` with every tick of ``trajectory``; return the samples.

    First the robot stands ``settle_s`` (simulated s) on its start targets (one sample at
    the end of it: the start of the walk); then each tick's states become joint targets
    (:class:`JointCommander`, control period ``trajectory.dt``) held for the whole steps
    of the physics nearest to one period, followed by one sample.

    Raises:
        ValueError: ``trajectory`` is batched, or ``settle_s`` is negative.

    """
    if trajectory.batched:
        raise ValueError('run_open_loop() needs an unbatched trajectory (T, 6)')
    if not settle_s >= 0.0:
        raise ValueError(f'settle_s = {settle_s!r} is invalid; allowed: a number >= 0 (s)')
    if settle_s > 0.0:
        physics.settle(settle_s)
    commander = JointCommander(physics.description)
    samples = SampleLog()
    samples.take(physics)
    steps = physics.steps_for(trajectory.dt)
    for tick in range(trajectory.ticks):
        command = commander.update(trajectory_states(trajectory, params, tick), trajectory.dt)
        physics.set_joint_targets(command.positions_rad)
        physics.step(steps)
        samples.take(physics)
    return samples.record(physics.description.joint_names, commander)
