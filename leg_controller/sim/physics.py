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

"""A small wrapper around MuJoCo's ``MjModel``/``MjData`` for the hexapod of a description.

:class:`HexapodPhysics` takes the 18 joint position targets in the description's command
order (:attr:`RobotDescription.joint_names`), advances the physics by whole steps of
``timestep_s``, and reads back what a robot's drivers would report: joint positions and
velocities (command order), the body's pose and twist (odometry) and each foot's ground
contact with its normal force. Nothing here uses wall time, and MuJoCo is deterministic:
equal descriptions, seeds and commands give bit-identical states.
"""

from dataclasses import dataclass
import math
from typing import Optional, Sequence

import mujoco
import numpy as np
import numpy.typing as npt

from leg_controller.kinematics.description import RobotDescription
from leg_controller.model.topology import LEGS
from leg_controller.sim.mjcf import (
    actuator_name, BODY_NAME, build_mjcf, FLOOR_NAME, foot_geom_name, foot_site_name,
    FREE_JOINT_NAME, neutral_joint_positions)


@dataclass(frozen=True)
class BodyState:
    """Pose and twist of the body frame ``base_link`` in the world (``odom``) frame.

    Attributes:
        position_m: body origin (x, y, z) in the world frame (m), shape (3,).
        quaternion_wxyz: orientation (w, x, y, z), unit norm, shape (4,).
        linear_velocity_world_m_s: velocity of the body origin, world axes (m/s), (3,).
        angular_velocity_world_rad_s: angular velocity, world axes (rad/s), (3,).
        linear_velocity_body_m_s: the same velocity in body axes (m/s), (3,).
        angular_velocity_body_rad_s: the angular velocity in body axes (rad/s), (3,).

    """

    position_m: npt.NDArray[np.float64]
    quaternion_wxyz: npt.NDArray[np.float64]
    linear_velocity_world_m_s: npt.NDArray[np.float64]
    angular_velocity_world_rad_s: npt.NDArray[np.float64]
    linear_velocity_body_m_s: npt.NDArray[np.float64]
    angular_velocity_body_rad_s: npt.NDArray[np.float64]

    def roll_pitch_yaw_rad(self) -> npt.NDArray[np.float64]:
        """Return roll, pitch and yaw (rad; z-y'-x'' Tait-Bryan angles), shape (3,)."""
        w, x, y, z = (float(v) for v in self.quaternion_wxyz)
        roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
        pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
        yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        return np.array([roll, pitch, yaw], dtype=np.float64)

    def tilt_rad(self) -> float:
        """Return the angle between the body's ``z`` axis and the world's ``z`` axis (rad)."""
        _w, x, y, _z = (float(v) for v in self.quaternion_wxyz)
        cos_tilt = 1.0 - 2.0 * (x * x + y * y)
        return math.acos(max(-1.0, min(1.0, cos_tilt)))


@dataclass(frozen=True)
class FootContactState:
    """Ground contact of the six feet, in leg order :data:`LEGS`.

    Attributes:
        legs: leg names (``L1 L2 L3 R1 R2 R3``).
        contact: True where the foot touches the floor, shape (6,).
        normal_force_n: total normal force of the foot's floor contacts (N, >= 0), (6,).
        foot_position_m: foot points in the world frame (m), shape (6, 3).

    """

    legs: Sequence[str]
    contact: npt.NDArray[np.bool_]
    normal_force_n: npt.NDArray[np.float64]
    foot_position_m: npt.NDArray[np.float64]


