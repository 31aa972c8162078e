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

"""The fit: parameter recovery from jittered synthetic footfalls, the command's outputs."""

import json
from pathlib import Path

import numpy as np
import pytest

from leg_controller import cli
from leg_controller.analysis import fit, objective
from leg_controller.model import events, gaitstats, ParameterError, Params, simulate

pytestmark = pytest.mark.unit

DATA = Path(__file__).resolve().parents[1] / 'data'

TRUE = Params(protraction_velocity_mm_s=70.0, retraction_ratio=0.7, m1_shift_mm=4.0)
"""Known non-default parameters: slower swings, faster stance than the defaults."""


def jittered_footfalls(params, runs, seconds, seed):
    """Footfalls of ``runs`` random starts, every event moved by -1, 0 or +1 tick (5 ms)."""
    rng = np.random.default_rng(seed)
    batch = simulate([params] * runs, steps=int(seconds / params.dt_s), batch=runs,
                     seed=seed, summary=True)

    def jitter(a):
        return a + rng.integers(-1, 2, a.size)
    return [events.Footfalls(tuple(jitter(a) for a in ff.lift_off),
                             tuple(jitter(a) for a in ff.touch_down), ff.dt_s, ff.label)
            for ff in batch.footfalls()]


def test_parameter_recovery():
    recs = jittered_footfalls(TRUE, runs=4, seconds=20.0, seed=11)
    target = objective.target_from_statistics(gaitstats.gait_statistics(recs, after_s=4.0))
    free = fit.parse_free(['protraction_velocity_mm_s', 'retraction_ratio', 'm1_shift_mm'])
    result = fit.fit(target, Params(), free, settings=fit.FitSettings(12.0, 4.0, 2, 1),
                     generations=12, popsize=5)
    got = dict(zip([f.label for f in free], fit.current_values(result.fitted, free)))
    assert result.fitted_distance < 0.5 * result.default_distance
    # stated tolerances: the two speeds within 8 % (they set swing and stance durations)
    assert got['protraction_velocity_mm_s'] == pytest.approx(70.0, rel=0.08)
    assert got['retraction_ratio'] == pytest.approx(0.7, rel=0.08)
    assert result.identifiable['protraction_velocity_mm_s']
    assert result.identifiable['retraction_ratio']
    # mechanism 1's strength barely changes these statistics: recovered or flagged
    assert abs(got['m1_shift_mm'] - 4.0) <= 2.0 or not result.identifiable['m1_shift_mm']


def test_fit_command_outputs(tmp_path, capsys):
    out = tmp_path / 'fitted.yaml'
    code = cli.main(['fit', '--target', str(DATA / 'aretaon_flat.yaml'), '--free',
                     'protraction_velocity_mm_s,m3_contra_strength[2]', '--speed-from-target',
                     '--generations', '1', '--popsize', '2', '--starts', '1', '--duration',
                     '8', '--settle', '2', '--quiet', '--out', str(out)])
    assert code == 0
    fitted = Params.from_yaml(out)
    # speed from the target: vr = 40.7 mm/s whatever the swing speed
    assert fitted.retraction_ratio * fitted.protraction_velocity_mm_s == pytest.approx(40.7)
    report = json.loads(out.with_suffix('.json').read_text(encoding='utf-8'))
    assert report['free'] == ['protraction_velocity_mm_s', 'm3_contra_strength[2]']
    assert report['distance']['fitted'] <= report['distance']['default']
    assert set(report['statistics']['ipsi_phase']) == {'target', 'target_sd', 'default',
                                                       'fitted'}
    assert set(report['uncertainty']['m3_contra_strength[2]']) == {
        'population_sd', 'distance_rise_10pct', 'identifiable', 'at_bound'}
    assert out.with_suffix('.png').stat().st_size > 10_000
    # the leg nodes read the same file (their own section merged on /**)
    assert Params.from_yaml(out, node='leg_L1') == fitted


def test_starts_at_spread_speeds():
    f = fit.speed_factors(3, 0.1)
    assert f[1] == 1.0 and f[0] == pytest.approx(2.0 - f[2]) and f[0] < 1.0 < f[2]
    p = Params(retraction_ratio=0.5)
    settings = fit.FitSettings(6.0, 1.0, 2, 3, speed_factors=(1.0, 1.5))
    pooled = fit.evaluate([p], settings)[0]
    # the same two runs, one at vr/vp 0.5 and one at 0.75, simulated one by one
    unit = np.random.default_rng(3).uniform(0.0, 1.0, (2, 6))
    recs = []
    for s, ratio in enumerate((0.5, 0.75)):
        q = p.replace(retraction_ratio=ratio)
        one = simulate([q], steps=1200, initial_positions=(q.pep_mm + unit[s] * q.amplitude_mm)
                       [None, :], summary=True)
        recs.append(one.run(0))
    assert pooled.to_dict() == gaitstats.gait_statistics(recs, after_s=1.0).to_dict()
    with pytest.raises(ParameterError, match='too large'):
        fit.speed_factors(8, 0.9)


def test_budget_stops_and_progress_reports_the_best_so_far():
    target = objective.read_target_yaml(DATA / 'aretaon_flat.yaml')
    seen = []
    result = fit.fit(target, Params(), fit.parse_free(['protraction_velocity_mm_s']),
                     settings=fit.FitSettings(4.0, 1.0, 1, 0), generations=50, popsize=3,
                     budget_s=0.0, progress=lambda g, best, s: seen.append((g, best)))
    # a zero budget ends the fit after its first generation
    assert result.generations == 1 and [g for g, _ in seen] == [1]
    assert seen[0][1] <= result.default_distance


def test_fix_and_ignore_errors(capsys):
    base = ['fit', '--target', str(DATA / 'aretaon_flat.yaml'), '--out', 'x.yaml']
    assert cli.main(base + ['--fix', 'm1_shift_mm']) == 2
    assert 'must be NAME=VALUE' in capsys.readouterr().err
    assert cli.main(base + ['--ignore', 'stride']) == 2
    assert '--ignore stride: not in the target' in capsys.readouterr().err
    assert cli.main(base + ['--free', 'm1_shift_mm', '--fix', 'm1_shift_mm=0']) == 2
    assert 'leaves no free parameter' in capsys.readouterr().err


@pytest.mark.parametrize('free, message', [
    (['speed'], 'not fittable'),
    (['m3_contra_strength'], 'name one element'),
    (['m1_shift_mm[0]'], 'is not a list'),
    (['m1_shift_mm', 'm1_shift_mm'], 'named twice'),
])
def test_bad_free_parameters(free, message):
    with pytest.raises(ParameterError, match=message):
        fit.parse_free(free)
