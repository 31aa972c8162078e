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

:func:`leg_controller.sim.closedloop.run_closed_loop` with the default description, the
leg nodes' default start and ``vr / vp = 0.5``. Off (the default), the contacts change
nothing: the walk is the open-loop walk of the ``simulate()`` gait, bit for bit. On, the
legs' trajectory is what ``simulate()`` computes from the contacts they used, bit for bit
(one rule on both paths). With ``min_swing_progress`` 0 a foot still on the ground at
lift-off ends its swing at once: why the minimum progress exists.
"""

import numpy as np
import pytest

from leg_controller.kinematics.description import default_description
from leg_controller.model import Params, simulate
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM as X0
from leg_controller.sim.closedloop import run_closed_loop, swing_durations_s
from leg_controller.sim.openloop import run_open_loop
from leg_controller.sim.physics import HexapodPhysics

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
