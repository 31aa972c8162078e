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

"""The reference simulator: shapes, determinism, update orders, bit-equality.

The strongest check: six independent per-leg controllers (what the leg nodes run), fed
only their neighbours' previous states, equal the batch simulator bit for bit.
"""

from typing import Dict, Optional

import numpy as np
import pytest

from leg_controller.model import (
    LegController, LEGS, LegSnapshot, neighbours, ParameterError, Params,
    random_initial_positions, simulate, Trajectory)

pytestmark = pytest.mark.unit


def run_controllers(params: Params, x0: np.ndarray, steps: int,
                    phases0: Optional[np.ndarray] = None) -> Trajectory:
    """Step six LegControllers in lockstep, each seeing only its neighbours' previous state."""
    ph0 = np.zeros(6, dtype=bool) if phases0 is None else phases0.astype(bool)
    ctrls = [LegController(leg, params, float(x0[i]), bool(ph0[i]))
             for i, leg in enumerate(LEGS)]
    out = {k: np.empty((steps + 1, 6)) for k in ('x', 'pep', 'aep')}
    phase = np.empty((steps + 1, 6), dtype=np.uint8)

    def record(k: int) -> None:
        for i, c in enumerate(ctrls):
            s = c.state
            out['x'][k, i], out['pep'][k, i], out['aep'][k, i] = (
                s.position_mm, s.pep_threshold_mm, s.aep_threshold_mm)
            phase[k, i] = s.swing

    record(0)
    for k in range(1, steps + 1):
        prev: Dict[str, LegSnapshot] = {c.leg: c.state for c in ctrls}
        for c in ctrls:
            c.step({role: prev[n] if n else None for role, n in neighbours(c.leg).items()})
        record(k)
    return Trajectory(out['x'], phase, out['pep'], out['aep'], params.dt_s)


def assert_bit_equal(a: Trajectory, b: Trajectory) -> None:
    for name in ('position', 'phase', 'pep_threshold', 'aep_threshold'):
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape, name
        bad = np.argwhere(x != y)
        assert bad.size == 0, f'{name} differs first at tick/leg {bad[0]}'


FIG5_START = np.array([6.0, -1.0, -8.0, 5.8, -1.2, -8.2])  # right legs 0.2 mm behind the left

VARIANTS = {
    'defaults': Params(),
    'slow': Params(retraction_ratio=0.2),
    'tripod': Params(retraction_ratio=1.0),
    'contra_inhibition': Params(m3_contra_strength=(1.0, 0.25, 0.5), m1_contra_shift_mm=8.0),
    'no_targeting_floor': Params(targeting=False, contra_po_floor=0.5),
    'unequal_sides': Params(retraction_scale=(1.05, 1.05, 1.05, 1.0, 1.0, 1.0)),
}


@pytest.mark.parametrize('name', sorted(VARIANTS))
def test_controllers_equal_simulator_bit_for_bit(name):
    p = VARIANTS[name]
    x0 = random_initial_positions(p, 1, seed=11)[0]
    assert_bit_equal(run_controllers(p, x0, 600), simulate(p, steps=600, initial_positions=x0))


def test_controllers_equal_simulator_from_fig5_start_and_swinging_legs():
    p = Params()
    assert_bit_equal(run_controllers(p, FIG5_START, 800),
                     simulate(p, steps=800, initial_positions=FIG5_START))
    ph = np.array([1, 0, 0, 0, 1, 0])
    assert_bit_equal(run_controllers(p, FIG5_START, 300, ph),
                     simulate(p, steps=300, initial_positions=FIG5_START, initial_phases=ph))


