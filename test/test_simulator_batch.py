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

"""Per-run parameters and the summary mode of the batch simulator."""

import numpy as np
import pytest

from leg_controller.model import gaitstats, ParameterError, Params, simulate

pytestmark = pytest.mark.unit

FIELDS = ('position', 'phase', 'pep_threshold', 'aep_threshold')


def varied(n, seed):
    """``n`` different parameter sets (speeds, mechanism strengths, per-leg lists)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        out.append(Params(
            retraction_ratio=float(rng.uniform(0.2, 1.0)),
            m1_shift_mm=float(rng.uniform(0.0, 12.0)),
            m1_contra_shift_mm=float(rng.choice([0.0, 2.0])),
            m2_shift_mm=float(rng.uniform(0.0, 6.0)),
            m3_ipsi_gain=float(rng.uniform(0.0, 1.0)),
            m3_contra_strength=tuple(float(v) for v in rng.uniform(0.0, 1.5, 3)),
            retraction_scale=tuple(float(v) for v in rng.uniform(0.8, 1.2, 6)),
            aep_mm=float(rng.uniform(8.0, 12.0)),
            pep_limit_mm=float(rng.uniform(-20.0, -16.0))))
    return out


@pytest.mark.parametrize('n, order', [(1, 'synchronous'), (3, 'synchronous'),
                                      (7, 'synchronous'), (3, 'sequential')])
def test_each_run_equals_a_single_run_with_its_parameters(n, order):
    params = [p.replace(update_order=order) for p in varied(n, seed=n)]
    x0 = np.random.default_rng(10 + n).uniform(-10.0, 8.0, (n, 6))
    batch = simulate(params, steps=600, initial_positions=x0)
    assert batch.batched
    for i, p in enumerate(params):
        single = simulate(p, steps=600, initial_positions=x0[i])
        for f in FIELDS:
            assert np.array_equal(getattr(batch, f)[i], getattr(single, f)), (i, f)
    if n > 1:  # the runs really differ
        assert not np.array_equal(batch.phase[0], batch.phase[1])


def test_summary_mode_keeps_exactly_the_footfalls():
    params = varied(5, seed=2)
    full = simulate(params, steps=800, batch=5, seed=4)
    summ = simulate(params, steps=800, batch=5, seed=4, summary=True)
    assert summ.runs == 5
    for i in range(5):
        a = gaitstats.footfalls_from_trajectory(full.run(i))[0]
        b = summ.run(i)
        for j in range(6):
            assert np.array_equal(a.lift_off[j], b.lift_off[j])
            assert np.array_equal(a.touch_down[j], b.touch_down[j])
        assert b.speed_mm_s == pytest.approx(a.speed_mm_s, rel=1e-9)
    # memory: 4 bytes per event plus constant per run, not per tick
    events = summ.ticks.size
    assert summ.nbytes < 4 * events + 100 * 5


def test_batch_errors():
    with pytest.raises(ParameterError, match='dt_s.*shared'):
        simulate([Params(), Params(dt_s=0.01)], steps=10, batch=2)
    with pytest.raises(ParameterError, match='does not match the 2 parameter sets'):
        simulate([Params(), Params()], steps=10, batch=3)
    with pytest.raises(ParameterError, match='synchronous'):
        simulate(Params(update_order='sequential'), steps=10, batch=2, summary=True)
