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

"""Leg kinematics: FK/IK round trip, clamping to the nearest pose within limits, speed limit."""

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from leg_controller.kinematics.description import default_description, description_from_mapping
from leg_controller.kinematics.geometry import LegGeometry
from leg_controller.kinematics.leg import (
    forward_kinematics, joint_origins, limit_joint_step, solve_ik)
from leg_controller.model.topology import LEGS

pytestmark = pytest.mark.unit

DESC = default_description()
# A second robot: knee may bend both ways, longer coxa range, mounts splayed.
WIDE = description_from_mapping({
    'leg_defaults': {'joints': {'coxa': {'min_rad': -1.4, 'max_rad': 1.2},
                                'tibia': {'min_rad': -2.5, 'max_rad': 0.6}}},
    'legs': {'L1': {'mount_yaw_rad': 0.8}, 'R3': {'mount_yaw_rad': -2.3}}})
SETTINGS = settings(max_examples=200, deadline=None, derandomize=True, database=None)


def _joint_angles(g: LegGeometry, data: st.DataObject) -> tuple:
    return tuple(data.draw(st.floats(j.min_rad, j.max_rad), label=j.name) for j in g.joints)


def test_neutral_stance_is_the_stated_pose() -> None:
    g = DESC.leg('L1')
    r = solve_ik(g, (0.12, 0.16, -0.09))
    assert not r.clamped
    # The tibia below the knee: the femur points up, the tibia down and back inward.
    assert r.q_rad[0] == pytest.approx(0.0, abs=1e-12)
    assert r.q_rad[1] > 0.0 > r.q_rad[2]
    pts = joint_origins(g, r.q_rad)
    assert pts[0] == pytest.approx([0.12, 0.06, 0.0])
    assert pts[1] == pytest.approx([0.12, 0.11, 0.0])  # coxa 0.05 m outward (+y)
    assert np.linalg.norm(pts[2] - pts[1]) == pytest.approx(0.08)
    assert np.linalg.norm(pts[3] - pts[2]) == pytest.approx(0.12)
    assert pts[3] == pytest.approx([0.12, 0.16, -0.09])
    # Mirror: R1 reaches the mirrored foot with the same femur and tibia angles.
    rr = solve_ik(DESC.leg('R1'), (0.12, -0.16, -0.09))
    assert rr.q_rad == pytest.approx(r.q_rad, abs=1e-12)


@pytest.mark.parametrize('desc', [DESC, WIDE], ids=['default', 'wide'])
@pytest.mark.parametrize('leg', LEGS)
@SETTINGS
@given(data=st.data())
def test_ik_fk_round_trip_within_0_1_mm(desc, leg: str, data: st.DataObject) -> None:
    g = desc.leg(leg)
    q = _joint_angles(g, data)
    foot = forward_kinematics(g, q)
    horizontal = math.hypot(foot[0] - g.mount_m[0], foot[1] - g.mount_m[1])
    r = solve_ik(g, foot)
    assert math.dist(forward_kinematics(g, r.q_rad), foot) < 1e-4
    assert r.error_m < 1e-4
    for j, v in zip(g.joints, r.q_rad):
        assert j.min_rad <= v <= j.max_rad
    if horizontal > 1e-3:
        assert not r.clamped
    if desc is DESC and q[2] < -0.05 and horizontal > 1e-3:
        # One knee-up solution per reachable point: the angles themselves come back.
        assert r.q_rad == pytest.approx(q, abs=1e-6)


@pytest.mark.parametrize('desc', [DESC, WIDE], ids=['default', 'wide'])
@SETTINGS
@given(leg=st.sampled_from(LEGS),
       target=st.tuples(st.floats(-0.6, 0.6), st.floats(-0.6, 0.6), st.floats(-0.6, 0.6)))
