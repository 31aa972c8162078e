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

"""Closed-loop walking of the simulated hexapod: what the body senses goes back to the legs.

:func:`run_closed_loop` runs, in one process and without ROS, what a lockstep graph of six
leg nodes, the bridge and the simulator computes. Per tick (one control period, the
model's ``dt_s``):

1. with a body velocity command (``body_velocity``): the body's odometry yaw goes through
   the :class:`~leg_controller.kinematics.heading.HeadingHold` (if one is given), which
   corrects the commanded ``angular.z``, and each leg's stance speed comes from the Twist
   (:func:`~leg_controller.model.command.retraction_from_twist` with the robot's
   :func:`~leg_controller.kinematics.body_twist.twist_geometry`, limits as the legs');
2. the six leg states become joint targets (the bridge's joint path,
   :class:`~leg_controller.kinematics.joints.JointCommander`), held for one period of
   physics steps;
3. the feet's contacts (normal force above the simulator node's threshold) go with the
   neighbours' states of that tick into the six
   :class:`~leg_controller.model.LegController` updates (synchronous order, as lockstep
   legs; a leg uses its contact only with ``touchdown_from_contact``).

With neither a command nor ``touchdown_from_contact`` the walk is the open-loop one
(:func:`~leg_controller.experiments.openloop.run_open_loop` of the same :func:`simulate` gait), bit
for bit. The contacts each update used are returned, so that :func:`simulate` given them
(``contacts=``) reproduces the legs' trajectory bit for bit: one rule, two paths.
"""

from dataclasses import dataclass
import math
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

from leg_controller.analysis.body_metrics import body_metrics, BodySeries, roll_pitch_yaw_rad
from leg_controller.experiments.openloop import SampleLog, SimRecord
from leg_controller.kinematics.body_twist import twist_geometries
from leg_controller.kinematics.description import RobotDescription
from leg_controller.kinematics.heading import HeadingHold
from leg_controller.kinematics.joints import JointCommander
from leg_controller.model.command import MAX_RATIO, MIN_RATIO, retraction_from_twist
from leg_controller.model.contact import contact_lost, stance_loaded
from leg_controller.model.controller import LegController, LegSnapshot
from leg_controller.model.gaitstats import footfalls_from_trajectory
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM, Params
from leg_controller.model.topology import LEGS, neighbours
from leg_controller.model.trajectory import Trajectory
from leg_controller.sim.defaults import CONTACT_FORCE_THRESHOLD_N
from leg_controller.sim.physics import HexapodPhysics


@dataclass(frozen=True)
class ClosedLoopRun:
    """A closed-loop walk of ``steps`` updates (``steps + 1`` control periods).

    Attributes:
        trajectory: the legs' states, tick 0 .. ``steps`` (shape (steps + 1, 6)).
        contacts: the foot contacts each update used, shape (steps, 6): row ``k`` was
            measured after the physics ran tick ``k``'s targets and went into the update
            to tick ``k + 1`` (the ``contacts`` argument of ``simulate``).
        record: the body, joints and feet, one sample before tick 0 takes effect and one
            after each control period (``steps + 2`` samples).
        stance_contact_losses: episodes of stance contact loss per leg ``L1 .. R3``
            (:func:`~leg_controller.model.contact.contact_lost`: a foot that touched the
            ground since its leg's touch-down reports no contact while still in stance).
        angular_z_rad_s: turning rate commanded to the legs in each period (rad/s), shape
            (steps + 1,); zeros without a body velocity command.
        heading_error_rad: the hold's heading error in each period (rad; 0 without a hold).
        retraction_velocity_mm_s: each leg's stance speed in each period (model mm/s),
            shape (steps + 1, 6), leg order ``L1 .. R3`` (``params``' without a command).
        speed_limited_periods: periods in which some leg's commanded speed was limited.
        hold_limited_periods: periods in which the hold's correction or error was limited.

    """

    trajectory: Trajectory
    contacts: npt.NDArray[np.bool_]
    record: SimRecord
    stance_contact_losses: npt.NDArray[np.int64]
    angular_z_rad_s: npt.NDArray[np.float64]
    heading_error_rad: npt.NDArray[np.float64]
    retraction_velocity_mm_s: npt.NDArray[np.float64]
    speed_limited_periods: int
    hold_limited_periods: int


