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

from typing import Any, List, Literal, Optional, overload, Sequence, Union

import numpy as np
import numpy.typing as npt

from leg_controller.model import mechanisms as mech
from leg_controller.model.coordination import coordinate, Receiver, receiver_constants, Senders
from leg_controller.model.gaitstats import FootfallBatch
from leg_controller.model.params import ParameterError, Params, SPECS
from leg_controller.model.topology import (
    CAUDAL_INDEX, CONTRA_INDEX, HAS_CAUDAL, HAS_CONTRA, HAS_ROSTRAL, NUM_LEGS, ROSTRAL_INDEX,
    SEGMENT_OF_LEG)
from leg_controller.model.trajectory import Trajectory

_ROLE_GATHER = (
    ('rostral', ROSTRAL_INDEX, HAS_ROSTRAL > 0.5),
    ('caudal', CAUDAL_INDEX, HAS_CAUDAL > 0.5),
    ('contra', CONTRA_INDEX, HAS_CONTRA > 0.5),
)


SHARED_KEYS = ('dt_s', 'targeting', 'update_order')
"""Parameters that every run of one batch must share (they select code paths or the tick)."""


class RunParams:
    """Per-run parameters of a batch: each number an array over the runs.

    Numbers have shape (N,) (broadcasting against the simulator's (6, N) states), per-leg
    and per-segment lists shape (k, N); :data:`SHARED_KEYS` are the common scalar values.
    The derived values are computed with the same operations as :class:`Params`', so that
    run ``i`` sees exactly the numbers a single run with ``runs[i]`` sees.
    """

    def __init__(self, runs: Sequence[Params]) -> None:
        """Stack the values of ``runs`` (a non-empty sequence of :class:`Params`)."""
        if len(runs) == 0 or not all(isinstance(p, Params) for p in runs):
            raise ParameterError('per-run parameters must be a non-empty sequence of Params')
        self.runs = len(runs)
        for name, spec in SPECS.items():
            values = [getattr(p, name) for p in runs]
            if name in SHARED_KEYS:
                if any(v != values[0] for v in values):
                    raise ParameterError(
                        f'parameter {name!r} differs between runs of one batch; it must be '
                        f'shared (run such batches separately)')
                setattr(self, name, values[0])
            elif spec.kind == 'floats':
                setattr(self, name, np.array(values, dtype=np.float64).T.copy())
            elif spec.kind == 'float':
                setattr(self, name, np.array(values, dtype=np.float64))
            else:
                setattr(self, name, values[0] if all(v == values[0] for v in values)
                        else np.array(values))

    def __getattr__(self, name: str) -> Any:
        """Fail like a missing attribute (for type checkers: values are set dynamically)."""
        raise AttributeError(name)

    @property
    def amplitude_mm(self) -> Any:
        """Return ``aep_mm - pep_mm`` per run (mm)."""
        return self.aep_mm - self.pep_mm

    @property
    def pep_cap_mm(self) -> Any:
        """Return ``aep_mm - min_stroke_mm`` per run (mm)."""
        return self.aep_mm - self.min_stroke_mm

    def retraction_velocities_mm_s(self) -> npt.NDArray[np.float64]:
        """Return ``vr`` per leg and run, shape (6, N), in mm/s."""
        out: npt.NDArray[np.float64] = (self.retraction_ratio * self.protraction_velocity_mm_s
                                        * self.retraction_scale)
        return out


def random_initial_positions(params: Union[Params, RunParams], batch: int,
                             seed: Optional[int] = None) -> npt.NDArray[np.float64]:
    """Return ``batch`` random starts, shape (batch, 6), uniform in [pep_mm, aep_mm] (mm).

    With per-run parameters, run ``i`` is drawn in its own [pep_mm, aep_mm].
    """
    rng = np.random.default_rng(seed)
    if isinstance(params, RunParams):
        return rng.uniform(params.pep_mm[:, None], params.aep_mm[:, None],
                           size=(batch, NUM_LEGS))
    return rng.uniform(params.pep_mm, params.aep_mm, size=(batch, NUM_LEGS))


