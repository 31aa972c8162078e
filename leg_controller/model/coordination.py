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

"""One receiver's effective thresholds from its neighbours: the single code path.

:func:`coordinate` turns the states of a receiver's three neighbour roles into its
effective PEP and AEP, calling each mechanism of :mod:`leg_controller.model.mechanisms`
exactly once per role. The per-leg controller (leg nodes) calls it with scalars; the batch
simulator calls it with arrays of shape (6, N) gathered so that row ``i`` holds the state
of leg ``i``'s neighbour in that role (N runs). Same function, same operation order:
bit-identical results. Shortcuts taken here are exact: a role that is always present
(``present is True``) is not multiplied by its mask, and mechanism 1c is not evaluated
while ``m1_contra_shift_mm`` is 0 (its shift is then ``-0.0``, the additive identity).

``params`` may also be the simulator's per-run parameter view, whose numbers are arrays of
shape (N,) (one value per run, broadcasting against the (6, N) states) and whose switches
(``targeting``) are shared by all runs: elementwise IEEE operations on an array of values
give, in each run, exactly what the same operations on that run's scalars give.
"""

from dataclasses import dataclass
import math
from typing import Any

import numpy as np

from leg_controller.model import mechanisms as mech, ops
from leg_controller.model.params import Params


@dataclass(frozen=True)
class Senders:
    """The state of the neighbours in one role, as the receiver(s) see it.

    Scalars for one receiver, or arrays broadcastable to the receivers' shape.

    Attributes:
        present: the neighbour exists and is heard from; absent ones contribute 0 and, for
            targeting, leave the intrinsic AEP.
        swing: the neighbour swings (True) or stands (False).
        position_mm: its position in its own frame (mm).
        retracted_mm: distance it retracted since its last touch-down (mm).
        speed_ratio: its ``q = vr / vp``.
        origin_mm: its frame origin on the body axis (mm).
        neutral_u: ``neutral_position(speed_ratio)`` if the caller has it already (the batch
            simulator computes it once per run), else ``None`` (computed here).
        po_u: ``contra_po_position(speed_ratio, contra_po_floor)`` likewise, or ``None``.

    ``present`` may be the Python constant ``True`` (every receiver hears this role): then
    the shifts are not multiplied by it, which is exact (``v * 1 == v``). ``swing`` may be
    bool or 0/1 integers (``uint8``, as in a :class:`~leg_controller.model.Trajectory`).

    """

    present: Any
    swing: Any
    position_mm: Any
    retracted_mm: Any
    speed_ratio: Any
    origin_mm: Any
    neutral_u: Any = None
    po_u: Any = None


@dataclass(frozen=True)
class Receiver:
    """Receiver-side constants (scalars for one leg, or (6,) arrays in leg order).

    Attributes:
        origin_mm: the receiver's frame origin on the body axis (mm).
        m2_contra_shift_mm: ``m2_shift_mm * m2_contra_strength[segment]``.
        m4_strength: ``m3_contra_strength[segment]``.

    """

    origin_mm: Any
    m2_contra_shift_mm: Any
    m4_strength: Any


@dataclass(frozen=True)
class Influences:
    """What :func:`coordinate` found: each mechanism's PEP shift and the thresholds (mm)."""

    m1_caudal_mm: Any
    m2_caudal_mm: Any
    m3_rostral_mm: Any
    m1_contra_mm: Any
    m2_contra_mm: Any
    m4_contra_mm: Any
    pep_unclamped_mm: Any
    pep_threshold_mm: Any
    aep_threshold_mm: Any


SHIFT_FIELDS = ('m1_caudal_mm', 'm2_caudal_mm', 'm3_rostral_mm', 'm1_contra_mm',
                'm2_contra_mm', 'm4_contra_mm', 'pep_unclamped_mm')
"""The fields of :class:`Influences` a leg publishes in its state, under these names.

``LegState`` carries them in this order (the thresholds it carries as the state's own
``pep_threshold`` / ``aep_threshold``)."""


def receiver_constants(params: Params, segment: Any, origin: Any = None) -> Receiver:
    """Return the :class:`Receiver` constants for a segment index (or an array of them)."""
    seg = np.asarray(segment)
    m2c = np.asarray(params.m2_contra_strength, dtype=np.float64)[seg]
    m4k = np.asarray(params.m3_contra_strength, dtype=np.float64)[seg]
    org = np.asarray(params.segment_origin_mm, dtype=np.float64)[seg]
    if isinstance(segment, int):  # one leg: Python floats (the fast path of model.ops)
        return Receiver(origin_mm=float(org) if origin is None else origin,
                        m2_contra_shift_mm=float(params.m2_shift_mm * m2c),
                        m4_strength=float(m4k))
    return Receiver(origin_mm=org if origin is None else origin,
                    m2_contra_shift_mm=params.m2_shift_mm * m2c,
                    m4_strength=m4k)


