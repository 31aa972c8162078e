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

"""Gait metrics over a :class:`~leg_controller.model.trajectory.Trajectory` (pure numpy).

Every function here takes an *unbatched* trajectory (arrays of shape (T, 6)) unless its
docstring says otherwise; :func:`map_runs` applies one to every run of a batched
trajectory. Events are tick indices: a *swing onset* of a leg is a tick ``k >= 1`` with
``phase[k-1] == 0`` and ``phase[k] == 1``; a *touch-down* is a tick with ``phase[k-1] == 1``
and ``phase[k] == 0``. Times are ``tick * dt`` in s.

Definitions (MODEL.md, "What the model must reproduce"):

- step period: time between consecutive swing onsets of one leg;
- swing duration: from a swing onset to the next touch-down; stance duration: from a
  touch-down to the next swing onset; duty factor: fraction of ticks in stance between the
  first and the last counted swing onset of the leg (whole cycles only);
- phase of leg B relative to leg A: ``(tB - tA) / (tA' - tA)`` for each swing onset ``tB``
  of B, where ``tA`` is A's last swing onset at or before ``tB`` and ``tA'`` A's next one,
  so the phase is in [0, 1); summarised by the circular mean (the angle of the mean unit
  vector ``exp(2 pi i phase)``, as a fraction of a cycle in [0, 1)), the circular spread
  ``1 - R`` (``R`` the mean resultant length: 0 when all phases agree, 1 when uniform) and
  the angular standard deviation ``sqrt(-2 ln R) / (2 pi)`` in cycles;
- adjacent pairs: ipsilateral pairs report the rostral leg relative to the caudal one
  (``L2/L3``, ``L1/L2``, ``R2/R3``, ``R1/R2``: small positive phases mean a metachronal
  wave running rear to front), contralateral pairs the right leg relative to the left
  (``R1/L1``, ``R2/L2``, ``R3/L3``); pair keys are ``'B/A'``, "B relative to A";
- overlapping-swing episode of two legs: a maximal run of ticks in which both legs swing,
  counted when it lasts at least ``min_ticks`` ticks (default 3);
- ipsilateral lag: the numerator of the ipsilateral phase in s, ``tB - tA``, set against
  the caudal leg's period at that step; the slope of a least-squares line
  ``lag = intercept + slope * period`` over all steps is 0 for a constant lag and equals
  the phase for a constant phase.

``after_s`` (where offered) ignores the transient: only events at time ``>= after_s`` are
counted (for a phase, B's onset), and only ticks at time ``>= after_s`` enter tick counts.
"""

from dataclasses import asdict, dataclass, field
import math
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, TypeVar

import numpy as np
import numpy.typing as npt

from leg_controller.model.topology import LEGS
from leg_controller.model.trajectory import Trajectory

IPSI_PAIRS: Tuple[Tuple[str, str], ...] = (
    ('L3', 'L2'), ('L2', 'L1'), ('R3', 'R2'), ('R2', 'R1'))
"""Adjacent ipsilateral pairs as (A, B) = (caudal, rostral): phase of B relative to A."""
CONTRA_PAIRS: Tuple[Tuple[str, str], ...] = (('L1', 'R1'), ('L2', 'R2'), ('L3', 'R3'))
"""Contralateral pairs as (A, B) = (left, right): phase of B relative to A."""
ADJACENT_PAIRS: Tuple[Tuple[str, str], ...] = IPSI_PAIRS + CONTRA_PAIRS
"""All seven adjacent pairs (A, B)."""
TRIPOD_GROUPS: Tuple[Tuple[str, str, str], ...] = (('L1', 'R2', 'L3'), ('R1', 'L2', 'R3'))
"""The two alternating tripods."""
GAIT_LABELS: Tuple[str, ...] = ('tripod', 'tetrapod', 'wave', 'irregular')
"""Possible gait labels, see :func:`gait_label`."""

