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

"""The simulated body walks when driven open loop by the model (no ROS).

The model's trajectory (``simulate()``, default parameters, ``vr / vp = 0.5``, the leg
nodes' default start) goes through the bridge's joint path (foot trajectory, inverse
kinematics, joint limits) into the MuJoCo hexapod of the default description for 10 s.
Bounds: those of the task (forward speed at least 80 % of ``stride_scale * vr``, body height
within 20 % of its start, no fall). A fall is the body centre below half its standing
height or tilted more than 30 degrees; a walk with these constants that stays upright
tilts by a few degrees at most, so both bounds only catch a real fall.
"""

import math

import numpy as np
import pytest

from leg_controller.experiments.openloop import run_open_loop, trajectory_states
from leg_controller.kinematics.description import default_description
from leg_controller.model import Params, simulate
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM
from leg_controller.model.topology import LEGS
from leg_controller.sim.physics import HexapodPhysics

pytestmark = pytest.mark.unit

DURATION_S = 10.0
FALL_HEIGHT_FRACTION = 0.5
FALL_TILT_RAD = math.radians(30.0)


def _tilt_rad(quaternion_wxyz: np.ndarray) -> np.ndarray:
    x, y = quaternion_wxyz[..., 1], quaternion_wxyz[..., 2]
    return np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0))


@pytest.fixture(scope='module')
def walk():
    """Return 10 s of the default walk, vr / vp = 0.5: description, params, trajectory, record."""
    desc = default_description()
    params = Params(retraction_ratio=0.5)
    trajectory = simulate(params, steps=int(round(DURATION_S / params.dt_s)),
                          initial_positions=DEFAULT_INITIAL_POSITIONS_MM)
    record = run_open_loop(HexapodPhysics(desc), trajectory, params, settle_s=0.5)
    return desc, params, trajectory, record


def test_walks_forward_at_the_commanded_speed(walk) -> None:
    desc, params, _trajectory, record = walk
    commanded_m_s = desc.stride_scale * params.retraction_velocities_mm_s()[0] * 1e-3
    duration = record.time_s[-1] - record.time_s[0]
    assert duration == pytest.approx(DURATION_S, abs=2 * params.dt_s)
    dx, dy = record.body_position_m[-1, :2] - record.body_position_m[0, :2]
    speed = dx / duration
    assert speed >= 0.8 * commanded_m_s, f'{speed:.4f} m/s, commanded {commanded_m_s:.4f} m/s'
    # Open-loop geometry cannot carry it faster than the feet push (slip only loses speed).
    assert speed <= 1.1 * commanded_m_s
    assert abs(dy) < 0.2 * dx          # forward, not sideways


def test_does_not_fall_and_keeps_its_height(walk) -> None:
    _desc, _params, _trajectory, record = walk
    z = record.body_position_m[:, 2]
    z0 = z[0]
    assert z.min() > FALL_HEIGHT_FRACTION * z0
    assert _tilt_rad(record.body_quaternion_wxyz).max() < FALL_TILT_RAD
    assert np.abs(z - z0).max() <= 0.2 * z0


def test_feet_touch_in_stance_and_lift_in_swing(walk) -> None:
    """Contacts follow the model's phases: the body stands on its stance legs."""
    _desc, params, trajectory, record = walk
    # record sample k + 1 follows the command of tick k.
    swing = np.array([[trajectory_states(trajectory, params, k)[leg].swing for leg in LEGS]
                      for k in range(trajectory.ticks)])
    contact = record.contact[1:]
    # Mid-swing samples (the foot is lifted most) are off the ground; stance samples on it,
    # apart from the first periods after touch-down while the foot settles.
    lifted = swing & np.roll(swing, 10, axis=0) & np.roll(swing, -10, axis=0)
    assert lifted.any()
    assert (~contact[lifted]).mean() > 0.95
    planted = ~swing & ~np.roll(swing, 10, axis=0) & ~np.roll(swing, -10, axis=0)
    assert contact[planted].mean() > 0.95
    assert record.clamped_targets == 0