def run_closed_loop(physics: HexapodPhysics, params: Params,
                    initial_positions_mm: Optional[npt.ArrayLike] = None,
                    steps: int = 0, *,
                    body_velocity: Optional[Tuple[float, float]] = None,
                    hold: Optional[HeadingHold] = None,
                    settle_s: float = 0.5,
                    contact_force_threshold_n: float = CONTACT_FORCE_THRESHOLD_N,
                    min_ratio: float = MIN_RATIO,
                    max_ratio: float = MAX_RATIO) -> ClosedLoopRun:
    """Walk ``physics`` for ``steps`` updates with the legs reading what the body senses.

    First the robot stands ``settle_s`` (simulated s) on its start targets (one sample at
    the end of it). Then per tick ``k = 0 .. steps`` as the module says; the update after
    tick ``steps`` is not made.

    Args:
        physics: the simulated robot (its description gives the Twist geometry).
        params: the model parameters (``dt_s`` is the control period; update order
            ``synchronous``, as the lockstep graph).
        initial_positions_mm: leg positions at tick 0 (mm, leg order ``L1 .. R3``, all in
            stance); default :data:`~leg_controller.model.params.DEFAULT_INITIAL_POSITIONS_MM`.
        steps: model updates (>= 0).
        body_velocity: ``(linear.x m/s, angular.z rad/s)``, the Twist on ``cmd_vel`` with a
            robot description: the legs' stance speeds come from it each period. None:
            ``params``' speed, no turning.
        hold: a heading hold to feed the odometry yaw through (needs ``body_velocity``).
        settle_s: the robot first stands this long on its start targets (simulated s).
        contact_force_threshold_n: a foot is in contact above this normal force (N).
        min_ratio: the legs' ``min_speed_ratio`` (with ``body_velocity``).
        max_ratio: the legs' ``max_speed_ratio`` (with ``body_velocity``).

    Raises:
        ValueError: a bad argument (named, with what is allowed).
        ParameterError: a command that is not finite, or limits out of order.

    """
    x0 = np.asarray(DEFAULT_INITIAL_POSITIONS_MM if initial_positions_mm is None
                    else initial_positions_mm, dtype=np.float64)
    if x0.shape != (len(LEGS),) or not np.all(np.isfinite(x0)):
        raise ValueError(f'initial_positions_mm must be 6 finite positions (mm, leg order '
                         f'{" ".join(LEGS)}), got {initial_positions_mm!r}')
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
        raise ValueError(f'steps = {steps!r} is invalid; allowed: an integer >= 0')
    if not settle_s >= 0.0:
        raise ValueError(f'settle_s = {settle_s!r} is invalid; allowed: a number >= 0 (s)')
    if params.update_order != 'synchronous':
        raise ValueError("run_closed_loop() runs update_order 'synchronous' (as the graph)")
    if hold is not None and body_velocity is None:
        raise ValueError('a heading hold needs body_velocity (linear.x, angular.z)')
    if body_velocity is not None:
        if len(body_velocity) != 2:
            raise ValueError(f'body_velocity = {body_velocity!r} is invalid; allowed: '
                             '(linear.x m/s, angular.z rad/s)')
        # validate the command once, before anything moves
        retraction_from_twist(params, LEGS[0], float(body_velocity[0]),
                              float(body_velocity[1]), min_ratio, max_ratio)
        geometry = twist_geometries(physics.description)
    if settle_s > 0.0:
        physics.settle(settle_s)
    dt = params.dt_s
    legs = [LegController(leg, params, float(x0[i])) for i, leg in enumerate(LEGS)]
    roles = [neighbours(leg) for leg in LEGS]
    commander = JointCommander(physics.description)
    samples = SampleLog()
    samples.take(physics)
    period = physics.steps_for(dt)
    t = int(steps) + 1
    pos = np.empty((t, len(LEGS)))
    phase = np.empty((t, len(LEGS)), dtype=np.uint8)
    pep = np.empty((t, len(LEGS)))
    aep = np.empty((t, len(LEGS)))
    turn = np.zeros(t)
    errors = np.zeros(t)
    speeds = np.full((t, len(LEGS)), params.retraction_velocity_mm_s)
    speed_limited = hold_limited = 0
    used = np.zeros((int(steps), len(LEGS)), dtype=np.bool_)
    losses = np.zeros(len(LEGS), dtype=np.int64)
    was_lost = np.zeros(len(LEGS), dtype=np.bool_)
    loaded = np.zeros(len(LEGS), dtype=np.bool_)
    for k in range(t):
        if body_velocity is not None:
            vx, wz = float(body_velocity[0]), float(body_velocity[1])
            if hold is not None:
                yaw = float(roll_pitch_yaw_rad(physics.body_state().quaternion_wxyz)[2])
                out = hold.update(yaw, physics.time_s, wz)
                wz = out.angular_z_rad_s
                errors[k] = out.error_rad
                hold_limited += int(out.limited)
            turn[k] = wz
            limited = False
            for i, c in enumerate(legs):
                cmd = retraction_from_twist(params, c.leg, vx, wz, min_ratio, max_ratio,
                                            geometry[c.leg])
                c.set_retraction_velocity(cmd.retraction_velocity_mm_s)
                speeds[k, i] = cmd.retraction_velocity_mm_s
                limited = limited or cmd.clamped
            speed_limited += int(limited)
        states: Dict[str, LegSnapshot] = {c.leg: c.state for c in legs}
        for i, c in enumerate(legs):
            s = c.state
            pos[k, i], phase[k, i] = s.position_mm, s.swing
            pep[k, i], aep[k, i] = s.pep_threshold_mm, s.aep_threshold_mm
        command = commander.update(states, dt)
        physics.set_joint_targets(command.positions_rad)
        physics.step(period)
        samples.take(physics)
        if k == steps:
            break
        contact = physics.foot_contacts(contact_force_threshold_n).contact
        used[k] = contact
        lost = np.asarray(contact_lost(phase[k], contact, loaded), dtype=np.bool_)
        loaded = np.asarray(stance_loaded(phase[k], contact, loaded), dtype=np.bool_)
        losses += lost & ~was_lost
        was_lost = lost
        for i, c in enumerate(legs):
            c.step({role: states[n] if n else None for role, n in roles[i].items()},
                   contact=bool(contact[i]))
    trajectory = Trajectory(pos, phase, pep, aep, dt)
    return ClosedLoopRun(trajectory, used,
                         samples.record(physics.description.joint_names, commander), losses,
                         turn, errors, speeds, speed_limited, hold_limited)


