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

"""Gait statistics from footfall events, pooled over recordings: model, bags and insects.

Every source is first turned into :class:`~leg_controller.model.events.Footfalls` (per leg,
the ticks of its lift-offs and touch-downs at a time resolution ``dt_s``): a simulated
:class:`Trajectory` through its phase transitions (:func:`footfalls_from_trajectory`), a
bag through the trajectory it holds, a footfall table
(:func:`leg_controller.analysis.footfalls.read_footfall_csv`) by rounding its times to the
resolution, and the simulator's summary mode directly (:class:`FootfallBatch`).
:func:`gait_statistics` then computes, pooled over one or several recordings (trials or
runs), the measures of :mod:`leg_controller.model.events` (the engine
:mod:`leg_controller.model.metrics` uses for one run):

- per leg: period, swing, stance and duty factor (stance ticks over cycle ticks, whole
  cycles only, pooled over the recordings);
- ``ipsi_phase``: lift-off phase of each rostral leg in the cycle of its caudal neighbour
  (pairs ``L2/L3 L1/L2 R2/R3 R1/R2``), ``contra_phase``: of each right leg in the cycle of
  its left partner (``R1/L1 R2/L2 R3/L3``), each pooled over its pairs and summarised by
  the circular mean in [0, 1) and the angular SD ``sqrt(-2 ln R) / (2 pi)`` (cycles);
- ``lag_slope`` / ``lag_intercept_s``: least-squares line of the ipsilateral lag (s)
  against the caudal leg's period (s), pooled over the four pairs;
- ``legs_in_swing``: fraction of ticks with 0..6 legs in swing, over the ticks at which
  every leg's state is known from the events (from the latest first event to the earliest
  last event of the six legs);
- ``speed_mm_s``: walking speed when the source knows it.

``after_s`` drops the transient as in :mod:`leg_controller.model.events`, and only ticks at
``>= after_s`` enter ``legs_in_swing``.
"""

from dataclasses import dataclass, field
import math
from typing import Any, Dict, List, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from leg_controller.model import events, metrics
from leg_controller.model.events import FootfallError, Footfalls
from leg_controller.model.topology import LEGS, NUM_LEGS
from leg_controller.model.trajectory import Trajectory


STAT_KEYS: Tuple[str, ...] = (
    'period_s', 'swing_s', 'stance_s', 'duty', 'ipsi_phase', 'contra_phase', 'lag_slope',
    'lag_intercept_s', 'legs_in_swing', 'speed_mm_s')
"""The statistics a target may name (keys of a statistics YAML)."""


def footfalls_from_trajectory(traj: Trajectory, label: str = '') -> List[Footfalls]:
    """Return the footfalls of each run of a trajectory (one element when unbatched).

    The events are the phase transitions (:func:`events.from_phase`); the speed
    is the mean over the legs of each leg's stance speed ``-(x[k] - x[k-1]) / dt`` (ticks
    where it stood both at ``k - 1`` and ``k``), i.e. the mean of the legs' ``vr``.
    """
    out = []
    for i, run in enumerate(metrics.map_runs(lambda t: t, traj)):
        stand = (run.phase[1:] == 0) & (run.phase[:-1] == 0)
        dx = -(run.position[1:] - run.position[:-1]) / run.dt
        per_leg = [float(np.mean(dx[stand[:, j], j])) for j in range(NUM_LEGS)
                   if np.any(stand[:, j])]
        speed = float(np.mean(per_leg)) if per_leg else float('nan')
        name = label if not traj.batched else f'{label}run {i}'
        out.append(events.from_phase(run.phase, run.dt, name, speed))
    return out