TRIPOD_MIN_FRACTION = 0.5
"""Tripod: at least this fraction of ticks has exactly one tripod group in swing."""
IPSI_OVERLAP_MAX_FRACTION = 0.05
"""Wave / tetrapod: at most this fraction of ticks has two adjacent ipsilateral legs in swing."""
WAVE_MAX_MEAN_SWING = 1.5
"""Wave: fewer legs than this in swing on average (duty factor above 0.75 for equal legs)."""
TETRAPOD_MAX_MEAN_SWING = 2.5
"""Tetrapod: from WAVE_MAX_MEAN_SWING up to (excluding) this many legs in swing on average."""

T = TypeVar('T')


def pair_key(a: str, b: str) -> str:
    """Return the key ``'B/A'`` of the phase of leg ``b`` relative to leg ``a``."""
    return f'{b}/{a}'


def overlap_key(a: str, b: str) -> str:
    """Return the key ``'A-B'`` of the overlapping swings of the pair (order as given)."""
    return f'{a}-{b}'


def _require_unbatched(traj: Trajectory, what: str) -> None:
    if traj.batched:
        raise ValueError(
            f'{what} needs an unbatched trajectory (T, 6); use map_runs() for a batch '
            f'of shape {traj.position.shape}')


def map_runs(fn: Callable[[Trajectory], T], traj: Trajectory) -> List[T]:
    """Apply ``fn`` to every run of a batched trajectory (or to an unbatched one once)."""
    if not traj.batched:
        return [fn(traj)]
    return [fn(traj.run(i)) for i in range(traj.position.shape[0])]


def _first_tick(traj: Trajectory, after_s: float) -> int:
    if after_s < 0.0 or not math.isfinite(after_s):
        raise ValueError(f'after_s must be a finite time >= 0 s, got {after_s}')
    return int(math.ceil(after_s / traj.dt - 1e-9))


def _transitions(phase: npt.NDArray[np.uint8], rising: bool) -> List[npt.NDArray[np.intp]]:
    p = phase.astype(np.int8)
    d = np.diff(p, axis=0)
    target = 1 if rising else -1
    return [np.flatnonzero(d[:, j] == target).astype(np.intp) + 1 for j in range(p.shape[1])]


def swing_onsets(traj: Trajectory, after_s: float = 0.0) -> List[npt.NDArray[np.intp]]:
    """Return per leg (in LEGS order) the ticks of the 0 -> 1 transitions at ``>= after_s``."""
    _require_unbatched(traj, 'swing_onsets()')
    k0 = _first_tick(traj, after_s)
    return [ev[ev >= k0] for ev in _transitions(traj.phase, rising=True)]


def touch_downs(traj: Trajectory, after_s: float = 0.0) -> List[npt.NDArray[np.intp]]:
    """Return per leg (in LEGS order) the ticks of the 1 -> 0 transitions at ``>= after_s``."""
    _require_unbatched(traj, 'touch_downs()')
    k0 = _first_tick(traj, after_s)
    return [ev[ev >= k0] for ev in _transitions(traj.phase, rising=False)]


def step_periods_s(traj: Trajectory, after_s: float = 0.0) -> List[npt.NDArray[np.float64]]:
    """Return per leg the step periods in s (differences of consecutive swing onsets)."""
    return [np.diff(on).astype(np.float64) * traj.dt for on in swing_onsets(traj, after_s)]


def _next_after(events: npt.NDArray[np.intp],
                starts: npt.NDArray[np.intp]) -> npt.NDArray[np.intp]:
    """For each start, the first event strictly after it, or -1."""
    idx = np.searchsorted(events, starts, side='right')
    out = np.full(starts.shape, -1, dtype=np.intp)
    ok = idx < events.size
    out[ok] = events[idx[ok]]
    return out


def swing_durations_s(traj: Trajectory,
                      after_s: float = 0.0) -> List[npt.NDArray[np.float64]]:
    """Return per leg the durations in s of the completed swings starting at ``>= after_s``."""
    onsets = swing_onsets(traj, after_s)
    downs = touch_downs(traj)
    out = []
    for on, td in zip(onsets, downs):
        nxt = _next_after(td, on)
        ok = nxt >= 0
        out.append((nxt[ok] - on[ok]).astype(np.float64) * traj.dt)
    return out


