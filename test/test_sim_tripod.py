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

"""The fixed tripod table: stroke, speeds, duty factor, antiphase tripods.

Expected values follow from the definition (same stroke ``A = aep - pep`` and speeds as
the model: stance ``A / vr``, swing ``A / vp``), worked out for the default stroke of
20 mm and ``vp = 100`` mm/s.
"""

import numpy as np
import pytest

from leg_controller.experiments.tripod import tripod_cycle_s, tripod_duty_factor, tripod_trajectory
from leg_controller.model import metrics, Params
from leg_controller.model.topology import LEGS

pytestmark = pytest.mark.unit


@pytest.mark.parametrize('ratio', [0.3, 0.5, 1.0])
def test_stroke_speeds_and_duty_factor(ratio: float) -> None:
    params = Params(retraction_ratio=ratio)
    vr, vp = 100.0 * ratio, 100.0
    cycle = 20.0 / vr + 20.0 / vp
    assert tripod_cycle_s(params) == pytest.approx(cycle)
    assert tripod_duty_factor(params) == pytest.approx(vp / (vp + vr))
    traj = tripod_trajectory(params, steps=int(round(4 * cycle / params.dt_s)))
    assert not traj.batched
    assert traj.position.min() >= params.pep_mm - 1e-9
    assert traj.position.max() <= params.aep_mm + 1e-9
    step = np.diff(traj.position, axis=0)
    stance = (traj.phase[1:] == 0) & (traj.phase[:-1] == 0)
    swing = (traj.phase[1:] == 1) & (traj.phase[:-1] == 1)
    np.testing.assert_allclose(step[stance], -vr * params.dt_s, rtol=1e-6)
    np.testing.assert_allclose(step[swing], vp * params.dt_s, rtol=1e-6)
    duty = metrics.duty_factors(traj)
    # Whole cycles measured in ticks: within a tick of the definition per cycle.
    np.testing.assert_allclose(duty, vp / (vp + vr), atol=params.dt_s / cycle + 1e-9)
    for periods in metrics.step_periods_s(traj):
        np.testing.assert_allclose(periods, cycle, atol=params.dt_s + 1e-9)
    assert (traj.aep_threshold == params.aep_mm).all()
    assert (traj.pep_threshold == params.pep_mm).all()


@pytest.mark.parametrize('ratio', [0.3, 1.0])
def test_tripods_in_antiphase_and_no_ipsilateral_overlap(ratio: float) -> None:
    params = Params(retraction_ratio=ratio)
    traj = tripod_trajectory(params, steps=2000, phase_offset=0.3)
    group = {leg: 0 if leg in ('L1', 'R2', 'L3') else 1 for leg in LEGS}
    i = {leg: LEGS.index(leg) for leg in LEGS}
    for a in LEGS:
        for b in LEGS:
            same = np.array_equal(traj.phase[:, i[a]], traj.phase[:, i[b]])
            assert same == (group[a] == group[b])
    ph = metrics.circular_stats(metrics.relative_phases(traj, 'L1', 'R1'))
    assert ph.mean == pytest.approx(0.5, abs=0.01)
    overlaps = metrics.overlap_counts(traj, min_ticks=1, pairs=metrics.IPSI_PAIRS)
    assert sum(overlaps.values()) == 0
    # The gait label's tripod needs one tripod in swing in most ticks: duty 0.5 only.
    assert (metrics.gait_label(traj) == 'tripod') == (ratio == 1.0)


def test_phase_offset_shifts_the_table() -> None:
    params = Params(retraction_ratio=0.5)
    cycle_ticks = tripod_cycle_s(params) / params.dt_s            # 120 ticks
    a = tripod_trajectory(params, steps=400)
    b = tripod_trajectory(params, steps=400, phase_offset=0.25)
    shift = int(round(0.25 * cycle_ticks))
    np.testing.assert_allclose(b.position[:-shift], a.position[shift:], atol=1e-9)
    # Offset 0: the first tripod has just touched down at the AEP, the other is half a
    # cycle on (stance of 2/3 of the cycle: in stance, 1/4 of the stroke from the AEP).
    assert a.position[0, LEGS.index('L1')] == pytest.approx(params.aep_mm)
    assert a.phase[0].tolist() == [0, 0, 0, 0, 0, 0]
    assert a.position[0, LEGS.index('R1')] == pytest.approx(params.aep_mm - 20.0 * 0.75)


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match='phase_offset'):
        tripod_trajectory(Params(), steps=10, phase_offset=1.0)
    with pytest.raises(ValueError, match='steps'):
        tripod_trajectory(Params(), steps=-1)
