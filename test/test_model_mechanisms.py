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

"""Each mechanism's form (MODEL.md, "Mechanisms") and its scalar/array bit-identity."""

import math

import numpy as np
import pytest

from leg_controller.model import mechanisms as mech
from leg_controller.model import Params

pytestmark = pytest.mark.unit

P = Params()
A = P.amplitude_mm


def test_portable_tanh_matches_math_tanh():
    z = np.random.default_rng(0).uniform(-30.0, 30.0, 200_000)
    z[:4] = [0.0, -0.0, 1e-300, -1e-12]
    t = mech.portable_tanh(z)
    ref = np.array([math.tanh(v) for v in z])
    assert np.max(np.abs(t - ref)) < 1e-15


@pytest.mark.parametrize('n', [1, 3, 7, 8, 9, 31, 1000])
def test_portable_tanh_is_bit_identical_on_scalars_and_arrays(n):
    z = np.random.default_rng(n).uniform(-10.0, 10.0, n)
    arr = mech.portable_tanh(z)
    for i in range(n):
        assert float(mech.portable_tanh(float(z[i]))) == arr[i]
        assert float(mech.portable_tanh(np.float64(z[i]))) == arr[i]
    # the same values inside a larger, differently shaped array
    big = mech.portable_tanh(np.tile(z, (3, 1)).T)
    assert np.array_equal(big[:, 2], arr)


def test_m1_inhibition_only_while_sender_swings():
    assert mech.inhibition_during_swing(True, 8.0) == -8.0
    assert mech.inhibition_during_swing(False, 8.0) == 0.0
    out = mech.inhibition_during_swing(np.array([True, False]), 8.0)
    assert out.tolist() == [-8.0, 0.0]


def test_m2_window_in_retracted_distance():
    r = np.array([0.0, 0.99, 1.0, 2.5, 4.0, 4.01])
    out = mech.excitation_at_stance_start(False, r, 1.0, 3.0, 4.0)
    assert out.tolist() == [0.0, 0.0, 4.0, 4.0, 4.0, 0.0]
    assert mech.excitation_at_stance_start(True, 2.0, 1.0, 3.0, 4.0) == 0.0


def test_m3_neutral_at_et_excites_behind_inhibits_in_front():
    gain = P.m3_ipsi_gain * A
    u_et = mech.neutral_position(0.5)
    assert u_et == 0.5
    f = mech.position_dependent_excitation
    assert f(False, 0.5, u_et, gain, P.m3_width, P.m3_inhibition) == 0.0
    behind = f(False, 0.1, u_et, gain, P.m3_width, P.m3_inhibition)
    assert 0.0 < behind <= gain
    assert behind == pytest.approx(gain * math.tanh(0.4 / 0.15), abs=1e-12)
    front = f(False, 1.0, u_et, gain, P.m3_width, P.m3_inhibition)
    assert front == pytest.approx(-P.m3_inhibition * gain)  # inhibition is capped
    assert f(True, 0.1, u_et, gain, P.m3_width, P.m3_inhibition) == 0.0  # swing: none
    # ET moves rostrally with speed and stays inside [0.05, 0.95]
    assert mech.neutral_position(np.array([0.01, 0.3, 1.0])).tolist() == [0.05, 0.3, 0.95]


def test_m4_triangle_excites_leading_leg_only():
    u_po = mech.contra_po_position(0.5, 0.0)
    u = np.linspace(-0.2, 1.0, 121)
    s = mech.contralateral_excitation(False, u, u_po, 1.0, A)
    assert np.all(s[(u < 0.0) | (u > u_po)] == 0.0)
    assert np.all(s >= 0.0)
    # peak where the two lines meet: A (uPO - u) / uPO = u A  ->  u = uPO / (1 + uPO)
    u_peak = u_po / (1.0 + u_po)
    assert u[np.argmax(s)] == pytest.approx(u_peak, abs=0.01)
    assert s.max() == pytest.approx(u_peak * A, abs=0.2)
    # never more than the sender's distance from its own PEP (u * A)
    assert np.all(s <= np.maximum(u, 0.0) * A + 1e-12)
    half = mech.contralateral_excitation(False, u, u_po, 0.5, A)
    assert np.allclose(half, 0.5 * s)
    assert mech.contralateral_excitation(True, 0.2, u_po, 1.0, A) == 0.0
    # the floor moves PO towards the midpoint at slow speeds
    assert mech.contra_po_position(0.1, 0.5) == 0.5