def stance_durations_s(traj: Trajectory,
                       after_s: float = 0.0) -> List[npt.NDArray[np.float64]]:
    """Return per leg the durations in s of completed stances starting at ``>= after_s``.

    A stance starts at a touch-down; the stance a run starts in is not counted.
    """
    downs = touch_downs(traj, after_s)
    onsets = swing_onsets(traj)
    out = []
    for td, on in zip(downs, onsets):
        nxt = _next_after(on, td)
        ok = nxt >= 0
        out.append((nxt[ok] - td[ok]).astype(np.float64) * traj.dt)
    return out


def duty_factors(traj: Trajectory, after_s: float = 0.0) -> npt.NDArray[np.float64]:
    """Return per leg (6,) the stance fraction of ticks over whole cycles (NaN: < 2 onsets).

    Whole cycles are the ticks from the first to (excluding) the last swing onset at
    ``>= after_s``.
    """
    onsets = swing_onsets(traj, after_s)
    out = np.full(len(LEGS), np.nan)
    for j, on in enumerate(onsets):
        if on.size >= 2:
            seg = traj.phase[on[0]:on[-1], j]
            out[j] = float(np.count_nonzero(seg == 0)) / float(seg.size)
    return out


def relative_phase_events(onsets_a: npt.NDArray[np.intp], onsets_b: npt.NDArray[np.intp],
                          ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64],
                                     npt.NDArray[np.intp]]:
    """Return (phase, A's period in ticks, B's onset tick) for each B onset inside A's cycles.

    ``phase = (tB - tA) / (tA' - tA)`` with ``tA <= tB < tA'`` consecutive onsets of A; B
    onsets before A's first or after A's last onset are dropped. Inputs are sorted ticks.
    """
    a = np.asarray(onsets_a, dtype=np.intp)
    b = np.asarray(onsets_b, dtype=np.intp)
    k = np.searchsorted(a, b, side='right') - 1
    ok = (k >= 0) & (k + 1 < a.size)
    k = k[ok]
    b = b[ok]
    lag = (b - a[k]).astype(np.float64)
    period = (a[k + 1] - a[k]).astype(np.float64)
    return lag / period, period, b


@dataclass(frozen=True)
class PhaseStats:
    """Circular statistics of a set of phases (fractions of a cycle).

    Attributes:
        mean: circular mean in [0, 1) (NaN without samples).
        spread: circular spread ``1 - R`` in [0, 1] (NaN without samples).
        angular_std: ``sqrt(-2 ln R) / (2 pi)`` in cycles (inf when ``R == 0``).
        resultant: mean resultant length ``R``.
        n: number of samples.

    """

    mean: float
    spread: float
    angular_std: float
    resultant: float
    n: int


def circular_stats(phases: npt.ArrayLike) -> PhaseStats:
    """Return the circular mean, spread and angular std of ``phases`` (cycles)."""
    p = np.asarray(phases, dtype=np.float64).ravel()
    if p.size == 0:
        nan = float('nan')
        return PhaseStats(nan, nan, nan, nan, 0)
    z = np.mean(np.exp(2j * np.pi * p))
    r = float(min(abs(z), 1.0))
    mean = float(np.angle(z) / (2.0 * np.pi)) % 1.0
    if mean >= 1.0:  # -tiny % 1.0 can round to exactly 1.0
        mean = 0.0
    std = math.sqrt(-2.0 * math.log(r)) / (2.0 * math.pi) if r > 0.0 else math.inf
    return PhaseStats(mean, 1.0 - r, std, r, int(p.size))


def relative_phases(traj: Trajectory, a: str, b: str,
                    after_s: float = 0.0) -> npt.NDArray[np.float64]:
    """Return the phases of leg ``b`` relative to leg ``a`` (B's onsets at ``>= after_s``)."""
    on_all = swing_onsets(traj)
    on_b = swing_onsets(traj, after_s)
    phase, _, _ = relative_phase_events(on_all[LEGS.index(a)], on_b[LEGS.index(b)])
    return phase


