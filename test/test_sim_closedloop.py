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

"""The closed loop legs -> joints -> MuJoCo body -> foot contacts -> legs (no ROS).

:func:`leg_controller.experiments.closedloop.run_closed_loop` with the default description, the
leg nodes' default start and ``vr / vp = 0.5``. Off (the default), the contacts change
nothing: the walk is the open-loop walk of the ``simulate()`` gait, bit for bit. On, the
legs' trajectory is what ``simulate()`` computes from the contacts they used, bit for bit
(one rule on both paths). With ``min_swing_progress`` 0 a foot still on the ground at
lift-off ends its swing at once: why the minimum progress exists.

With a body velocity command (the Twist as body velocity) and the heading hold:
the heading-hold bounds come from this walk measured once (default robot and model, the
legs' default start, ``linear.x`` 0.15 m/s = vr/vp 0.5, 2 s after 0.5 s standing;
deterministic): without the hold the body yaws -1.21 degrees and drifts -6.5 mm sideways,
with it (gain 8 /s) -0.08 degrees and -1.5 mm. The test asks for a drift without the hold
of at least half the measured one (so that there is something to correct) and for the
hold to cut yaw and lateral drift to a quarter and a half of that.
"""

import numpy as np
import pytest

from leg_controller.experiments.closedloop import (
    hold_trial, run_closed_loop, speed_for_ratio, swing_durations_s)
from leg_controller.experiments.openloop import run_open_loop
from leg_controller.kinematics.description import default_description
from leg_controller.kinematics.heading import HeadingHold
from leg_controller.model import Params, simulate
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM as X0, ParameterError
from leg_controller.sim.physics import HexapodPhysics

pytestmark = pytest.mark.unit

STEPS = 400  # 2 s


def assert_same_trajectory(a, b):
    """Assert equal bytes (bit for bit) of every field of two trajectories."""
    same = {name: np.ascontiguousarray(getattr(a, name)).tobytes()
            == np.ascontiguousarray(getattr(b, name)).tobytes()
            for name in ('position', 'phase', 'pep_threshold', 'aep_threshold')}
    assert all(same.values()), f'differs: {same}'


def test_off_the_closed_loop_is_the_open_loop_walk():
    desc = default_description()
    p = Params(retraction_ratio=0.5)
    run = run_closed_loop(HexapodPhysics(desc), p, X0, STEPS)
    gait = simulate(p, steps=STEPS, initial_positions=X0)
    assert_same_trajectory(run.trajectory, gait)
    assert run.contacts.any() and not run.contacts.all()  # contacts came, and were ignored
    record = run_open_loop(HexapodPhysics(desc), gait, p)
    assert np.array_equal(run.record.body_position_m, record.body_position_m)
    assert np.array_equal(run.record.contact, record.contact)


@pytest.mark.parametrize('progress', [0.0, 0.5])
def test_on_simulate_given_the_contacts_reproduces_the_legs(progress):
    p = Params(retraction_ratio=0.5, touchdown_from_contact=True, min_swing_progress=progress)
    run = run_closed_loop(HexapodPhysics(default_description()), p, X0, STEPS)
    assert run.contacts.shape == (STEPS, 6)
    assert_same_trajectory(run.trajectory, simulate(p, steps=STEPS, initial_positions=X0,
                                                    contacts=run.contacts))


def test_without_a_minimum_progress_contact_at_lift_off_ends_every_swing():
    desc = default_description()
    off = Params(retraction_ratio=0.5)
    full = swing_durations_s(run_closed_loop(HexapodPhysics(desc), off, X0, STEPS).trajectory)
    cut = swing_durations_s(run_closed_loop(
        HexapodPhysics(desc), off.replace(touchdown_from_contact=True, min_swing_progress=0.0),
        X0, STEPS).trajectory)
    # a model swing lasts about 0.2 s (20 mm at 100 mm/s); cut ones a tick or two
    assert np.mean(full) > 0.15
    assert np.mean(cut) < 0.1 * np.mean(full)


def test_straight_without_hold_equals_the_open_loop_walk():
    desc, params = default_description(), Params()
    vx = speed_for_ratio(desc, params, params.retraction_ratio)
    closed = run_closed_loop(HexapodPhysics(desc), params, X0, 150, body_velocity=(vx, 0.0))
    trajectory = simulate(params, steps=150, initial_positions=X0)
    opened = run_open_loop(HexapodPhysics(desc), trajectory, params)
    assert np.array_equal(closed.record.joint_targets_rad, opened.joint_targets_rad)
    assert np.array_equal(closed.record.body_position_m, opened.body_position_m)
    assert np.all(closed.retraction_velocity_mm_s == 50.0)
    assert closed.speed_limited_periods == 0 and not np.any(closed.angular_z_rad_s)


def test_turn_command_slows_the_inner_legs_and_the_hold_corrects_angular_z():
    desc, params = default_description(), Params()
    r = run_closed_loop(HexapodPhysics(desc), params, X0, 40, body_velocity=(0.15, 0.1),
                        hold=HeadingHold(8.0, 0.3))
    # left turn: the left legs (L1 L2 L3) slower than the right ones, every period
    assert np.all(r.retraction_velocity_mm_s[:, :3] < r.retraction_velocity_mm_s[:, 3:])
    # the commanded rate is 0.1 plus the hold's correction, at most 0.3 away
    assert r.angular_z_rad_s[0] == 0.1
    assert np.all(np.abs(r.angular_z_rad_s - 0.1) <= 0.3)
    assert np.all(r.angular_z_rad_s - 0.1
                  == pytest.approx(np.clip(8.0 * r.heading_error_rad, -0.3, 0.3)))
    with pytest.raises(ParameterError, match='linear.x'):
        run_closed_loop(HexapodPhysics(desc), params, X0, 1, body_velocity=(float('nan'), 0.0))
    with pytest.raises(ValueError, match='steps'):
        run_closed_loop(HexapodPhysics(desc), params, X0, -1, body_velocity=(0.1, 0.0))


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