def swing_durations_s(trajectory: Trajectory) -> List[float]:
    """Return the durations (s) of the completed swings of every leg of ``trajectory``."""
    ff = footfalls_from_trajectory(trajectory)[0]
    out: List[float] = []
    for lift, down in zip(ff.lift_off, ff.touch_down):
        for tick in lift:
            later = down[down > tick]
            if later.size:
                out.append(float(later[0] - tick) * trajectory.dt)
    return out


def contact_touchdowns(trajectory: Trajectory) -> int:
    """Return how many swings of ``trajectory`` ended before their AEP threshold.

    The threshold rule ends a swing only past ``AEP'`` (``x > AEP'`` in the last swing
    state, the AEP' of the update that ends it), so any other touch-down was the contact's.
    """
    ph = trajectory.phase.astype(np.int8)
    k, leg = np.nonzero(np.diff(ph, axis=0) == -1)  # update k -> k + 1 ended a swing
    last = trajectory.position[k, leg]
    return int(np.count_nonzero(~(last > trajectory.aep_threshold[k + 1, leg])))


def closed_loop_numbers(run: ClosedLoopRun, description: RobotDescription, params: Params,
                        *, after_s: float) -> Dict[str, Any]:
    """Return the body numbers of a closed-loop walk (as the ablation's) and its swings.

    ``after_s``: start of the measured part (s from the start of the walk) for the body
    numbers and the overlaps (:func:`leg_controller.experiments.ablation.run_numbers`); the swing
    and contact numbers cover the whole walk.
    """
    from leg_controller.experiments.ablation import run_numbers
    out: Dict[str, Any] = run_numbers(run.trajectory, run.record, description, params,
                                      after_s=after_s)
    swings = np.asarray(swing_durations_s(run.trajectory), dtype=np.float64)
    stance = run.trajectory.phase[:-1] == 0
    nan = float('nan')
    stance_ticks = int(np.count_nonzero(stance))
    out.update({
        'swings': int(swings.size),
        'swing_mean_s': float(np.mean(swings)) if swings.size else nan,
        'swing_min_s': float(np.min(swings)) if swings.size else nan,
        'swing_max_s': float(np.max(swings)) if swings.size else nan,
        'contact_touchdowns': contact_touchdowns(run.trajectory),
        'stance_contact_losses': int(run.stance_contact_losses.sum()),
        'stance_ticks_without_contact': float(np.count_nonzero(stance & ~run.contacts))
        / float(max(1, stance_ticks)),
    })
    return out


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
    run = run_closed_loop(HexapodPhysics(description), params, initial_positions_mm, steps,
                          body_velocity=(linear_x, 0.0), hold=hold, max_ratio=max_ratio)
    m = body_metrics(BodySeries.from_record(run.record), 1000.0 * linear_x)
    yaw = np.unwrap(roll_pitch_yaw_rad(run.record.body_quaternion_wxyz)[:, 2])
    return {'yaw_drift_deg': m.yaw_drift_deg,
            'max_abs_yaw_deg': math.degrees(float(np.max(np.abs(yaw - yaw[0])))),
            'lateral_drift_mm': m.lateral_drift_mm, 'speed_mm_s': m.speed_mm_s,
            'commanded_speed_mm_s': m.commanded_speed_mm_s, 'speed_ratio': m.speed_ratio,
            'fell': m.fell, 'speed_limited_periods': run.speed_limited_periods,
            'hold_limited_periods': run.hold_limited_periods}
