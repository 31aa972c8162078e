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

"""Gait metrics on ideal sawtooth gaits whose numbers are known by construction.

Expected values come from the construction in ``leg_controller.analysis.synthetic``:
period ``P dt``, swing ``S dt``, duty ``(P - S) / P``, phase ``((o_B - o_A) mod P) / P``.
"""

import json
import math

import numpy as np
import pytest

from leg_controller.analysis import synthetic
from leg_controller.model import metrics
from leg_controller.model.topology import LEGS

pytestmark = pytest.mark.unit

DT = 0.005


def tripod(ticks: int = 400):
    # P = 40, S = 20: duty 1/2, groups half a period apart.
    return synthetic.ideal_gait(40, 20, synthetic.scaled_offsets(synthetic.TRIPOD_OFFSETS, 20),
                                ticks, DT)


def tetrapod(ticks: int = 600):
    # P = 60, S = 20: duty 2/3, three slots of 20 ticks with two legs each.
    return synthetic.ideal_gait(60, 20,
                                synthetic.scaled_offsets(synthetic.TETRAPOD_OFFSETS, 20),
                                ticks, DT)


def wave(ticks: int = 1200):
    # P = 120, S = 20: duty 5/6, six slots of 20 ticks with one leg each.
    return synthetic.ideal_gait(120, 20, synthetic.scaled_offsets(synthetic.WAVE_OFFSETS, 20),
                                ticks, DT)


def test_onsets_and_touchdowns_are_the_transitions():
    traj = tripod(200)
    on = metrics.swing_onsets(traj)
    td = metrics.touch_downs(traj)
    # L1 has offset 0: swings on ticks [0, 20), [40, 60), ...; tick 0 has no predecessor.
    assert on[LEGS.index('L1')].tolist() == [40, 80, 120, 160]
    assert td[LEGS.index('L1')].tolist() == [20, 60, 100, 140, 180]
    # R1 has offset 20: swings on [20, 40), [60, 80), ...
    assert on[LEGS.index('R1')].tolist() == [20, 60, 100, 140, 180]
    assert metrics.swing_onsets(traj, after_s=100 * DT)[0].tolist() == [120, 160]


@pytest.mark.parametrize('make, period, swing', [(tripod, 40, 20), (tetrapod, 60, 20),
                                                 (wave, 120, 20)])
def test_period_swing_stance_duty_match_construction(make, period, swing):
    traj = make()
    for j in range(6):
        assert np.allclose(metrics.step_periods_s(traj)[j], period * DT)
        assert np.allclose(metrics.swing_durations_s(traj)[j], swing * DT)
        assert np.allclose(metrics.stance_durations_s(traj)[j], (period - swing) * DT)
    assert np.allclose(metrics.duty_factors(traj), (period - swing) / period)


def test_phases_match_offsets():
    traj = wave()
    phases = metrics.pair_phases(traj)
    # Wave offsets (in sixths): L3 0, L2 1, L1 2, R3 3, R2 4, R1 5.
    assert np.allclose(phases['L2/L3'], 1 / 6)
    assert np.allclose(phases['L1/L2'], 1 / 6)
    assert np.allclose(phases['R2/R3'], 1 / 6)
    assert np.allclose(phases['R1/L1'], 3 / 6)
    assert np.allclose(phases['R3/L3'], 3 / 6)
    t = tetrapod()
    # Tetrapod offsets (in thirds): L3 0, L2 1, L1 2; R1 0, R3 1, R2 2.
    assert np.allclose(metrics.relative_phases(t, 'L3', 'L2'), 1 / 3)
    assert np.allclose(metrics.relative_phases(t, 'L1', 'R1'), 1 / 3)
    assert np.allclose(metrics.relative_phases(t, 'R1', 'L1'), 2 / 3)


