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

"""``hexapod experiment ablation`` on a tiny configuration, checked against the core.

One speed, every condition, one start of 1.5 s: the table must list every condition, and
its numbers must be what the body metrics give for the same run walked again here through
the core functions (MuJoCo is deterministic, so a re-run is the same walk).
"""

import csv
import json
import math

import numpy as np
import pytest

from leg_controller.analysis.body_metrics import body_metrics, BodySeries
from leg_controller.cli import main
from leg_controller.experiments import ablation
from leg_controller.kinematics.description import default_description
from leg_controller.model import metrics, Params

pytestmark = pytest.mark.unit

TINY = ['--speeds', '0.5', '--starts', '1', '--duration', '1.5', '--after', '0.5',
        '--seed', '7', '--quiet']


@pytest.fixture(scope='module')
def tiny(tmp_path_factory):
    """Run the CLI once; return (output dir, stdout text, exit code)."""
    import contextlib
    import io
    out = tmp_path_factory.mktemp('ablation')
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        code = main(['experiment', 'ablation', *TINY, '-o', str(out)])
    return out, buffer.getvalue(), code


def test_table_has_every_condition(tiny) -> None:
    out, text, code = tiny
    assert code == 0
    with open(out / 'ablation.csv', newline='', encoding='utf-8') as handle:
        rows = list(csv.DictReader(handle))
    assert [r['condition'] for r in rows] == list(ablation.CONDITION_NAMES)
    assert {r['vr_vp'] for r in rows} == {'0.5'}
    for key in ('speed_mm_s', 'commanded_speed_mm_s', 'slip_mean_mm_s', 'falls',
                'min_margin_mm', 'unstable_fraction', 'ipsi_overlaps'):
        assert key in rows[0]
    lines = text.splitlines()
    for name in ablation.CONDITION_NAMES:
        assert any(line.startswith(name + ' ') for line in lines), name
    md = (out / 'ablation.md').read_text(encoding='utf-8').splitlines()
    assert len(md) == 2 + len(ablation.CONDITION_NAMES)
    assert [line.split('|')[2].strip() for line in md[2:]] == list(ablation.CONDITION_NAMES)
    png = out / 'ablation.png'
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_numbers_are_the_body_metrics_of_the_same_walk(tiny) -> None:
    out, _text, _code = tiny
    with open(out / 'ablation.json', encoding='utf-8') as handle:
        result = json.load(handle)
    assert result['settings']['starts'] == 1 and result['settings']['seed'] == 7
    runs = {r['condition']: r for r in result['runs']}
    summary = {r['condition']: r for r in result['summary']}
    desc = default_description()
    base = Params()
    positions, offsets = ablation.random_starts(base, 1, 7)
    for name in ('all', 'no_m3', 'tripod'):
        cond = ablation.condition(name)
        params = ablation.condition_params(base, cond, 0.5)
        traj = ablation.gait(cond, params, 300, positions[0], float(offsets[0]))
        record = ablation.walk(desc, traj, params, 0.5)
        m = body_metrics(BodySeries.from_record(record), 3.0 * 50.0, after_s=0.5)
        run = runs[name]
        for key in ('speed_mm_s', 'slip_mean_mm_s', 'unstable_fraction', 'height_std_mm',
                    'yaw_drift_deg'):
            assert run[key] == pytest.approx(getattr(m, key), rel=1e-9, abs=1e-12), key
        assert run['commanded_speed_mm_s'] == 150.0
        assert run['fell'] == m.fell
        ipsi = metrics.overlap_counts(traj, 3, 0.5, metrics.IPSI_PAIRS)
        assert run['ipsi_overlaps'] == sum(ipsi.values())
        # One start: the summary row is that run (falls counts the runs that fell).
        row = summary[name]
        assert row['speed_mm_s'] == pytest.approx(m.speed_mm_s, rel=1e-12)
        assert row['falls'] == int(m.fell)
        if math.isfinite(m.min_margin_mm):
            assert row['min_margin_mm'] == pytest.approx(m.min_margin_mm, rel=1e-12)
        else:
            assert row['min_margin_mm'] is None        # -inf is written as null
    # The tripod never overlaps ipsilateral swings; the model's starts are its own.
    assert runs['tripod']['ipsi_overlaps'] == 0


