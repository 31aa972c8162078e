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

"""Gait statistics: a hand-made footfall table, wrap-around, one answer for every source."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from leg_controller import cli
from leg_controller.analysis import objective, summary
from leg_controller.analysis.footfalls import read_footfall_csv, write_footfall_csv
from leg_controller.model import events, gaitstats, metrics, Params
from leg_controller.model.topology import LEGS

pytestmark = pytest.mark.unit

DATA = Path(__file__).resolve().parents[1] / 'data' / 'aretaon_footfalls.csv'

# Cycle start ticks (dt = 0.01 s) of the hind legs; periods 100, 120, 80, 140, 100 ticks.
STARTS = [0, 100, 220, 300, 440, 540]
# Each rostral leg lifts off this fraction of the caudal leg's cycle later (ticks are
# rounded), the right legs half a cycle after their left partners; swings last 30 ticks.
OFFSETS = {'L3': 0.0, 'L2': 0.4, 'L1': 0.8, 'R3': 0.5, 'R2': 0.9, 'R1': 1.3}
SWING = 30


def hand_table():
    """Return {leg: lift-off ticks} and the CSV text of the hand-made table."""
    lifts = {}
    for leg, off in OFFSETS.items():
        lifts[leg] = [STARTS[k] + int(round(off * (STARTS[k + 1] - STARTS[k])))
                      for k in range(len(STARTS) - 1)]
    lines = ['trial,leg,lift_off_s,touch_down_s,next_lift_off_s']
    for leg in LEGS:
        lo = lifts[leg]
        for k in range(len(lo)):
            nxt = f'{lo[k + 1] / 100:.2f}' if k + 1 < len(lo) else ''
            lines.append(f't1,{leg},{lo[k] / 100:.2f},{(lo[k] + SWING) / 100:.2f},{nxt}')
    return lifts, '\n'.join(lines) + '\n'


def phase_in(a_lifts, b_lift):
    """Phase of one lift-off of B in the enclosing cycle of A (plain loop), or None."""
    for k in range(len(a_lifts) - 1):
        if a_lifts[k] <= b_lift < a_lifts[k + 1]:
            return (b_lift - a_lifts[k]) / (a_lifts[k + 1] - a_lifts[k]), \
                (a_lifts[k + 1] - a_lifts[k])
    return None


def circ_mean_sd(ph):
    c = sum(math.cos(2 * math.pi * p) for p in ph) / len(ph)
    s = sum(math.sin(2 * math.pi * p) for p in ph) / len(ph)
    r = math.hypot(c, s)
    return (math.atan2(s, c) / (2 * math.pi)) % 1.0, math.sqrt(-2 * math.log(r)) / (2 * math.pi)


def test_hand_made_table(tmp_path):
    lifts, text = hand_table()
    path = tmp_path / 'hand.csv'
    path.write_text(text, encoding='utf-8')
    recs = read_footfall_csv(path, resolution_s=0.01)
    st = gaitstats.gait_statistics(recs)
    dt = 0.01
    periods, stances, duties = [], [], []
    for leg in LEGS:
        lo = lifts[leg]
        per = [(b - a) * dt for a, b in zip(lo, lo[1:])]
        periods += per
        stances += [p - SWING * dt for p in per]
        duties.append(sum(p - SWING * dt for p in per) / sum(per))
        assert st.per_leg[leg]['period_s'] == pytest.approx(np.mean(per), abs=1e-12)
        assert st.per_leg[leg]['swing_s'] == pytest.approx(SWING * dt, abs=1e-12)
        assert st.per_leg[leg]['duty'] == pytest.approx(duties[-1], abs=1e-12)
    assert st.summary['period_s'][0] == pytest.approx(np.mean(periods), abs=1e-12)
    assert st.summary['period_s'][1] == pytest.approx(np.std(periods, ddof=1), abs=1e-12)
    assert st.summary['stance_s'][0] == pytest.approx(np.mean(stances), abs=1e-12)
    assert st.summary['swing_s'][2] == 6 * 5
    # phases: rostral in the caudal leg's cycle; right in the left partner's cycle
    ipsi, lag, per_c = [], [], []
    for a, b in (('L3', 'L2'), ('L2', 'L1'), ('R3', 'R2'), ('R2', 'R1')):
        for t in lifts[b]:
            got = phase_in(lifts[a], t)
            if got is not None:
                ipsi.append(got[0])
                lag.append(got[0] * got[1] * dt)
                per_c.append(got[1] * dt)
    contra = [g[0] for a, b in (('L1', 'R1'), ('L2', 'R2'), ('L3', 'R3'))
              for t in lifts[b] for g in [phase_in(lifts[a], t)] if g is not None]
    m, sd = circ_mean_sd(ipsi)
    assert st.summary['ipsi_phase'][:2] == pytest.approx((m, sd), abs=1e-12)
    assert st.summary['ipsi_phase'][2] == len(ipsi)
    assert m == pytest.approx(0.4, abs=0.02)
    m, sd = circ_mean_sd(contra)
    assert st.summary['contra_phase'][:2] == pytest.approx((m, sd), abs=1e-12)
    # lag regression by the closed form
    x, y = np.array(per_c), np.array(lag)
    slope = np.sum((x - x.mean()) * (y - y.mean())) / np.sum((x - x.mean()) ** 2)
    assert st.summary['lag_slope'][0] == pytest.approx(slope, abs=1e-9)
    assert st.summary['lag_intercept_s'][0] == pytest.approx(y.mean() - slope * x.mean(),
                                                             abs=1e-9)
    # legs in swing, tick by tick over the window where every leg's state is known
    w0 = max(lifts[leg][0] for leg in LEGS)
    w1 = min(lifts[leg][-1] + SWING for leg in LEGS)
    hist = [0] * 7
    for k in range(w0, w1):
        n = sum(any(lo <= k < lo + SWING for lo in lifts[leg]) for leg in LEGS)
        hist[n] += 1
    assert st.legs_in_swing_ticks == w1 - w0
    assert st.legs_in_swing == pytest.approx([h / (w1 - w0) for h in hist], abs=1e-15)


def test_circular_wrap_around():
    # R1 lifts off alternately just before and just after L1: phases 0.95 and 0.05.
    lo = np.arange(0, 1000, 100)
    r1 = lo[1:-1] + np.where(np.arange(1, lo.size - 1) % 2 == 0, 5, -5)
    lifts = [lo, lo, lo, r1, lo, lo]
    downs = [x + 30 for x in lifts]
    st = gaitstats.gait_statistics(events.Footfalls(tuple(lifts), tuple(downs), 0.01))
    assert st.per_pair['R1/L1']['mean'] == pytest.approx(0.0, abs=1e-9) or \
        st.per_pair['R1/L1']['mean'] == pytest.approx(1.0, abs=1e-9)
    # angular SD of +-0.05 cycles: sqrt(-2 ln cos(0.1 pi)) / (2 pi)
    expected = math.sqrt(-2 * math.log(math.cos(0.1 * math.pi))) / (2 * math.pi)
    assert st.per_pair['R1/L1']['sd'] == pytest.approx(expected, abs=1e-12)
    assert float(objective.circular_difference(0.02, 0.97)) == pytest.approx(0.05)


def test_trajectory_footfalls_and_bag_agree_exactly(tmp_path):
    traj = summary.simulate_run(Params(retraction_ratio=0.4), steps=1200, seed=4)
    direct = gaitstats.gait_statistics(gaitstats.footfalls_from_trajectory(traj), after_s=1.0)
    csv_path = tmp_path / 'ff.csv'
    write_footfall_csv(csv_path, gaitstats.footfalls_from_trajectory(traj))
    from_csv = gaitstats.gait_statistics(read_footfall_csv(csv_path), after_s=1.0)
    a, b = direct.to_dict(), from_csv.to_dict()
    a['summary'].pop('speed_mm_s')  # a footfall table does not know the speed
    b['summary'].pop('speed_mm_s')
    assert a == b
    # the same definitions as metrics.py on the trajectory itself
    duty = metrics.duty_factors(traj, after_s=1.0)
    assert [direct.per_leg[leg]['duty'] for leg in LEGS] == duty.tolist()
    phases = metrics.pair_phases(traj, after_s=1.0)
    pooled = np.concatenate([phases[metrics.pair_key(x, y)] for x, y in metrics.IPSI_PAIRS])
    assert direct.summary['ipsi_phase'][0] == metrics.circular_stats(pooled).mean
    lag, _ = metrics.ipsilateral_lag(traj, after_s=1.0)
    assert direct.summary['lag_slope'][0] == lag.slope
    assert direct.summary['speed_mm_s'][0] == pytest.approx(40.0, rel=1e-9)
    import coordinator_msgs.msg  # noqa: F401  (built by the bootstrap: a failure is a bug)
    from bag_rig import write_trajectory_bag
    bag = tmp_path / 'run'
    other = summary.simulate_run(Params(retraction_ratio=0.6), steps=1200, seed=5)
    write_trajectory_bag(bag, traj, 0.4, namespaces=('/a', '/b'), others=(other,))
    from leg_controller.cli.stats import load_statistics_source
    stats, _, _ = load_statistics_source(bag, after_s=1.0, namespace='/a')
    assert stats.to_dict() == direct.to_dict()
    stats_b, _, _ = load_statistics_source(bag, after_s=1.0, namespace='/b')
    assert stats_b.to_dict() == gaitstats.gait_statistics(
        gaitstats.footfalls_from_trajectory(other), after_s=1.0).to_dict()


def test_aretaon_flat_trials():
    # data/README.md: 3 flat trials, 119 cycles; period 0.75 +- 0.10 s
    recs = read_footfall_csv(DATA, trials='flat')
    assert len(recs) == 3
    st = gaitstats.gait_statistics(recs)
    assert st.summary['period_s'][2] == 119
    assert st.summary['period_s'][0] == pytest.approx(0.75, abs=0.01)
    assert len(read_footfall_csv(DATA, trials='stairs')) == 4
    assert len(read_footfall_csv(DATA, trials='*_00_0[14]')) == 2


def test_stats_cli_json_and_yaml_roundtrip(tmp_path, capsys):
    assert cli.main(['stats', str(DATA), '--trials', 'flat', '--json']) == 0
    doc = json.loads(capsys.readouterr().out)
    target = doc['target']
    import yaml
    path = tmp_path / 't.yaml'
    path.write_text(yaml.safe_dump(target), encoding='utf-8')
    loaded = objective.read_target_yaml(path)
    assert loaded.values['ipsi_phase'][0] == doc['summary']['ipsi_phase']['mean']
    assert cli.main(['stats', str(path)]) == 0
    assert 'ipsi_phase' in capsys.readouterr().out


@pytest.mark.parametrize('text, message', [
    ('leg,lift_off_s\nL1,0.1\n', 'missing column(s) touch_down_s'),
    ('leg,lift_off_s,touch_down_s\n' + ''.join(f'{g},0.1,0.3\n{g},0.2,0.4\n' for g in LEGS),
     'overlapping events'),
    ('leg,lift_off_s,touch_down_s\nL1,0.3,0.2\n', 'overlapping events, touch-down'),
    ('leg,lift_off_s,touch_down_s\n' + ''.join(f'{g},0.1,0.3\n' for g in LEGS[:5]),
     'leg R3 never steps'),
    ('leg,lift_off_s,touch_down_s\nL7,0.1,0.3\n', "leg 'L7' is not one of"),
    ('leg,lift_off_s,touch_down_s\nL1,0.1012,0.3\n', 'not a multiple of the resolution'),
])
def test_bad_footfall_tables(tmp_path, capsys, text, message):
    path = tmp_path / 'bad.csv'
    path.write_text(text, encoding='utf-8')
    with pytest.raises(events.FootfallError, match='^.*' + _re(message)):
        read_footfall_csv(path)
    assert cli.main(['stats', str(path)]) == 2
    assert message in capsys.readouterr().err


def _re(s):
    import re
    return re.escape(s)


@pytest.mark.parametrize('text, message', [
    ('period_s: {mean: 0.7}\nspeed: {mean: 3}\n', 'unknown statistic(s) speed'),
    ('duty: {mean: 0.6, weight: 2}\n', 'unknown key(s) weight'),
    ('legs_in_swing: {mean: [0.1, 0.9]}\n', 'list of 7 numbers'),
    ('duty: {mean: 0.6, sd: 0}\n', 'sd must be > 0'),
])
def test_bad_statistics_yaml(tmp_path, text, message):
    path = tmp_path / 'bad.yaml'
    path.write_text(text, encoding='utf-8')
    with pytest.raises(events.FootfallError, match=_re(message)):
        objective.read_target_yaml(path)


def test_distance_is_zero_at_the_target_and_wraps_phases():
    t = objective.target_from_mapping({'ipsi_phase': {'mean': 0.98, 'sd': 0.1},
                                       'duty': {'mean': 0.6}})
    assert objective.distance(t, {'ipsi_phase': 0.98, 'duty': 0.6}) == 0.0
    # 0.02 is 0.04 cycles from 0.98 on the circle: (0.04 / 0.1)**2 / 2 terms
    assert objective.distance(t, {'ipsi_phase': 0.02, 'duty': 0.6}) == pytest.approx(0.08)
    assert objective.distance(t, {'ipsi_phase': float('nan'), 'duty': 0.6}) == math.inf
