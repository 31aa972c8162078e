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

"""The heading hold's control law (``leg_controller.kinematics.heading``), pure.

Expected values follow from the law in the module docstring: ``angular.z = w_cmd +
clip(gain * wrap(yaw_ref - yaw), +-max)``, ``yaw_ref`` the first yaw plus the integral of
the commanded rate, the error at most ``max_error_rad``.
"""

import math

import pytest

from leg_controller.kinematics.heading import (
    heading_correction_rad_s, HeadingHold, wrap_angle_rad)

pytestmark = pytest.mark.unit


def test_no_error_passes_the_command_through():
    hold = HeadingHold(8.0, 0.3)
    out = hold.update(0.7, 0.0, 0.05)   # the first yaw is the heading
    assert out.angular_z_rad_s == 0.05 and out.error_rad == 0.0 and not out.limited
    assert hold.reference_rad == pytest.approx(0.7)


def test_proportional_correction_turns_back_toward_the_heading():
    hold = HeadingHold(8.0, 0.3)
    hold.update(0.0, 0.0, 0.0)
    out = hold.update(-0.01, 0.1, 0.0)     # drifted right by 0.01 rad: turn left
    assert out.error_rad == pytest.approx(0.01)
    assert out.correction_rad_s == pytest.approx(0.08) and not out.limited
    assert out.angular_z_rad_s == pytest.approx(0.08)
    out = hold.update(0.02, 0.2, 0.0)      # now left of it: turn right
    assert out.angular_z_rad_s == pytest.approx(-0.16)


def test_the_reference_follows_the_commanded_turn():
    hold = HeadingHold(8.0, 0.3)
    for k in range(101):                  # the body turns exactly as asked: no correction
        t = 0.01 * k
        out = hold.update(0.2 * t, t, 0.2)
        assert out.correction_rad_s == pytest.approx(0.0, abs=1e-12)
    assert hold.reference_rad == pytest.approx(0.2)
    out = hold.update(0.2, 1.5, 0.0)       # 0.5 s more at 0.2 rad/s: 0.1 rad behind
    assert out.error_rad == pytest.approx(0.1)


def test_limits_of_the_correction_and_of_the_error():
    hold = HeadingHold(8.0, 0.3, max_error_rad=0.5)
    hold.update(0.0, 0.0, 0.0)
    out = hold.update(-0.1, 0.1, 0.0)      # 8 * 0.1 = 0.8 rad/s asked, 0.3 allowed
    assert out.correction_rad_s == 0.3 and out.limited
    out = hold.update(-2.0, 0.2, 0.0)      # 2 rad behind: error kept at 0.5
    assert out.error_rad == 0.5 and out.limited
    assert hold.reference_rad == pytest.approx(-1.5)   # dragged along with the body
    assert heading_correction_rad_s(-1.0, 2.0, 0.4) == -0.4
    assert heading_correction_rad_s(0.1, 2.0, 0.4) == pytest.approx(0.2)


def test_angles_wrap_across_pi():
    assert wrap_angle_rad(math.pi + 0.1) == pytest.approx(-math.pi + 0.1)
    hold = HeadingHold(1.0, 1.0)
    hold.update(math.pi - 0.05, 0.0, 0.0)
    out = hold.update(-math.pi + 0.05, 0.1, 0.0)   # 0.1 rad left of the heading, not 6.18
    assert out.error_rad == pytest.approx(-0.1)


def test_gain_zero_is_open_loop_and_reset_takes_a_new_heading():
    hold = HeadingHold(0.0, 0.3)
    hold.update(0.0, 0.0, 0.1)
    assert hold.update(-0.3, 1.0, 0.1).angular_z_rad_s == 0.1
    hold.set_gains(1.0, 0.3)
    hold.reset()
    assert hold.update(-0.3, 2.0, 0.0).error_rad == 0.0


def test_invalid_constants_and_inputs_are_rejected():
    with pytest.raises(ValueError, match='gain_per_s'):
        HeadingHold(-1.0)
    with pytest.raises(ValueError, match='max_correction_rad_s'):
        HeadingHold(1.0, 0.0)
    with pytest.raises(ValueError, match='max_error_rad'):
        HeadingHold(1.0, 0.3, math.nan)
    hold = HeadingHold()
    with pytest.raises(ValueError, match='yaw_rad'):
        hold.update(math.nan, 0.0, 0.0)
    with pytest.raises(ValueError, match='angular_z_rad_s'):
        hold.update(0.0, 0.0, math.inf)
    with pytest.raises(ValueError, match='gain_per_s'):
        hold.set_gains(math.inf, 0.3)
