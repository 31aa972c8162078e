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

"""The 18 joint targets of the robot from the six leg states: what the bridge node computes.

Per leg: model state -> foot target (:class:`~leg_controller.kinematics.foot.FootTrajectory`)
-> joint angles (:func:`~leg_controller.kinematics.leg.solve_ik`, clamped to the reachable
set within the limits) -> at most ``max_velocity_rad_s * period`` from the previous command
(:func:`~leg_controller.kinematics.leg.limit_joint_step`). A leg without a new state keeps
its last foot target. The result is in the description's command order.
"""

from dataclasses import dataclass
from typing import List, Mapping, Optional, Tuple

import numpy as np
import numpy.typing as npt

from leg_controller.kinematics.description import RobotDescription
from leg_controller.kinematics.foot import FootTrajectory
from leg_controller.kinematics.leg import limit_joint_step, solve_ik
from leg_controller.model.controller import LegSnapshot
from leg_controller.model.topology import LEGS


@dataclass(frozen=True)
class JointCommand:
    """One control period's output.

    Attributes:
        positions_rad: the 18 joint targets (rad) in command order
            (:attr:`RobotDescription.joint_names`), shape (18,), each within its limits.
        feet_m: the six foot targets (body frame, m) before clamping, shape (6, 3), leg
            order ``L1 .. R3``.
        clamped_legs: legs whose foot target was not reachable (nearest pose taken).
        velocity_limited: number of joints whose step was shortened to the velocity limit.
        held_legs: legs that had no new state and kept their last foot target.

    """

    positions_rad: npt.NDArray[np.float64]
    feet_m: npt.NDArray[np.float64]
    clamped_legs: Tuple[str, ...]
    velocity_limited: int
    held_legs: Tuple[str, ...]


class JointCommander:
    """Joint targets of the whole robot, one control period at a time.

    Counters (totals since construction): ``clamped_targets`` (leg foot targets clamped),
    ``velocity_limited_joints``, ``held_leg_updates`` (legs that kept their last target).

    Args:
        description: the robot.

    """

    def __init__(self, description: RobotDescription) -> None:
        self._desc = description
        self._feet = [FootTrajectory(g, description) for g in description.legs]
        self._order = np.asarray(description.command_index(), dtype=np.intp)
        self._max_velocity = np.array(
            [j.max_velocity_rad_s for g in description.legs for j in g.joints],
            dtype=np.float64)
        self._previous: Optional[npt.NDArray[np.float64]] = None
        self.clamped_targets = 0
        self.velocity_limited_joints = 0
        self.held_leg_updates = 0

    @property
    def description(self) -> RobotDescription:
        """Return the robot description."""
        return self._desc

    @property
    def previous_rad(self) -> Optional[npt.NDArray[np.float64]]:
        """Return the last command (rad, command order, shape (18,)), or None before the first."""
        return None if self._previous is None else self._previous[self._order]

    def update(self, states: Mapping[str, Optional[LegSnapshot]],
               period_s: float) -> JointCommand:
        """Return the joint targets for the legs' new states.

        Args:
            states: ``{leg: its new state}``; a leg missing or ``None`` keeps its last foot
                target (neutral stance before its first state).
            period_s: time since the previous command (s, > 0): the velocity limit allows
                ``max_velocity_rad_s * period_s`` per joint. The first command is not limited
                (there is nothing to limit it against).

        Raises:
            ValueError: a state holds a non-finite position or AEP, or ``period_s`` is not
                positive (nothing is changed then).

        """
        if not (np.isfinite(period_s) and period_s > 0.0):
            raise ValueError(f'period_s = {period_s!r} must be a positive finite number of s')
        for leg, s in states.items():
            if leg not in LEGS:
                raise ValueError(f'unknown leg {leg!r}: allowed are {", ".join(LEGS)}')
            if s is not None and not (np.isfinite(s.position_mm)
                                      and np.isfinite(s.aep_threshold_mm)):
                raise ValueError(f'state of {leg} is not finite: position_mm = '
                                 f'{s.position_mm!r}, aep_threshold_mm = {s.aep_threshold_mm!r}')
        held: List[str] = []
        clamped: List[str] = []
        feet = np.empty((len(LEGS), 3), dtype=np.float64)
        q = np.empty(3 * len(LEGS), dtype=np.float64)
        for i, (leg, g, foot) in enumerate(zip(LEGS, self._desc.legs, self._feet)):
            s = states.get(leg)
            if s is None:
                held.append(leg)
                target = foot.foot_m
            else:
                target = foot.update(s.swing, s.position_mm, s.aep_threshold_mm)
            feet[i] = target
            result = solve_ik(g, target)
            if result.clamped:
                clamped.append(leg)
            q[3 * i:3 * i + 3] = result.q_rad
        limited_count = 0
        if self._previous is not None:
            q, limited = limit_joint_step(self._previous, q, self._max_velocity, period_s)
            limited_count = int(np.count_nonzero(limited))
        self._previous = q
        self.clamped_targets += len(clamped)
        self.velocity_limited_joints += limited_count
        self.held_leg_updates += len(held)
        return JointCommand(positions_rad=q[self._order], feet_m=feet,
                            clamped_legs=tuple(clamped), velocity_limited=limited_count,
                            held_legs=tuple(held))