def _as_starts(params: Any, initial_positions: Optional[npt.ArrayLike],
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


def _as_contacts(contacts: npt.ArrayLike, steps: int, n: int,
                 batched: bool) -> npt.NDArray[np.bool_]:
    """Return ``contacts`` as a (steps, 6, N) bool block (the simulator's layout)."""
    c = np.asarray(contacts)
    if c.dtype.kind not in 'biu' or (c.dtype.kind != 'b' and not np.all((c == 0) | (c == 1))):
        raise ParameterError('contacts must be booleans (or 0/1) per tick and leg')
    if c.shape == (steps, NUM_LEGS):
        return np.ascontiguousarray(np.broadcast_to(c.astype(bool)[:, :, None],
                                                    (steps, NUM_LEGS, n)))
    if batched and c.shape == (n, steps, NUM_LEGS):
        return np.ascontiguousarray(np.moveaxis(c.astype(bool), 0, 2))
    wanted = f'({steps}, 6)' + (f' or ({n}, {steps}, 6)' if batched else '')
    raise ParameterError(f'contacts must have shape {wanted} (steps, leg order L1 L2 L3 R1 R2 '
                         f'R3), got {c.shape}')


@overload
def simulate(params: Union[Params, Sequence[Params]], *, steps: int,
             initial_positions: Optional[npt.ArrayLike] = None,
             initial_phases: Optional[npt.ArrayLike] = None,
             batch: Optional[int] = None, seed: Optional[int] = None,
             contacts: Optional[npt.ArrayLike] = None,
             summary: Literal[False] = False) -> Trajectory: ...


@overload
def simulate(params: Union[Params, Sequence[Params]], *, steps: int,
             initial_positions: Optional[npt.ArrayLike] = None,
             initial_phases: Optional[npt.ArrayLike] = None,
             batch: Optional[int] = None, seed: Optional[int] = None,
             contacts: Optional[npt.ArrayLike] = None,
             summary: Literal[True]) -> FootfallBatch: ...


def simulate(params: Union[Params, Sequence[Params]], *, steps: int,
             initial_positions: Optional[npt.ArrayLike] = None,
             initial_phases: Optional[npt.ArrayLike] = None,
             batch: Optional[int] = None, seed: Optional[int] = None,
             contacts: Optional[npt.ArrayLike] = None,
             summary: bool = False) -> Union[Trajectory, FootfallBatch]:
    """Run the model for ``steps`` ticks from given (or random) starts.

    Args:
        params: the model parameters (update order, speeds, mechanisms); or one
            :class:`Params` per run (a sequence of N): a batch of N runs in one call, run
            ``i`` bit-identical to a single run with ``params[i]`` (``dt_s``,
            ``targeting`` and ``update_order`` must be shared).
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
        contacts: optional foot contacts (sensory touch-down, used only where
            ``touchdown_from_contact`` is on): True/1 where a foot reports ground contact,
            shape (steps, 6) (for one run, or repeated for every run of a batch) or
            (N, steps, 6); row ``k`` is what the feet reported with the state of tick ``k``
            and is used by the update from tick ``k`` to ``k + 1`` (what a leg node holds
            when it computes that tick). ``None``: no contact (the AEP threshold alone).
        summary: keep only the lift-off and touch-down ticks of every leg and run (memory
            grows with the number of steps, not ticks) and return a
            :class:`~leg_controller.model.gaitstats.FootfallBatch`.

    Returns:
        A :class:`Trajectory` with arrays of shape (T, 6) for one run or (N, T, 6) for a
        batch (``T = steps + 1``). Deterministic: equal inputs give bit-identical output.
        The arrays are views of one (T, 6, N) block per field (tick-major storage, which
        keeps the simulation cache-friendly); use ``np.ascontiguousarray`` if needed.
        With ``summary=True`` a :class:`FootfallBatch` instead (always batched).

    """
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
        raise ParameterError(f'steps = {steps!r} must be a non-negative integer')
    per_run = not isinstance(params, Params)
    p: Any = params if isinstance(params, Params) else RunParams(list(params))
    if per_run:
        if batch is not None and batch != p.runs:
            raise ParameterError(f'batch = {batch} does not match the {p.runs} parameter sets')
        batch = p.runs
    if summary and p.update_order == 'sequential':
        raise ParameterError("summary=True needs update_order 'synchronous'")
    x0, swing0, batched = _as_starts(p, initial_positions, initial_phases, batch, seed)
    n = x0.shape[0]
    if per_run and n != p.runs:
        raise ParameterError(f'initial_positions have {n} rows for {p.runs} parameter sets')
    t = int(steps) + 1
    touch = None if contacts is None else _as_contacts(contacts, int(steps), n, batched)
    flag = p.touchdown_from_contact
    if touch is not None and isinstance(flag, np.ndarray):  # per run: mask the others
        touch &= flag.astype(bool)
    if touch is not None and not np.any(flag):
        touch = None  # touch-down from contact is off: the threshold rule alone
    # Internal layout (T, 6, N): a tick is one contiguous block and gathering a role's
    # senders is a copy of whole rows. The returned arrays are (N, T, 6) views of it. In
    # summary mode only two ticks are kept (previous and current, alternating).
    kept = 2 if summary else t
    pos = np.empty((kept, NUM_LEGS, n), dtype=np.float64)
    phase = np.empty((kept, NUM_LEGS, n), dtype=np.uint8)
    pep_th = np.empty((kept, NUM_LEGS, n), dtype=np.float64)
    aep_th = np.empty((kept, NUM_LEGS, n), dtype=np.float64)

    def col(a: Any) -> Any:
        """Per-leg constants (6,) as (6, 1) columns; per-run ones are (6, N) already."""
        a = np.asarray(a)
        return a[:, None] if a.ndim == 1 else a

    vr = p.retraction_velocities_mm_s()
    vr_step = col(vr * p.dt_s)
    vp_step = p.protraction_velocity_mm_s * p.dt_s
    speed_ratio = col(vr / p.protraction_velocity_mm_s)
    origins = col(np.asarray(p.segment_origin_mm, dtype=np.float64)[SEGMENT_OF_LEG])
    rec = receiver_constants(p, SEGMENT_OF_LEG)
    receiver = Receiver(col(rec.origin_mm), col(rec.m2_contra_shift_mm), col(rec.m4_strength))

    pos[0] = x0.T
    phase[0] = swing0.T
    pep_th[0] = p.pep_mm
    aep_th[0] = p.aep_mm
    r = np.ascontiguousarray(mech.initial_retracted(swing0.T, x0.T, p.aep_mm))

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
            present=True if present.all() else col(present.astype(np.float64)),
            swing=g_s[rows], position_mm=g_x[rows], retracted_mm=g_r[rows], speed_ratio=q,
            origin_mm=origins[idx], neutral_u=mech.neutral_position(q),
            po_u=mech.contra_po_position(q, p.contra_po_floor))
    rostral, caudal, contra = roles['rostral'], roles['caudal'], roles['contra']
    take = np.take

    def gather(x: npt.NDArray[np.float64], swing: npt.NDArray[np.uint8],
               r: npt.NDArray[np.float64]) -> None:
        # mode='clip' (the indices are in range anyway): with out=, the default mode='raise'
        # goes through a buffered copy that is ~5x slower.
        take(x, index, axis=0, out=g_x, mode='clip')
        take(r, index, axis=0, out=g_r, mode='clip')
        take(swing, index, axis=0, out=g_s, mode='clip')

    pep_limit = p.pep_limit_mm
    min_stroke = p.min_stroke_mm
    min_progress = p.min_swing_progress
    lift_off = np.ascontiguousarray(x0.T)  # where each leg's current swing began (mm)

    def touchdown(k: int, x: Any, aep: Any) -> Any:
        """Sensory touch-down of update ``k`` (None when off), as LegController.step."""
        if touch is None:
            return None
        return mech.contact_touchdown(touch[k - 1], x, lift_off, aep, min_progress)
    if summary:
        events: List[npt.NDArray[np.int32]] = []  # per tick: leg * N + run of the changes
        for k in range(1, t):
            a, b = (k - 1) % 2, k % 2
            x = pos[a]
            gather(x, phase[a], r)
            inf = coordinate(p, receiver, rostral, caudal, contra,
                             out_pep=pep_th[b], out_aep=aep_th[b])
            swing = mech.transition(phase[a], x, r, inf.pep_threshold_mm,
                                    inf.aep_threshold_mm, min_stroke, pep_limit,
                                    touchdown=touchdown(k, x, inf.aep_threshold_mm),
                                    out=phase[b])
            if touch is not None:
                lift_off = mech.lift_off_position(phase[a], swing, x, lift_off)
            mech.move(swing, x, r, vr_step, vp_step, out=(pos[b], r))
            events.append(np.flatnonzero(phase[b] != phase[a]).astype(np.int32))
        speed = np.mean(np.broadcast_to(col(vr), (NUM_LEGS, n)), axis=0)
        return FootfallBatch.from_tick_chunks(events, swing0.T.astype(np.uint8), t,
                                              float(p.dt_s), speed)
    if p.update_order != 'sequential':
        for k in range(1, t):
            x = pos[k - 1]
            gather(x, phase[k - 1], r)
            inf = coordinate(p, receiver, rostral, caudal, contra,
                             out_pep=pep_th[k], out_aep=aep_th[k])
            swing = mech.transition(phase[k - 1], x, r, inf.pep_threshold_mm,
                                    inf.aep_threshold_mm, min_stroke, pep_limit,
                                    touchdown=touchdown(k, x, inf.aep_threshold_mm),
                                    out=phase[k])
            if touch is not None:
                lift_off = mech.lift_off_position(phase[k - 1], swing, x, lift_off)
            mech.move(swing, x, r, vr_step, vp_step, out=(pos[k], r))
    else:
        x = pos[0].copy()
        swing = phase[0].copy()
        for k in range(1, t):
            for i in range(NUM_LEGS):
                gather(x, swing, r)
                inf = coordinate(p, receiver, rostral, caudal, contra)
                td_i = None if touch is None else mech.contact_touchdown(
                    touch[k - 1, i], x[i], lift_off[i], inf.aep_threshold_mm[i], min_progress)
                s_i = mech.transition(swing[i], x[i], r[i], inf.pep_threshold_mm[i],
                                      inf.aep_threshold_mm[i], min_stroke, pep_limit,
                                      touchdown=td_i)
                lift_off[i] = mech.lift_off_position(swing[i], s_i, x[i], lift_off[i])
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
        return Trajectory(pos_v[0], phase_v[0], pep_v[0], aep_v[0], p.dt_s)
    return Trajectory(pos_v, phase_v, pep_v, aep_v, p.dt_s)