def test_clamping_never_exceeds_a_limit(desc, leg: str, target: tuple) -> None:
    g = desc.leg(leg)
    r = solve_ik(g, target)
    for j, v in zip(g.joints, r.q_rad):
        assert j.min_rad <= v <= j.max_rad, (j, v)
    assert math.dist(forward_kinematics(g, r.q_rad), r.foot_m) < 1e-12
    assert r.error_m == pytest.approx(math.dist(r.foot_m, target), abs=1e-12)
    if not r.clamped:
        assert r.error_m < 1e-9


def _grid_distance_m(g: LegGeometry, q1: float, target: tuple, n: int = 241) -> float:
    """Brute force: the nearest foot over a grid of femur/tibia angles at coxa angle q1."""
    q2 = np.linspace(g.joints[1].min_rad, g.joints[1].max_rad, n)[:, None]
    q3 = np.linspace(g.joints[2].min_rad, g.joints[2].max_rad, n)[None, :]
    r = g.coxa_m + g.femur_m * np.cos(q2) + g.tibia_m * np.cos(q2 + q3)
    z = g.mount_m[2] + g.femur_m * np.sin(q2) + g.tibia_m * np.sin(q2 + q3)
    h = g.mount_yaw_rad + q1
    x = g.mount_m[0] + np.cos(h) * r
    y = g.mount_m[1] + np.sin(h) * r
    return float(np.min(np.sqrt((x - target[0]) ** 2 + (y - target[1]) ** 2
                                + (z - target[2]) ** 2)))


@settings(max_examples=150, deadline=None, derandomize=True, database=None)
@given(leg=st.sampled_from(LEGS),
       target=st.tuples(st.floats(-0.4, 0.4), st.floats(-0.4, 0.4), st.floats(-0.4, 0.3)))
def test_clamped_target_goes_to_the_nearest_pose_of_the_leg_plane(leg: str,
                                                                  target: tuple) -> None:
    g = DESC.leg(leg)
    r = solve_ik(g, target)
    # No pose of the grid (same coxa angle) is nearer than the closed-form answer; the
    # slack is the grid's spacing (1.5 deg steps on links of 0.08 and 0.12 m: < 4 mm).
    assert r.error_m <= _grid_distance_m(g, r.q_rad[0], target) + 1e-9
    if r.clamped:
        assert r.error_m > 0.0


def test_unreachable_targets_are_reported() -> None:
    g = DESC.leg('L2')
    far = solve_ik(g, (0.0, 0.6, -0.09))   # beyond full reach
    assert far.clamped and far.error_m == pytest.approx(math.hypot(0.54 - 0.05, 0.09) - 0.2)
    assert far.q_rad[2] == 0.0              # stretched: the tibia at its limit
    behind = solve_ik(g, (0.0, -0.16, -0.09))  # under the other side of the body
    assert behind.clamped and behind.error_m > 0.1
    side = solve_ik(g, (0.2, 0.0, -0.09))  # 90 deg forward of the leg, beyond the coxa range
    assert side.clamped and side.q_rad[0] == g.joints[0].max_rad  # counter-clockwise = +x
    with pytest.raises(ValueError, match='finite'):
        solve_ik(g, (0.0, float('nan'), 0.0))
    with pytest.raises(ValueError, match='3 coordinates'):
        solve_ik(g, (0.0, 0.1))


@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(prev=st.lists(st.floats(-3, 3), min_size=18, max_size=18),
       want=st.lists(st.floats(-3, 3), min_size=18, max_size=18),
       v=st.floats(0.1, 20.0), period=st.floats(1e-4, 0.05))
def test_joint_step_limit(prev: list, want: list, v: float, period: float) -> None:
    p, w = np.array(prev), np.array(want)
    out, limited = limit_joint_step(p, w, np.full(18, v), period)
    assert np.all(np.abs(out - p) <= v * period + 1e-12)  # 1e-12: rounding of p +- step
    assert np.all((np.minimum(p, w) <= out) & (out <= np.maximum(p, w)))
    assert np.array_equal(limited, out != w)
    assert np.array_equal(out[~limited], w[~limited])
    with pytest.raises(ValueError, match='period_s'):
        limit_joint_step(p, w, np.full(18, v), 0.0)
