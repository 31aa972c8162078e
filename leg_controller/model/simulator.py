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

"""The vectorised reference simulator: all six legs of N independent runs at once."""

from typing import Optional

import numpy as np
import numpy.typing as npt

from leg_controller.model import mechanisms as mech
from leg_controller.model.coordination import coordinate, Receiver, receiver_constants, Senders
from leg_controller.model.params import ParameterError, Params
from leg_controller.model.topology import (
    CAUDAL_INDEX, CONTRA_INDEX, HAS_CAUDAL, HAS_CONTRA, HAS_ROSTRAL, NUM_LEGS, ROSTRAL_INDEX,
    SEGMENT_OF_LEG)
from leg_controller.model.trajectory import Trajectory

_ROLE_GATHER = (
    ('rostral', ROSTRAL_INDEX, HAS_ROSTRAL > 0.5),
    ('caudal', CAUDAL_INDEX, HAS_CAUDAL > 0.5),
    ('contra', CONTRA_INDEX, HAS_CONTRA > 0.5),
)


def random_initial_positions(params: Params, batch: int,
                             seed: Optional[int] = None) -> npt.NDArray[np.float64]:
    """Return ``batch`` random starts, shape (batch, 6), uniform in [pep_mm, aep_mm] (mm)."""
    rng = np.random.default_rng(seed)
    return rng.uniform(params.pep_mm, params.aep_mm, size=(batch, NUM_LEGS))


def _as_starts(params: Params, initial_positions: Optional[npt.ArrayLike],
               initial_phases: Optional[npt.ArrayLike], batch: Optional[int],
               seed: Optional[int]) -> tuple:
    if batch is not None and (isinstance(batch, bool) or not isinstance(batch, (int, np.integer))
                              or batch < 1):
        raise ParameterError(f'batch = {batch!r} must be a positive integer or None')
    if initial_positions is None:
        if batch is None:
            raise ParameterError('simulate() needs initial_positions, or batch (with an '
                                 'optional seed) for random starts')
        x0 = random_initial_positions(params, int(batch), seed)
        batched = True
    else:
        x0 = np.array(initial_positions, dtype=np.float64)
        if x0.shape == (NUM_LEGS,):
            batched = batch is not None
            x0 = np.broadcast_to(x0, (int(batch) if batch else 1, NUM_LEGS)).copy()
        elif x0.ndim == 2 and x0.shape[1] == NUM_LEGS:
            if batch is not None and batch != x0.shape[0]:
                raise ParameterError(f'batch = {batch} does not match initial_positions with '
                                     f'{x0.shape[0]} rows')
            batched = True
        else:
            raise ParameterError(f'initial_positions must have shape (6,) or (N, 6) in leg '
                                 f'order L1 L2 L3 R1 R2 R3, got {x0.shape}')
    if not np.all(np.isfinite(x0)):
        raise ParameterError('initial_positions must be finite (mm)')
    if initial_phases is None:
        swing0 = np.zeros(x0.shape, dtype=bool)
    else:
        ph = np.asarray(initial_phases)
        if ph.dtype.kind not in 'biu' or not np.all((ph == 0) | (ph == 1)):
            raise ParameterError('initial_phases must be 0 (stance) or 1 (swing) per leg')
        try:
            swing0 = np.broadcast_to(ph.astype(bool), x0.shape).copy()
        except ValueError:
            raise ParameterError(f'initial_phases shape {ph.shape} does not match '
                                 f'initial_positions shape {x0.shape}') from None
    return x0, swing0, batched


