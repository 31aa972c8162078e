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

"""Foot trajectories from model states, and the 18 joint targets of the whole robot."""

import math
from typing import Dict, List

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from leg_controller.kinematics.description import default_description, description_from_mapping
from leg_controller.kinematics.foot import (
    advance_swing_progress, FootTrajectory, swing_lift_m, swing_peak_m)
from leg_controller.kinematics.joints import JointCommander
from leg_controller.model import LEGS, Params, simulate, Trajectory
from leg_controller.model.controller import LegSnapshot
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM

pytestmark = pytest.mark.unit

DESC = default_description()
GROUND = -DESC.stance_height_m


def _run(ratio: float, steps: int = 3000) -> Trajectory:
    return simulate(Params(retraction_ratio=ratio), steps=steps,
                    initial_positions=DEFAULT_INITIAL_POSITIONS_MM)


def _snapshots(tr: Trajectory, k: int) -> Dict[str, LegSnapshot]:
    return {leg: LegSnapshot(leg, k, bool(tr.phase[k, i]), float(tr.position[k, i]), 0.0,
                             50.0, 100.0, float(tr.pep_threshold[k, i]),
                             float(tr.aep_threshold[k, i]))
            for i, leg in enumerate(LEGS)}


def _feet(tr: Trajectory) -> np.ndarray:
    """Foot targets (T, 6, 3) in m of a simulated run."""
    planners = [FootTrajectory(g, DESC) for g in DESC.legs]
    out = np.empty((tr.ticks, 6, 3))
    for k in range(tr.ticks):
        for i, p in enumerate(planners):
            out[k, i] = p.update(bool(tr.phase[k, i]), float(tr.position[k, i]),
                                 float(tr.aep_threshold[k, i]))
    return out


@pytest.mark.parametrize('ratio', [0.3, 0.5, 1.0])
def test_foot_follows_the_model_and_is_continuous_across_phase_changes(ratio: float) -> None:
    tr = _run(ratio)
    feet = _feet(tr)
    swing = tr.phase.astype(bool)
    neutral = np.array([g.neutral_foot_m for g in DESC.legs])
    # Horizontal: neutral + stride_scale * position, in both phases.
    np.testing.assert_allclose(feet[..., 0], neutral[:, 0] + 3e-3 * tr.position, atol=1e-12)
    np.testing.assert_array_equal(feet[..., 1], np.broadcast_to(neutral[:, 1], swing.shape))
    # Stance on the ground line; swing above it, never above step_height.
    assert np.all(feet[..., 2][~swing] == GROUND)
    assert np.all(feet[..., 2][swing] >= GROUND)
    assert np.max(feet[..., 2]) <= GROUND + DESC.step_height_m + 1e-12
    # Full swings (about the 20 mm stroke) reach the full step height.
    assert np.max(feet[..., 2]) == pytest.approx(GROUND + DESC.step_height_m, abs=5e-4)
    # No jump at a phase change: a swinging foot moves stride_scale * vp * dt = 1.5 mm
    # forward per tick (vp 100 mm/s, dt 5 ms); at lift-off and touch-down the whole step
    # (with the lift) stays within twice that. A foot dropping from its lift to the
    # ground would jump by up to step_height (30 mm).
    change = np.diff(tr.phase.astype(int), axis=0) != 0
    steps = np.linalg.norm(np.diff(feet, axis=0), axis=2)
    per_tick = DESC.stride_scale * 100.0 * 0.005 * 1e-3
    assert change.sum() > 100
    assert np.max(steps[change]) <= 2.0 * per_tick
    # Touch-down at the AEP threshold: the last swing position is at most vp * dt past it,
    # then stance retracts vr * dt (vr <= vp here), so the foot is within one tick of it.
    down = np.argwhere(np.diff(tr.phase.astype(int), axis=0) == -1)
    for k, i in down:
        assert abs(feet[k + 1, i, 0] - neutral[i, 0] - 3e-3 * tr.aep_threshold[k + 1, i]) \
            <= per_tick + 1e-12


