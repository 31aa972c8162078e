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

"""Closed-loop walks of the simulated hexapod (no ROS): the Twist as body velocity, heading hold.

The heading-hold bounds come from this walk measured once (default robot and model, the
legs' default start, ``linear.x`` 0.15 m/s = vr/vp 0.5, 2 s after 0.5 s standing;
deterministic): without the hold the body yaws -1.21 degrees and drifts -6.5 mm sideways,
with it (gain 8 /s) -0.08 degrees and -1.5 mm. The test asks for a drift without the hold
of at least half the measured one (so that there is something to correct) and for the
hold to cut yaw and lateral drift to a quarter and a half of that.
"""

import numpy as np
import pytest

from leg_controller.kinematics.description import default_description
from leg_controller.kinematics.heading import HeadingHold
from leg_controller.model import Params, simulate
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM, ParameterError
from leg_controller.sim.closedloop import hold_trial, run_closed_loop, speed_for_ratio
from leg_controller.sim.openloop import run_open_loop
from leg_controller.sim.physics import HexapodPhysics


def test_straight_without_hold_equals_the_open_loop_walk():
    desc, params = default_description(), Params()
    vx = speed_for_ratio(desc, params, params.retraction_ratio)
    closed = run_closed_loop(HexapodPhysics(desc), params, vx, steps=150)
    trajectory = simulate(params, steps=150, initial_positions=DEFAULT_INITIAL_POSITIONS_MM)
    opened = run_open_loop(HexapodPhysics(desc), trajectory, params)
    assert np.array_equal(closed.sim.joint_targets_rad, opened.joint_targets_rad)
    assert np.array_equal(closed.sim.body_position_m, opened.body_position_m)
    assert np.all(closed.retraction_velocity_mm_s == 50.0)
    assert closed.speed_limited_periods == 0 and not np.any(closed.angular_z_rad_s)


def test_turn_command_slows_the_inner_legs_and_the_hold_corrects_angular_z():
    desc, params = default_description(), Params()
    r = run_closed_loop(HexapodPhysics(desc), params, 0.15, 0.1, steps=40,
                        hold=HeadingHold(8.0, 0.3))
    # left turn: the left legs (L1 L2 L3) slower than the right ones, every period
    assert np.all(r.retraction_velocity_mm_s[:, :3] < r.retraction_velocity_mm_s[:, 3:])
    # the commanded rate is 0.1 plus the hold's correction, at most 0.3 away
    assert r.angular_z_rad_s[0] == 0.1
    assert np.all(np.abs(r.angular_z_rad_s - 0.1) <= 0.3)
    assert np.all(r.angular_z_rad_s - 0.1
                  == pytest.approx(np.clip(8.0 * r.heading_error_rad, -0.3, 0.3)))
    with pytest.raises(ParameterError, match='linear.x'):
        run_closed_loop(HexapodPhysics(desc), params, float('nan'), steps=1)
    with pytest.raises(ValueError, match='steps'):
        run_closed_loop(HexapodPhysics(desc), params, 0.1, steps=-1)


def test_heading_hold_reduces_yaw_and_lateral_drift():
    desc, params = default_description(), Params()
    off = hold_trial(desc, params, 0.5, gain_per_s=None, steps=400)
    on = hold_trial(desc, params, 0.5, gain_per_s=8.0, steps=400)
    assert abs(off['yaw_drift_deg']) >= 0.6
    assert abs(on['yaw_drift_deg']) <= 0.25 * abs(off['yaw_drift_deg'])
    assert abs(on['lateral_drift_mm']) <= 0.5 * abs(off['lateral_drift_mm'])
    # the hold does not cost speed (measured 0.929 and 0.928 of the command)
    assert on['speed_ratio'] >= off['speed_ratio'] - 0.02
    assert not on['fell'] and not off['fell']
