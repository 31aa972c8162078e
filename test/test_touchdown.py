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

"""Sensory touch-down (model parameters ``touchdown_from_contact``, ``min_swing_progress``).

The rule (:func:`leg_controller.model.mechanisms.contact_touchdown`) on its own, in one
:class:`LegController`, and in :func:`simulate` given contacts, which must equal a per-tick
loop of six controllers bit for bit; off by default, and then nothing changes.
"""

from typing import Dict, Optional

import numpy as np
import pytest

from leg_controller.model import (
    LegController, LEGS, LegSnapshot, neighbours, ParameterError, Params,
    random_initial_positions, simulate, Trajectory)
from leg_controller.model import mechanisms as mech

pytestmark = pytest.mark.unit

ON = Params(touchdown_from_contact=True)


def run_controllers(params: Params, x0: np.ndarray, contacts: Optional[np.ndarray],
                    steps: int) -> Trajectory:
    """Six LegControllers in lockstep; ``contacts[k]`` goes with the update k -> k + 1."""
    ctrls = [LegController(leg, params, float(x0[i])) for i, leg in enumerate(LEGS)]
    x = np.empty((steps + 1, 6))
    pep = np.empty((steps + 1, 6))
    aep = np.empty((steps + 1, 6))
    phase = np.empty((steps + 1, 6), dtype=np.uint8)

    def record(k: int) -> None:
        for i, c in enumerate(ctrls):
            s = c.state
            x[k, i], pep[k, i], aep[k, i], phase[k, i] = (
                s.position_mm, s.pep_threshold_mm, s.aep_threshold_mm, s.swing)

    record(0)
    for k in range(1, steps + 1):
        prev: Dict[str, LegSnapshot] = {c.leg: c.state for c in ctrls}
        for i, c in enumerate(ctrls):
            contact = None if contacts is None else bool(contacts[k - 1, i])
            c.step({role: prev[n] if n else None for role, n in neighbours(c.leg).items()},
                   contact=contact)
        record(k)
    return Trajectory(x, phase, pep, aep, params.dt_s)


def assert_bit_equal(a: Trajectory, b: Trajectory) -> None:
    """Assert equal bytes (bit for bit: -0.0 differs from 0.0 here) of every field."""
    same = {name: np.ascontiguousarray(getattr(a, name)).tobytes()
            == np.ascontiguousarray(getattr(b, name)).tobytes()
            for name in ('position', 'phase', 'pep_threshold', 'aep_threshold')}
    assert all(same.values()), f'differs: {same}'


def swing_ticks(trajectory: Trajectory) -> list:
    """Lengths (ticks) of the completed swings of every leg."""
    out = []
    for i in range(6):
        ph = trajectory.phase[:, i].astype(int)
        starts = np.flatnonzero(np.diff(ph) == 1) + 1
        ends = np.flatnonzero(np.diff(ph) == -1) + 1
        out += [int(e - s) for s in starts for e in ends[ends > s][:1]]
    return out


# ------------------------------------------------------------------- the rule alone
def test_contact_ends_a_swing_only_after_the_minimum_progress():
    # lift-off at -10, AEP' 10: a 20 mm swing; progress 0.5 is at 0 mm
    td = mech.contact_touchdown
    assert not bool(td(True, -0.01, -10.0, 10.0, 0.5))  # 0.4995 done: contact ignored
    assert bool(td(True, 0.0, -10.0, 10.0, 0.5))        # exactly half: touch-down
    assert not bool(td(False, 5.0, -10.0, 10.0, 0.5))   # no contact: nothing
    assert bool(td(True, -10.0, -10.0, 10.0, 0.0))      # 0: any contact counts
    assert not bool(td(True, 9.99, -10.0, 10.0, 1.0))   # 1: only at the threshold itself
    assert bool(td(True, -5.0, -10.0, -12.0, 0.5))      # AEP' behind lift-off: done
    # in transition(): a swing leg in contact past the progress touches down, one before
    # it swings on, and the AEP threshold still ends a swing without contact
    t = mech.transition
    assert not bool(t(True, 0.0, 0.0, -10.0, 10.0, 5.0, -18.0,
                      touchdown=td(True, 0.0, -10.0, 10.0, 0.5)))
    assert bool(t(True, -0.01, 0.0, -10.0, 10.0, 5.0, -18.0,
                  touchdown=td(True, -0.01, -10.0, 10.0, 0.5)))
    assert not bool(t(True, 10.2, 0.0, -10.0, 10.0, 5.0, -18.0,
                      touchdown=td(False, 10.2, -10.0, 10.0, 0.5)))
    # a stance leg is not changed by it (it lifts off by its own rule only)
    assert not bool(t(False, 0.0, 1.0, -10.0, 10.0, 5.0, -18.0, touchdown=True))


def test_rule_is_bit_identical_on_scalars_and_arrays():
    rng = np.random.default_rng(3)
    n = 257
    contact = rng.random(n) < 0.5
    x, lo, aep = rng.uniform(-20, 12, n), rng.uniform(-20, 0, n), rng.uniform(-5, 12, n)
    m = rng.random(n)
    got = mech.contact_touchdown(contact, x, lo, aep, m)
    for i in range(n):
        assert bool(got[i]) == bool(mech.contact_touchdown(
            bool(contact[i]), float(x[i]), float(lo[i]), float(aep[i]), float(m[i])))
    was, now = rng.random(n) < 0.5, rng.random(n) < 0.5
    lift = mech.lift_off_position(was, now, x, lo)
    assert np.array_equal(lift, np.where(now & ~was, x, lo))


