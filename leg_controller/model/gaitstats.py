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

"""Gait statistics from footfall events: one definition for the model, bags and insects.

Every source is first turned into :class:`Footfalls` (per leg, the ticks of its lift-offs
and touch-downs at a time resolution ``dt_s``): a simulated :class:`Trajectory` through
its phase transitions (:func:`footfalls_from_trajectory`, the events of
:mod:`leg_controller.model.metrics`), a bag through the trajectory it holds, a footfall
table (:func:`read_footfall_csv`) by rounding its times to the resolution, and the
simulator's summary mode directly. :func:`gait_statistics` then computes, pooled over one
or several recordings (trials or runs), with exactly the definitions of
:mod:`leg_controller.model.metrics` (it calls its phase, circular and lag functions):

- per leg: period (lift-off to next lift-off), swing (lift-off to the next touch-down),
  stance (touch-down to the next lift-off) and duty factor (stance ticks over cycle ticks,
  whole cycles only, as :func:`metrics.duty_factors`);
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

``after_s`` drops the transient: only lift-offs at ``>= after_s`` start counted cycles and
phases (the reference cycle of a phase may start earlier, as in metrics), only touch-downs
at ``>= after_s`` start counted stances, and only ticks at ``>= after_s`` are counted.
"""

import csv
from dataclasses import dataclass, field
import fnmatch
import math
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from leg_controller.model import metrics
from leg_controller.model.topology import LEGS, NUM_LEGS
from leg_controller.model.trajectory import Trajectory

IntArray = npt.NDArray[np.int64]


class FootfallError(ValueError):
    """Footfall input that cannot be read: missing columns, overlapping events, no steps."""


STAT_KEYS: Tuple[str, ...] = (
    'period_s', 'swing_s', 'stance_s', 'duty', 'ipsi_phase', 'contra_phase', 'lag_slope',
    'lag_intercept_s', 'legs_in_swing', 'speed_mm_s')
"""The statistics a target may name (keys of a statistics YAML)."""

PHASE_KEYS = frozenset({'ipsi_phase', 'contra_phase'})
"""Statistics that are phases (compared on the circle)."""

DEFAULT_SD: Dict[str, float] = {
    'period_s': 0.1, 'swing_s': 0.05, 'stance_s': 0.1, 'duty': 0.05, 'ipsi_phase': 0.1,
    'contra_phase': 0.1, 'lag_slope': 0.2, 'lag_intercept_s': 0.05, 'legs_in_swing': 0.05,
    'speed_mm_s': 5.0}
"""The weight (as an SD) of a target statistic given without ``sd``."""

YAML_META_KEYS = frozenset({'source', 'note'})
"""Free-text keys a statistics YAML may carry besides :data:`STAT_KEYS`."""

CSV_REQUIRED = ('leg', 'lift_off_s', 'touch_down_s')
"""Columns every footfall table must have."""

DEFAULT_RESOLUTION_S = 0.005
"""Time resolution of footfall tables (the insect data's 200 Hz; the model's dt)."""


