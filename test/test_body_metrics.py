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

"""Body metrics on hand-made series with answers worked out here, and on a short walk.

The hand-made series build orientations from roll, pitch and yaw with their own quaternion
product (z-y'-x'': q = qz(yaw) qy(pitch) qx(roll)), and the expected numbers come from the
motion that was put in (speed, radius, angles, foot motion, foot layout), not from the
code under test.
"""

import math

import numpy as np
import pytest

from leg_controller.analysis import body_metrics as bm
from leg_controller.kinematics.description import default_description
from leg_controller.kinematics.leg import solve_ik
from leg_controller.model import Params, simulate, stability
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM
from leg_controller.model.topology import LEGS

pytestmark = pytest.mark.unit

DT = 0.01


def quat(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Return (w, x, y, z) of qz(yaw) * qy(pitch) * qx(roll)."""
    def mul(a, b):
        w1, x1, y1, z1 = a
        w2, x2, y2, z2 = b
        return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                         w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                         w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                         w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])
    qx = np.array([math.cos(roll / 2), math.sin(roll / 2), 0.0, 0.0])
    qy = np.array([math.cos(pitch / 2), 0.0, math.sin(pitch / 2), 0.0])
    qz = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
    return mul(qz, mul(qy, qx))


# Feet of a rectangle around the body origin, body frame (m): x +-0.12 and 0, y +-0.16.
FEET_BODY = np.array([[0.12, 0.16], [0.0, 0.16], [-0.12, 0.16],
                      [0.12, -0.16], [0.0, -0.16], [-0.12, -0.16]])


def series(t, xy, z, rpy, contact=None, force=None, feet=None) -> bm.BodySeries:
    """Return a series: body at (xy, z) with angles rpy (T, 3); feet planted by default."""
    n = len(t)
    pos = np.column_stack([xy, z])
    q = np.array([quat(*a) for a in rpy])
    if feet is None:
        feet = np.zeros((n, 6, 3))
        feet[:, :, :2] = FEET_BODY[np.newaxis]
    return bm.BodySeries(time_s=t, body_position_m=pos, body_quaternion_wxyz=q,
                         contact=np.ones((n, 6), bool) if contact is None else contact,
                         normal_force_n=np.full((n, 6), 3.0) if force is None else force,
                         foot_position_m=feet)


def test_straight_walk_along_a_yawed_heading() -> None:
    # 0.2 m/s along a heading of 30 degrees for 5 s, 0.09 m high, level.
    t = np.arange(501) * DT
    yaw = math.radians(30.0)
    v = 0.2
    xy = np.column_stack([v * t * math.cos(yaw), v * t * math.sin(yaw)])
    s = series(t, xy, np.full(t.size, 0.09), np.tile([0.0, 0.0, yaw], (t.size, 1)))
    m = bm.body_metrics(s, commanded_speed_mm_s=250.0)
    assert m.duration_s == pytest.approx(5.0)
    assert m.forward_distance_mm == pytest.approx(1000.0)
    assert m.distance_mm == pytest.approx(1000.0)
    assert m.path_length_mm == pytest.approx(1000.0)
    assert m.lateral_drift_mm == pytest.approx(0.0, abs=1e-9)
    assert m.yaw_drift_deg == pytest.approx(0.0, abs=1e-9)
    assert m.speed_mm_s == pytest.approx(200.0)
    assert m.commanded_speed_mm_s == 250.0
    assert m.speed_ratio == pytest.approx(0.8)
    assert m.height_mean_mm == pytest.approx(90.0)
    assert m.height_std_mm == pytest.approx(0.0, abs=1e-9)
    assert m.roll_rms_deg == pytest.approx(0.0, abs=1e-9)
    d = m.to_dict()
    assert d['speed_mm_s'] == m.speed_mm_s and d['commanded_speed_mm_s'] == 250.0


def test_sideways_motion_is_drift_not_speed() -> None:
    # Heading +x, the body slides +y (left) at 0.05 m/s while walking +x at 0.1 m/s.
    t = np.arange(201) * DT
    xy = np.column_stack([0.1 * t, 0.05 * t])
    s = series(t, xy, np.full(t.size, 0.09), np.zeros((t.size, 3)))
    m = bm.body_metrics(s, 100.0)
    assert m.speed_mm_s == pytest.approx(100.0)
    assert m.lateral_drift_mm == pytest.approx(100.0)             # 0.05 m/s * 2 s, left
    assert m.distance_mm == pytest.approx(1000.0 * math.hypot(0.2, 0.1))


def test_circle_is_measured_along_the_body_axis() -> None:
    # Radius 0.5 m, a quarter circle in 5 s, heading along the tangent (counter-clockwise).
    r = 0.5
    t = np.arange(501) * DT
    theta = (math.pi / 2) * t / t[-1]
    xy = np.column_stack([r * np.sin(theta), r * (1.0 - np.cos(theta))])
    s = series(t, xy, np.full(t.size, 0.09), np.column_stack(
        [np.zeros(t.size), np.zeros(t.size), theta]))
    m = bm.body_metrics(s, 0.0)
    chord = 2.0 * r * math.sin((theta[1] - theta[0]) / 2.0)   # per interval, m
    assert m.forward_distance_mm == pytest.approx(1e3 * chord * (t.size - 1), rel=1e-12)
    assert m.path_length_mm == pytest.approx(m.forward_distance_mm, rel=1e-12)
    assert m.distance_mm == pytest.approx(1e3 * r * math.sqrt(2.0))
    assert m.yaw_drift_deg == pytest.approx(90.0)
    assert m.lateral_drift_mm == pytest.approx(500.0)
    assert math.isnan(m.speed_ratio)                           # nothing commanded


def test_height_and_attitude() -> None:
    # Height 0.09 + 0.004 sin, roll constant 2 deg, pitch 3 deg sin over whole periods.
    t = np.arange(400) * DT                                   # 4 s, 2 periods of 2 s
    w = 2 * math.pi / 2.0
    z = 0.09 + 0.004 * np.sin(w * t)
    roll = np.full(t.size, math.radians(2.0))
    pitch = math.radians(3.0) * np.sin(w * t)
    s = series(t, np.zeros((t.size, 2)), z, np.column_stack([roll, pitch, np.zeros(t.size)]))
    m = bm.body_metrics(s, 0.0)
    assert m.height_mean_mm == pytest.approx(90.0, abs=1e-9)
    assert m.height_std_mm == pytest.approx(4.0 / math.sqrt(2.0), rel=1e-9)
    assert m.height_min_mm == pytest.approx(1e3 * z.min())
    assert m.roll_rms_deg == pytest.approx(2.0)
    assert m.pitch_rms_deg == pytest.approx(3.0 / math.sqrt(2.0), rel=1e-9)
    # Tilt of the z axis: cos(tilt) = cos(roll) cos(pitch) for these angles.
    worst = math.degrees(math.acos(math.cos(math.radians(2.0)) * math.cos(math.radians(3.0))))
    assert m.tilt_max_deg == pytest.approx(worst, abs=1e-3)
    assert not m.fell and m.falls == 0 and math.isnan(m.first_fall_s)


def test_slip_counts_supporting_feet_only() -> None:
    t = np.arange(101) * DT
    n = t.size
    feet = np.zeros((n, 6, 3))
    feet[:, :, :2] = FEET_BODY
    contact = np.zeros((n, 6), bool)
    force = np.zeros((n, 6))
    # L1 planted; L2 slides 20 mm/s in x; R1 touches but carries 0.1 N (below the 0.5 N of
    # support) and moves 1 m/s; the others swing (no contact) and move 1 m/s.
    contact[:, [0, 1, 3]] = True
    force[:, 0] = force[:, 1] = 4.0
    force[:, 3] = 0.1
    feet[:, 1, 0] += 0.02 * t
    for j in (2, 3, 4, 5):
        feet[:, j, 0] += 1.0 * t
    s = series(t, np.zeros((n, 2)), np.full(n, 0.09), np.zeros((n, 3)), contact, force, feet)
    m = bm.body_metrics(s, 0.0)
    assert m.slip_mean_mm_s == pytest.approx(10.0)                # (0 + 20) / 2
    assert m.slip_p95_mm_s == pytest.approx(20.0)
    assert m.slip_distance_mm == pytest.approx(20.0)              # 20 mm/s for 1 s
    assert m.mean_supporting_feet == pytest.approx(2.0)
    # With no force threshold, R1's 1 m/s counts too: (0 + 20 + 1000) / 3.
    m0 = bm.body_metrics(s, 0.0, min_contact_force_n=0.0)
    assert m0.slip_mean_mm_s == pytest.approx(1020.0 / 3.0)
    # A foot that supports at only one end of an interval is not slipping in it.
    contact2 = contact.copy()
    contact2[::2, 1] = False
    m2 = bm.body_metrics(series(t, np.zeros((n, 2)), np.full(n, 0.09), np.zeros((n, 3)),
                                contact2, force, feet), 0.0)
    assert m2.slip_mean_mm_s == pytest.approx(0.0)


def test_static_margin_of_the_supporting_feet() -> None:
    # Body at (1.0, -2.0), yawed 90 degrees; feet = the rectangle rotated with it.
    t = np.arange(4) * DT
    c, s_ = 0.0, 1.0                                        # cos, sin of 90 degrees
    world = np.column_stack([c * FEET_BODY[:, 0] - s_ * FEET_BODY[:, 1],
                             s_ * FEET_BODY[:, 0] + c * FEET_BODY[:, 1]]) + [1.0, -2.0]
    feet = np.zeros((4, 6, 3))
    feet[:, :, :2] = world
    contact = np.ones((4, 6), bool)
    contact[1] = [True, False, True, False, True, False]   # tripod L1 L3 R2
    contact[2] = [True, False, False, True, False, False]  # two feet, L1 R1
    contact[3] = False                                     # none
    s = series(t, np.tile([1.0, -2.0], (4, 1)), np.full(4, 0.09),
               np.tile([0.0, 0.0, math.pi / 2], (4, 1)), contact, None, feet)
    m = bm.body_metrics(s, 0.0)
    # Body frame, m. Six feet: the origin is 0.12 from the front and rear edges.
    # Tripod L1 (0.12, 0.16), R2 (0, -0.16), L3 (-0.12, 0.16): the nearest edges are L1-R2
    # (0.32 x - 0.12 y - 0.0192 = 0) and its mirror L3-R2, 0.0192 / hypot(0.32, 0.12) away.
    # L1 and R1 only: the segment x = 0.12, 0.12 from the origin, outside: -0.12.
    norm = math.hypot(0.32, 0.12)
    expected = [120.0, 1e3 * 0.0192 / norm, -120.0]
    margins = stability.feet_margin_mm(feet[:, :, :2] * 1e3, contact, [1000.0, -2000.0])
    np.testing.assert_allclose(margins[:3], expected, rtol=1e-9)
    assert margins[3] == -math.inf
    assert m.min_margin_mm == -math.inf
    assert m.unstable_fraction == pytest.approx(0.5)
    assert m.mean_margin_mm == pytest.approx(np.mean(expected))
    # A centre of mass 0.02 m forward in body axes (world +y here): 0.10 from the front
    # edge; L1-R2 at (0.02, 0): |0.32 * 0.02 - 0.0192| / norm; the segment 0.10 away.
    shifted = bm.body_metrics(s, 0.0, com_offset_m=(0.02, 0.0, 0.0))
    moved = [100.0, 1e3 * (0.0192 - 0.32 * 0.02) / norm, -100.0]
    assert shifted.mean_margin_mm == pytest.approx(np.mean(moved))


def test_feet_margin_per_row_com_equals_the_model_margin() -> None:
    rng = np.random.default_rng(3)
    geom = stability.StabilityGeometry()
    pos = rng.uniform(-10, 10, size=(50, 6))
    phase = rng.integers(0, 2, size=(50, 6)).astype(np.uint8)
    expected = stability.stability_margin_mm(pos, phase, geom)
    feet = stability.foot_positions_mm(pos, geom)
    shift = rng.uniform(-500, 500, size=(50, 2))
    com = np.array([geom.com_x_mm, 0.0]) + shift
    got = stability.feet_margin_mm(feet + shift[:, np.newaxis, :], phase == 0, com)
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)
    with pytest.raises(ValueError, match='com_mm'):
        stability.feet_margin_mm(feet, phase == 0, np.zeros((3, 2)))


def test_falls_by_height_and_by_tilt() -> None:
    t = np.arange(100) * DT
    z = np.full(t.size, 0.09)
    z[30:40] = 0.04                                          # below half of 0.09 m
    z[60:62] = 0.046                                         # above half: not a fall
    rpy = np.zeros((t.size, 3))
    rpy[70:75, 0] = math.radians(35.0)                       # tipped
    rpy[80:85, 1] = math.radians(25.0)                       # steep, but under 30 degrees
    s = series(t, np.zeros((t.size, 2)), z, rpy)
    m = bm.body_metrics(s, 0.0)
    assert m.fell and m.falls == 2
    assert m.first_fall_s == pytest.approx(0.30)
    # Falls count over the whole series even when the measured part starts later.
    late = bm.body_metrics(s, 0.0, after_s=0.5)
    assert late.falls == 2 and late.first_fall_s == pytest.approx(0.30)
    assert late.samples == 50
    # Thresholds are parameters.
    assert bm.body_metrics(s, 0.0, fall_tilt_deg=20.0).falls == 3
    assert not bm.body_metrics(s, 0.0, fall_height_fraction=0.4, fall_tilt_deg=40.0).fell


def test_after_s_measures_the_later_part() -> None:
    # 1 s at 0.3 m/s, then 2 s at 0.1 m/s.
    t = np.arange(301) * DT
    x = np.where(t <= 1.0, 0.3 * t, 0.3 + 0.1 * (t - 1.0))
    s = series(t, np.column_stack([x, np.zeros(t.size)]), np.full(t.size, 0.09),
               np.zeros((t.size, 3)))
    assert bm.body_metrics(s, 100.0).speed_mm_s == pytest.approx(500.0 / 3.0)
    late = bm.body_metrics(s, 100.0, after_s=1.0)
    assert late.speed_mm_s == pytest.approx(100.0)
    assert late.speed_ratio == pytest.approx(1.0)
    assert late.duration_s == pytest.approx(2.0)


def test_bad_input_names_what_is_wrong() -> None:
    t = np.arange(5) * DT
    good = dict(time_s=t, body_position_m=np.zeros((5, 3)),
                body_quaternion_wxyz=np.tile([1.0, 0, 0, 0], (5, 1)),
                contact=np.ones((5, 6), bool), normal_force_n=np.ones((5, 6)),
                foot_position_m=np.zeros((5, 6, 3)))
    with pytest.raises(ValueError, match=r'foot_position_m must have shape \(5, 6, 3\)'):
        bm.BodySeries(**{**good, 'foot_position_m': np.zeros((5, 3))})
    with pytest.raises(ValueError, match='strictly increasing'):
        bm.BodySeries(**{**good, 'time_s': t[::-1]})
    with pytest.raises(ValueError, match='body_position_m must be finite'):
        bm.BodySeries(**{**good, 'body_position_m': np.full((5, 3), np.nan)})
    with pytest.raises(ValueError, match='T >= 2'):
        bm.BodySeries(**{k: v[:1] for k, v in good.items()})
    s = bm.BodySeries(**good)
    with pytest.raises(ValueError, match='commanded_speed_mm_s'):
        bm.body_metrics(s, -1.0)
    with pytest.raises(ValueError, match='fewer than 2 samples'):
        bm.body_metrics(s, 0.0, after_s=1.0)
    with pytest.raises(ValueError, match='fall_tilt_deg'):
        bm.body_metrics(s, 0.0, fall_tilt_deg=0.0)
    with pytest.raises(ValueError, match='min_contact_force_n'):
        bm.body_metrics(s, 0.0, min_contact_force_n=-1.0)


def test_feet_from_joints_hand_made_pose() -> None:
    desc = default_description()
    # Every leg at its neutral stance angles; body at (1, 2, 0.1), yawed 90 degrees.
    q_leg = {g.leg: solve_ik(g, (*g.neutral_foot_m, -desc.stance_height_m)).q_rad
             for g in desc.legs}
    by_name = {n: q for g in desc.legs for n, q in zip(g.joint_names, q_leg[g.leg])}
    q = np.array([[by_name[n] for n in desc.joint_names]] * 2)
    feet = bm.feet_from_joints(desc, q, np.tile([1.0, 2.0, 0.1], (2, 1)),
                               np.tile(quat(0.0, 0.0, math.pi / 2), (2, 1)))
    for j, leg in enumerate(LEGS):
        nx, ny = desc.leg(leg).neutral_foot_m
        # Rotating (x, y) by 90 degrees gives (-y, x).
        assert feet[0, j] == pytest.approx([1.0 - ny, 2.0 + nx, 0.1 - desc.stance_height_m],
                                           abs=1e-9)
    with pytest.raises(ValueError, match='joint_positions_rad'):
        bm.feet_from_joints(desc, q[:, :17], np.zeros((2, 3)), np.zeros((2, 4)))


@pytest.fixture(scope='module')
def short_walk():
    """Return 3 s of the default walk at vr/vp 0.5 (description, params, record)."""
    from leg_controller.experiments.openloop import run_open_loop
    from leg_controller.sim.physics import HexapodPhysics
    desc = default_description()
    params = Params(retraction_ratio=0.5)
    traj = simulate(params, steps=600, initial_positions=DEFAULT_INITIAL_POSITIONS_MM)
    return desc, params, run_open_loop(HexapodPhysics(desc), traj, params, settle_s=0.5)


def test_short_open_loop_walk(short_walk) -> None:
    desc, params, record = short_walk
    s = bm.BodySeries.from_record(record)
    commanded = bm.commanded_speed_mm_s(desc, params)
    assert commanded == pytest.approx(desc.stride_scale * 0.5 * 100.0)   # 3 * vr (mm/s)
    m = bm.body_metrics(s, commanded, after_s=1.0)
    # Independent: net x displacement over time of the measured part (the walk is along x).
    k = np.searchsorted(s.time_s, s.time_s[0] + 1.0 - 1e-9)
    dx = (s.body_position_m[-1, 0] - s.body_position_m[k, 0]) * 1e3
    assert m.speed_mm_s == pytest.approx(dx / (s.time_s[-1] - s.time_s[k]), rel=0.01)
    # Bounds of the walk test (test_sim_walk.py): at least 80 % of the commanded speed, no
    # fall, height within 20 % of the start; open loop cannot beat the feet by much.
    assert 0.8 <= m.speed_ratio <= 1.1
    assert not m.fell
    z0 = 1e3 * s.body_position_m[0, 2]
    assert abs(m.height_min_mm - z0) <= 0.2 * z0 and abs(m.height_max_mm - z0) <= 0.2 * z0
    # At vr/vp 0.5 each leg is in stance 2/3 of the time: about 4 of 6 feet support.
    assert 3.0 <= m.mean_supporting_feet <= 5.0
    # Supporting feet mostly hold: their mean speed is well below the body's.
    assert m.slip_mean_mm_s < 0.5 * m.speed_mm_s
    assert m.min_margin_mm < m.mean_margin_mm and m.mean_margin_mm > 0.0
    assert 0.0 <= m.unstable_fraction < 0.5


def test_feet_from_joints_match_the_physics_feet(short_walk) -> None:
    desc, _params, record = short_walk
    feet = bm.feet_from_joints(desc, record.joint_positions_rad, record.body_position_m,
                               record.body_quaternion_wxyz)
    # The physics' foot points are one physics step older than its joint and body readings
    # (HexapodPhysics.foot_contacts): allow the distance a foot moves in one step.
    step_s = desc.sim.timestep_s
    speed = np.linalg.norm(np.diff(record.foot_position_m, axis=0), axis=2) / np.diff(
        record.time_s)[:, np.newaxis]
    err = np.linalg.norm(feet - record.foot_position_m, axis=2)
    assert np.all(err[1:] <= 2.0 * speed.max() * step_s + 1e-4)
    assert np.median(err) < 1e-3