@pytest.mark.parametrize('n', [1, 2, 7, 64, 513])
def test_batch_rows_equal_single_runs(n):
    p = Params()
    starts = random_initial_positions(p, n, seed=n)
    batch = simulate(p, steps=300, initial_positions=starts)
    assert batch.position.shape == (n, 301, 6)
    for i in sorted({0, n // 2, n - 1}):
        assert_bit_equal(batch.run(i), simulate(p, steps=300, initial_positions=starts[i]))


def test_shapes_and_tick_zero():
    p = Params()
    x0 = np.linspace(-9.0, 9.0, 6)
    tr = simulate(p, steps=10, initial_positions=x0)
    assert tr.position.shape == (11, 6) and tr.phase.dtype == np.uint8
    assert np.array_equal(tr.position[0], x0)
    assert np.all(tr.pep_threshold[0] == p.pep_mm) and np.all(tr.aep_threshold[0] == p.aep_mm)
    assert tr.dt == p.dt_s and tr.legs == LEGS
    # one tick moves a stance leg back by vr dt and a swinging leg forward by vp dt
    step = np.where(tr.phase[1] == 1, p.protraction_velocity_mm_s * p.dt_s,
                    -p.retraction_velocities_mm_s() * p.dt_s)
    assert np.allclose(tr.position[1] - tr.position[0], step)
    assert 0 < tr.phase[1].sum() < 6  # excitation lifted some legs at once, not all
    batch = simulate(p, steps=10, batch=4, seed=1)
    assert batch.position.shape == (4, 11, 6) and batch.batched
    repeated = simulate(p, steps=10, initial_positions=x0, batch=3)
    assert np.array_equal(repeated.position[2], tr.position)


def test_deterministic_and_seeded():
    p = Params()
    a = simulate(p, steps=400, batch=20, seed=7)
    b = simulate(p, steps=400, batch=20, seed=7)
    c = simulate(p, steps=400, batch=20, seed=8)
    assert_bit_equal(a.run(5), b.run(5))
    assert not np.array_equal(a.position[:, 0], c.position[:, 0])
    starts = a.position[:, 0]
    assert np.all((starts >= p.pep_mm) & (starts <= p.aep_mm))


def test_both_update_orders_run_and_differ():
    x0 = random_initial_positions(Params(), 1, seed=3)[0]
    sync = simulate(Params(), steps=1000, initial_positions=x0)
    seq = simulate(Params(update_order='sequential'), steps=1000, initial_positions=x0)
    assert seq.position.shape == sync.position.shape
    assert not np.array_equal(seq.position, sync.position)
    # both walk: every leg steps repeatedly
    for tr in (sync, seq):
        assert np.all((np.diff(tr.phase.astype(int), axis=0) == 1).sum(axis=0) >= 6)


def test_sequential_later_legs_see_earlier_legs_new_state():
    # L1 at its PEP lifts off in update 1; under the sequential order L2 (updated after L1)
    # already sees L1 swinging, so its AEP target is the fixed one in that same update.
    p = Params(update_order='sequential')
    x0 = np.array([-10.5, 0.0, 0.0, 5.0, 0.0, 0.0])
    seq = simulate(p, steps=1, initial_positions=x0)
    sync = simulate(p.replace(update_order='synchronous'), steps=1, initial_positions=x0)
    assert seq.phase[1, 0] == 1 and sync.phase[1, 0] == 1
    assert seq.aep_threshold[1, 1] == p.target_fixed_mm
    assert sync.aep_threshold[1, 1] < p.target_fixed_mm


@pytest.mark.parametrize('kwargs, match', [
    ({'initial_positions': np.zeros(5)}, r'shape \(6,\) or \(N, 6\)'),
    ({'initial_positions': np.full(6, np.nan)}, 'finite'),
    ({}, 'needs initial_positions, or batch'),
    ({'batch': 0}, 'positive integer'),
    ({'initial_positions': np.zeros((3, 6)), 'batch': 4}, 'does not match'),
    ({'initial_positions': np.zeros(6), 'initial_phases': [2, 0, 0, 0, 0, 0]}, '0 .stance.'),
])
def test_simulate_rejects_bad_input(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        simulate(Params(), steps=5, **kwargs)


def test_controller_rejects_wrong_neighbour_and_bad_speed():
    c = LegController('L2', Params(), 0.0)
    other = LegController('R3', Params(), 0.0).state
    with pytest.raises(ValueError, match='R3 given as its rostral neighbour, expected L1'):
        c.step({'rostral': other})
    with pytest.raises(ValueError, match='unknown neighbour role'):
        c.step({'diagonal': other})
    with pytest.raises(ParameterError, match='retraction velocity'):
        c.set_retraction_velocity(-1.0)
    with pytest.raises(ValueError, match='unknown leg'):
        LegController('L4', Params(), 0.0)


def test_absent_neighbours_are_neutral():
    p = Params()
    c = LegController('L2', p, 0.0)
    res = c.step({})
    inf = res.influences
    assert (inf.m1_caudal_mm, inf.m2_caudal_mm, inf.m3_rostral_mm, inf.m1_contra_mm,
            inf.m2_contra_mm, inf.m4_contra_mm) == (0.0,) * 6
    assert inf.pep_threshold_mm == p.pep_mm and inf.aep_threshold_mm == p.aep_mm
    assert res.present == {'rostral': False, 'caudal': False, 'contra': False}


def test_controller_step_with_elapsed_time():
    p = Params()
    c = LegController('L1', p, 0.0)
    c.step({}, dt_s=0.012)  # a late realtime tick: moved by vr * 12 ms
    assert c.state.position_mm == pytest.approx(-p.retraction_velocity_mm_s('L1') * 0.012)
    assert c.state.retracted_mm == pytest.approx(p.aep_mm + 0.6)
    with pytest.raises(ValueError, match='dt_s'):
        c.step({}, dt_s=float('nan'))