def simulate(params: Params, *, steps: int,
             initial_positions: Optional[npt.ArrayLike] = None,
             initial_phases: Optional[npt.ArrayLike] = None,
             batch: Optional[int] = None, seed: Optional[int] = None) -> Trajectory:
    """Run the model for ``steps`` ticks from given (or random) starts.

    Args:
        params: the model parameters (update order, speeds, mechanisms).
        steps: number of model updates; the trajectory has ``steps + 1`` ticks (tick 0 is
            the initial state, tick k the state after k updates, as in Box 2).
        initial_positions: mm, leg frame, shape (6,) for one run or (N, 6) for N runs, leg
            order L1 L2 L3 R1 R2 R3. ``None`` draws ``batch`` random starts uniformly in
            [pep_mm, aep_mm] from ``np.random.default_rng(seed)``. A (6,) start with
            ``batch=N`` is repeated N times.
        initial_phases: 0 (stance) or 1 (swing) per leg, broadcastable to the positions;
            default all stance. Stance legs start with ``r = max(aep - x, 0)`` (as if they
            touched down at the intrinsic AEP).
        batch: number of runs N (see above), or ``None``.
        seed: seed of the random starts.

    Returns:
        A :class:`Trajectory` with arrays of shape (T, 6) for one run or (N, T, 6) for a
        batch (``T = steps + 1``). Deterministic: equal inputs give bit-identical output.
        The arrays are views of one (T, 6, N) block per field (tick-major storage, which
        keeps the simulation cache-friendly); use ``np.ascontiguousarray`` if needed.

    """
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
        raise ParameterError(f'steps = {steps!r} must be a non-negative integer')
    x0, swing0, batched = _as_starts(params, initial_positions, initial_phases, batch, seed)
    n = x0.shape[0]
    t = int(steps) + 1
    # Internal layout (T, 6, N): a tick is one contiguous block and gathering a role's
    # senders is a copy of whole rows. The returned arrays are (N, T, 6) views of it.
    pos = np.empty((t, NUM_LEGS, n), dtype=np.float64)
    phase = np.empty((t, NUM_LEGS, n), dtype=np.uint8)
    pep_th = np.empty((t, NUM_LEGS, n), dtype=np.float64)
    aep_th = np.empty((t, NUM_LEGS, n), dtype=np.float64)

    col = (slice(None), None)  # per-leg constants as (6, 1) columns
    vr = params.retraction_velocities_mm_s()
    vr_step = (vr * params.dt_s)[col]
    vp_step = params.protraction_velocity_mm_s * params.dt_s
    speed_ratio = (vr / params.protraction_velocity_mm_s)[col]
    origins = np.asarray(params.segment_origin_mm, dtype=np.float64)[SEGMENT_OF_LEG][col]
    rec = receiver_constants(params, SEGMENT_OF_LEG)
    receiver = Receiver(rec.origin_mm[col], rec.m2_contra_shift_mm[col], rec.m4_strength[col])

    pos[0] = x0.T
    phase[0] = swing0.T
    pep_th[0] = params.pep_mm
    aep_th[0] = params.aep_mm
    r = np.ascontiguousarray(mech.initial_retracted(swing0.T, x0.T, params.aep_mm))

    # The senders' state as each receiver sees it: one gather per field for all three roles
    # (rows 0-5 rostral, 6-11 caudal, 12-17 contra) into buffers that the Senders of the
    # three roles view, so they are built once. Constants of the senders (speed ratio,
    # origin, and the two points derived from the speed ratio) are gathered once too.
    index = np.concatenate([idx for _, idx, _ in _ROLE_GATHER])
    g_x = np.empty((3 * NUM_LEGS, n), dtype=np.float64)
    g_r = np.empty((3 * NUM_LEGS, n), dtype=np.float64)
    g_s = np.empty((3 * NUM_LEGS, n), dtype=np.uint8)
    roles = {}
    for j, (name, idx, present) in enumerate(_ROLE_GATHER):
        rows = slice(j * NUM_LEGS, (j + 1) * NUM_LEGS)
        q = speed_ratio[idx]
        roles[name] = Senders(
            present=True if present.all() else present.astype(np.float64)[col],
            swing=g_s[rows], position_mm=g_x[rows], retracted_mm=g_r[rows], speed_ratio=q,
            origin_mm=origins[idx], neutral_u=mech.neutral_position(q),
            po_u=mech.contra_po_position(q, params.contra_po_floor))
    rostral, caudal, contra = roles['rostral'], roles['caudal'], roles['contra']
    take = np.take

    def gather(x: npt.NDArray[np.float64], swing: npt.NDArray[np.uint8],
               r: npt.NDArray[np.float64]) -> None:
        # mode='clip' (the indices are in range anyway): with out=, the default mode='raise'
        # goes through a buffered copy that is ~5x slower.
        take(x, index, axis=0, out=g_x, mode='clip')
        take(r, index, axis=0, out=g_r, mode='clip')
        take(swing, index, axis=0, out=g_s, mode='clip')

    pep_limit = params.pep_limit_mm
    min_stroke = params.min_stroke_mm
    if params.update_order != 'sequential':
        for k in range(1, t):
            x = pos[k - 1]
            gather(x, phase[k - 1], r)
            inf = coordinate(params, receiver, rostral, caudal, contra,
                             out_pep=pep_th[k], out_aep=aep_th[k])
            swing = mech.transition(phase[k - 1], x, r, inf.pep_threshold_mm,
                                    inf.aep_threshold_mm, min_stroke, pep_limit,
                                    out=phase[k])
            mech.move(swing, x, r, vr_step, vp_step, out=(pos[k], r))
    else:
        x = pos[0].copy()
        swing = phase[0].copy()
        for k in range(1, t):
            for i in range(NUM_LEGS):
                gather(x, swing, r)
                inf = coordinate(params, receiver, rostral, caudal, contra)
                s_i = mech.transition(swing[i], x[i], r[i], inf.pep_threshold_mm[i],
                                      inf.aep_threshold_mm[i], min_stroke, pep_limit)
                x_i, r_i = mech.move(s_i, x[i], r[i], vr_step[i], vp_step)
                swing[i] = s_i
                x[i] = x_i
                r[i] = r_i
                pep_th[k, i] = inf.pep_threshold_mm[i]
                aep_th[k, i] = inf.aep_threshold_mm[i]
            pos[k] = x
            phase[k] = swing
    pos_v, phase_v, pep_v, aep_v = (np.moveaxis(a, 2, 0) for a in (pos, phase, pep_th, aep_th))
    if not batched:
        return Trajectory(pos_v[0], phase_v[0], pep_v[0], aep_v[0], params.dt_s)
    return Trajectory(pos_v, phase_v, pep_v, aep_v, params.dt_s)