class FootfallBatch:
    """The footfalls of N simulated runs, as the simulator's summary mode keeps them.

    Stores per (leg, run) the ticks of its phase changes (int32, 4 bytes per event) and the
    initial phase; the kind of each event follows from the alternation. :meth:`run` gives
    run ``i`` as :class:`Footfalls`, equal to :func:`footfalls_from_trajectory` of the full
    trajectory's run ``i`` (except the speed, here the mean of the legs' ``vr``).
    """

    def __init__(self, ticks: npt.NDArray[np.int32], offsets: npt.NDArray[np.int64],
                 initial_phase: npt.NDArray[np.uint8], total_ticks: int, dt_s: float,
                 speed_mm_s: npt.NDArray[np.float64]) -> None:
        """Hold the events grouped by ``leg * N + run`` (see :meth:`from_flat_events`)."""
        self.ticks = ticks
        self.offsets = offsets
        self.initial_phase = initial_phase
        self.total_ticks = int(total_ticks)
        self.dt_s = float(dt_s)
        self.speed_mm_s = speed_mm_s
        self.runs = int(initial_phase.shape[1])

    @classmethod
    def from_tick_chunks(cls, chunks: Sequence[npt.NDArray[np.int32]],
                         initial_phase: npt.NDArray[np.uint8], total_ticks: int, dt_s: float,
                         speed_mm_s: npt.NDArray[np.float64]) -> 'FootfallBatch':
        """Group events given per tick: ``chunks[k - 1]`` holds ``leg * N + run`` of tick k.

        Two passes without a sort (a leg changes phase at most once per tick): count the
        events per group, then place each tick's events at the groups' next free slots.
        Peak memory is about 8 bytes per event.
        """
        n = int(initial_phase.shape[1])
        width = NUM_LEGS * n
        counts = np.zeros(width, dtype=np.int64)
        for c in chunks:
            counts[c] += 1
        offsets = np.zeros(width + 1, dtype=np.int64)
        np.cumsum(counts, out=offsets[1:])
        del counts
        cursor = offsets[:-1].copy()
        ticks = np.empty(int(offsets[-1]), dtype=np.int32)
        for k, c in enumerate(chunks, start=1):
            if c.size:
                ticks[cursor[c]] = k
                cursor[c] += 1
        return cls(ticks, offsets, initial_phase, total_ticks, dt_s, speed_mm_s)

    @property
    def nbytes(self) -> int:
        """Return the memory held, in bytes."""
        return int(self.ticks.nbytes + self.offsets.nbytes + self.initial_phase.nbytes
                   + self.speed_mm_s.nbytes)

    def run(self, i: int) -> Footfalls:
        """Return the footfalls of run ``i``."""
        if not 0 <= i < self.runs:
            raise IndexError(f'run {i} of a batch of {self.runs}')
        lift, down = [], []
        for j in range(NUM_LEGS):
            g = j * self.runs + i
            ev = self.ticks[self.offsets[g]:self.offsets[g + 1]].astype(np.int64)
            # the first change leaves the initial phase: lift-offs are the even-numbered
            # events of a leg that starts in stance, the odd-numbered ones otherwise
            first_lift = 0 if self.initial_phase[j, i] == 0 else 1
            lift.append(ev[first_lift::2])
            down.append(ev[1 - first_lift::2])
        return Footfalls(tuple(lift), tuple(down), self.dt_s, f'run {i}',
                         float(self.speed_mm_s[i]))

    def footfalls(self) -> List[Footfalls]:
        """Return every run's footfalls."""
        return [self.run(i) for i in range(self.runs)]


# ------------------------------------------------------------------ the statistics
@dataclass
class GaitStatistics:
    """Gait statistics pooled over recordings (see the module docstring).

    ``summary[key] = (mean, sd, n)`` for each key of :data:`STAT_KEYS` except
    ``legs_in_swing`` (``legs_in_swing`` holds the 7 fractions, ``legs_in_swing_ticks``
    the number of ticks they are over). Phases: circular mean and angular SD. Lag: slope
    and intercept with the residual SD and the number of lags. Per-leg and per-pair
    details for reports. NaN where there are no samples.
    """

    summary: Dict[str, Tuple[float, float, int]]
    legs_in_swing: List[float]
    legs_in_swing_ticks: int
    per_leg: Dict[str, Dict[str, float]] = field(default_factory=dict)
    per_pair: Dict[str, Dict[str, float]] = field(default_factory=dict)
    phase_samples: Dict[str, npt.NDArray[np.float64]] = field(default_factory=dict)
    recordings: int = 0

    def value(self, key: str) -> Any:
        """Return the mean of one statistic (the 7 fractions for ``legs_in_swing``)."""
        if key == 'legs_in_swing':
            return list(self.legs_in_swing)
        return self.summary[key][0]

    def as_target(self) -> Dict[str, Dict[str, Any]]:
        """Return ``{key: {mean, sd}}`` (a statistics YAML) of every known statistic."""
        out: Dict[str, Dict[str, Any]] = {}
        for key in STAT_KEYS:
            if key == 'legs_in_swing':
                if all(math.isfinite(v) for v in self.legs_in_swing):
                    out[key] = {'mean': [float(v) for v in self.legs_in_swing]}
                continue
            mean, sd, n = self.summary[key]
            if math.isfinite(mean):
                entry: Dict[str, Any] = {'mean': float(mean)}
                if math.isfinite(sd) and sd > 0.0 and n > 1:
                    entry['sd'] = float(sd)
                out[key] = entry
        return out

    def to_dict(self) -> Dict[str, Any]:
        """Return a JSON-serialisable dict (non-finite floats become None)."""
        doc = {'summary': {k: {'mean': m, 'sd': s, 'n': n}
                           for k, (m, s, n) in self.summary.items()},
               'legs_in_swing': self.legs_in_swing,
               'legs_in_swing_ticks': self.legs_in_swing_ticks,
               'per_leg': self.per_leg, 'per_pair': self.per_pair,
               'recordings': self.recordings}
        out: Dict[str, Any] = metrics.jsonable(doc)
        return out


