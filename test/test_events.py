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

"""One event engine: every source of the same walk gives the same step measures, exactly.

The walk is one run of ``simulate()``. Its period, swing, stance, duty factor, phases (mean,
angular SD, count per adjacent pair) and ipsilateral lag slope are computed through every
way the package reads a walk: the trajectory (``GaitMetrics``), its footfalls
(``gait_statistics``), the footfall CSV written from them and read back, a bag written from
the trajectory (read by ``analysis.summary.load_bag`` as ``hexapod analyze`` does, by
``hexapod analyze --json`` itself and by ``hexapod stats``' loader), and the simulator's
summary mode (``FootfallBatch``). All must equal the engine applied to the footfalls, bit
for bit.
"""

import json
import math

import numpy as np
import pytest

from leg_controller import cli
from leg_controller.analysis import summary
from leg_controller.analysis.footfalls import read_footfall_csv, write_footfall_csv
from leg_controller.model import events, gaitstats, metrics, Params, simulate
from leg_controller.model.topology import LEGS

pytestmark = pytest.mark.unit

AFTER_S = 1.0
PARAMS = Params(retraction_ratio=0.4)


def engine_measures(ff, after_s):
    """Return the measures computed by the engine directly on one recording's events."""
    def mean(x):
        return float(np.mean(x)) if x.size else float('nan')
    periods = events.periods_s(ff, after_s)
    swings = events.swing_durations_s(ff, after_s)
    stances = events.stance_durations_s(ff, after_s)
    duty = events.duty_factors(ff, after_s)
    phases = {k: events.circular_stats(v) for k, v in events.pair_phases(ff, after_s).items()}
    lags = events.ipsilateral_lags(ff, after_s)
    lag = events.fit_lag(np.concatenate([a for a, _ in lags.values()]),
                         np.concatenate([p for _, p in lags.values()]))
    return {
        'period': {leg: mean(periods[j]) for j, leg in enumerate(LEGS)},
        'swing': {leg: mean(swings[j]) for j, leg in enumerate(LEGS)},
        'stance': {leg: mean(stances[j]) for j, leg in enumerate(LEGS)},
        'duty': {leg: float(duty[j]) for j, leg in enumerate(LEGS)},
        'phase_mean': {k: s.mean for k, s in phases.items()},
        'phase_sd': {k: s.angular_std for k, s in phases.items()},
        'phase_n': {k: s.n for k, s in phases.items()},
        'lag_slope': lag.slope,
    }


def from_metrics(gm):
    """Return the measures of a GaitMetrics (or its JSON dict)."""
    d = gm if isinstance(gm, dict) else gm.to_dict()
    return {'period': d['period_mean_s'], 'swing': d['swing_mean_s'],
            'stance': d['stance_mean_s'], 'duty': d['duty_factor'],
            'phase_mean': d['phase_mean'], 'phase_sd': d['phase_angular_std'],
            'phase_n': d['phase_n'], 'lag_slope': d['lag_slope']}


def from_statistics(st):
    """Return the measures of a GaitStatistics of one recording."""
    return {
        'period': {leg: st.per_leg[leg]['period_s'] for leg in LEGS},
        'swing': {leg: st.per_leg[leg]['swing_s'] for leg in LEGS},
        'stance': {leg: st.per_leg[leg]['stance_s'] for leg in LEGS},
        'duty': {leg: st.per_leg[leg]['duty'] for leg in LEGS},
        'phase_mean': {k: v['mean'] for k, v in st.per_pair.items()},
        'phase_sd': {k: v['sd'] for k, v in st.per_pair.items()},
        'phase_n': {k: int(v['n']) for k, v in st.per_pair.items()},
        'lag_slope': st.summary['lag_slope'][0],
    }


def same_events(a, b):
    pairs = zip(a.lift_off + a.touch_down, b.lift_off + b.touch_down)
    return all(np.array_equal(x, y) for x, y in pairs)