def pair_phases(traj: Trajectory, after_s: float = 0.0,
                pairs: Sequence[Tuple[str, str]] = ADJACENT_PAIRS,
                ) -> Dict[str, npt.NDArray[np.float64]]:
    """Return ``{'B/A': phases}`` for each (A, B) of ``pairs`` (default: all adjacent)."""
    on_all = swing_onsets(traj)
    on_after = swing_onsets(traj, after_s)
    out = {}
    for a, b in pairs:
        phase, _, _ = relative_phase_events(on_all[LEGS.index(a)], on_after[LEGS.index(b)])
        out[pair_key(a, b)] = phase
    return out


def legs_in_swing(traj: Trajectory) -> npt.NDArray[np.int64]:
    """Return the number of legs in swing per tick, shape (T,) or (N, T) for a batch."""
    count: npt.NDArray[np.int64] = np.count_nonzero(traj.phase != 0, axis=-1).astype(np.int64)
    return count


def run_lengths(mask: npt.NDArray[np.bool_],
                ) -> Tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """Return (start, length) of the maximal True runs of a 1-D mask."""
    m = np.concatenate(([False], mask.astype(bool), [False]))
    d = np.diff(m.astype(np.int8))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1)
    return starts.astype(np.intp), (ends - starts).astype(np.intp)


def overlap_episodes(traj: Trajectory, a: str, b: str, min_ticks: int = 3,
                     after_s: float = 0.0) -> List[Tuple[int, int]]:
    """Return the overlapping-swing episodes of legs ``a`` and ``b`` as (start tick, ticks).

    An episode is a maximal run of ticks at ``>= after_s`` where both legs swing, at least
    ``min_ticks`` long (a run that straddles ``after_s`` counts with its later part only).
    """
    _require_unbatched(traj, 'overlap_episodes()')
    if min_ticks < 1:
        raise ValueError(f'min_ticks must be an integer >= 1, got {min_ticks}')
    k0 = _first_tick(traj, after_s)
    both = (traj.phase[:, LEGS.index(a)] != 0) & (traj.phase[:, LEGS.index(b)] != 0)
    both[:k0] = False
    starts, lengths = run_lengths(both)
    keep = lengths >= min_ticks
    return [(int(s), int(n)) for s, n in zip(starts[keep], lengths[keep])]


def overlap_counts(traj: Trajectory, min_ticks: int = 3, after_s: float = 0.0,
                   pairs: Sequence[Tuple[str, str]] = ADJACENT_PAIRS) -> Dict[str, int]:
    """Return ``{'A-B': number of overlapping-swing episodes}`` for each pair."""
    return {overlap_key(a, b): len(overlap_episodes(traj, a, b, min_ticks, after_s))
            for a, b in pairs}