def _mean_sd(x: npt.NDArray[np.float64]) -> Tuple[float, float, int]:
    n = int(x.size)
    if n == 0:
        return float('nan'), float('nan'), 0
    return float(np.mean(x)), float(np.std(x, ddof=1)) if n > 1 else float('nan'), n


def _swing_counts(ff: Footfalls, k0: int) -> npt.NDArray[np.int64]:
    """Return the number of legs in swing at each tick where all six states are known."""
    firsts, lasts = [], []
    for j in range(NUM_LEGS):
        ev = np.concatenate([ff.lift_off[j], ff.touch_down[j]])
        if ev.size == 0:
            return np.zeros(0, dtype=np.int64)
        firsts.append(int(ev.min()))
        lasts.append(int(ev.max()))
    w0, w1 = max(max(firsts), k0), min(lasts)
    if w1 <= w0:
        return np.zeros(0, dtype=np.int64)
    delta = np.zeros(w1 - w0 + 1, dtype=np.int64)
    for j in range(NUM_LEGS):
        lo, td = ff.lift_off[j], ff.touch_down[j]
        # a swing runs from its lift-off tick to (excluding) the next touch-down tick; a leg
        # whose first event is a touch-down swung before it
        starts = lo
        ends = events.next_after(td, lo)
        if td.size and (lo.size == 0 or td[0] < lo[0]):
            starts = np.concatenate([[w0], starts])
            ends = np.concatenate([[td[0]], ends])
        ends = np.where(ends < 0, w1, ends)
        s = np.clip(starts, w0, w1) - w0
        e = np.clip(ends, w0, w1) - w0
        keep = e > s
        np.add.at(delta, s[keep], 1)
        np.add.at(delta, e[keep], -1)
    counts: npt.NDArray[np.int64] = np.cumsum(delta[:-1])
    return counts


