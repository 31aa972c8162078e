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

"""The coordination mechanisms, one small pure function each (MODEL.md, "Mechanisms").

Every function works on Python/NumPy scalars and on NumPy arrays of any shape alike (the
arguments broadcast), and uses only IEEE-754 basic operations (``+ - * /``, comparisons,
``minimum``/``maximum``/``clip``, ``rint``, exact scaling by powers of two, table lookups).
Selections are written as exact arithmetic (``value * mask`` with a 0/1 mask: ``v * 1 == v``
and ``v * 0 == 0`` for finite ``v``) rather than ``np.where``, which is several times slower
on unpredictable masks.
That makes one and the same expression give bit-identical results on the scalar path of
a leg node and on the vectorised path of the batch simulator, on every CPU: the only
transcendental function the model needs, ``tanh``, is therefore computed by
:func:`portable_tanh` and not by ``np.tanh``/``math.tanh`` (whose SIMD and scalar
implementations differ in the last bit).
The elementwise operations go through :mod:`leg_controller.model.ops`, which computes them
with Python's operators on a leg's Python floats (the same IEEE operations, the same results,
at a fraction of a NumPy call's cost) and with NumPy on arrays.

Conventions: positions in mm in the leg's own frame, forward positive; ``u`` is a sender's
normalised position ``(x - pep) / A`` (1 at its AEP, 0 at its PEP); ``q = vr / vp`` its speed
ratio. A PEP shift is positive for excitation (earlier lift-off) and negative for inhibition.
Functions that return a PEP shift are *sender signals*: they depend only on the sender's
state and on parameters of the receiving segment, so a receiver adds them up locally.
"""

from decimal import Decimal, localcontext
import math
from typing import Any, Tuple, Union

import numpy as np
import numpy.typing as npt

from leg_controller.model import ops

ArrayLike = Union[float, np.floating, npt.NDArray[np.float64]]
BoolLike = Union[bool, np.bool_, npt.NDArray[np.bool_]]

# ------------------------------------------------------------------ portable tanh
_TANH_STEPS_PER_UNIT = 128  # table spacing h = 1/128 (a power of two: j * h is exact)
_TANH_SATURATION = 20.0  # tanh(20) = 1 - 8.5e-18 rounds to 1.0 in float64
# Taylor coefficients of tanh(r) = r - r**3/3 + 2 r**5/15 - ...; for |r| <= h/2 = 1/256 the
# first omitted term, 17 r**7 / 315, is below 8e-19.
_TANH_C3 = -1.0 / 3.0
_TANH_C5 = 2.0 / 15.0


def _tanh_table() -> npt.NDArray[np.float64]:
    """Return ``T`` with ``T[j + 2560] = tanh(j / 128)`` for ``j = -2560 .. 2560``.

    Odd-symmetric by construction (``T[2560 - j] = -T[2560 + j]`` exactly). Each value is
    correctly rounded to float64, computed with :mod:`decimal` (software arithmetic, 40
    significant digits), so the table is the same on every machine; built once, at import.
    """
    n = int(_TANH_SATURATION * _TANH_STEPS_PER_UNIT) + 1
    values = []
    with localcontext() as ctx:
        ctx.prec = 40
        for j in range(n):
            e = (Decimal(2 * j) / _TANH_STEPS_PER_UNIT).exp()
            values.append(float((e - 1) / (e + 1)))
    positive = np.array(values, dtype=np.float64)
    table = np.concatenate([-positive[:0:-1], positive])
    table.flags.writeable = False
    return table


_TANH_TABLE = _tanh_table()
_TANH_LIST = _TANH_TABLE.tolist()  # the same values as Python floats (the scalar path)
_TANH_TABLE_OFFSET = int(_TANH_SATURATION * _TANH_STEPS_PER_UNIT)