@dataclass(frozen=True)
class Footfalls:
    """Lift-off and touch-down ticks of the six legs in one recording (a trial or a run).

    Events of one leg must alternate (a lift-off, then a touch-down, ...), with no two at
    the same tick; anything else raises :class:`FootfallError` naming the leg and time.

    Attributes:
        lift_off: six sorted int64 arrays (leg order L1..R3), ticks of the lift-offs.
        touch_down: six sorted int64 arrays, ticks of the touch-downs.
        dt_s: length of a tick in s (the time resolution).
        label: name of the recording (trial name, run number).
        speed_mm_s: walking speed in mm/s, NaN when unknown.

    """

    lift_off: Tuple[IntArray, ...]
    touch_down: Tuple[IntArray, ...]
    dt_s: float
    label: str = ''
    speed_mm_s: float = float('nan')

    def __post_init__(self) -> None:
        """Check six legs, sorted ticks and alternating events."""
        if len(self.lift_off) != NUM_LEGS or len(self.touch_down) != NUM_LEGS:
            raise FootfallError(f'footfalls need six legs {LEGS}, got {len(self.lift_off)} '
                                f'lift-off and {len(self.touch_down)} touch-down lists')
        if not (self.dt_s > 0.0 and math.isfinite(self.dt_s)):
            raise FootfallError(f'footfall resolution dt_s must be positive, got {self.dt_s}')
        where = f' in {self.label}' if self.label else ''
        for j, leg in enumerate(LEGS):
            lo = np.asarray(self.lift_off[j], dtype=np.int64)
            td = np.asarray(self.touch_down[j], dtype=np.int64)
            ticks = np.concatenate([lo, td])
            kind = np.concatenate([np.ones(lo.size, np.int8), np.zeros(td.size, np.int8)])
            order = np.argsort(ticks, kind='stable')
            ticks, kind = ticks[order], kind[order]
            same = np.flatnonzero(np.diff(ticks) == 0)
            if same.size:
                raise FootfallError(f'leg {leg}{where}: two events at the same time '
                                    f'{ticks[same[0]] * self.dt_s:.6g} s')
            bad = np.flatnonzero(kind[1:] == kind[:-1])
            if bad.size:
                what = 'lift-off' if kind[bad[0]] else 'touch-down'
                raise FootfallError(
                    f'leg {leg}{where}: overlapping events, two {what}s in a row at '
                    f'{ticks[bad[0]] * self.dt_s:.6g} s and {ticks[bad[0] + 1] * self.dt_s:.6g}'
                    f' s (each lift-off must be followed by one touch-down before the next)')
            object.__setattr__(self, 'lift_off', self.lift_off[:j] + (lo,)
                               + tuple(self.lift_off[j + 1:]))
            object.__setattr__(self, 'touch_down', self.touch_down[:j] + (td,)
                               + tuple(self.touch_down[j + 1:]))


