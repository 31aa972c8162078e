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

"""Closed-loop walking of the simulated hexapod: a body velocity command, odometry fed back.

:func:`run_closed_loop` runs, without ROS, what the graph of six leg nodes, the bridge and
the simulator computes when a Twist on ``cmd_vel`` is the robot's body velocity (a robot
description in use), optionally with the bridge's heading hold. Per control period
(the model's ``dt_s``):

1. the body's odometry yaw (:meth:`HexapodPhysics.body_state`) goes through the
   :class:`~leg_controller.kinematics.heading.HeadingHold` (if one is given), which
   corrects the commanded ``angular.z``;
2. each leg's stance speed comes from the Twist
   (:func:`~leg_controller.model.command.retraction_from_twist` with the robot's
   :func:`~leg_controller.kinematics.body_twist.twist_geometry`, limits as the legs');
3. the six leg states become joint targets
   (:class:`~leg_controller.kinematics.joints.JointCommander`, the bridge's joint path),
   held for one period of physics steps;
4. the six :class:`~leg_controller.model.controller.LegController` step synchronously from
   each other's states of that tick (as lockstep legs do).

With no hold and a straight command whose speed equals that of ``params`` this computes
what :func:`~leg_controller.sim.openloop.run_open_loop` computes from
:func:`~leg_controller.model.simulate` (``synchronous`` order). Deterministic.
"""

from dataclasses import dataclass
import math
from typing import Dict, List, Optional, Union

import numpy as np
import numpy.typing as npt

from leg_controller.kinematics.body_twist import twist_geometries
from leg_controller.kinematics.description import RobotDescription
from leg_controller.kinematics.heading import HeadingHold
from leg_controller.kinematics.joints import JointCommander
from leg_controller.model.command import MAX_RATIO, MIN_RATIO, retraction_from_twist
from leg_controller.model.controller import LegController
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM, Params
from leg_controller.model.topology import LEGS, neighbours
from leg_controller.sim.body_metrics import body_metrics, BodySeries, roll_pitch_yaw_rad
from leg_controller.sim.openloop import _Samples, SimRecord
from leg_controller.sim.physics import HexapodPhysics


@dataclass(frozen=True)
class ClosedLoopRecord:
    """A closed-loop walk: the body samples and what was commanded (``T`` samples).

    Sample 0 is the start (after settling); sample ``k > 0`` follows control period ``k - 1``,
    whose commands are at index ``k - 1`` of the per-period arrays (``T - 1`` periods).

    Attributes:
        sim: the body, joint and foot samples.
        angular_z_rad_s: turning rate commanded to the legs in each period (rad/s), (T-1,).
        heading_error_rad: the hold's heading error in each period (rad; 0 without a
            hold), (T-1,).
        retraction_velocity_mm_s: each leg's stance speed in each period (model mm/s),
            shape (T-1, 6), leg order ``L1 .. R3``.
        speed_limited_periods: periods in which some leg's speed was limited.
        hold_limited_periods: periods in which the hold's correction or error was limited.

    """

    sim: SimRecord
    angular_z_rad_s: npt.NDArray[np.float64]
    heading_error_rad: npt.NDArray[np.float64]
    retraction_velocity_mm_s: npt.NDArray[np.float64]
    speed_limited_periods: int
    hold_limited_periods: int