def overlap_counts_batch(traj: Trajectory, a: str, b: str, min_ticks: int = 3,
                         after_s: float = 0.0) -> npt.NDArray[np.int64]:
    """Return the episode count of the pair per run, shape (N,) (vectorised over the batch).

    Same definition as :func:`overlap_episodes`; an unbatched trajectory gives shape (1,).
    """
    if min_ticks < 1:
        raise ValueError(f'min_ticks must be an integer >= 1, got {min_ticks}')
    phase = traj.phase if traj.batched else traj.phase[np.newaxis]
    k0 = _first_tick(traj, after_s)
    both = (phase[:, :, LEGS.index(a)] != 0) & (phase[:, :, LEGS.index(b)] != 0)
    both[:, :k0] = False
    n = both.shape[0]
    padded = np.zeros((n, both.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = both
    d = np.diff(padded, axis=1)
    rows_s, cols_s = np.nonzero(d == 1)
    rows_e, cols_e = np.nonzero(d == -1)
    # np.nonzero is row-major, so starts and ends pair up in order.
    lengths = cols_e - cols_s
    long_enough = lengths >= min_ticks
    return np.bincount(rows_s[long_enough], minlength=n).astype(np.int64)


def classify_swing_counts(phase: npt.NDArray[np.uint8]) -> str:
    """Return the gait label of a block of ticks (shape (T, 6)) by the rule of the module.

    Rule, checked in this order over the ticks of the block:

    1. ``tripod`` if at least 50 % of the ticks have exactly the legs of one tripod group
       (L1 R2 L3 or R1 L2 R3) in swing (this implies ipsilateral neighbours in antiphase);
    2. ``irregular`` if no leg swings at all, or if two adjacent ipsilateral legs swing
       together in more than 5 % of the ticks (no metachronal order);
    3. ``wave`` if on average fewer than 1.5 legs are in swing;
    4. ``tetrapod`` if on average 1.5 to 2.5 legs are in swing;
    5. ``irregular`` otherwise.

    For ideal patterns of equal legs with duty factor ``beta`` the mean number of legs in
    swing is ``6 (1 - beta)``: 3 for the tripod (beta 1/2), 2 for the tetrapod (beta 2/3)
    and 1 for the wave gait (beta 5/6); the bounds 1.5 and 2.5 are the midpoints, i.e.
    duty factors 0.75 and 0.58. The mean, not the maximum, is used because the left and the
    right metachronal waves are not locked: in slow walking a left and a right leg often
    swing together although each side steps one leg at a time.
    """
    if phase.ndim != 2 or phase.shape[1] != len(LEGS) or phase.shape[0] == 0:
        raise ValueError(f'phase block must have shape (T > 0, 6), got {phase.shape}')
    swing = phase != 0
    count = np.count_nonzero(swing, axis=1)
    ticks = float(count.size)
    tripod = np.zeros(count.shape, dtype=bool)
    for group in TRIPOD_GROUPS:
        want = np.zeros(len(LEGS), dtype=bool)
        want[[LEGS.index(g) for g in group]] = True
        tripod |= np.all(swing == want, axis=1)
    if np.count_nonzero(tripod) / ticks >= TRIPOD_MIN_FRACTION:
        return 'tripod'
    if not np.any(count):
        return 'irregular'
    ipsi_both = np.zeros(count.shape, dtype=bool)
    for a, b in IPSI_PAIRS:
        ipsi_both |= swing[:, LEGS.index(a)] & swing[:, LEGS.index(b)]
    if np.count_nonzero(ipsi_both) / ticks > IPSI_OVERLAP_MAX_FRACTION:
        return 'irregular'
    mean_swing = float(np.mean(count))
    if mean_swing < WAVE_MAX_MEAN_SWING:
        return 'wave'
    if mean_swing < TETRAPOD_MAX_MEAN_SWING:
        return 'tetrapod'
    return 'irregular'


def gait_label(traj: Trajectory, after_s: float = 0.0) -> str:
    """Return the gait label of the ticks at ``>= after_s`` (see :func:`classify_swing_counts`)."""
    _require_unbatched(traj, 'gait_label()')
    k0 = _first_tick(traj, after_s)
    if k0 >= traj.ticks:
        return 'irregular'
    return classify_swing_counts(traj.phase[k0:])


GAIT_WINDOW_S = 2.0
"""Default length in s of the windows of the gait label over time (summary and live)."""


def window_bounds(ticks: int, dt_s: float, window_s: float = GAIT_WINDOW_S,
                  after_s: float = 0.0) -> List[Tuple[int, int]]:
    """Return ``(start, stop)`` tick ranges of the gait windows of a run of ``ticks`` rows.

    Consecutive windows of ``round(window_s / dt_s)`` ticks from ``after_s``; the last one is
    kept when it is at least half a window long; a run shorter than one window gives a
    single window over all its ticks at ``>= after_s``. The last element is therefore the
    window a live display shows while the run has reached ``ticks`` rows.
    """
    if not (window_s > 0.0 and math.isfinite(window_s)):
        raise ValueError(f'window_s must be a positive finite time in s, got {window_s}')
    if not (dt_s > 0.0 and math.isfinite(dt_s)):
        raise ValueError(f'dt_s must be a positive finite time in s, got {dt_s}')
    if after_s < 0.0 or not math.isfinite(after_s):
        raise ValueError(f'after_s must be a finite time >= 0 s, got {after_s}')
    k0 = int(math.ceil(after_s / dt_s - 1e-9))
    width = max(1, int(round(window_s / dt_s)))
    out: List[Tuple[int, int]] = []
    start = k0
    while start < ticks:
        stop = min(start + width, ticks)
        if stop - start < width / 2 and out:
            break
        out.append((start, stop))
        start = stop
    return out


def gait_windows(traj: Trajectory, window_s: float = GAIT_WINDOW_S,
                 after_s: float = 0.0) -> List[Tuple[float, float, str]]:
    """Return ``(start_s, end_s, label)`` for the windows of :func:`window_bounds`."""
    _require_unbatched(traj, 'gait_windows()')
    return [(start * traj.dt, stop * traj.dt, classify_swing_counts(traj.phase[start:stop]))
            for start, stop in window_bounds(traj.ticks, traj.dt, window_s, after_s)]


def hold_indices(times: npt.NDArray[np.int64],
                 grid: npt.NDArray[np.int64]) -> npt.NDArray[np.intp]:
    """Return for each grid time the index of the last sample at or before it (-1: none).

    ``times`` (sorted, ascending) are the sample times of one leg, e.g. header stamps in
    ns; this is how states of legs that tick at different moments are put on one grid.
    """
    return np.searchsorted(times, grid, side='right') - 1


def time_grid(start: int, end: int, dt_ns: float) -> npt.NDArray[np.int64]:
    """Return the grid ``start + round(k * dt_ns)`` for k = 0, 1, ... up to ``end`` (ns)."""
    if end < start:
        return np.zeros(0, dtype=np.int64)
    count = int(np.floor((end - start) / dt_ns)) + 1
    return start + np.round(np.arange(count) * dt_ns).astype(np.int64)


def live_gait_window(origin: int, times: Sequence[npt.NDArray[np.int64]],
                     phases: Sequence[npt.NDArray[np.uint8]], step: float, dt_s: float,
                     window_s: float = GAIT_WINDOW_S, after_s: float = 0.0,
                     ) -> Optional[Tuple[float, float, str]]:
    """Return the gait window a run's summary would end with if the run ended now.

    The states seen so far (per leg in LEGS order: sorted sample ``times`` and ``phases``)
    are put on the grid ``origin + round(k * step)`` as a bag is read (each leg's last
    state at or before each grid time, :func:`hold_indices`): ticks with ``origin`` 0 and
    ``step`` 1 for a lockstep run, header stamps in ns with the legs' latest first stamp
    and ``dt_s * 1e9`` for a realtime run. The grid runs to the earliest last sample; the
    window is the last of :func:`window_bounds`, labelled by :func:`classify_swing_counts`
    as :func:`gait_windows` labels it. Returns ``(start_s, end_s, label)``, or None when no
    window has begun or the states kept do not reach back to its start.
    """
    if len(times) != len(LEGS) or len(phases) != len(LEGS):
        raise ValueError(f'need the samples of {len(LEGS)} legs, got {len(times)}')
    if any(t.size == 0 for t in times):
        return None
    end = min(int(t[-1]) for t in times)
    if end < origin:
        return None
    count = int(np.floor((end - origin) / step)) + 1
    bounds = window_bounds(count, dt_s, window_s, after_s)
    if not bounds:
        return None
    start, stop = bounds[-1]
    grid = origin + np.round(np.arange(start, stop) * step).astype(np.int64)
    columns = []
    for leg_times, leg_phases in zip(times, phases):
        index = hold_indices(leg_times, grid)
        if index[0] < 0:
            return None
        columns.append(leg_phases[index])
    return start * dt_s, stop * dt_s, classify_swing_counts(np.stack(columns, axis=1))


@dataclass(frozen=True)
class LagFit:
    """Ipsilateral lag against the caudal leg's period, with a least-squares line.

    Attributes:
        lag_s: lags in s, one per rostral swing onset, pooled over the ipsilateral pairs.
        period_s: the caudal leg's period in s at that step.
        slope: d lag / d period (NaN when fewer than 2 distinct periods).
        intercept_s: lag at zero period in s (NaN likewise).

    """

    lag_s: npt.NDArray[np.float64]
    period_s: npt.NDArray[np.float64]
    slope: float
    intercept_s: float


def fit_lag(lag_s: npt.ArrayLike, period_s: npt.ArrayLike) -> LagFit:
    """Fit ``lag = intercept + slope * period`` by least squares over the steps."""
    lag = np.asarray(lag_s, dtype=np.float64).ravel()
    per = np.asarray(period_s, dtype=np.float64).ravel()
    if lag.shape != per.shape:
        raise ValueError(f'lag_s and period_s differ in length: {lag.size} vs {per.size}')
    if lag.size < 2 or float(np.ptp(per)) <= 0.0:
        return LagFit(lag, per, float('nan'), float('nan'))
    design = np.stack([np.ones_like(per), per], axis=1)
    coef, *_ = np.linalg.lstsq(design, lag, rcond=None)
    return LagFit(lag, per, float(coef[1]), float(coef[0]))


def ipsilateral_lag(traj: Trajectory, after_s: float = 0.0) -> Tuple[LagFit, Dict[str, LagFit]]:
    """Return the pooled lag fit and the fit per ipsilateral pair ``'B/A'``."""
    on_all = swing_onsets(traj)
    on_after = swing_onsets(traj, after_s)
    per_pair = {}
    lags = []
    periods = []
    for a, b in IPSI_PAIRS:
        phase, period, _ = relative_phase_events(on_all[LEGS.index(a)],
                                                 on_after[LEGS.index(b)])
        lag = phase * period * traj.dt
        per = period * traj.dt
        per_pair[pair_key(a, b)] = fit_lag(lag, per)
        lags.append(lag)
        periods.append(per)
    return fit_lag(np.concatenate(lags), np.concatenate(periods)), per_pair


def _mean(x: npt.NDArray[np.float64]) -> float:
    return float(np.mean(x)) if x.size else float('nan')


def _std(x: npt.NDArray[np.float64]) -> float:
    return float(np.std(x)) if x.size else float('nan')


@dataclass
class GaitMetrics:
    """All gait metrics of one run (see the module docstring for the definitions).

    Per-leg dicts are keyed by leg name; phase dicts by ``'B/A'``; overlap dicts by
    ``'A-B'``. Times in s, margins in mm. ``stability`` is None when no geometry was given.
    """

    dt_s: float
    duration_s: float
    after_s: float
    min_ticks: int
    steps: Dict[str, int]
    period_mean_s: Dict[str, float]
    period_std_s: Dict[str, float]
    swing_mean_s: Dict[str, float]
    stance_mean_s: Dict[str, float]
    duty_factor: Dict[str, float]
    phase_mean: Dict[str, float]
    phase_spread: Dict[str, float]
    phase_angular_std: Dict[str, float]
    phase_n: Dict[str, int]
    overlaps: Dict[str, int]
    ipsi_overlaps: int
    contra_overlaps: int
    legs_in_swing_fraction: List[float]
    gait_label: str
    gait_windows: List[Tuple[float, float, str]]
    lag_slope: float
    lag_intercept_s: float
    lag_n: int
    lag_slope_per_pair: Dict[str, float]
    swing_onsets: Dict[str, List[int]] = field(default_factory=dict)
    touch_downs: Dict[str, List[int]] = field(default_factory=dict)
    stability: Optional[Dict[str, float]] = None

    def to_dict(self) -> Dict[str, Any]:
        """Return a JSON-serialisable dict (non-finite floats become None)."""
        out: Dict[str, Any] = jsonable(asdict(self))
        return out


def jsonable(obj: Any) -> Any:
    """Return ``obj`` with numpy values as Python ones and non-finite floats as None."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        value = float(obj)
        return value if math.isfinite(value) else None
    return obj


def compute_gait_metrics(traj: Trajectory, *, after_s: float = 0.0, min_ticks: int = 3,
                         window_s: float = GAIT_WINDOW_S, geometry: Optional[Any] = None,
                         ) -> GaitMetrics:
    """Return the :class:`GaitMetrics` of an unbatched trajectory.

    Args:
        traj: one run, arrays (T, 6).
        after_s: ignore events and ticks before this time in s (the transient).
        min_ticks: minimum length of a counted overlapping-swing episode.
        window_s: window length in s of the gait labels over time.
        geometry: a :class:`leg_controller.model.stability.StabilityGeometry` (or anything
            with ``segment_origin_mm``, ``foot_lateral_mm`` and ``com_x_mm``, e.g. Params)
            to add the static stability summary; None to skip it.

    """
    _require_unbatched(traj, 'compute_gait_metrics()')
    onsets = swing_onsets(traj, after_s)
    downs = touch_downs(traj, after_s)
    periods = step_periods_s(traj, after_s)
    swings = swing_durations_s(traj, after_s)
    stances = stance_durations_s(traj, after_s)
    duty = duty_factors(traj, after_s)
    phases = pair_phases(traj, after_s)
    stats = {k: circular_stats(v) for k, v in phases.items()}
    overlaps = overlap_counts(traj, min_ticks, after_s)
    k0 = _first_tick(traj, after_s)
    n_swing = legs_in_swing(traj)[k0:]
    hist = np.bincount(n_swing, minlength=len(LEGS) + 1).astype(np.float64)
    frac = (hist / hist.sum()).tolist() if n_swing.size else [float('nan')] * (len(LEGS) + 1)
    pooled, per_pair = ipsilateral_lag(traj, after_s)
    stability = None
    if geometry is not None:
        from leg_controller.model import stability as stab
        stability = stab.stability_summary(traj, stab.StabilityGeometry.from_params(geometry),
                                           after_s=after_s).to_dict()
    ipsi = sum(overlaps[overlap_key(a, b)] for a, b in IPSI_PAIRS)
    contra = sum(overlaps[overlap_key(a, b)] for a, b in CONTRA_PAIRS)
    return GaitMetrics(
        dt_s=float(traj.dt),
        duration_s=float((traj.ticks - 1) * traj.dt),
        after_s=float(after_s),
        min_ticks=int(min_ticks),
        steps={leg: int(onsets[j].size) for j, leg in enumerate(LEGS)},
        period_mean_s={leg: _mean(periods[j]) for j, leg in enumerate(LEGS)},
        period_std_s={leg: _std(periods[j]) for j, leg in enumerate(LEGS)},
        swing_mean_s={leg: _mean(swings[j]) for j, leg in enumerate(LEGS)},
        stance_mean_s={leg: _mean(stances[j]) for j, leg in enumerate(LEGS)},
        duty_factor={leg: float(duty[j]) for j, leg in enumerate(LEGS)},
        phase_mean={k: s.mean for k, s in stats.items()},
        phase_spread={k: s.spread for k, s in stats.items()},
        phase_angular_std={k: s.angular_std for k, s in stats.items()},
        phase_n={k: s.n for k, s in stats.items()},
        overlaps=overlaps,
        ipsi_overlaps=int(ipsi),
        contra_overlaps=int(contra),
        legs_in_swing_fraction=[float(x) for x in frac],
        gait_label=gait_label(traj, after_s),
        gait_windows=gait_windows(traj, window_s, after_s),
        lag_slope=pooled.slope,
        lag_intercept_s=pooled.intercept_s,
        lag_n=int(pooled.lag_s.size),
        lag_slope_per_pair={k: f.slope for k, f in per_pair.items()},
        swing_onsets={leg: onsets[j].tolist() for j, leg in enumerate(LEGS)},
        touch_downs={leg: downs[j].tolist() for j, leg in enumerate(LEGS)},
        stability=stability,
    )
