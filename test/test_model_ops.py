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

"""``model.ops`` on Python scalars gives exactly NumPy's result (value, sign of zero, NaN).

The reference is NumPy itself, on 0-d arrays and inside 16-element arrays (NumPy's SIMD
loops); every mechanism is then checked the same way, Python floats against arrays, so
a leg node (scalars) and the batch simulator (arrays) stay bit-identical.
"""

import itertools
import math
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from leg_controller.model import mechanisms as mech
from leg_controller.model import ops, Params

pytestmark = pytest.mark.unit

SPECIAL = [0.0, -0.0, 1.0, -1.0, 20.0, -20.0, 0.5, 2.5, -2.5, math.inf, -math.inf, math.nan]
FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64)


def same(a: Any, b: Any) -> bool:
    """Return True when two float results are bit-identical (NaN equals NaN)."""
    a, b = float(a), float(b)
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)


def numpy_results(fn: Any, *args: float, scalars: int = 0) -> list:
    """Return NumPy's answers: on 0-d arrays and on element 5 of 16-element arrays.

    The last ``scalars`` arguments stay Python floats (clip's bounds, as the model passes
    them: NumPy's clip treats a tie of zeros differently when its bounds are arrays).
    """
    n = len(args) - scalars
    with np.errstate(all='ignore'):
        return [fn(*(np.asarray(a) for a in args[:n]), *args[n:]),
                fn(*(np.full(16, a) for a in args[:n]), *args[n:])[5]]


BINARY = [(ops.minimum, np.minimum), (ops.maximum, np.maximum), (ops.add, np.add),
          (ops.multiply, np.multiply)]


@pytest.mark.parametrize('op,ref', BINARY, ids=lambda f: getattr(f, '__name__', ''))
def test_binary_ops_on_special_values_equal_numpy(op, ref):
    for a, b in itertools.product(SPECIAL, repeat=2):
        got = op(a, b)
        assert type(got) is float, (a, b)  # the Python branch was taken
        for want in numpy_results(ref, a, b):
            assert same(got, want), f'{op.__name__}({a!r}, {b!r}) = {got!r}, numpy {want!r}'


@pytest.mark.parametrize('op,ref', BINARY[:2] + BINARY[3:], ids=lambda f: f.__name__)
def test_a_bool_second_argument_counts_as_zero_or_one(op, ref):
    for a, b in itertools.product(SPECIAL, (False, True)):
        for want in numpy_results(ref, a, b):
            assert same(op(a, b), want), (a, b)


def test_clip_on_special_values_equals_numpy():
    for x, lo, hi in itertools.product(SPECIAL, repeat=3):
        got = ops.clip(x, lo, hi)
        assert type(got) is float
        for want in numpy_results(ops.np_clip, x, lo, hi, scalars=2):
            assert same(got, want), f'clip({x!r}, {lo!r}, {hi!r}) = {got!r}, numpy {want!r}'


def test_rint_rounds_half_to_even_with_the_sign_of_the_argument():
    values = SPECIAL + [0.49999999999999994, -0.2, 1.5, -1.5, 3.5, 2.0 ** 52 + 0.5, 1e300]
    for x in values:
        for want in numpy_results(np.rint, x):
            assert same(ops.rint(x), want), x


def test_logical_not_and_asarray_keep_python_types():
    assert ops.logical_not(True) is False and ops.logical_not(False) is True
    assert ops.asarray(1.5) == 1.5 and type(ops.asarray(1.5)) is float
    np.testing.assert_array_equal(ops.logical_not(np.array([True, False])), [False, True])
    assert isinstance(ops.asarray([1.0, 2.0]), np.ndarray)


@settings(max_examples=500, deadline=None)
@given(FLOATS, FLOATS, FLOATS)
def test_ops_on_random_floats_equal_numpy(a, b, c):
    for op, ref in BINARY:
        for want in numpy_results(ref, a, b):
            assert same(op(a, b), want), (op.__name__, a, b)
    for want in numpy_results(ops.np_clip, a, b, c, scalars=2):
        assert same(ops.clip(a, b, c), want), (a, b, c)
    for want in numpy_results(np.rint, a):
        assert same(ops.rint(a), want), a