def _heard(value: Any, present: Any) -> Any:
    """Return ``value`` where the sender is present and 0 where it is not (exact)."""
    return value if present is True else value * present


def _is_off(shift: Any) -> bool:
    """Return True when a shift is +0.0 (for per-run arrays: in every run)."""
    if isinstance(shift, float):
        return shift == 0.0 and math.copysign(1.0, shift) > 0.0
    s = np.asarray(shift)
    return bool(np.all(s == 0.0) and not np.any(np.signbit(s)))


def coordinate(params: Params, receiver: Receiver, rostral: Senders, caudal: Senders,
               contra: Senders, *, out_pep: Any = None, out_aep: Any = None) -> Influences:
    """Return the receiver's mechanism shifts and effective thresholds for this tick.

    ``out_pep`` / ``out_aep``: optional arrays (of the receivers' shape) that receive the
    effective PEP and AEP, so that the batch simulator writes them straight into its
    trajectory; the returned :class:`Influences` then holds these arrays.
    """
    p = params
    amp = p.amplitude_mm
    # From the caudal neighbour: mechanisms 1 and 2 (rostrally directed).
    m1_c = _heard(mech.inhibition_during_swing(caudal.swing, p.m1_shift_mm), caudal.present)
    m2_c = _heard(mech.excitation_at_stance_start(
        caudal.swing, caudal.retracted_mm, p.m2_onset_mm, p.m2_width_mm,
        p.m2_shift_mm), caudal.present)
    # From the rostral neighbour: mechanism 3 (caudally directed) and targeting.
    u_r = mech.normalised_position(rostral.position_mm, p.pep_mm, amp)
    u_et = (mech.neutral_position(rostral.speed_ratio) if rostral.neutral_u is None
            else rostral.neutral_u)
    m3_r = _heard(mech.position_dependent_excitation(
        rostral.swing, u_r, u_et, p.m3_ipsi_gain * amp, p.m3_width, p.m3_inhibition),
        rostral.present)
    if p.targeting:
        present = rostral.present
        if present is True:
            aep = mech.aep_target(rostral.swing, u_r, rostral.position_mm, rostral.origin_mm,
                                  receiver.origin_mm, p.target_gap_mm, p.target_fixed_mm,
                                  out=out_aep)
        else:
            target = mech.aep_target(rostral.swing, u_r, rostral.position_mm,
                                     rostral.origin_mm, receiver.origin_mm, p.target_gap_mm,
                                     p.target_fixed_mm)
            # exact select: target where the rostral leg is present, else the intrinsic AEP
            aep = ops.add(target * present, p.aep_mm * ops.logical_not(present),
                          out=out_aep)
    else:
        aep = ops.add(p.aep_mm, 0.0 * rostral.position_mm, out=out_aep)
    # From the contralateral partner: mechanisms 1, 2 (contralateral versions) and 4.
    u_x = mech.normalised_position(contra.position_mm, p.pep_mm, amp)
    u_po = (mech.contra_po_position(contra.speed_ratio, p.contra_po_floor)
            if contra.po_u is None else contra.po_u)
    shift = p.m1_contra_shift_mm
    if _is_off(shift):
        # off: swing * -0.0 is -0.0 whatever the sender does, heard or not
        m1_x = mech.NO_SHIFT
    else:
        m1_x = _heard(mech.inhibition_during_swing(contra.swing, shift), contra.present)
    m2_x = _heard(mech.excitation_at_stance_start(
        contra.swing, contra.retracted_mm, p.m2_onset_mm, p.m2_width_mm,
        receiver.m2_contra_shift_mm), contra.present)
    m4_x = _heard(mech.contralateral_excitation(
        contra.swing, u_x, u_po, receiver.m4_strength, amp), contra.present)
    pep_unclamped, pep = mech.effective_pep(p.pep_mm, m1_c, m2_c, m3_r, m1_x, m2_x, m4_x,
                                            p.pep_cap_mm, out=out_pep)
    return Influences(m1_c, m2_c, m3_r, m1_x, m2_x, m4_x, pep_unclamped, pep, aep)
