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

"""Closed-loop walking of the simulated hexapod: the feet's contacts go back to the legs.

:func:`run_closed_loop` is the loop a graph of leg nodes, the bridge and the simulator runs,
in one process and in lockstep, without ROS: each tick, six
:class:`~leg_controller.model.LegController` (each fed its neighbours' states of the
previous tick and its own foot's latest contact, as a lockstep leg node is) compute the
next states; the bridge's joint path
(:class:`~leg_controller.kinematics.joints.JointCommander`) turns them into joint targets;
:class:`~leg_controller.sim.physics.HexapodPhysics` runs one control period; its foot
contacts are what the legs use in the next tick. With ``touchdown_from_contact`` off the
legs ignore the contacts and the walk is the open-loop one
(:func:`~leg_controller.sim.openloop.run_open_loop` of the same :func:`simulate` gait).

The contacts each tick used are returned, so that :func:`~leg_controller.model.simulate`
given them (``contacts=``) reproduces the legs' trajectory bit for bit: one rule, two paths.
"""

from dataclasses import dataclass
from typing import Any, Dict, List

import numpy as np
import numpy.typing as npt

from leg_controller.kinematics.description import RobotDescription
from leg_controller.kinematics.joints import JointCommander
from leg_controller.model.contact import contact_lost, stance_loaded
from leg_controller.model.controller import LegController, LegSnapshot
from leg_controller.model.gaitstats import footfalls_from_trajectory
from leg_controller.model.params import Params
from leg_controller.model.topology import LEGS, neighbours
from leg_controller.model.trajectory import Trajectory
from leg_controller.sim.openloop import _Samples, SimRecord
from leg_controller.sim.physics import HexapodPhysics
from leg_controller.sim.settings import HEXAPOD_SIM_SPECS

CONTACT_FORCE_THRESHOLD_N: float = float(HEXAPOD_SIM_SPECS['contact_force_threshold_n'].default)
"""Default contact threshold (N): the ``hexapod_sim`` node's, so the legs here see what they
would see on ``hexapod/foot_contacts``."""


@dataclass(frozen=True)
class ClosedLoopRun:
    """A closed-loop walk.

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

    """

    trajectory: Trajectory
    contacts: npt.NDArray[np.bool_]
    record: SimRecord
    stance_contact_losses: npt.NDArray[np.int64]


def run_closed_loop(physics: HexapodPhysics, params: Params,
                    initial_positions_mm: npt.ArrayLike, steps: int, *,
                    settle_s: float = 0.5,
                    contact_force_threshold_n: float = CONTACT_FORCE_THRESHOLD_N
                    ) -> ClosedLoopRun:
    """Walk ``physics`` for ``steps`` ticks with the legs reading its foot contacts.

    First the robot stands ``settle_s`` (simulated s) on its start targets (one sample at
    the end of it). Then per tick ``k = 0 .. steps``: tick ``k``'s states become joint
    targets for one control period (``params.dt_s``, the physics steps nearest to it), a
    sample is taken, and (for ``k < steps``) the contacts (normal force above
    ``contact_force_threshold_n``) go into the update to tick ``k + 1``. Synchronous order
    (every leg sees its neighbours' previous states, as the lockstep graph).

    Raises:
        ValueError: a bad argument (named, with what is allowed).

    """
    x0 = np.asarray(initial_positions_mm, dtype=np.float64)
    if x0.shape != (len(LEGS),) or not np.all(np.isfinite(x0)):
        raise ValueError(f'initial_positions_mm must be 6 finite positions (mm, L1..R3), got '
                         f'{x0.shape}')
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
        raise ValueError(f'steps = {steps!r} is invalid; allowed: an integer >= 0')
    if not settle_s >= 0.0:
        raise ValueError(f'settle_s = {settle_s!r} is invalid; allowed: a number >= 0 (s)')
    if params.update_order != 'synchronous':
        raise ValueError("run_closed_loop() runs update_order 'synchronous' (as the graph)")
    if settle_s > 0.0:
        physics.settle(settle_s)
    dt = params.dt_s
    legs = [LegController(leg, params, float(x0[i])) for i, leg in enumerate(LEGS)]
    roles = [neighbours(leg) for leg in LEGS]
    commander = JointCommander(physics.description)
    samples = _Samples()
    samples.take(physics)
    period = physics.steps_for(dt)
    t = int(steps) + 1
    pos = np.empty((t, len(LEGS)))
    phase = np.empty((t, len(LEGS)), dtype=np.uint8)
    pep = np.empty((t, len(LEGS)))
    aep = np.empty((t, len(LEGS)))
    used = np.zeros((int(steps), len(LEGS)), dtype=np.bool_)
    losses = np.zeros(len(LEGS), dtype=np.int64)
    was_lost = np.zeros(len(LEGS), dtype=np.bool_)
    loaded = np.zeros(len(LEGS), dtype=np.bool_)
    for k in range(t):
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
    return ClosedLoopRun(trajectory, used, samples.record(physics.description.joint_names,
                                                          commander), losses)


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
    numbers and the overlaps (:func:`leg_controller.sim.ablation.run_numbers`); the swing
    and contact numbers cover the whole walk.
    """
    from leg_controller.sim.ablation import run_numbers  # (it imports the model's tables)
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