def test_zero_vertical_speed_at_lift_off_and_touch_down() -> None:
    # The lift profile's slope at both ends is 0: over the first and last 2 % of a swing
    # the lift stays below 0.5 % of the peak (sin(pi * 0.02) ** 2 = 0.0039).
    for s in (0.0, 0.01, 0.02, 0.98, 0.99, 1.0):
        assert swing_lift_m(s, 1.0) <= 0.004
    assert swing_lift_m(0.5, 0.03) == pytest.approx(0.03)
    h = 1e-6
    assert (swing_lift_m(h, 1.0) - swing_lift_m(0.0, 1.0)) / h == pytest.approx(0.0, abs=1e-4)
    assert (swing_lift_m(1.0, 1.0) - swing_lift_m(1.0 - h, 1.0)) / h == pytest.approx(
        0.0, abs=1e-4)


def test_short_swings_lift_less() -> None:
    # A 4 mm model swing is 12 mm of foot travel: lift at most max_lift_ratio * 12 mm.
    assert swing_peak_m(0.012, 0.03, 0.5) == pytest.approx(0.006)
    assert swing_peak_m(0.2, 0.03, 0.5) == 0.03
    assert swing_peak_m(-0.01, 0.03, 0.5) == 0.0
    foot = FootTrajectory(DESC.leg('L2'), DESC)
    foot.update(False, 6.0, 10.0)
    zs = [foot.update(True, x, 10.0)[2] for x in np.arange(6.5, 10.01, 0.5)]
    assert max(zs) - GROUND <= 0.5 * (10.0 - 6.0) * 3e-3 + 1e-12
    assert max(zs) - GROUND > 0.0


def test_an_aep_jump_in_swing_does_not_jump_the_foot() -> None:
    # Targeting switches to its fixed target when the rostral leg lifts off: the AEP
    # threshold jumps forward (here 6.5 -> 11 mm) in the middle of a swing.
    foot = FootTrajectory(DESC.leg('L3'), DESC)
    foot.update(False, -10.0, 6.5)
    xs = np.arange(-9.5, 11.01, 0.5)
    aeps = np.where(xs < 0.0, 6.5, 11.0)
    z = np.array([foot.update(True, float(x), float(a))[2] for x, a in zip(xs, aeps)])
    dz = np.abs(np.diff(z))
    jump = int(np.argmax(xs >= 0.0)) - 1
    # Recomputing the progress from scratch would move the foot by
    # 30 mm * |sin^2(pi 10/20.5) - sin^2(pi 10/16.5)| = 4.3 mm in that tick; advancing it
    # keeps the step no larger than the steps around it.
    assert dz[jump] <= max(dz[jump - 1], dz[jump + 1]) + 1e-12
    assert np.all(np.diff([advance_swing_progress(0.4, 0.0, 0.5, a) for a in (6.0, 11.0)])
                  <= 0.0)
    assert advance_swing_progress(0.3, 1.0, 1.5, 1.0) == 1.0   # AEP not ahead: done
    assert advance_swing_progress(0.5, 0.0, 2.0, 4.0) == pytest.approx(0.75)


def test_start_in_swing_and_bad_values() -> None:
    foot = FootTrajectory(DESC.leg('R1'), DESC)
    assert foot.foot_m == (0.12, -0.16, GROUND)
    assert foot.update(True, 0.0, 10.0)[2] == GROUND   # lift-off here: progress 0
    assert foot.lift_off_mm == 0.0
    with pytest.raises(ValueError, match='finite'):
        foot.update(True, math.nan, 10.0)


def _command_run(desc, tr: Trajectory, drop: Dict[int, List[str]] = None) -> List:
    c = JointCommander(desc)
    out = []
    for k in range(tr.ticks):
        states = _snapshots(tr, k)
        for leg in (drop or {}).get(k, []):
            states[leg] = None
        out.append(c.update(states, 0.005))
    return c, out