def test_circular_stats():
    s = metrics.circular_stats([0.95, 0.05])
    assert s.mean == pytest.approx(0.0, abs=1e-12) or s.mean == pytest.approx(1.0)
    # Two unit vectors +-18 degrees apart: R = cos(18 deg).
    assert s.spread == pytest.approx(1 - math.cos(math.radians(18)))
    assert s.angular_std == pytest.approx(
        math.sqrt(-2 * math.log(math.cos(math.radians(18)))) / (2 * math.pi))
    assert metrics.circular_stats([0.25, 0.25, 0.25]).mean == pytest.approx(0.25)
    assert metrics.circular_stats([0.0, 0.5]).spread == pytest.approx(1.0)
    assert metrics.circular_stats([]).n == 0


def test_gait_labels_of_ideal_patterns():
    assert metrics.gait_label(tripod()) == 'tripod'
    assert metrics.gait_label(tetrapod()) == 'tetrapod'
    assert metrics.gait_label(wave()) == 'wave'
    # All six legs in phase: 6 or 0 legs swing, none of the rules holds.
    inphase = synthetic.ideal_gait(40, 20, {leg: 0 for leg in LEGS}, 400, DT)
    assert metrics.gait_label(inphase) == 'irregular'
    # Left and right waves in step (L3 with R3, ...): two legs swing at a time, but on
    # average one (duty 5/6) and never two ipsilateral neighbours: still a wave gait.
    paired = synthetic.ideal_gait(120, 20, {'L3': 0, 'R3': 0, 'L2': 40, 'R2': 40, 'L1': 80,
                                            'R1': 80}, 1200, DT)
    assert set(metrics.legs_in_swing(paired).tolist()) == {0, 2}
    assert metrics.gait_label(paired) == 'wave'
    # The same duty with L2 swinging right after L3 overlapping it by 10 ticks per cycle
    # (10 / 120 > 5 % of ticks): irregular.
    overlapping = synthetic.ideal_gait(120, 20, {'L3': 0, 'R3': 60, 'L2': 10, 'R2': 80,
                                                 'L1': 40, 'R1': 100}, 1200, DT)
    assert metrics.gait_label(overlapping) == 'irregular'
    # Standing still is not a gait.
    standing = synthetic.from_swings({}, 200, DT)
    assert metrics.gait_label(standing) == 'irregular'


def test_gait_windows_follow_a_change_of_gait():
    a = tripod(400)
    b = wave(400)
    joined = synthetic._make(np.concatenate([a.position, b.position]),
                             np.concatenate([a.phase, b.phase]), DT, 10.0, -10.0)
    win = metrics.gait_windows(joined, window_s=1.0)
    assert [w[2] for w in win] == ['tripod', 'tripod', 'wave', 'wave']
    assert win[0][:2] == (0.0, 1.0)
    assert win[-1][1] == pytest.approx(4.0)


def test_overlap_episodes_min_ticks_and_after():
    # L1 swings [10, 20) and L2 [17, 26): both swing on ticks 17, 18, 19 (3 ticks).
    traj = synthetic.from_swings({'L1': [(10, 20), (60, 70)], 'L2': [(17, 26), (62, 64)]},
                                 100, DT)
    assert metrics.overlap_episodes(traj, 'L1', 'L2') == [(17, 3)]
    assert metrics.overlap_episodes(traj, 'L1', 'L2', min_ticks=2) == [(17, 3), (62, 2)]
    assert metrics.overlap_episodes(traj, 'L1', 'L2', min_ticks=4) == []
    # after_s = 18 ticks cuts the first episode to 2 ticks.
    assert metrics.overlap_episodes(traj, 'L1', 'L2', min_ticks=2, after_s=18 * DT) == [
        (18, 2), (62, 2)]
    counts = metrics.overlap_counts(traj)
    assert counts['L2-L1'] == 1 and counts['L1-R1'] == 0