def _tanh_scalar(z: float) -> float:
    """Return :func:`portable_tanh` of one Python float, with Python's float operations."""
    c: float = ops.clip(z, -_TANH_SATURATION, _TANH_SATURATION)
    j: float = ops.rint(c * float(_TANH_STEPS_PER_UNIT))
    r = c - j * (1.0 / _TANH_STEPS_PER_UNIT)
    big_t: float = _TANH_LIST[int(j) + _TANH_TABLE_OFFSET]
    s = r * r
    t = r + (r * s) * (_TANH_C3 + _TANH_C5 * s)
    return (big_t + t) / (1.0 + big_t * t)


def portable_tanh(z: ArrayLike) -> Any:
    """Return ``tanh(z)`` computed with basic IEEE operations only (bit-reproducible).

    ``z`` is clipped to [-20, 20] (tanh is +-1.0 in float64 beyond), then reduced as
    ``z = j h + r`` with ``h = 1/128``, integer ``j = rint(z / h)`` and ``|r| <= h / 2``
    (both steps exact, as ``h`` is a power of two); the addition theorem gives
    ``tanh(j h + r) = (T_j + t) / (1 + T_j t)`` with ``T_j = tanh(j h)`` from a correctly
    rounded, odd-symmetric table and ``t = tanh(r)`` from its degree-5 Taylor polynomial.
    Odd symmetry is exact: ``portable_tanh(-z) == -portable_tanh(z)`` (except that both
    zeros give ``+0.0``). Absolute error below 1e-15 against ``math.tanh`` (at most about 4
    units in the last place). Works on scalars (a Python float gives a Python float, other
    scalars ``np.float64``) and arrays; 18 elementwise operations, the same on every path.
    """
    if type(z) is float:  # one leg's tick
        return _tanh_scalar(z)
    a = np.asarray(z, dtype=np.float64)
    if a.ndim == 0:  # NumPy scalars and 0-d arrays: the same path, as np.float64
        return np.float64(_tanh_scalar(float(a)))
    c = ops.np_clip(a, -_TANH_SATURATION, _TANH_SATURATION)
    # Arrays: the same operations in the same order, in place on this function's own
    # temporaries (every intermediate has the shape of z), which saves most allocations.
    j = np.multiply(c, float(_TANH_STEPS_PER_UNIT))
    np.rint(j, out=j)
    index = j.astype(np.intp)
    index += _TANH_TABLE_OFFSET  # non-negative indices: take's fast path
    big_t = _TANH_TABLE.take(index)
    r = np.subtract(c, np.multiply(j, 1.0 / _TANH_STEPS_PER_UNIT, out=j), out=c)
    s = np.multiply(r, r, out=j)
    t = np.multiply(r, s)                      # r * s
    np.multiply(s, _TANH_C5, out=s)            # C5 * s
    np.add(s, _TANH_C3, out=s)                 # C3 + C5 * s
    np.multiply(t, s, out=t)                   # (r * s) * (C3 + C5 * s)
    np.add(r, t, out=t)                        # t = r + ...
    den = np.multiply(big_t, t, out=s)         # T * t
    np.add(den, 1.0, out=den)                  # 1 + T * t
    np.add(big_t, t, out=big_t)                # T + t
    return np.divide(big_t, den, out=big_t)


NO_SHIFT = -0.0
"""The shift of a mechanism that is off: ``inhibition_during_swing(s, 0.0)`` is ``-0.0``
for every ``s`` (the additive identity, so :func:`effective_pep` may skip it)."""


# ---------------------------------------------------------------- building blocks
def normalised_position(position_mm: ArrayLike, pep_mm: float, amplitude_mm: float) -> Any:
    """Return ``u = (x - pep) / A``: 1 at the intrinsic AEP, 0 at the intrinsic PEP."""
    return (position_mm - pep_mm) / amplitude_mm


def neutral_position(speed_ratio: ArrayLike) -> Any:
    """Return ``uET = clamp(q, 0.05, 0.95)``: where mechanism 3 is neutral (Fig. 2, ET)."""
    return ops.minimum(ops.maximum(speed_ratio, 0.05), 0.95)


