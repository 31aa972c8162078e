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

"""Sweep specs, the grid run, its CSV and its plot."""

import csv

import numpy as np
import pytest

from leg_controller.analysis import sweep
from leg_controller.model import metrics, Params, simulate
from leg_controller.model import stability

pytestmark = pytest.mark.unit


def test_parse_vary():
    v = sweep.parse_vary('retraction_ratio=0.2:1.0:5')
    assert v.name == 'retraction_ratio' and v.index is None
    assert v.values == pytest.approx((0.2, 0.4, 0.6, 0.8, 1.0))
    v = sweep.parse_vary('m3_contra_strength[2]=0:1:3')
    assert v.label == 'm3_contra_strength[2]' and v.values == (0.0, 0.5, 1.0)
    p = v.apply(Params(), 0.5)
    assert p.m3_contra_strength == (1.0, 0.5, 0.5)


@pytest.mark.parametrize('spec, message', [
    ('walking_speed=0:1:3', 'unknown numeric parameter .walking_speed.*retraction_ratio'),
    ('targeting=0:1:2', 'unknown numeric parameter'),
    ('retraction_ratio=0.2:1.0', 'start:stop:count'),
    ('retraction_ratio=a:1:3', 'must be numbers'),
    ('retraction_ratio=0.2:1:0', 'count >= 1'),
    ('retraction_ratio', 'name=start:stop:count'),
    ('m3_contra_strength=0:1:3', r'm3_contra_strength\[i\]'),
    ('m3_contra_strength[3]=0:1:3', r'i in 0..2'),
    ('com_x_mm[0]=0:1:3', 'single number'),
])
def test_parse_vary_errors(spec, message):
    with pytest.raises(sweep.SweepError, match=message):
        sweep.parse_vary(spec)


def test_bad_grid_point_fails_before_running():
    # pep_mm = 12 is not below aep_mm = 10: Params rejects it before any simulation.
    with pytest.raises(ValueError, match='pep_mm'):
        sweep.run_sweep(Params(), [sweep.parse_vary('pep_mm=-10:12:2')], starts=2, steps=10,
                        after_s=0.0)
    with pytest.raises(sweep.SweepError, match='transient'):
        sweep.run_sweep(Params(), [sweep.parse_vary('com_x_mm=-20:-10:2')], starts=2,
                        steps=10, after_s=5.0)


def test_sweep_rows_match_direct_metrics(tmp_path):
    varies = [sweep.parse_vary('com_x_mm=-30:-10:3')]
    seen = []
    rows = sweep.run_sweep(Params(), varies, starts=3, steps=600, seed=4, after_s=1.0,
                           progress=lambda i, n, note: seen.append((i, n)))
    assert seen[0] == (0, 3) and seen[-1] == (3, 3)
    assert [r['com_x_mm'] for r in rows] == [-30.0, -20.0, -10.0]
    # Recompute one grid point by hand from the same batch.
    p = Params().replace(com_x_mm=-20.0)
    traj = simulate(p, steps=600, batch=3, seed=4)
    margin = stability.stability_margin_mm(traj.position[:, 200:], traj.phase[:, 200:],
                                           stability.StabilityGeometry.from_params(p))
    assert rows[1]['stable_fraction'] == pytest.approx(float(np.mean(margin > 0)))
    assert rows[1]['min_margin_mm'] == pytest.approx(float(margin.min()))
    contra = [sum(metrics.overlap_counts(traj.run(i), after_s=1.0,
                                         pairs=metrics.CONTRA_PAIRS).values())
              for i in range(3)]
    assert rows[1]['contra_overlaps'] == pytest.approx(np.mean(contra))
    # Moving the centre of mass changes only the stability columns: same walking.
    assert rows[0]['period_s'] == rows[2]['period_s']
    csv_path = sweep.write_csv(rows, tmp_path / 'out' / 'sweep.csv')
    with open(csv_path, newline='', encoding='utf-8') as handle:
        read = list(csv.DictReader(handle))
    assert float(read[1]['stable_fraction']) == rows[1]['stable_fraction']
    assert list(read[0]) == ['com_x_mm'] + list(sweep.SWEEP_METRICS)
    png = sweep.plot_sweep(rows, varies, 'stable_fraction', tmp_path / 'line.png')
    assert png.is_file()
    with pytest.raises(sweep.SweepError, match='allowed: stable_fraction'):
        sweep.check_metric('speed')