def test_overlap_counts_of_ideal_patterns_and_batch_agrees():
    assert sum(metrics.overlap_counts(tripod()).values()) == 0
    assert sum(metrics.overlap_counts(wave()).values()) == 0
    inphase = synthetic.ideal_gait(40, 20, {leg: 0 for leg in LEGS}, 400, DT)
    # Ten cycles of 40 ticks, every pair swings together in each.
    assert set(metrics.overlap_counts(inphase).values()) == {10}
    batch = synthetic._make(np.stack([tripod().position, inphase.position]),
                            np.stack([tripod().phase, inphase.phase]), DT, 10.0, -10.0)
    assert metrics.overlap_counts_batch(batch, 'L1', 'R1').tolist() == [0, 10]
    assert metrics.overlap_counts_batch(batch, 'L1', 'R2').tolist() == [10, 10]


def test_legs_in_swing():
    assert set(metrics.legs_in_swing(tripod()).tolist()) == {3}
    assert set(metrics.legs_in_swing(tetrapod()).tolist()) == {2}
    assert set(metrics.legs_in_swing(wave()).tolist()) == {1}


def _lag_trajectory(lag_of_period):
    # Caudal leg L3 with periods 40, 60, 80, 100 (and R3 the same); the rostral leg L2
    # starts its swing lag_of_period(P) ticks after each L3 onset. Swings last 5 ticks.
    periods = [40, 60, 80, 100, 40, 60]
    on3 = synthetic.onsets_from_periods(10, periods)
    on2 = [o + lag_of_period(p) for o, p in zip(on3[:-1], periods)]
    swings = {'L3': [(o, o + 5) for o in on3], 'L2': [(o, o + 5) for o in on2]}
    return synthetic.from_swings(swings, on3[-1] + 20, DT)


def test_lag_fit_constant_lag_and_constant_phase():
    fit, per_pair = metrics.ipsilateral_lag(_lag_trajectory(lambda p: 12))
    assert fit.slope == pytest.approx(0.0, abs=1e-9)
    assert fit.intercept_s == pytest.approx(12 * DT)
    assert per_pair['L2/L3'].lag_s.size == 6
    fit, _ = metrics.ipsilateral_lag(_lag_trajectory(lambda p: p // 4))
    assert fit.slope == pytest.approx(0.25)
    assert fit.intercept_s == pytest.approx(0.0, abs=1e-9)
    assert math.isnan(metrics.fit_lag([0.1], [0.5]).slope)


def test_gait_metrics_bundle_and_json():
    traj = tetrapod()
    gm = metrics.compute_gait_metrics(traj, after_s=0.5)
    assert gm.gait_label == 'tetrapod'
    assert gm.period_mean_s['L1'] == pytest.approx(60 * DT)
    assert gm.duty_factor['R3'] == pytest.approx(2 / 3)
    assert gm.phase_mean['L2/L3'] == pytest.approx(1 / 3)
    assert gm.phase_spread['L2/L3'] == pytest.approx(0.0, abs=1e-12)
    assert gm.ipsi_overlaps == 0 and gm.contra_overlaps == 0
    assert gm.legs_in_swing_fraction[2] == pytest.approx(1.0)
    assert gm.stability is None
    d = json.loads(json.dumps(gm.to_dict(), allow_nan=False))
    assert d['period_mean_s']['L1'] == pytest.approx(0.3)
    assert d['swing_onsets']['L3'][0] >= 100  # after 0.5 s = 100 ticks
    # NaN (no lag fit: every period is the same) becomes null, not an invalid token.
    assert d['lag_slope'] is None


def test_map_runs_and_unbatched_guard():
    batch = synthetic._make(np.stack([tripod().position, wave(400).position]),
                            np.stack([tripod().phase, wave(400).phase]), DT, 10.0, -10.0)
    assert metrics.map_runs(metrics.gait_label, batch) == ['tripod', 'wave']
    with pytest.raises(ValueError, match='unbatched'):
        metrics.swing_onsets(batch)
    with pytest.raises(ValueError, match='min_ticks'):
        metrics.overlap_episodes(tripod(), 'L1', 'L2', min_ticks=0)
    with pytest.raises(ValueError, match='after_s'):
        metrics.swing_onsets(tripod(), after_s=-1.0)