def footfalls_from_trajectory(traj: Trajectory, label: str = '') -> List[Footfalls]:
    """Return the footfalls of each run of a trajectory (one element when unbatched).

    The events are :func:`metrics.swing_onsets` and :func:`metrics.touch_downs`; the speed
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
        out.append(Footfalls(tuple(metrics.swing_onsets(run)), tuple(metrics.touch_downs(run)),
                             float(run.dt), name, speed))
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
        out: Dict[str, Any] = metrics._jsonable(doc)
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
        ends = metrics._next_after(td, lo)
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
        metrics.pair_key(a, b): [] for a, b in metrics.ADJACENT_PAIRS}
    pair_lag: Dict[str, List[npt.NDArray[np.float64]]] = {
        metrics.pair_key(a, b): [] for a, b in metrics.IPSI_PAIRS}
    pair_period: Dict[str, List[npt.NDArray[np.float64]]] = {
        metrics.pair_key(a, b): [] for a, b in metrics.IPSI_PAIRS}
    hist = np.zeros(NUM_LEGS + 1, dtype=np.int64)
    speeds = []
    for ff in recs:
        dt = ff.dt_s
        k0 = int(math.ceil(after_s / dt - 1e-9))
        on_after = [lo[lo >= k0] for lo in ff.lift_off]
        for j, leg in enumerate(LEGS):
            on, td = on_after[j], ff.touch_down[j]
            samples = leg_samples[leg]
            samples['period_s'].append(np.diff(on).astype(np.float64) * dt)
            nxt = metrics._next_after(td, on)
            ok = nxt >= 0
            samples['swing_s'].append((nxt[ok] - on[ok]).astype(np.float64) * dt)
            td_after = td[td >= k0]
            nxt_on = metrics._next_after(ff.lift_off[j], td_after)
            ok = nxt_on >= 0
            samples['stance_s'].append((nxt_on[ok] - td_after[ok]).astype(np.float64) * dt)
            # whole cycles between the first and last counted lift-off (metrics.duty_factors)
            if on.size >= 2:
                cyc_td = metrics._next_after(td, on[:-1])
                stance = on[1:] - cyc_td
                period = np.diff(on)
                stance_ticks[leg] += float(np.sum(stance))
                cycle_ticks[leg] += float(np.sum(period))
                samples['duty'].append(stance.astype(np.float64) / period)
        for a, b in metrics.ADJACENT_PAIRS:
            key = metrics.pair_key(a, b)
            phase, period, _ = metrics.relative_phase_events(
                ff.lift_off[LEGS.index(a)], on_after[LEGS.index(b)])
            pair_phase[key].append(phase)
            if key in pair_lag:
                pair_lag[key].append(phase * period * dt)
                pair_period[key].append(period * dt)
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
    for name, pairs in (('ipsi_phase', metrics.IPSI_PAIRS),
                        ('contra_phase', metrics.CONTRA_PAIRS)):
        keys = [metrics.pair_key(a, b) for a, b in pairs]
        for key in keys:
            st = metrics.circular_stats(cat(pair_phase[key]))
            per_pair[key] = {'mean': st.mean, 'sd': st.angular_std, 'n': float(st.n)}
        allp = cat([cat(pair_phase[k]) for k in keys])
        phase_samples[name] = allp
        st = metrics.circular_stats(allp)
        summary[name] = (st.mean, st.angular_std, st.n)
    lags = cat([cat(v) for v in pair_lag.values()])
    pers = cat([cat(v) for v in pair_period.values()])
    fit = metrics.fit_lag(lags, pers)
    resid = float(np.std(lags - (fit.intercept_s + fit.slope * pers), ddof=1)) \
        if lags.size > 2 and math.isfinite(fit.slope) else float('nan')
    summary['lag_slope'] = (fit.slope, float('nan'), int(lags.size))
    summary['lag_intercept_s'] = (fit.intercept_s, resid, int(lags.size))
    sp = np.asarray(speeds, dtype=np.float64)
    summary['speed_mm_s'] = _mean_sd(sp)
    total = int(hist.sum())
    frac = [float(h) / total for h in hist] if total else [float('nan')] * (NUM_LEGS + 1)
    return GaitStatistics(summary, frac, total, per_leg, per_pair, phase_samples, len(recs))


# ------------------------------------------------------------------ footfall tables
def _parse_trials(spec: Optional[str], rows: List[Dict[str, str]]) -> List[Dict[str, str]]:
    """Keep the rows of the trials named by ``spec`` ('flat', 'stairs' or globs)."""
    if not spec:
        return rows
    keep = [False] * len(rows)
    for pattern in (p.strip() for p in spec.split(',')):
        if pattern in ('flat', 'stairs'):
            if rows and 'stair_height_mm' not in rows[0]:
                raise FootfallError(f'--trials {pattern} needs a stair_height_mm column')
            for i, r in enumerate(rows):
                try:
                    h = float(r['stair_height_mm'])
                except ValueError:
                    raise FootfallError(f'stair_height_mm {r["stair_height_mm"]!r} is not a '
                                        f'number') from None
                keep[i] = keep[i] or (h == 0.0) == (pattern == 'flat')
        else:
            for i, r in enumerate(rows):
                keep[i] = keep[i] or fnmatch.fnmatchcase(r.get('trial', ''), pattern)
    kept = [r for r, k in zip(rows, keep) if k]
    if not kept:
        raise FootfallError(f'no trial matches {spec!r} (give flat, stairs, or trial-name '
                            f'globs separated by commas)')
    return kept


def _tick(value: str, column: str, line: int, resolution_s: float) -> int:
    try:
        t = float(value)
    except ValueError:
        raise FootfallError(f'line {line}: {column} = {value!r} is not a number (s)') from None
    if not math.isfinite(t):
        raise FootfallError(f'line {line}: {column} = {value!r} is not finite')
    k = round(t / resolution_s)
    if abs(k * resolution_s - t) > 1e-6:
        raise FootfallError(f'line {line}: {column} = {value} s is not a multiple of the '
                            f'resolution {resolution_s} s (set --resolution)')
    return int(k)


def read_footfall_csv(path: Union[str, Path], trials: Optional[str] = None,
                      resolution_s: float = DEFAULT_RESOLUTION_S) -> List[Footfalls]:
    """Read a footfall table (one row per step cycle) into one :class:`Footfalls` per trial.

    Columns: ``leg`` (L1..R3), ``lift_off_s``, ``touch_down_s`` (required), ``trial`` and
    ``next_lift_off_s`` (optional), ``stair_height_mm`` (for ``trials='flat'``/``'stairs'``);
    other columns are ignored. ``trials``: ``'flat'``, ``'stairs'`` or comma-separated
    globs of trial names. Times are rounded to ``resolution_s`` and must be multiples of it.
    """
    p = Path(path)
    if not p.is_file():
        raise FootfallError(f'footfall file {str(p)!r} does not exist')
    with open(p, newline='', encoding='utf-8') as handle:
        reader = csv.DictReader(handle)
        columns = list(reader.fieldnames or [])
        missing = [c for c in CSV_REQUIRED if c not in columns]
        if missing:
            raise FootfallError(f'{p}: missing column(s) {", ".join(missing)}; a footfall '
                                f'table needs {", ".join(CSV_REQUIRED)} (optional: trial, '
                                f'next_lift_off_s, stair_height_mm), got {", ".join(columns)}')
        rows = [dict(r, _line=str(i + 2)) for i, r in enumerate(reader)]
    rows = _parse_trials(trials, rows)
    events: Dict[str, Dict[str, Tuple[set, List[int]]]] = {}
    for r in rows:
        line = int(r['_line'])
        leg = r['leg'].strip()
        if leg not in LEGS:
            raise FootfallError(f'line {line}: leg {leg!r} is not one of {" ".join(LEGS)}')
        lo = _tick(r['lift_off_s'], 'lift_off_s', line, resolution_s)
        td = _tick(r['touch_down_s'], 'touch_down_s', line, resolution_s)
        if td <= lo:
            raise FootfallError(f'line {line}: overlapping events, touch-down {r["touch_down_s"]}'
                                f' s is not after lift-off {r["lift_off_s"]} s')
        trial = events.setdefault(r.get('trial') or '', {})
        lifts, downs = trial.setdefault(leg, (set(), []))
        lifts.add(lo)
        downs.append(td)
        nxt = (r.get('next_lift_off_s') or '').strip()
        if nxt:
            nlo = _tick(nxt, 'next_lift_off_s', line, resolution_s)
            if nlo <= td:
                raise FootfallError(f'line {line}: overlapping events, next lift-off {nxt} s '
                                    f'is not after touch-down {r["touch_down_s"]} s')
            lifts.add(nlo)
    if not events:
        raise FootfallError(f'{p}: no footfalls (empty table)')
    out = []
    for name, legs in events.items():
        where = f' in trial {name}' if name else ''
        for leg in LEGS:
            if leg not in legs:
                raise FootfallError(f'leg {leg} never steps{where} (no row for it): every '
                                    f'trial needs footfalls of all six legs')
        lift = tuple(np.array(sorted(legs[leg][0]), dtype=np.int64) for leg in LEGS)
        down = tuple(np.array(sorted(legs[leg][1]), dtype=np.int64) for leg in LEGS)
        out.append(Footfalls(lift, down, float(resolution_s), name or str(p.name)))
    return out


def write_footfall_csv(path: Union[str, Path], recordings: Sequence[Footfalls]) -> None:
    """Write footfalls as a table that :func:`read_footfall_csv` reads back exactly.

    One row per completed swing (lift-off with its touch-down); ``next_lift_off_s`` when the
    leg lifts off again. Times in s with enough digits for the tick to round back.
    """
    with open(path, 'w', newline='', encoding='utf-8') as handle:
        writer = csv.writer(handle)
        writer.writerow(['trial', 'leg', 'lift_off_s', 'touch_down_s', 'next_lift_off_s'])
        for ff in recordings:
            for j, leg in enumerate(LEGS):
                lo, td = ff.lift_off[j], ff.touch_down[j]
                nxt = metrics._next_after(td, lo)
                for k, (a, b) in enumerate(zip(lo, nxt)):
                    if b < 0:
                        continue
                    c = lo[k + 1] if k + 1 < lo.size else None
                    writer.writerow([ff.label, leg, repr(float(a * ff.dt_s)),
                                     repr(float(b * ff.dt_s)),
                                     '' if c is None else repr(float(c * ff.dt_s))])


# ------------------------------------------------------------------ statistics YAML
@dataclass(frozen=True)
class Target:
    """A fit target: ``{key: (mean, sd)}``; ``legs_in_swing`` has 7-element mean and sd."""

    values: Dict[str, Tuple[Any, Any]]
    source: str = ''

    def keys(self) -> List[str]:
        """Return the statistics the target names, in :data:`STAT_KEYS` order."""
        return [k for k in STAT_KEYS if k in self.values]


def target_from_mapping(doc: Mapping[str, Any], source: str = '') -> Target:
    """Validate a statistics YAML document and return the :class:`Target`."""
    if not isinstance(doc, Mapping):
        raise FootfallError(f'{source}: a statistics YAML must be a mapping of statistics')
    unknown = sorted(str(k) for k in doc if k not in STAT_KEYS and k not in YAML_META_KEYS)
    if unknown:
        raise FootfallError(f'{source}: unknown statistic(s) {", ".join(unknown)}; allowed: '
                            f'{", ".join(STAT_KEYS)} (and free text under '
                            f'{", ".join(sorted(YAML_META_KEYS))})')
    values: Dict[str, Tuple[Any, Any]] = {}
    for key in STAT_KEYS:
        if key not in doc:
            continue
        entry = doc[key]
        if not isinstance(entry, Mapping) or 'mean' not in entry:
            raise FootfallError(f'{source}: {key} must be {{mean: x, sd: y}} (sd optional)')
        extra = sorted(str(k) for k in entry if k not in ('mean', 'sd'))
        if extra:
            raise FootfallError(f'{source}: {key} has unknown key(s) {", ".join(extra)}; '
                                f'allowed: mean, sd')
        n = NUM_LEGS + 1 if key == 'legs_in_swing' else 0
        mean = _numbers(entry['mean'], key, 'mean', n)
        sd = _numbers(entry.get('sd', [DEFAULT_SD[key]] * n if n else DEFAULT_SD[key]),
                      key, 'sd', n)
        if np.any(np.asarray(sd) <= 0.0):
            raise FootfallError(f'{source}: {key}.sd must be > 0, got {entry.get("sd")}')
        values[key] = (mean, sd)
    if not values:
        raise FootfallError(f'{source}: the statistics YAML names no statistic; give any of '
                            f'{", ".join(STAT_KEYS)}')
    return Target(values, str(doc.get('source', source)))


def _numbers(value: Any, key: str, what: str, n: int) -> Any:
    def one(v: Any) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise FootfallError(f'{key}.{what} = {v!r} must be a finite number')
        return float(v)
    if n:
        if not isinstance(value, (list, tuple)) or len(value) != n:
            raise FootfallError(f'{key}.{what} must be a list of {n} numbers (0..6 legs)')
        return [one(v) for v in value]
    return one(value)


def read_target_yaml(path: Union[str, Path]) -> Target:
    """Read a statistics YAML (see :func:`target_from_mapping`)."""
    import yaml
    with open(path, encoding='utf-8') as handle:
        doc = yaml.safe_load(handle)
    return target_from_mapping(doc, str(path))


def target_from_statistics(stats: GaitStatistics, source: str = '') -> Target:
    """Return the target of measured statistics (sd = the step-to-step SD where known)."""
    return target_from_mapping(stats.as_target(), source)


def circular_difference(a: Any, b: Any) -> Any:
    """Return ``a - b`` wrapped to [-0.5, 0.5) cycles."""
    return (np.asarray(a, dtype=np.float64) - b + 0.5) % 1.0 - 0.5


def distance_terms(target: Target, values: Mapping[str, Any]) -> Dict[str, Any]:
    """Return per target key the squared z-score ``((model - target) / sd)**2``.

    ``values[key]`` is the model's mean (array over candidates allowed; the 7 fractions of
    ``legs_in_swing`` on the last axis). Phases differ on the circle; ``legs_in_swing``
    contributes the mean of its seven terms. NaN (no steps) gives ``inf``.
    """
    out = {}
    for key in target.keys():
        mean, sd = target.values[key]
        v = np.asarray(values[key], dtype=np.float64)
        if key in PHASE_KEYS:
            z = circular_difference(v, mean) / sd
        else:
            z = (v - np.asarray(mean)) / np.asarray(sd)
        term = z * z
        if key == 'legs_in_swing':
            term = np.mean(term, axis=-1)
        out[key] = np.where(np.isfinite(term), term, np.inf)
    return out


def distance(target: Target, values: Mapping[str, Any]) -> Any:
    """Return the mean of :func:`distance_terms` (0 = every statistic matched)."""
    terms = distance_terms(target, values)
    return sum(terms.values()) / len(terms)