def gait_statistics(recordings: Union[Footfalls, Sequence[Footfalls]],
                    after_s: float = 0.0) -> GaitStatistics:
    """Return the :class:`GaitStatistics` pooled over one or several recordings."""
    recs = [recordings] if isinstance(recordings, Footfalls) else list(recordings)
    if not recs:
        raise FootfallError('gait_statistics() needs at least one recording')
    if after_s < 0.0 or not math.isfinite(after_s):
        raise ValueError(f'after_s must be a finite time >= 0 s, got {after_s}')
    leg_samples: Dict[str, Dict[str, List[npt.NDArray[np.float64]]]] = {
        leg: {'period_s': [], 'swing_s': [], 'stance_s': [], 'duty': []} for leg in LEGS}
    stance_ticks = {leg: 0.0 for leg in LEGS}
    cycle_ticks = {leg: 0.0 for leg in LEGS}
    pair_phase: Dict[str, List[npt.NDArray[np.float64]]] = {
        events.pair_key(a, b): [] for a, b in events.ADJACENT_PAIRS}
    pair_lag: Dict[str, List[npt.NDArray[np.float64]]] = {
        events.pair_key(a, b): [] for a, b in events.IPSI_PAIRS}
    pair_period: Dict[str, List[npt.NDArray[np.float64]]] = {
        events.pair_key(a, b): [] for a, b in events.IPSI_PAIRS}
    hist = np.zeros(NUM_LEGS + 1, dtype=np.int64)
    speeds = []
    for ff in recs:
        k0 = events.first_tick(ff.dt_s, after_s)
        periods = events.periods_s(ff, after_s)
        swings = events.swing_durations_s(ff, after_s)
        stances = events.stance_durations_s(ff, after_s)
        cycles = events.duty_cycles(ff, after_s)
        for j, leg in enumerate(LEGS):
            samples = leg_samples[leg]
            samples['period_s'].append(periods[j])
            samples['swing_s'].append(swings[j])
            samples['stance_s'].append(stances[j])
            stance, cycle = cycles[j]
            if cycle.size:
                stance_ticks[leg] += float(np.sum(stance))
                cycle_ticks[leg] += float(np.sum(cycle))
                samples['duty'].append(stance.astype(np.float64) / cycle)
        for key, phase in events.pair_phases(ff, after_s).items():
            pair_phase[key].append(phase)
        for key, (lag, period) in events.ipsilateral_lags(ff, after_s).items():
            pair_lag[key].append(lag)
            pair_period[key].append(period)
        counts = _swing_counts(ff, k0)
        hist += np.bincount(counts, minlength=NUM_LEGS + 1)[:NUM_LEGS + 1]
        if math.isfinite(ff.speed_mm_s):
            speeds.append(ff.speed_mm_s)

    def cat(parts: List[npt.NDArray[np.float64]]) -> npt.NDArray[np.float64]:
        return np.concatenate(parts) if parts else np.zeros(0)

    per_leg: Dict[str, Dict[str, float]] = {}
    pooled: Dict[str, List[npt.NDArray[np.float64]]] = {k: [] for k in
                                                        ('period_s', 'swing_s', 'stance_s',
                                                         'duty')}
    for leg in LEGS:
        entry: Dict[str, float] = {}
        for key, parts in leg_samples[leg].items():
            x = cat(parts)
            pooled[key].append(x)
            entry[key] = _mean_sd(x)[0]
            entry[key + '_sd'] = _mean_sd(x)[1]
        entry['duty'] = (stance_ticks[leg] / cycle_ticks[leg] if cycle_ticks[leg] > 0
                         else float('nan'))
        entry['steps'] = float(cat(leg_samples[leg]['period_s']).size)
        per_leg[leg] = entry
    summary: Dict[str, Tuple[float, float, int]] = {}
    for key in ('period_s', 'swing_s', 'stance_s'):
        summary[key] = _mean_sd(cat(pooled[key]))
    total_cycle = sum(cycle_ticks.values())
    duty_x = cat(pooled['duty'])
    summary['duty'] = (sum(stance_ticks.values()) / total_cycle if total_cycle > 0
                       else float('nan'), _mean_sd(duty_x)[1], int(duty_x.size))
    per_pair: Dict[str, Dict[str, float]] = {}
    phase_samples: Dict[str, npt.NDArray[np.float64]] = {}
    for name, pairs in (('ipsi_phase', events.IPSI_PAIRS),
                        ('contra_phase', events.CONTRA_PAIRS)):
        keys = [events.pair_key(a, b) for a, b in pairs]
        for key in keys:
            st = events.circular_stats(cat(pair_phase[key]))
            per_pair[key] = {'mean': st.mean, 'sd': st.angular_std, 'n': float(st.n)}
        allp = cat([cat(pair_phase[k]) for k in keys])
        phase_samples[name] = allp
        st = events.circular_stats(allp)
        summary[name] = (st.mean, st.angular_std, st.n)
    lags = cat([cat(v) for v in pair_lag.values()])
    pers = cat([cat(v) for v in pair_period.values()])
    fit = events.fit_lag(lags, pers)
    resid = float(np.std(lags - (fit.intercept_s + fit.slope * pers), ddof=1)) \
        if lags.size > 2 and math.isfinite(fit.slope) else float('nan')
    summary['lag_slope'] = (fit.slope, float('nan'), int(lags.size))
    summary['lag_intercept_s'] = (fit.intercept_s, resid, int(lags.size))
    sp = np.asarray(speeds, dtype=np.float64)
    summary['speed_mm_s'] = _mean_sd(sp)
    total = int(hist.sum())
    frac = [float(h) / total for h in hist] if total else [float('nan')] * (NUM_LEGS + 1)
    return GaitStatistics(summary, frac, total, per_leg, per_pair, phase_samples, len(recs))