def run_closed_loop(physics: HexapodPhysics, params: Params, linear_x_m_s: float,
                    angular_z_rad_s: float = 0.0, *, steps: int,
                    hold: Optional[HeadingHold] = None, settle_s: float = 0.5,
                    initial_positions_mm: Optional[npt.ArrayLike] = None,
                    min_ratio: float = MIN_RATIO,
                    max_ratio: float = MAX_RATIO) -> ClosedLoopRecord:
    """Walk ``physics`` for ``steps + 1`` control periods under a body velocity command.

    Args:
        physics: the simulated robot (its description gives the Twist geometry).
        params: the model parameters (``dt_s`` is the control period).
        linear_x_m_s: forward body speed asked for (m/s).
        angular_z_rad_s: turning rate asked for (rad/s, positive to the left).
        steps: model updates; ``steps + 1`` periods are commanded, one per tick ``0 ..
            steps`` (as :func:`~leg_controller.sim.openloop.run_open_loop` plays a
            trajectory of ``steps`` updates).
        hold: a heading hold to feed the odometry yaw through (None: open loop in yaw).
        settle_s: the robot first stands this long on its start targets (simulated s).
        initial_positions_mm: leg positions at tick 0 (mm, leg order), all in stance;
            default :data:`~leg_controller.model.params.DEFAULT_INITIAL_POSITIONS_MM`.
        min_ratio: the legs' ``min_speed_ratio``.
        max_ratio: the legs' ``max_speed_ratio``.

    Raises:
        ValueError: ``steps`` below 0, ``settle_s`` negative, or starts of the wrong shape.
        ParameterError: a command that is not finite, or limits out of order.

    """
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
        raise ValueError(f'steps = {steps!r} is invalid; allowed: an integer >= 0')
    if not settle_s >= 0.0:
        raise ValueError(f'settle_s = {settle_s!r} is invalid; allowed: a number >= 0 (s)')
    start = np.asarray(DEFAULT_INITIAL_POSITIONS_MM if initial_positions_mm is None
                       else initial_positions_mm, dtype=np.float64)
    if start.shape != (len(LEGS),) or not np.all(np.isfinite(start)):
        raise ValueError(f'initial_positions_mm must be 6 finite numbers (mm, leg order '
                         f'{" ".join(LEGS)}), got {initial_positions_mm!r}')
    # validate the command once, before anything moves
    retraction_from_twist(params, LEGS[0], linear_x_m_s, angular_z_rad_s, min_ratio,
                          max_ratio)
    if settle_s > 0.0:
        physics.settle(settle_s)
    geometry = twist_geometries(physics.description)
    controllers = {leg: LegController(leg, params, float(x)) for leg, x in zip(LEGS, start)}
    roles = {leg: {r: n for r, n in neighbours(leg).items() if n is not None} for leg in LEGS}
    commander = JointCommander(physics.description)
    samples = _Samples()
    samples.take(physics)
    dt = params.dt_s
    period_steps = physics.steps_for(dt)
    turn: List[float] = []
    errors: List[float] = []
    speeds: List[List[float]] = []
    speed_limited = hold_limited = 0
    for _tick in range(steps + 1):
        wz = angular_z_rad_s
        if hold is not None:
            yaw = float(roll_pitch_yaw_rad(physics.body_state().quaternion_wxyz)[2])
            out = hold.update(yaw, physics.time_s, angular_z_rad_s)
            wz = out.angular_z_rad_s
            errors.append(out.error_rad)
            hold_limited += int(out.limited)
        else:
            errors.append(0.0)
        turn.append(wz)
        row = []
        limited = False
        for leg, c in controllers.items():
            cmd = retraction_from_twist(params, leg, linear_x_m_s, wz, min_ratio, max_ratio,
                                        geometry[leg])
            c.set_retraction_velocity(cmd.retraction_velocity_mm_s)
            row.append(cmd.retraction_velocity_mm_s)
            limited = limited or cmd.clamped
        speeds.append(row)
        speed_limited += int(limited)
        states = {leg: c.state for leg, c in controllers.items()}
        command = commander.update(states, dt)
        physics.set_joint_targets(command.positions_rad)
        physics.step(period_steps)
        samples.take(physics)
        for leg, c in controllers.items():
            c.step({role: states[n] for role, n in roles[leg].items()})
    sim: SimRecord = samples.record(physics.description.joint_names, commander)
    by_period: Dict[str, npt.NDArray[np.float64]] = {
        'turn': np.asarray(turn, dtype=np.float64),
        'errors': np.asarray(errors, dtype=np.float64),
        'speeds': np.asarray(speeds, dtype=np.float64).reshape(len(speeds), len(LEGS))}
    return ClosedLoopRecord(sim=sim, angular_z_rad_s=by_period['turn'],
                            heading_error_rad=by_period['errors'],
                            retraction_velocity_mm_s=by_period['speeds'],
                            speed_limited_periods=speed_limited,
                            hold_limited_periods=hold_limited)


def speed_for_ratio(description: RobotDescription, params: Params, speed_ratio: float) -> float:
    """Return the ``linear.x`` (m/s) whose legs walk at ``vr / vp = speed_ratio`` straight.

    That is ``speed_ratio * vp * stride_scale / 1000`` (the inverse of the straight-ahead
    conversion ``vr = 1000 * linear.x / stride_scale``).
    """
    return speed_ratio * params.protraction_velocity_mm_s * description.stride_scale / 1000.0


def hold_trial(description: RobotDescription, params: Params, speed_ratio: float, *,
               gain_per_s: Optional[float], steps: int,
               initial_positions_mm: Optional[npt.ArrayLike] = None,
               max_ratio: float = MAX_RATIO) -> Dict[str, Union[float, int, bool]]:
    """Walk a fresh body straight ahead at ``speed_ratio`` with or without the heading hold.

    Args:
        description: the robot.
        params: the model parameters.
        speed_ratio: the commanded speed as ``vr / vp`` (:func:`speed_for_ratio`).
        gain_per_s: the hold's gain (other constants: the defaults of
            :class:`HeadingHold`), or None for no hold.
        steps: model updates of the walk.
        initial_positions_mm: the leg positions at tick 0 (default: the legs' defaults).
        max_ratio: the legs' ``max_speed_ratio``.

    Returns:
        ``yaw_drift_deg`` (end minus start, counter-clockwise positive), ``max_abs_yaw_deg``
        (largest deviation from the start heading), ``lateral_drift_mm`` (across the start
        heading, left positive), ``speed_mm_s``, ``commanded_speed_mm_s`` (``1000 *
        linear.x``), ``speed_ratio`` (of the two), ``fell``, ``speed_limited_periods`` and
        ``hold_limited_periods``.

    """
    linear_x = speed_for_ratio(description, params, speed_ratio)
    hold = None if gain_per_s is None else HeadingHold(gain_per_s)
    record = run_closed_loop(HexapodPhysics(description), params, linear_x, steps=steps,
                             hold=hold, initial_positions_mm=initial_positions_mm,
                             max_ratio=max_ratio)
    m = body_metrics(BodySeries.from_record(record.sim), 1000.0 * linear_x)
    yaw = np.unwrap(roll_pitch_yaw_rad(record.sim.body_quaternion_wxyz)[:, 2])
    return {'yaw_drift_deg': m.yaw_drift_deg,
            'max_abs_yaw_deg': math.degrees(float(np.max(np.abs(yaw - yaw[0])))),
            'lateral_drift_mm': m.lateral_drift_mm, 'speed_mm_s': m.speed_mm_s,
            'commanded_speed_mm_s': m.commanded_speed_mm_s, 'speed_ratio': m.speed_ratio,
            'fell': m.fell, 'speed_limited_periods': record.speed_limited_periods,
            'hold_limited_periods': record.hold_limited_periods}
