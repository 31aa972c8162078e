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

"""The Twist on ``cmd_vel`` as stance speeds: model units (default) and a robot's body velocity.

Expected values come from the formula of ``leg_controller.model.command`` (README "Driving a
robot"): ``vr = (1000 * linear.x - angular.z * y_mm) / body_mm_per_model_mm *
retraction_scale``, with ``y_mm = 1000 * neutral_foot_m[1]`` and ``body_mm_per_model_mm =
stride_scale`` for a robot (default description: feet at y = +-0.16 m, stride_scale 3),
and ``y_mm = +-foot_lateral_mm`` (20 mm), scale 1, in model units.
"""

import math

import numpy as np
import pytest

from leg_controller.kinematics.body_twist import twist_geometries, twist_geometry
from leg_controller.kinematics.description import (
    default_description, description_from_mapping, DescriptionError, to_mapping)
from leg_controller.model.command import (
    model_twist_geometry, retraction_from_twist, TwistGeometry)
from leg_controller.model.params import ParameterError, Params
from leg_controller.model.topology import LEGS, segment, side

pytestmark = pytest.mark.unit


def speeds(params, description, vx, wz, **kw):
    geo = twist_geometries(description)
    return {leg: retraction_from_twist(params, leg, vx, wz, geometry=geo[leg], **kw)
            for leg in LEGS}


def test_straight_every_leg_gets_1000_vx_over_stride_scale():
    p = Params()
    for scale in (3.0, 2.5):
        mapping = to_mapping(default_description())
        mapping['stride_scale'] = scale
        desc = description_from_mapping(mapping)
        for vx in (0.06, 0.15, 0.2):
            got = speeds(p, desc, vx, 0.0)
            for cmd in got.values():
                assert cmd.retraction_velocity_mm_s == pytest.approx(1000.0 * vx / scale,
                                                                     rel=1e-12)
                assert not cmd.clamped
    # 0.15 m/s on the default robot is the default gait's vr = 0.5 * vp = 50 mm/s exactly
    assert {c.retraction_velocity_mm_s for c in speeds(p, default_description(), 0.15,
                                                       0.0).values()} == {50.0}


def test_turning_makes_the_outer_legs_faster_in_the_ratio_of_the_geometry():
    p, desc = Params(), default_description()
    vx, wz = 0.15, 0.2
    got = speeds(p, desc, vx, wz)   # turning left: the right legs are outside
    y = desc.leg('L2').neutral_foot_m[1]
    assert y == 0.16
    for leg in LEGS:
        inner = side(leg) == 'L'
        want = 1000.0 * (vx - wz * (y if inner else -y)) / desc.stride_scale
        assert got[leg].retraction_velocity_mm_s == pytest.approx(want, rel=1e-12)
    ratio = got['R2'].retraction_velocity_mm_s / got['L2'].retraction_velocity_mm_s
    assert ratio == pytest.approx((vx + wz * y) / (vx - wz * y), rel=1e-12)
    assert ratio > 1.0
    right = speeds(p, desc, vx, -wz)  # turning right: mirror image
    assert right['L1'].retraction_velocity_mm_s == pytest.approx(
        got['R1'].retraction_velocity_mm_s, rel=1e-12)
    # each leg from its own neutral foot: L2 further out turns more
    mapping = to_mapping(desc)
    mapping['legs']['L2']['neutral_foot_m'] = [0.0, 0.2]
    wide = speeds(p, description_from_mapping(mapping), vx, wz)
    assert wide['L2'].retraction_velocity_mm_s == pytest.approx(
        1000.0 * (vx - wz * 0.2) / 3.0, rel=1e-12)
    assert wide['L1'].retraction_velocity_mm_s == got['L1'].retraction_velocity_mm_s


def test_limits_clamp_and_report():
    p, desc = Params(), default_description()
    fast = speeds(p, desc, 0.4, 0.0)       # 133 mm/s asked, vp = 100
    assert all(c.clamped and c.retraction_velocity_mm_s == 100.0 for c in fast.values())
    assert fast['L1'].requested_mm_s == pytest.approx(400.0 / 3.0)
    slow = speeds(p, desc, 0.15, 0.0, min_ratio=0.6, max_ratio=0.8)
    assert all(c.clamped and c.retraction_velocity_mm_s == 60.0 for c in slow.values())
    # a sharp turn at speed: the outer side is limited, the inner side is not
    turn = speeds(p, desc, 0.27, 0.5)
    assert turn['R1'].clamped and turn['R1'].retraction_velocity_mm_s == 100.0
    assert not turn['L1'].clamped
    assert turn['L1'].retraction_velocity_mm_s == pytest.approx(1000 * (0.27 - 0.08) / 3)
    back = speeds(p, desc, -0.1, 0.0)      # backward is not modelled: the lowest speed
    assert all(c.clamped and c.retraction_velocity_mm_s == pytest.approx(5.0)
               for c in back.values())


def test_invalid_input_is_rejected_with_a_clear_error():
    p, desc = Params(), default_description()
    g = twist_geometry(desc, 'L1')
    with pytest.raises(ParameterError, match='linear.x'):
        retraction_from_twist(p, 'L1', math.nan, 0.0, geometry=g)
    with pytest.raises(ParameterError, match='angular.z'):
        retraction_from_twist(p, 'L1', 0.1, math.inf, geometry=g)
    with pytest.raises(ParameterError, match='min_ratio <= max_ratio'):
        retraction_from_twist(p, 'L1', 0.1, 0.0, 0.9, 0.5, geometry=g)
    with pytest.raises(ParameterError, match='body_mm_per_model_mm'):
        TwistGeometry(160.0, 0.0)
    with pytest.raises(ParameterError, match='foot_y_mm'):
        TwistGeometry(math.nan, 3.0)
    with pytest.raises(DescriptionError, match='unknown leg'):
        twist_geometry(desc, 'M1')


def test_model_units_are_unchanged_without_a_description():
    # the mapping before robot descriptions existed (README): vr = (1000 * vx -/+ wz *
    # foot_lateral_mm) * retraction_scale, left -, right +; bit for bit
    rng = np.random.default_rng(5)
    p = Params(retraction_scale=(1.0, 1.1, 0.9, 1.0, 1.05, 0.95), foot_lateral_mm=(18, 21, 23))
    for _ in range(200):
        vx, wz = rng.uniform(-0.05, 0.15), rng.uniform(-3.0, 3.0)
        for i, leg in enumerate(LEGS):
            sign = -1.0 if side(leg) == 'L' else 1.0
            old = (1000.0 * vx + sign * wz * p.foot_lateral_mm[segment(leg)]) \
                * p.retraction_scale[i]
            new = retraction_from_twist(p, leg, vx, wz, 0.001, 10.0)
            assert new.requested_mm_s == old
            assert retraction_from_twist(p, leg, vx, wz, 0.001, 10.0,
                                         model_twist_geometry(p, leg)) == new
