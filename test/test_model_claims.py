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

"""The paper's claims (MODEL.md, "What the model must reproduce"), as seeded checks.

Each test runs the reference simulator from seeded random or constructed starts and
asserts the qualitative result the paper reports; the thresholds are MODEL.md's.
"""

import numpy as np
import pytest

from leg_controller.model import LEGS, Params, simulate
from leg_controller.model.metrics import (
    legs_in_swing, overlap_counts_batch, overlap_episodes, relative_phases)

pytestmark = pytest.mark.unit

IPSI_PAIRS = (('L1', 'L2'), ('L2', 'L3'), ('R1', 'R2'), ('R2', 'R3'))
CONTRA_PAIRS = (('L1', 'R1'), ('L2', 'R2'), ('L3', 'R3'))


@pytest.mark.parametrize('ratio', [0.2, 0.3, 0.5])
def test_steady_metachronal_walking_without_ipsilateral_overlaps(ratio):
    p = Params(retraction_ratio=ratio)
    tr = simulate(p, steps=int(25.0 / p.dt_s), batch=24, seed=100 + int(ratio * 10))
    for a, b in IPSI_PAIRS:
        counts = overlap_counts_batch(tr, a, b, min_ticks=3, after_s=5.0)
        assert counts.sum() == 0, f'{a}-{b} overlaps after 5 s at vr/vp = {ratio}: {counts}'
    # Rear-to-front waves: the rostral leg's phase relative to the caudal one in 0.1..0.45.
    for n in range(0, 24, 6):
        run = tr.run(n)
        for caudal, rostral in (('L3', 'L2'), ('L2', 'L1'), ('R3', 'R2'), ('R2', 'R1')):
            ph = relative_phases(run, caudal, rostral, after_s=5.0)
            assert ph.size >= 5
            med = float(np.median(ph))
            assert 0.1 <= med <= 0.45, f'{rostral} rel {caudal} = {med:.2f} (run {n})'


def test_tripod_at_equal_speeds():
    p = Params(retraction_ratio=1.0)
    tr = simulate(p, steps=int(20.0 / p.dt_s), batch=12, seed=5)
    k0 = int(5.0 / p.dt_s)
    three = legs_in_swing(tr)[:, k0:] == 3
    # At vr = vp stance and swing both last A / vp, so three legs swing on average in any
    # gait; whether the three swing at the same time is what makes a tripod. With every
    # coupling off the legs have exactly three in swing 22 % of the time (these seeds;
    # 20/64 = 31 % for independent phases), a perfect tripod always but for the hand-over
    # ticks. "Most of the time" (MODEL.md) is more than half; 0.7 lies between (measured
    # 0.91).
    assert np.mean(three) > 0.7
    medians = []
    grouped = []
    for n in range(12):
        run = tr.run(n)
        for caudal, rostral in (('L3', 'L2'), ('L2', 'L1'), ('R3', 'R2'), ('R2', 'R1')):
            medians.append(float(np.median(relative_phases(run, caudal, rostral,
                                                           after_s=5.0))))
        # the two tripods L1 R2 L3 / R1 L2 R3 swing as groups
        sw = run.phase[k0:]
        g1 = sw[:, [0, 4, 2]].sum(axis=1) == 3
        g2 = sw[:, [3, 1, 5]].sum(axis=1) == 3
        grouped.append(np.mean(g1 | g2))
    # one of the two tripods in swing more than 70 % of the time (the bound above), in at
    # least 80 % of the runs: at most 2 of 12 runs still in a transient (measured 1)
    assert np.mean(np.array(grouped) > 0.7) >= 0.8, grouped
    # ipsilateral neighbours near antiphase, i.e. within a tenth of a period of 0.5, in
    # (almost) every run and pair: at most 7 of the 48 medians outside (measured 2, both
    # of the run above)
    antiphase = (np.array(medians) >= 0.4) & (np.array(medians) <= 0.6)
    assert np.mean(antiphase) >= 0.85, sorted(medians)


def fig4_pair(strength: float, contra_inhibition_mm: float) -> np.ndarray:
    """Overlap episodes of the front pair for the 9 starts of Fig. 4 (index 0: symmetric)."""
    # MODEL.md: with m1, m2, m3 off and targeting off only the contralateral coupling is
    # left; each segment pair is then independent, so the front pair is "one pair alone".
    p = Params(m1_shift_mm=0.0, m2_shift_mm=0.0, m3_ipsi_gain=0.0, targeting=False,
               m3_contra_strength=(strength,) * 3, m1_contra_shift_mm=contra_inhibition_mm)
    others = np.linspace(p.aep_mm, p.pep_mm, 9)  # 9 positions from AEP to PEP
    x0 = np.zeros((9, 6))
    x0[:, :3] = p.aep_mm                          # left legs at their AEP
    x0[:, 3:] = others[:, None]                   # the partner at one of 9 positions
    tr = simulate(p, steps=int(10.0 / p.dt_s), initial_positions=x0)
    return overlap_counts_batch(tr, 'L1', 'R1', min_ticks=3)