class HexapodPhysics:
    """The simulated hexapod of ``description`` (see the module docstring).

    The robot starts in the neutral stance (every foot at its neutral point on the floor,
    joints at their inverse kinematics) at rest, with the joint targets at the same angles.

    Args:
        description: the robot.
        seed: seed of ``np.random.default_rng`` for the start perturbation.
        joint_noise_rad: standard deviation of a normal perturbation of the start joint
            angles (rad; 0 = none, the default: the start is then exactly the neutral
            stance and the seed has no effect). Perturbed angles stay within the limits.

    Raises:
        ValueError: ``joint_noise_rad`` is negative or not finite.

    """

    def __init__(self, description: RobotDescription, *, seed: int = 0,
                 joint_noise_rad: float = 0.0) -> None:
        if not (math.isfinite(joint_noise_rad) and joint_noise_rad >= 0.0):
            raise ValueError(f'joint_noise_rad = {joint_noise_rad!r} is invalid; allowed: a '
                             'finite number >= 0 (rad)')
        self._desc = description
        self._xml = build_mjcf(description)
        self._model = mujoco.MjModel.from_xml_string(self._xml)
        self._data = mujoco.MjData(self._model)
        m = self._model
        names = description.joint_names
        self._qpos_adr = np.array(
            [m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)] for n in names],
            dtype=np.intp)
        self._dof_adr = np.array(
            [m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)] for n in names],
            dtype=np.intp)
        self._ctrl_index = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, actuator_name(n)) for n in names],
            dtype=np.intp)
        self._ctrl_low = m.actuator_ctrlrange[self._ctrl_index, 0].copy()
        self._ctrl_high = m.actuator_ctrlrange[self._ctrl_index, 1].copy()
        free = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, FREE_JOINT_NAME)
        self._free_qpos = int(m.jnt_qposadr[free])
        self._free_dof = int(m.jnt_dofadr[free])
        self._body_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, BODY_NAME)
        self._floor_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_NAME)
        self._foot_geoms = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, foot_geom_name(leg)) for leg in LEGS],
            dtype=np.intp)
        self._foot_sites = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, foot_site_name(leg)) for leg in LEGS],
            dtype=np.intp)
        self._leg_of_geom = {int(g): i for i, g in enumerate(self._foot_geoms)}
        self._force6 = np.zeros(6, dtype=np.float64)
        self._steps = 0

        leg_major = [n for g in description.legs for n in g.joint_names]
        neutral = dict(zip(leg_major, neutral_joint_positions(description)))
        start = np.array([neutral[n] for n in names], dtype=np.float64)
        if joint_noise_rad > 0.0:
            rng = np.random.default_rng(seed)
            start = start + rng.normal(0.0, joint_noise_rad, size=start.shape)
        start = np.clip(start, self._ctrl_low, self._ctrl_high)
        self._data.qpos[self._qpos_adr] = start
        self._data.ctrl[self._ctrl_index] = start
        mujoco.mj_forward(m, self._data)

    # ------------------------------------------------------------------ properties
    @property
    def description(self) -> RobotDescription:
        """Return the robot description the model was built from."""
        return self._desc

    @property
    def mjcf(self) -> str:
        """Return the MJCF XML of the model."""
        return self._xml

    @property
    def model(self) -> 'mujoco.MjModel':
        """Return the ``MjModel`` (for reading: a change to it changes the simulation)."""
        return self._model

    @property
    def data(self) -> 'mujoco.MjData':
        """Return the ``MjData`` (for reading: a change to it changes the simulation)."""
        return self._data

    @property
    def timestep_s(self) -> float:
        """Return the physics step (s)."""
        return float(self._model.opt.timestep)

    @property
    def time_s(self) -> float:
        """Return the simulated time since the start (s): steps taken times the step."""
        return self._steps * self.timestep_s

    @property
    def steps(self) -> int:
        """Return the number of physics steps taken."""
        return self._steps

    @property
    def joint_limits_rad(self) -> npt.NDArray[np.float64]:
        """Return the joint ranges (rad) in command order, shape (18, 2): min, max."""
        return np.stack([self._ctrl_low, self._ctrl_high], axis=1)

    # ------------------------------------------------------------------ commands
    def set_joint_targets(self, targets_rad: npt.ArrayLike) -> int:
        """Set the 18 servo targets (rad, command order); return how many were clipped.

        A target beyond its joint range is clipped to the range (a servo cannot go there).

        Raises:
            ValueError: not 18 values, or a value that is not finite.

        """
        q = np.asarray(targets_rad, dtype=np.float64)
        n = len(self._ctrl_index)
        if q.shape != (n,):
            raise ValueError(f'joint targets have shape {q.shape}; expected ({n},) in the order '
                             f'{", ".join(self._desc.joint_names)}')
        if not np.all(np.isfinite(q)):
            bad = [self._desc.joint_names[i] for i in np.flatnonzero(~np.isfinite(q))]
            raise ValueError(f'joint targets must be finite; not finite: {", ".join(bad)}')
        clipped = np.clip(q, self._ctrl_low, self._ctrl_high)
        self._data.ctrl[self._ctrl_index] = clipped
        return int(np.count_nonzero(clipped != q))

    def joint_targets_rad(self) -> npt.NDArray[np.float64]:
        """Return the current servo targets (rad, command order), shape (18,)."""
        return np.array(self._data.ctrl[self._ctrl_index], dtype=np.float64)

    def steps_for(self, duration_s: float) -> int:
        """Return the number of whole physics steps nearest to ``duration_s`` (at least 1)."""
        return max(1, int(round(duration_s / self.timestep_s)))

    def step(self, steps: int = 1) -> None:
        """Advance the physics by ``steps`` steps of :attr:`timestep_s`.

        Raises:
            ValueError: ``steps`` is not a positive integer.

        """
        if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
            raise ValueError(f'steps = {steps!r} is invalid; allowed: an integer >= 1')
        mujoco.mj_step(self._model, self._data, nstep=int(steps))
        self._steps += int(steps)

    # ------------------------------------------------------------------ readings
    def joint_positions_rad(self) -> npt.NDArray[np.float64]:
        """Return the 18 joint angles (rad, command order), shape (18,)."""
        return np.array(self._data.qpos[self._qpos_adr], dtype=np.float64)

    def joint_velocities_rad_s(self) -> npt.NDArray[np.float64]:
        """Return the 18 joint velocities (rad/s, command order), shape (18,)."""
        return np.array(self._data.qvel[self._dof_adr], dtype=np.float64)

    def joint_efforts_nm(self) -> npt.NDArray[np.float64]:
        """Return the 18 servo torques (N m, command order), shape (18,)."""
        return np.array(self._data.actuator_force[self._ctrl_index], dtype=np.float64)

    def body_state(self) -> BodyState:
        """Return the body's pose and twist now (after the last step).

        Read from the free joint's state (MuJoCo: linear velocity in world axes, angular
        velocity in body axes); both are given in both frames.
        """
        d = self._data
        pos = d.qpos[self._free_qpos:self._free_qpos + 3].copy()
        quat = d.qpos[self._free_qpos + 3:self._free_qpos + 7].copy()
        quat /= np.linalg.norm(quat)
        v_world = d.qvel[self._free_dof:self._free_dof + 3].copy()
        w_body = d.qvel[self._free_dof + 3:self._free_dof + 6].copy()
        rot9 = np.empty(9, dtype=np.float64)
        mujoco.mju_quat2Mat(rot9, quat)              # body axes -> world axes
        rot = rot9.reshape(3, 3)
        return BodyState(position_m=pos, quaternion_wxyz=quat,
                         linear_velocity_world_m_s=v_world,
                         angular_velocity_world_rad_s=rot @ w_body,
                         linear_velocity_body_m_s=rot.T @ v_world,
                         angular_velocity_body_rad_s=w_body)

    def foot_contacts(self, min_force_n: float = 0.0) -> FootContactState:
        """Return each foot's floor contact, normal force (N) and position.

        A foot is in contact when MuJoCo reports a contact of it with the floor whose total
        normal force exceeds ``min_force_n`` (N). These are what the last step computed from
        its start state (MuJoCo's ``mj_step`` finds contacts and forces before it
        integrates), so they lag the joint and body readings by one physics step; before the
        first step, the start state's.
        """
        m, d = self._model, self._data
        force = np.zeros(len(LEGS), dtype=np.float64)
        touching = np.zeros(len(LEGS), dtype=np.bool_)
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if g1 == self._floor_id:
                g1, g2 = g2, g1
            leg = self._leg_of_geom.get(g1)
            if leg is None or g2 != self._floor_id:
                continue
            mujoco.mj_contactForce(m, d, i, self._force6)
            touching[leg] = True
            force[leg] += max(0.0, float(self._force6[0]))
        feet = d.site_xpos[self._foot_sites].copy()
        touching &= force > min_force_n
        return FootContactState(legs=LEGS, contact=touching, normal_force_n=force,
                                foot_position_m=feet)

    def settle(self, duration_s: float = 0.5) -> None:
        """Hold the current joint targets for ``duration_s`` of simulated time."""
        self.step(self.steps_for(duration_s))


def total_weight_n(description: RobotDescription, gravity_m_s2: Optional[float] = None) -> float:
    """Return the robot's weight (N) under standard gravity (or ``gravity_m_s2``)."""
    g = 9.81 if gravity_m_s2 is None else gravity_m_s2
    return description.total_mass_kg * g
