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

"""Support polygon and static margin on configurations computed by hand.

Geometry (MODEL.md defaults): segment origins 0, -20, -40 mm; feet 20 mm either side;
centre of mass at (-20, 0). With every leg at x = 0 the feet are at (0, +-20), (-20, +-20),
(-40, +-20) (left +y).
"""

import math

import numpy as np
import pytest

from leg_controller.analysis import synthetic
from leg_controller.model import stability
from leg_controller.model.topology import LEGS

pytestmark = pytest.mark.unit

G = stability.StabilityGeometry()
ZERO = np.zeros(6)


def phase_of(stance_legs):
    return np.array([0 if leg in stance_legs else 1 for leg in LEGS], dtype=np.uint8)


def margin(stance_legs, pos=ZERO, geometry=G):
    return float(stability.stability_margin_mm(pos, phase_of(stance_legs), geometry))


def test_feet_in_body_frame_left_is_plus_y():
    feet = stability.foot_positions_mm(np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]), G)
    assert feet[LEGS.index('L1')].tolist() == [1.0, 20.0]
    assert feet[LEGS.index('L3')].tolist() == [-37.0, 20.0]
    assert feet[LEGS.index('R2')].tolist() == [-15.0, -20.0]


def test_all_six_rectangle():
    # Rectangle x in [-40, 0], y in [-20, 20]; CoM at its centre: 20 mm to every side.
    assert margin(LEGS) == pytest.approx(20.0)


def test_tripod_triangle():
    # L1 (0, 20), R2 (-20, -20), L3 (-40, 20). Edge L1-R2 is 2x - y + 20 = 0, so the CoM
    # (-20, 0) is |-40 + 20| / sqrt(5) from it; the edge L1-L3 (y = 20) is 20 away.
    assert margin(('L1', 'R2', 'L3')) == pytest.approx(20 / math.sqrt(5))
    assert margin(('R1', 'L2', 'R3')) == pytest.approx(20 / math.sqrt(5))


def test_outside_triangle_is_negative_distance():
    # L1 (0, 20), R1 (0, -20), L2 (-20, 20): nearest edge R1-L2 (2x + y + 20 = 0), the
    # perpendicular foot lies inside the segment (t = 0.6): distance 20 / sqrt(5).
    assert margin(('L1', 'R1', 'L2')) == pytest.approx(-20 / math.sqrt(5))


def test_fewer_than_three_or_collinear_feet():
    assert margin(('L1', 'R1')) == pytest.approx(-20.0)        # segment x = 0
    assert margin(('L1',)) == pytest.approx(-math.hypot(20, 20))
    assert margin(('L1', 'L2', 'L3')) == pytest.approx(-20.0)  # collinear at y = 20
    assert margin(()) == -math.inf
    # CoM exactly on the segment L2-R2: margin 0, not statically stable.
    assert margin(('L2', 'R2')) == pytest.approx(0.0)


def test_shifting_feet_moves_the_margin():
    # Four legs L1 R1 L3 R3 at x = 0: rectangle x in [-40, 0] as before: margin 20.
    assert margin(('L1', 'R1', 'L3', 'R3')) == pytest.approx(20.0)
    # Move every foot 15 mm forward: the rear edge is at x = -25, 5 mm behind the CoM.
    assert margin(('L1', 'R1', 'L3', 'R3'), pos=np.full(6, 15.0)) == pytest.approx(5.0)
    # 25 mm forward: the CoM is 5 mm behind the polygon.
    assert margin(('L1', 'R1', 'L3', 'R3'), pos=np.full(6, 25.0)) == pytest.approx(-5.0)


def test_vectorised_over_ticks_and_batch_matches_single_ticks():
    rng = np.random.default_rng(7)
    pos = rng.uniform(-15.0, 15.0, size=(3, 50, 6))
    phase = (rng.uniform(size=(3, 50, 6)) < 0.4).astype(np.uint8)
    batch = stability.stability_margin_mm(pos, phase, G)
    assert batch.shape == (3, 50)
    for n in range(3):
        for t in range(0, 50, 7):
            single = stability.stability_margin_mm(pos[n, t], phase[n, t], G)
            assert float(single) == batch[n, t]


def test_margin_agrees_with_hull_drawing():
    # Independent check: for random stance sets with a solid hull, the CoM is inside the
    # monotone-chain hull exactly when the margin is positive, and the margin equals the
    # smallest distance to a hull edge line.
    rng = np.random.default_rng(3)
    com = np.array([G.com_x_mm, 0.0])
    for _ in range(200):
        pos = rng.uniform(-20.0, 20.0, size=6)
        stance = rng.uniform(size=6) < 0.6
        if stance.sum() < 3:
            continue
        feet = stability.foot_positions_mm(pos, G)
        hull = stability.support_polygon_mm(feet, stance)
        if len(hull) < 3:
            continue
        dists = []
        for a, b in zip(hull, np.roll(hull, -1, axis=0)):
            e = b - a
            dists.append((e[0] * (com[1] - a[1]) - e[1] * (com[0] - a[0])) / np.hypot(*e))
        m = float(stability.stability_margin_mm(pos, (~stance).astype(np.uint8), G))
        if min(dists) > 1e-9:
            assert m == pytest.approx(min(dists))
        else:
            assert m <= 1e-9


def test_summary_of_a_tripod_run_and_params_geometry():
    traj = synthetic.ideal_gait(40, 20, synthetic.scaled_offsets(synthetic.TRIPOD_OFFSETS, 20),
                                200, 0.005)
    s = stability.stability_summary(traj, G)
    assert 0.0 < s.stable_fraction <= 1.0
    assert s.min_margin_mm <= s.mean_margin_mm
    assert s.ticks == 200
    narrow = stability.StabilityGeometry(foot_lateral_mm=(5.0, 5.0, 5.0))
    assert stability.stability_summary(traj, narrow).mean_margin_mm < s.mean_margin_mm
    with pytest.raises(ValueError, match='foot_lateral_mm'):
        stability.StabilityGeometry(foot_lateral_mm=(1.0, -1.0, 1.0))
    with pytest.raises(ValueError, match='segment_origin_mm'):
        stability.StabilityGeometry(segment_origin_mm=(0.0, 1.0))