def test_one_controller_touches_down_at_half_its_swing_in_contact():
    p = ON  # min_swing_progress 0.5 by default
    c = LegController('L1', p, -9.9)  # alone: no neighbours, intrinsic thresholds
    while not c.state.swing:  # contact all along, also while it stands
        c.step({}, contact=True)
    lift_off = c.lift_off_mm
    assert lift_off < p.pep_mm
    ticks = 1
    while c.state.swing:
        before = c.state
        c.step({}, contact=True)
        ticks += 1
    # it touched down at the first state at least half-way from lift-off to the AEP
    half = 0.5 * (p.aep_mm - lift_off)
    assert before.position_mm - lift_off >= half
    assert before.position_mm - p.protraction_velocity_mm_s * p.dt_s - lift_off < half
    assert before.position_mm < p.aep_mm  # well before the threshold would have ended it
    # without contact the same leg swings to the AEP threshold: about twice as long
    d = LegController('L1', p, -9.9)
    while not d.state.swing:
        d.step({})
    full = 1
    while d.state.swing:
        d.step({}, contact=False)
        full += 1
    assert d.state.position_mm > p.aep_mm - 1.0
    assert ticks < full * 0.6


# ---------------------------------------------------- off by default, and the threshold
def test_off_by_default_contacts_change_nothing():
    p = Params()
    assert p.touchdown_from_contact is False
    x0 = random_initial_positions(p, 1, seed=5)[0]
    ref = simulate(p, steps=500, initial_positions=x0)
    everywhere = np.ones((500, 6), dtype=bool)
    assert_bit_equal(simulate(p, steps=500, initial_positions=x0, contacts=everywhere), ref)
    assert_bit_equal(run_controllers(p, x0, everywhere, 500), ref)


def test_on_without_contact_is_the_threshold_rule():
    x0 = random_initial_positions(ON, 1, seed=6)[0]
    ref = simulate(Params(), steps=500, initial_positions=x0)
    assert_bit_equal(simulate(ON, steps=500, initial_positions=x0), ref)
    nowhere = np.zeros((500, 6), dtype=bool)
    assert_bit_equal(simulate(ON, steps=500, initial_positions=x0, contacts=nowhere), ref)
    assert_bit_equal(run_controllers(ON, x0, None, 500), ref)


# ------------------------------------------------------- simulate() == the controllers
@pytest.mark.parametrize('progress', [0.0, 0.3, 0.5, 0.9, 1.0])
def test_simulate_with_contacts_equals_controllers_bit_for_bit(progress):
    p = ON.replace(min_swing_progress=progress)
    rng = np.random.default_rng(int(progress * 10))
    x0 = random_initial_positions(p, 1, seed=7)[0]
    contacts = rng.random((800, 6)) < 0.7
    sim = simulate(p, steps=800, initial_positions=x0, contacts=contacts)
    assert_bit_equal(run_controllers(p, x0, contacts, 800), sim)
    if progress < 1.0:  # the contacts changed the walk
        assert not np.array_equal(sim.phase, simulate(p, steps=800,
                                                      initial_positions=x0).phase)


def test_contacts_everywhere_shorten_every_swing():
    x0 = random_initial_positions(ON, 1, seed=8)[0]
    off = swing_ticks(simulate(ON, steps=2000, initial_positions=x0))
    on = swing_ticks(simulate(ON, steps=2000, initial_positions=x0,
                              contacts=np.ones((2000, 6), dtype=bool)))
    assert np.mean(on) < 0.7 * np.mean(off)


def test_batches_and_per_run_parameters_equal_single_runs():
    runs = [ON, Params(), ON.replace(min_swing_progress=0.8)]
    starts = random_initial_positions(ON, 3, seed=9)
    contacts = np.random.default_rng(1).random((3, 400, 6)) < 0.6
    batch = simulate(runs, steps=400, initial_positions=starts, contacts=contacts)
    summary = simulate(runs, steps=400, initial_positions=starts, contacts=contacts,
                       summary=True)
    for i, p in enumerate(runs):
        single = simulate(p, steps=400, initial_positions=starts[i], contacts=contacts[i])
        assert_bit_equal(batch.run(i), single)
        assert_bit_equal(single, run_controllers(p, starts[i], contacts[i], 400))
        lifts = np.flatnonzero(np.diff(single.phase[:, 0].astype(int)) == 1) + 1
        assert summary.run(i).lift_off[0].tolist() == lifts.tolist()
    # one (steps, 6) array is used for every run of a batch
    shared = simulate(ON, steps=400, initial_positions=starts, contacts=contacts[0])
    assert_bit_equal(shared.run(2), simulate(ON, steps=400, initial_positions=starts[2],
                                             contacts=contacts[0]))


@pytest.mark.parametrize('contacts, match', [
    (np.ones((10, 6)) * 0.5, 'booleans'),
    (np.ones((11, 6), dtype=bool), r'shape \(10, 6\)'),
    (np.ones((10, 5), dtype=bool), r'shape \(10, 6\)'),
])
def test_bad_contacts_are_refused_naming_what_is_allowed(contacts, match):
    with pytest.raises(ParameterError, match=match):
        simulate(ON, steps=10, initial_positions=np.zeros(6), contacts=contacts)