def test_every_source_of_one_walk_gives_the_same_measures(tmp_path, capsys):
    import coordinator_msgs.msg  # noqa: F401  (built by the bootstrap: a failure is a bug)
    from bag_rig import write_trajectory_bag

    start = np.random.default_rng(4).uniform(PARAMS.pep_mm, PARAMS.aep_mm, size=len(LEGS))
    traj = simulate(PARAMS, steps=1600, initial_positions=start)
    ff = gaitstats.footfalls_from_trajectory(traj)[0]
    expected = engine_measures(ff, AFTER_S)
    # a real walk: every leg steps, every pair has phases
    assert all(math.isfinite(v) for v in expected['period'].values())
    assert all(n >= 5 for n in expected['phase_n'].values())

    # the simulator's summary mode: the same events, no trajectory
    batch = simulate([PARAMS], steps=1600, initial_positions=start[None, :], summary=True)
    assert same_events(batch.run(0), ff)
    # the footfall table written from the walk and read back
    csv_path = tmp_path / 'walk.csv'
    write_footfall_csv(csv_path, [ff])
    (from_csv,) = read_footfall_csv(csv_path)
    assert same_events(from_csv, ff)
    # a lockstep bag of the walk
    bag = tmp_path / 'walk'
    write_trajectory_bag(bag, traj, PARAMS.retraction_ratio)
    bag_traj, _ = summary.load_bag(bag)
    from leg_controller.cli.stats import load_statistics_source
    bag_stats, _, bag_recs = load_statistics_source(bag, after_s=AFTER_S)
    assert same_events(bag_recs[0], ff)
    json_path = tmp_path / 'walk.json'
    assert cli.main(['analyze', str(bag), '--after', str(AFTER_S), '--json',
                     str(json_path)]) == 0
    capsys.readouterr()

    sources = {
        'trajectory (GaitMetrics)': from_metrics(
            metrics.compute_gait_metrics(traj, after_s=AFTER_S)),
        'footfalls (gait_statistics)': from_statistics(
            gaitstats.gait_statistics(ff, after_s=AFTER_S)),
        'summary mode (FootfallBatch)': from_statistics(
            gaitstats.gait_statistics(batch.run(0), after_s=AFTER_S)),
        'footfall CSV': from_statistics(gaitstats.gait_statistics(from_csv, after_s=AFTER_S)),
        'bag (load_bag, GaitMetrics)': from_metrics(
            metrics.compute_gait_metrics(bag_traj, after_s=AFTER_S)),
        'bag (hexapod analyze --json)': from_metrics(
            json.loads(json_path.read_text(encoding='utf-8'))),
        'bag (hexapod stats)': from_statistics(bag_stats),
    }
    for name, got in sources.items():
        assert got == expected, name
    # and the metrics' one-leg functions are the engine's
    assert [x.tolist() for x in metrics.step_periods_s(traj, AFTER_S)] == \
        [x.tolist() for x in events.periods_s(ff, AFTER_S)]
    assert metrics.duty_factors(traj, AFTER_S).tolist() == \
        events.duty_factors(ff, AFTER_S).tolist()


def test_duty_factor_from_events_is_the_stance_fraction_of_ticks():
    """The event definition equals counting stance ticks over whole cycles."""
    start = np.random.default_rng(7).uniform(PARAMS.pep_mm, PARAMS.aep_mm, size=len(LEGS))
    traj = simulate(PARAMS.replace(retraction_ratio=0.8), steps=1400, initial_positions=start)
    ff = events.from_phase(traj.phase, traj.dt)
    for after_s in (0.0, 0.7, 2.0):
        duty = events.duty_factors(ff, after_s)
        for j, on in enumerate(events.lift_offs(ff, after_s)):
            seg = traj.phase[on[0]:on[-1], j]
            assert duty[j] == float(np.count_nonzero(seg == 0)) / float(seg.size)


def test_engine_on_a_hand_made_recording():
    # L1 lifts off at 0, 100, 220, 300 and touches down 30 ticks later; the others copy it
    lo = np.array([0, 100, 220, 300])
    td = lo + 30
    ff = events.Footfalls((lo,) * 6, (td,) * 6, 0.01)
    assert events.periods_s(ff)[0] == pytest.approx([1.0, 1.2, 0.8])
    assert events.swing_durations_s(ff)[0] == pytest.approx([0.3] * 4)
    assert events.stance_durations_s(ff)[0] == pytest.approx([0.7, 0.9, 0.5])
    assert events.duty_factors(ff)[0] == (70 + 90 + 50) / 300
    # after 1.1 s: lift-offs 220, 300 (one cycle), touch-downs 130, 250, 330
    assert events.periods_s(ff, 1.1)[0] == pytest.approx([0.8])
    assert events.stance_durations_s(ff, 1.1)[0] == pytest.approx([0.9, 0.5])
    assert events.swing_durations_s(ff, 1.1)[0] == pytest.approx([0.3, 0.3])
    assert events.duty_factors(ff, 1.1)[0] == 50 / 80
    # a leg that steps once has no whole cycle
    one = events.Footfalls((np.array([5]),) * 6, (np.array([9]),) * 6, 0.01)
    assert math.isnan(events.duty_factors(one)[0])
    assert events.next_after(np.array([3, 8]), np.array([0, 3, 8])).tolist() == [3, 8, -1]


def test_circular_stats_agree_with_scipy_to_rounding_not_bit_for_bit():
    """scipy.stats.circmean/circstd give the same statistics up to a few ulps only.

    The engine keeps its own (numpy) circular statistics because scipy's differ in the
    last bits for about a quarter of the samples here, which would change the numbers of
    ``hexapod analyze`` and ``hexapod stats``.
    """
    from scipy.stats import circmean, circstd
    rng = np.random.default_rng(0)
    differ = 0
    for _ in range(200):
        p = rng.normal(rng.uniform(0.0, 1.0), rng.uniform(0.01, 0.3), rng.integers(1, 200)) % 1
        st = events.circular_stats(p)
        mean = float(circmean(p, high=1.0, low=0.0))
        sd = float(circstd(p, high=1.0, low=0.0))
        assert abs((mean - st.mean + 0.5) % 1.0 - 0.5) < 1e-12
        assert sd == pytest.approx(st.angular_std, abs=1e-12)
        differ += mean != st.mean or sd != st.angular_std
    assert differ > 0  # if scipy ever agrees exactly, the engine could use it