def test_joint_targets_of_a_walk_stay_within_limits_and_speed() -> None:
    slow = description_from_mapping(
        {'leg_defaults': {'joints': {k: {'max_velocity_rad_s': 6.0}
                                     for k in ('coxa', 'femur', 'tibia')}}})
    tr = _run(1.0, 2000)
    c, out = _command_run(slow, tr)
    q = np.array([r.positions_rad for r in out])
    lo = np.array([j.min_rad for g in slow.legs for j in g.joints])
    hi = np.array([j.max_rad for g in slow.legs for j in g.joints])
    assert q.shape == (tr.ticks, 18) and np.all(np.isfinite(q))
    assert np.all((lo <= q) & (q <= hi))
    assert np.max(np.abs(np.diff(q, axis=0))) <= 6.0 * 0.005 + 1e-12
    # The gait at vr/vp 1 needs more than 6 rad/s (about 10 in full swings): limited, counted.
    assert c.velocity_limited_joints > 0
    assert c.velocity_limited_joints == sum(r.velocity_limited for r in out)
    assert c.clamped_targets == 0


def test_a_missing_leg_keeps_its_foot_and_is_reported() -> None:
    tr = _run(0.5, 300)
    c, out = _command_run(DESC, tr, {k: ['R2'] for k in range(100, 200)})
    assert out[150].held_legs == ('R2',)
    assert out[99].held_legs == ()
    np.testing.assert_array_equal(out[150].feet_m[4], out[99].feet_m[4])
    np.testing.assert_array_equal(out[150].positions_rad[12:15], out[99].positions_rad[12:15])
    assert not np.array_equal(out[150].feet_m[0], out[99].feet_m[0])
    assert c.held_leg_updates == 100


def test_an_unreachable_foot_is_clamped_and_counted() -> None:
    far = description_from_mapping({'stride_scale': 12.0})  # 12 x 18 mm back: out of range
    tr = _run(0.5, 400)
    c, out = _command_run(far, tr)
    assert c.clamped_targets > 0
    lo = np.array([j.min_rad for g in far.legs for j in g.joints])
    hi = np.array([j.max_rad for g in far.legs for j in g.joints])
    q = np.array([r.positions_rad for r in out])
    assert np.all((lo <= q) & (q <= hi))


def test_command_order_follows_joint_order() -> None:
    names = list(DESC.joint_names)
    order = names[::-1]
    rev = description_from_mapping({'joint_order': order})
    tr = _run(0.5, 50)
    _, a = _command_run(DESC, tr)
    _, b = _command_run(rev, tr)
    np.testing.assert_array_equal(b[-1].positions_rad, a[-1].positions_rad[::-1])
    with pytest.raises(ValueError, match='period_s'):
        JointCommander(DESC).update({}, 0.0)
    bad = _snapshots(tr, 0)
    bad['L1'] = LegSnapshot('L1', 0, False, math.inf, 0.0, 50.0, 100.0, -10.0, 10.0)
    with pytest.raises(ValueError, match='not finite'):
        JointCommander(DESC).update(bad, 0.005)


@settings(max_examples=25, deadline=None, derandomize=True, database=None)
@given(ratio=st.floats(0.1, 1.0), seed=st.integers(0, 2**31 - 1),
       targeting=st.booleans())
def test_no_jump_at_any_phase_change_from_random_starts(ratio: float, seed: int,
                                                        targeting: bool) -> None:
    params = Params(retraction_ratio=ratio, targeting=targeting)
    tr = simulate(params, steps=800, seed=seed, batch=1).run(0)
    feet = _feet(tr)
    change = np.diff(tr.phase.astype(int), axis=0) != 0
    steps = np.linalg.norm(np.diff(feet, axis=0), axis=2)
    per_tick = DESC.stride_scale * 100.0 * 0.005 * 1e-3   # as in the test above
    assert np.max(steps[change], initial=0.0) <= 2.0 * per_tick
    assert np.all(feet[..., 2][~tr.phase.astype(bool)] == GROUND)