def test_fig4_full_strength_prevents_overlaps_from_every_nonsymmetric_start():
    counts = fig4_pair(1.0, 0.0)
    assert counts[0] > 0             # the exactly symmetric start keeps overlapping
    assert np.all(counts[1:] == 0)


@pytest.mark.parametrize('strength', [0.5, 0.25])
def test_fig4_weaker_forms_overlap_and_contralateral_inhibition_repairs(strength):
    weak = fig4_pair(strength, 0.0)
    assert np.any(weak[1:] > 0), f'strength {strength}: no start overlapped'
    repaired = fig4_pair(strength, 8.0)  # inhibition at the ipsilateral strength
    assert np.all(repaired[1:] == 0)


def fig5_recovery(strengths, contra_inhibition_mm=0.0, n=60, seed=21):
    """Last in-phase (overlapping contralateral) swing time per segment, and their counts.

    Starts are bilaterally symmetric (right legs 0.2 mm behind the left, MODEL.md), with the
    left legs' positions drawn at random; vr/vp = 0.3, a slow walk as in the paper's
    figure (at 0.5 this formulation recovers faster from rear-strongest coupling than from
    front-strongest, against the paper). The step period is then A/vr + A/vp = 0.87 s, so
    the 20 s hold about 23 steps.
    """
    rng = np.random.default_rng(seed)
    left = rng.uniform(-10.0, 10.0, (n, 3))
    x0 = np.concatenate([left, left - 0.2], axis=1)
    p = Params(retraction_ratio=0.3, m3_contra_strength=strengths,
               m1_contra_shift_mm=contra_inhibition_mm)
    tr = simulate(p, steps=int(20.0 / p.dt_s), initial_positions=x0)
    last = np.zeros((n, 3))
    count = np.zeros((n, 3))
    for i in range(n):
        run = tr.run(i)
        for s, (a, b) in enumerate(CONTRA_PAIRS):
            ep = overlap_episodes(run, a, b, min_ticks=3)
            count[i, s] = len(ep)
            last[i, s] = ep[-1][0] * p.dt_s if ep else 0.0
    return last, count


@pytest.fixture(scope='module')
def front_strongest():
    """Fig. 5a, strengths (1.0, 0.5, 0.25): computed once for the two tests using it."""
    return fig5_recovery((1.0, 0.5, 0.25))


def test_fig5_symmetric_starts_recover_front_first_and_faster_than_rear_strongest(
        front_strongest):
    last_a, count_a = front_strongest
    last_b, _ = fig5_recovery((0.25, 0.5, 1.0))
    # most runs recover: no in-phase step after 15 s, i.e. alternation through the last
    # 5 s (about 6 steps); "most" as at least 70 % of the runs, since the weaker middle and
    # rear coupling can sustain in-phase stepping, as section 5.2 says of weak forms
    # (measured 78 %)
    assert np.mean(last_a.max(axis=1) < 15.0) >= 0.7
    # front pair first: on average the front pair stops stepping in phase earliest
    mean_a = last_a.mean(axis=0)
    assert mean_a[0] < mean_a[1] and mean_a[0] < mean_a[2]
    # rear-strongest coupling recovers more slowly (median time of the last in-phase step)
    assert np.median(last_b.max(axis=1)) > np.median(last_a.max(axis=1))
    assert np.mean(last_b[:, 0] <= last_b[:, 1:].min(axis=1)) < np.mean(
        last_a[:, 0] <= last_a[:, 1:].min(axis=1))


def test_fig5c_contralateral_inhibition_makes_almost_no_in_phase_steps(front_strongest):
    _, count_a = front_strongest
    _, count_c = fig5_recovery((1.0, 0.25, 0.5), contra_inhibition_mm=8.0)
    # "almost no in-phase steps": fewer than 1.5 in-phase episodes per segment pair in the
    # 20 s of about 23 steps, i.e. under 7 % of the steps (measured 1.06) ...
    assert count_c.mean() < 1.5
    # ... and at most a quarter of those of Fig. 5a without the inhibition, so the
    # reduction is the inhibition's (measured 0.14)
    assert count_c.mean() < 0.25 * count_a.mean()


def test_exactly_symmetric_start_stays_symmetric_under_synchronous_order():
    left = np.array([6.0, -1.0, -8.0])
    p = Params()
    tr = simulate(p, steps=3000, initial_positions=np.concatenate([left, left]))
    assert np.array_equal(tr.position[:, :3], tr.position[:, 3:])
    # ...which is a property of the synchronous order: the sequential loop breaks it
    seq = simulate(p.replace(update_order='sequential'), steps=3000,
                   initial_positions=np.concatenate([left, left]))
    assert not np.array_equal(seq.position[:, :3], seq.position[:, 3:])
    assert LEGS[:3] == ('L1', 'L2', 'L3')