def contra_po_position(speed_ratio: ArrayLike, po_floor: float) -> Any:
    """Return ``uPO = clamp(max(q, floor), 0.001, 1)``: the PO point of mechanism 4."""
    return ops.minimum(ops.maximum(ops.maximum(speed_ratio, po_floor), 0.001), 1.0)


# ------------------------------------------------------------------- mechanisms
def inhibition_during_swing(sender_swing: BoolLike, shift_mm: float) -> Any:
    """Mechanism 1 (Fig. 1a): PEP shift ``-shift_mm`` while the sender swings, else 0.

    Ipsilateral caudal -> rostral with ``m1_shift_mm``; contralateral with
    ``m1_contra_shift_mm`` (0 = off).
    """
    return ops.asarray(sender_swing) * -shift_mm


def excitation_at_stance_start(sender_swing: BoolLike, retracted_mm: ArrayLike,
                               onset_mm: float, width_mm: float, shift_mm: ArrayLike) -> Any:
    """Mechanism 2 (Fig. 1b): PEP shift ``+shift_mm`` early in the sender's stance.

    Active while the sender is in stance with ``onset <= r <= onset + width`` (``r`` the
    distance it retracted since touch-down, so the onset is a delay inversely proportional to
    the retraction speed). Ipsilateral caudal -> rostral with ``m2_shift_mm``; contralateral
    with ``m2_shift_mm * m2_contra_strength[segment]``.
    """
    active = ops.logical_not(sender_swing) & (retracted_mm >= onset_mm) & (
        retracted_mm <= onset_mm + width_mm)
    return active * shift_mm


def position_dependent_excitation(sender_swing: BoolLike, u: ArrayLike, u_et: ArrayLike,
                                  gain_mm: float, width: float, inhibition: float) -> Any:
    """Mechanism 3 (Fig. 1c): rostral -> caudal ipsilateral, sender in stance.

    ``shift = gain_mm * max(tanh((uET - u) / width), -inhibition)`` with
    ``gain_mm = m3_ipsi_gain * A``: excitation grows as the sender retracts past its neutral
    position ET, a small inhibition while it is in front of it; 0 while the sender swings.
    """
    s = gain_mm * ops.maximum(portable_tanh((u_et - u) / width), -inhibition)
    return s * ops.logical_not(sender_swing)


def contralateral_excitation(sender_swing: BoolLike, u: ArrayLike, u_po: ArrayLike,
                             strength: ArrayLike, amplitude_mm: float) -> Any:
    """Mechanism 4 (Fig. 4 shaded triangles): each contralateral partner on the other.

    For a sender in stance with ``0 <= u <= uPO``:
    ``shift = k * min(A (uPO - u) / uPO, u A)``, else 0. The first term is the minimal line
    through (AEP of receiver, PEP of sender) and (PEP of receiver, PO of sender); the cap
    ``u A`` (never more than the sender's distance from its own PEP) makes the triangle, so
    only the leading leg of the pair is excited. ``k`` is ``m3_contra_strength[segment]``.

    As ``A > 0`` and ``uPO > 0``, the smaller of the two lines is negative exactly when ``u``
    is outside ``[0, uPO]`` (rounding keeps the signs), so the window is ``max(line, 0)``.
    """
    line = ops.minimum(amplitude_mm * (u_po - u) / u_po, u * amplitude_mm)
    return strength * ops.maximum(line, 0.0) * ops.logical_not(sender_swing)