def test_m5_target_blends_fixed_and_follow():
    f = mech.aep_target
    # sender (front leg, origin 0) at its PEP in stance: follow its foot, 2 mm behind
    at_pep = f(False, 0.0, P.pep_mm, 0.0, -20.0, P.target_gap_mm, P.target_fixed_mm)
    assert at_pep == pytest.approx(P.pep_mm + 0.0 - 2.0 + 20.0)
    # sender at its AEP, or swinging: the fixed forward target
    assert f(False, 1.0, P.aep_mm, 0.0, -20.0, 2.0, 11.0) == 11.0
    assert f(True, 0.3, -4.0, 0.0, -20.0, 2.0, 11.0) == 11.0
    # never beyond the fixed target
    assert f(False, 0.0, 30.0, 0.0, -20.0, 2.0, 11.0) == 11.0


def test_effective_pep_sum_and_clamp():
    unclamped, pep = mech.effective_pep(-10.0, -8.0, 4.0, 3.0, 0.0, 4.0, 5.0, 5.0)
    assert unclamped == pytest.approx(-2.0) and pep == pytest.approx(-2.0)
    unclamped, pep = mech.effective_pep(-10.0, 0.0, 4.0, 10.0, 0.0, 4.0, 5.0, 5.0)
    assert unclamped == pytest.approx(13.0) and pep == 5.0


def test_transition_rules():
    # transition(swing, x, r, PEP', AEP', min_stroke, pep_limit); MODEL.md step 2.
    t = mech.transition
    assert bool(t(False, -10.5, 20.0, -10.0, 10.0, 5.0, -18.0))      # behind PEP': lift off
    assert not bool(t(False, -10.0, 20.0, -10.0, 10.0, 5.0, -18.0))  # strictly behind only
    assert bool(t(False, -18.0, 0.0, -30.0, 10.0, 5.0, -18.0))   # mechanical limit, any r
    assert bool(t(True, 10.0, 0.0, -10.0, 10.0, 5.0, -18.0))     # not yet past AEP': swing
    assert not bool(t(True, 10.2, 0.0, -10.0, 10.0, 5.0, -18.0))  # past AEP': touch down
    # behind PEP' but not yet min_stroke retracted since touch-down: keep standing
    assert not bool(t(False, 0.0, 4.999, 5.0, 10.0, 5.0, -18.0))
    assert bool(t(False, 0.0, 5.0, 5.0 + 1e-9, 10.0, 5.0, -18.0))  # r >= min_stroke: lift
    # arrays, bool and uint8 phases alike
    got = t(np.array([0, 0, 1], dtype=np.uint8), np.array([0.0, 0.0, 0.0]),
            np.array([1.0, 6.0, 0.0]), 4.0, 10.0, 5.0, -18.0)
    assert got.tolist() == [0, 1, 1]


def test_touchdown_below_cap_does_not_lift_before_min_stroke():
    """A leg that targeting lands below ``aep - min_stroke`` retracts min_stroke first.

    Reproduces the flaw of the first specification (MODEL.md step 2): with the AEP target at
    2 mm (below the cap 10 - 5 = 5 mm) and an excited PEP' at the cap, the old rule
    ``x < PEP'`` lifted the leg on the first stance tick. Now it stands until it has
    retracted ``min_stroke_mm`` (5 mm at vr dt = 0.25 mm: 20 ticks).
    """
    p = Params()
    vr_step = 0.25
    x, r, swing = 2.2, 0.0, False   # just touched down past an AEP' of 2 mm
    pep_eff = p.pep_cap_mm         # fully excited: PEP' at the cap, 5 mm
    assert x < pep_eff             # the old rule would lift off at once
    ticks = 0
    while not swing:
        swing = bool(mech.transition(False, x, r, pep_eff, 2.0, p.min_stroke_mm,
                                     p.pep_limit_mm))
        if not swing:
            x, r = (float(v) for v in mech.move(False, x, r, vr_step, 1.0))
            ticks += 1
    assert r >= p.min_stroke_mm
    assert ticks == 20
    assert x == pytest.approx(2.2 - 20 * vr_step)


def test_move_and_retracted_distance():
    x, r = mech.move(np.array([False, True]), np.array([0.0, 0.0]), np.array([2.0, 3.0]),
                     0.25, 0.5)
    assert x.tolist() == [-0.25, 0.5]
    assert r.tolist() == [2.25, 0.0]
    assert float(mech.initial_retracted(False, 6.0, 10.0)) == 4.0
    assert float(mech.initial_retracted(True, 6.0, 10.0)) == 0.0