def test_arrays_and_out_go_to_numpy():
    out = np.empty(3)
    got = ops.minimum(np.array([1.0, -0.0, 3.0]), 0.0, out=out)
    assert got is out
    assert np.signbit(out).tolist() == [False, False, False]
    assert isinstance(ops.maximum(np.float64(1.0), 2.0), np.floating)


# The mechanisms: Python floats (a leg node) against arrays (the batch simulator).
P = Params()
A = P.amplitude_mm
POS = st.one_of(st.sampled_from([0.0, -0.0, P.pep_mm, P.aep_mm, P.pep_cap_mm]),
                st.floats(-30.0, 30.0, width=64))
RATIO = st.floats(0.01, 2.0, width=64)
SWING = st.booleans()


def check_mechanism(fn: Any, *args: Any) -> None:
    """``fn`` on Python scalars equals ``fn`` on 1- and 16-element arrays, bit for bit."""
    got = fn(*args)
    for g in (got if isinstance(got, tuple) else (got,)):
        assert type(g) in (float, bool), (fn, args, type(g))  # computed without NumPy
    for n in (1, 16):
        arrays = [np.full(n, a, dtype=bool if type(a) is bool else np.float64) for a in args]
        want = fn(*arrays)
        want = want if isinstance(want, tuple) else (want,)
        got_t = got if isinstance(got, tuple) else (got,)
        for g, w in zip(got_t, want):
            assert same(g, np.asarray(w).reshape(-1)[0]), (fn.__name__, args, g, w)


@settings(max_examples=300, deadline=None)
@given(SWING, SWING, POS, POS, POS, RATIO, RATIO, POS)
def test_every_mechanism_is_bit_identical_on_python_floats_and_arrays(
        swing, swing2, x, r, y, q, q2, follow):
    u = mech.normalised_position(x, P.pep_mm, A)
    check_mechanism(lambda a: mech.normalised_position(a, P.pep_mm, A), x)
    check_mechanism(mech.neutral_position, q)
    check_mechanism(lambda a: mech.contra_po_position(a, P.contra_po_floor), q2)
    check_mechanism(lambda s: mech.inhibition_during_swing(s, P.m1_shift_mm), swing)
    check_mechanism(lambda s, rr: mech.excitation_at_stance_start(
        s, rr, P.m2_onset_mm, P.m2_width_mm, P.m2_shift_mm), swing, abs(r))
    check_mechanism(lambda s, uu, e: mech.position_dependent_excitation(
        s, uu, e, P.m3_ipsi_gain * A, P.m3_width, P.m3_inhibition), swing, u,
        float(mech.neutral_position(q)))
    check_mechanism(lambda s, uu, po: mech.contralateral_excitation(s, uu, po, 0.5, A),
                    swing, u, float(mech.contra_po_position(q2, P.contra_po_floor)))
    check_mechanism(lambda s, uu, xx, o: mech.aep_target(
        s, uu, xx, o, -20.0, P.target_gap_mm, P.target_fixed_mm), swing, u, x, follow)
    check_mechanism(lambda a, b, c: mech.effective_pep(P.pep_mm, a, b, c, -0.0, 0.0, b,
                                                       P.pep_cap_mm), -abs(x), abs(r), y)
    check_mechanism(lambda s, xx, rr, pe, ae: mech.transition(
        s, xx, rr, pe, ae, P.min_stroke_mm, P.pep_limit_mm), swing, x, abs(r), y, follow)
    check_mechanism(lambda c, xx, lo, ae: mech.contact_touchdown(c, xx, lo, ae, 0.5),
                    swing2, x, y, follow)
    check_mechanism(lambda s, xx, rr: mech.move(s, xx, rr, 0.6, 1.2), swing, x, abs(r))
    check_mechanism(lambda s, xx: mech.initial_retracted(s, xx, P.aep_mm), swing, x)
    check_mechanism(mech.portable_tanh, (y - x) / 0.7)