def aep_target(sender_swing: BoolLike, sender_u: ArrayLike, sender_position_mm: ArrayLike,
               sender_origin_mm: ArrayLike, receiver_origin_mm: ArrayLike,
               gap_mm: float, fixed_mm: float, *, out: Any = None) -> Any:
    """Mechanism 5 (targeting): the receiver's effective AEP from its rostral neighbour.

    ``follow = (x_s + origin_s) - gap - origin_r`` puts the foot ``gap`` behind the rostral
    foot (body frame); the weight ``w = clamp(u, 0, 1)`` in the sender's stance and 1 in its
    swing blends it with the fixed forward target:
    ``AEP' = min(w * fixed + (1 - w) * follow, fixed)``. ``out``: optional result array.
    """
    follow = ((sender_position_mm + sender_origin_mm) - gap_mm) - receiver_origin_mm
    # max(clamp(u, 0, 1), swing) is 1 in swing and clamp(u, 0, 1) in stance.
    w = ops.maximum(ops.clip(sender_u, 0.0, 1.0), sender_swing)
    return ops.minimum(w * fixed_mm + (1.0 - w) * follow, fixed_mm, out=out)


# --------------------------------------------------------- thresholds and the step
def effective_pep(pep_mm: float, m1_caudal: ArrayLike, m2_caudal: ArrayLike,
                  m3_rostral: ArrayLike, m1_contra: ArrayLike, m2_contra: ArrayLike,
                  m4_contra: ArrayLike, cap_mm: float, *, out: Any = None) -> Tuple[Any, Any]:
    """Return ``(PEP' unclamped, PEP' clamped)``: the intrinsic PEP plus all shifts.

    The sum is taken in this fixed order on every path (floating-point addition is not
    associative); absent neighbours contribute 0. ``PEP'`` is clamped to at most
    ``cap_mm = aep - min_stroke``: no influence may lift a leg right after touch-down.
    ``out``: optional array for the clamped PEP.

    A term that is :data:`NO_SHIFT` (what mechanism 1c gives when it is off) is not added,
    which is exact, as ``v + (-0.0) == v`` for every ``v``.
    """
    total = pep_mm + m1_caudal
    for term in (m2_caudal, m3_rostral, m1_contra, m2_contra, m4_contra):
        if term is NO_SHIFT:
            continue
        if type(total) is np.ndarray and np.shape(term) == total.shape:
            np.add(total, term, out=total)  # in place on our own sum: same value
        else:
            total = total + term
    return total, ops.minimum(total, cap_mm, out=out)


def transition(swing: BoolLike, position_mm: ArrayLike, retracted_mm: ArrayLike,
               pep_eff_mm: ArrayLike, aep_eff_mm: ArrayLike, min_stroke_mm: float,
               pep_limit_mm: float, *, touchdown: Any = None, out: Any = None) -> Any:
    """Return the new phase (True = swing) after the threshold comparison of Box 2.

    In stance: lift off when ``x < PEP'`` and the leg has retracted at least
    ``min_stroke_mm`` since its last touch-down (``r >= min_stroke_mm``), or when
    ``x <= pep_limit`` (posterior mechanical limit, whatever ``r``). The stroke condition
    keeps the cap ``PEP' <= aep_mm - min_stroke_mm`` meaningful when targeting has put the
    touch-down point below the cap (MODEL.md, step 2). In swing: touch down when
    ``x > AEP'``. ``swing`` may be bool or 0/1 integers; ``out``: optional result array
    (bool or ``uint8``).

    Computed as ``(x < PEP' & r >= min_stroke) | x < nextafter(pep_limit, inf)`` (for
    floats, ``x <= a`` is ``x < nextafter(a, inf)``) and ``(lift | swing) ^ (swing & land)``
    (``lift`` in stance, ``not land`` in swing).

    ``touchdown``: optional extra touch-down condition (bool, broadcastable), what
    :func:`contact_touchdown` gives; a swinging leg where it is True touches down whatever
    its position. ``None`` (the default) is the threshold rule alone, unchanged.
    """
    # per-run limits (arrays, batch simulator) take np.nextafter: the same IEEE operation
    limit = (math.nextafter(pep_limit_mm, math.inf) if isinstance(pep_limit_mm, float)
             else np.nextafter(pep_limit_mm, np.inf))
    lift = ((position_mm < pep_eff_mm) & (retracted_mm >= min_stroke_mm)) | (
        position_mm < limit)
    land = position_mm > aep_eff_mm
    if touchdown is not None:
        land = land | touchdown
    if type(swing) is bool and type(lift) is bool and type(land) is bool and out is None:
        return (lift | swing) ^ (swing & land)  # one leg: Python bools, the same rule
    swing = np.asarray(swing)
    return np.bitwise_xor(lift | swing, swing & land, out=out)