def test_conditions_switch_off_what_they_say() -> None:
    base = Params()
    changed = {}
    for cond in ablation.CONDITIONS:
        p = ablation.condition_params(base, cond, 0.3)
        assert p.retraction_ratio == 0.3
        changed[cond.name] = {k for k, v in p.to_dict().items()
                              if v != base.to_dict()[k] and k != 'retraction_ratio'}
    assert changed['all'] == set() and changed['tripod'] == set()
    assert changed['no_m1'] == {'m1_shift_mm'}          # m1_contra_shift_mm is 0 already
    assert ablation.condition_params(base.replace(m1_contra_shift_mm=2.0),
                                     ablation.condition('no_m1'), 0.3).m1_contra_shift_mm == 0
    assert changed['no_m2'] == {'m2_shift_mm'}
    assert changed['no_m3'] == {'m3_ipsi_gain'}
    assert changed['no_m4'] == {'m3_contra_strength'}
    assert changed['no_targeting'] == {'targeting'}
    assert ablation.condition('tripod').tripod


def test_summary_aggregates_over_starts() -> None:
    def run(start, speed_ratio, fell, margin, yaw):
        row = {key: 1.0 for key in ablation.RUN_KEYS}
        row.update(condition='all', vr_vp=0.5, start=start, speed_ratio=speed_ratio,
                   fell=fell, min_margin_mm=margin, yaw_drift_deg=yaw,
                   slip_mean_mm_s=math.nan if start == 2 else 4.0)
        return row
    rows = ablation.summarise([run(0, 0.9, False, 10.0, -2.0), run(1, 1.0, True, -5.0, 1.0),
                               run(2, 0.8, True, 3.0, 3.0)])
    assert len(rows) == 1
    row = rows[0]
    assert row['starts'] == 3 and row['falls'] == 2
    assert row['min_margin_mm'] == -5.0
    assert row['speed_ratio'] == pytest.approx(0.9)
    assert row['speed_ratio_std'] == pytest.approx(np.std([0.9, 1.0, 0.8]))
    assert row['abs_yaw_drift_deg'] == pytest.approx(2.0)
    assert row['slip_mean_mm_s'] == pytest.approx(4.0)         # NaN left out
    assert 'all' in ablation.format_table(rows)


def test_random_starts_are_seeded_and_within_the_stroke() -> None:
    base = Params()
    a = ablation.random_starts(base, 4, 1)
    b = ablation.random_starts(base, 4, 1)
    c = ablation.random_starts(base, 4, 2)
    np.testing.assert_array_equal(a[0], b[0])
    assert not np.array_equal(a[0], c[0])
    assert a[0].min() >= base.pep_mm and a[0].max() <= base.aep_mm
    assert ((a[1] >= 0.0) & (a[1] < 1.0)).all()


def test_bad_options_are_reported(tmp_path, capsys) -> None:
    code = main(['experiment', 'ablation', '--conditions', 'all,no_m9', '--quiet',
                 '-o', str(tmp_path)])
    assert code == 2
    err = capsys.readouterr().err
    assert "unknown condition 'no_m9'" in err and 'no_targeting' in err
    assert main(['experiment', 'ablation', '--after', '5', '--duration', '2', '--quiet',
                 '-o', str(tmp_path)]) == 2
    assert 'after_s' in capsys.readouterr().err
    assert not (tmp_path / 'ablation.csv').exists()


def test_planned_unstable_fraction() -> None:
    desc = default_description()
    # The tripod table at duty 0.5 always stands on one tripod around the body origin
    # (its feet stay within 30 mm of x = +-0.12, 0 at y = +-0.16): never unstable as planned.
    from leg_controller.experiments.tripod import tripod_trajectory
    params = Params(retraction_ratio=1.0)
    traj = tripod_trajectory(params, steps=400)
    assert ablation.planned_unstable_fraction(traj, desc, 0.0) == 0.0
    # Lift the first tripod's L1 in the first 100 ticks too: two feet only, unstable there.
    phase = traj.phase.copy()
    phase[:100, 0] = 1
    lifted = traj.__class__(traj.position, phase, traj.pep_threshold, traj.aep_threshold,
                            traj.dt)
    two_feet = np.count_nonzero(np.sum(phase[:100] == 0, axis=1) <= 2)
    assert two_feet > 0
    fraction = ablation.planned_unstable_fraction(lifted, desc, 0.0)
    assert fraction == pytest.approx(two_feet / traj.ticks)
    assert ablation.planned_unstable_fraction(lifted, desc, 100 * traj.dt) == 0.0