def contact_touchdown(contact: BoolLike, position_mm: ArrayLike, lift_off_mm: ArrayLike,
                      aep_eff_mm: ArrayLike, min_progress: ArrayLike) -> Any:
    """Sensory touch-down (an extension of Box 2): True where ground contact ends a swing.

    A swinging leg that lifted off at ``lift_off_mm`` and is at ``position_mm`` has done
    the fraction ``(x - lift_off) / (AEP' - lift_off)`` of its swing (0 at lift-off, 1 at
    the effective AEP ``aep_eff_mm``). Its foot's ``contact`` ends the swing once that
    fraction is at least ``min_progress`` (in [0, 1]); earlier contact (the foot still
    leaving the ground, or scraping it on the way up) is ignored. Written without a
    division, ``x - lift_off >= min_progress * (AEP' - lift_off)``, so an AEP' at or
    behind the lift-off point counts as done. Meaningful for swinging legs only: pass the
    result to :func:`transition` as ``touchdown``, which applies it in swing.
    """
    done = (position_mm - lift_off_mm) >= min_progress * (aep_eff_mm - lift_off_mm)
    if type(contact) is bool and type(done) is bool:
        return contact and done
    return np.logical_and(contact, done)


def lift_off_position(was_swing: BoolLike, swing: BoolLike, position_mm: ArrayLike,
                      lift_off_mm: ArrayLike) -> Any:
    """Return the lift-off position after a transition from ``was_swing`` to ``swing``.

    Where a stance leg has just lifted off it is ``position_mm`` (its last stance position,
    before it moves in the new phase), elsewhere ``lift_off_mm`` unchanged (a selection:
    exact). A leg that starts in swing takes its initial position as lift-off point.
    """
    if type(swing) is bool and type(was_swing) is bool:  # one leg (a node): no arrays
        return position_mm if swing and not was_swing else lift_off_mm
    started = np.logical_and(swing, np.logical_not(was_swing))
    return np.where(started, position_mm, lift_off_mm)


def move(swing: BoolLike, position_mm: ArrayLike, retracted_mm: ArrayLike,
         retraction_step_mm: ArrayLike, protraction_step_mm: ArrayLike, *,
         out: Any = None) -> Tuple[Any, Any]:
    """Return ``(x, r)`` after one tick of movement in the (new) phase.

    Stance: ``x - vr dt`` and ``r + vr dt``; swing: ``x + vp dt`` and ``r = 0`` (so ``r`` is
    0 at touch-down and counts the distance retracted since). The steps ``vr dt`` and
    ``vp dt`` are computed once by the caller, identically on every path. ``out``: optional
    pair of arrays ``(x, r)`` for the results (``r`` may be ``retracted_mm`` itself).
    """
    x_out, r_out = (None, None) if out is None else out
    stance = ops.logical_not(swing)
    # (vp dt * swing - vr dt * stance) is exactly +vp dt or -vr dt, and x + (-a) == x - a.
    x = ops.add(position_mm, protraction_step_mm * swing - retraction_step_mm * stance,
                out=x_out)
    r = ops.multiply(retracted_mm + retraction_step_mm, stance, out=r_out)
    return x, r


def initial_retracted(phase_swing: BoolLike, position_mm: ArrayLike, aep_mm: float) -> Any:
    """Return the initial ``r``: stance legs as if they touched down at the intrinsic AEP."""
    return ops.maximum(aep_mm - position_mm, 0.0) * ops.logical_not(phase_swing)
