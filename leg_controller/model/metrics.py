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
trajectory. Events are tick indices: a *swing onset* (lift-off) of a leg is a tick
``k >= 1`` with ``phase[k-1] == 0`` and ``phase[k] == 1``; a *touch-down* is a tick with
``phase[k-1] == 1`` and ``phase[k] == 0``. Times are ``tick * dt`` in s.

Period, swing, stance, duty factor, phases and the ipsilateral lag are measured on these
events by :mod:`leg_controller.model.events`, the one implementation that the pooled
statistics (:mod:`leg_controller.model.gaitstats`), bags and footfall tables use too; its
docstring has their definitions. Defined here, on the ticks of the trajectory:

- adjacent pairs: ipsilateral pairs report the rostral leg relative to the caudal one
  (``L2/L3``, ``L1/L2``, ``R2/R3``, ``R1/R2``: small positive phases mean a metachronal
  wave running rear to front), contralateral pairs the right leg relative to the left
  (``R1/L1``, ``R2/L2``, ``R3/L3``); pair keys are ``'B/A'``, "B relative to A"; a set of
  phases is summarised by the circular mean, the circular spread ``1 - R`` (``R`` the mean
  resultant length: 0 when all phases agree, 1 when uniform) and the angular standard
  deviation ``sqrt(-2 ln R) / (2 pi)`` in cycles;
- overlapping-swing episode of two legs: a maximal run of ticks in which both legs swing,
  counted when it lasts at least ``min_ticks`` ticks (default 3);
- the slope of a least-squares line ``lag = intercept + slope * period`` over all steps is
  0 for a constant lag and equals the phase for a constant phase;
- legs in swing, gait labels and windows (:func:`classify_swing_counts`).

``after_s`` (where offered) ignores the transient: only events at time ``>= after_s`` are
counted (for a phase, B's onset), and only ticks at time ``>= after_s`` enter tick counts.
"""

from dataclasses import asdict, dataclass, field
import math
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, TypeVar

import numpy as np
import numpy.typing as npt

from leg_controller.model import events
# The pairs, pair_key, circular_stats and fit_lag are the event engine's; offered here too
# because every user of the metrics names them.
from leg_controller.model.events import (  # noqa: F401
    ADJACENT_PAIRS, circular_stats, CONTRA_PAIRS, fit_lag, IPSI_PAIRS, LagFit, pair_key)
from leg_controller.model.topology import LEGS
from leg_controller.model.trajectory import Trajectory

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
    return events.first_tick(traj.dt, after_s)


def _footfalls(traj: Trajectory, what: str) -> events.Footfalls:
    """Return the lift-offs and touch-downs of an unbatched trajectory (no speed)."""
    _require_unbatched(traj, what)
    return events.from_phase(traj.phase, traj.dt)


def swing_onsets(traj: Trajectory, after_s: float = 0.0) -> List[npt.NDArray[np.int64]]:
    """Return per leg (in LEGS order) the ticks of the 0 -> 1 transitions at ``>= after_s``."""
    return events.lift_offs(_footfalls(traj, 'swing_onsets()'), after_s)


def touch_downs(traj: Trajectory, after_s: float = 0.0) -> List[npt.NDArray[np.int64]]:
    """Return per leg (in LEGS order) the ticks of the 1 -> 0 transitions at ``>= after_s``."""
    return events.touch_downs(_footfalls(traj, 'touch_downs()'), after_s)


def step_periods_s(traj: Trajectory, after_s: float = 0.0) -> List[npt.NDArray[np.float64]]:
    """Return per leg the step periods in s (:func:`events.periods_s`)."""
    return events.periods_s(_footfalls(traj, 'step_periods_s()'), after_s)


def swing_durations_s(traj: Trajectory,
                      after_s: float = 0.0) -> List[npt.NDArray[np.float64]]:
    """Return per leg the durations in s of the completed swings starting at ``>= after_s``."""
    return events.swing_durations_s(_footfalls(traj, 'swing_durations_s()'), after_s)


def stance_durations_s(traj: Trajectory,
                       after_s: float = 0.0) -> List[npt.NDArray[np.float64]]:
    """Return per leg the durations in s of completed stances starting at ``>= after_s``.

    A stance starts at a touch-down; the stance a run starts in is not counted.
    """
    return events.stance_durations_s(_footfalls(traj, 'stance_durations_s()'), after_s)


def duty_factors(traj: Trajectory, after_s: float = 0.0) -> npt.NDArray[np.float64]:
    """Return per leg (6,) the stance fraction of ticks over whole cycles (NaN: < 2 onsets).

    Whole cycles are the ticks from the first to (excluding) the last swing onset at
    ``>= after_s`` (:func:`events.duty_factors`).
    """
    return events.duty_factors(_footfalls(traj, 'duty_factors()'), after_s)


def relative_phases(traj: Trajectory, a: str, b: str,
                    after_s: float = 0.0) -> npt.NDArray[np.float64]:
    """Return the phases of leg ``b`` relative to leg ``a`` (B's onsets at ``>= after_s``)."""
    return events.pair_phase_events(_footfalls(traj, 'relative_phases()'), a, b, after_s)[0]


def pair_phases(traj: Trajectory, after_s: float = 0.0,
                pairs: Sequence[Tuple[str, str]] = ADJACENT_PAIRS,
                ) -> Dict[str, npt.NDArray[np.float64]]:
    """Return ``{'B/A': phases}`` for each (A, B) of ``pairs`` (default: all adjacent)."""
    return events.pair_phases(_footfalls(traj, 'pair_phases()'), after_s, pairs)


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


def _lag_fits(ff: events.Footfalls, after_s: float) -> Tuple[LagFit, Dict[str, LagFit]]:
    lags = events.ipsilateral_lags(ff, after_s)
    per_pair = {key: fit_lag(lag, per) for key, (lag, per) in lags.items()}
    pooled = fit_lag(np.concatenate([lag for lag, _ in lags.values()]),
                     np.concatenate([per for _, per in lags.values()]))
    return pooled, per_pair


def ipsilateral_lag(traj: Trajectory, after_s: float = 0.0) -> Tuple[LagFit, Dict[str, LagFit]]:
    """Return the pooled lag fit and the fit per ipsilateral pair ``'B/A'``."""
    return _lag_fits(_footfalls(traj, 'ipsilateral_lag()'), after_s)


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
    ff = _footfalls(traj, 'compute_gait_metrics()')
    onsets = events.lift_offs(ff, after_s)
    downs = events.touch_downs(ff, after_s)
    periods = events.periods_s(ff, after_s)
    swings = events.swing_durations_s(ff, after_s)
    stances = events.stance_durations_s(ff, after_s)
    duty = events.duty_factors(ff, after_s)
    phases = events.pair_phases(ff, after_s)
    stats = {k: circular_stats(v) for k, v in phases.items()}
    overlaps = overlap_counts(traj, min_ticks, after_s)
    k0 = _first_tick(traj, after_s)
    n_swing = legs_in_swing(traj)[k0:]
    hist = np.bincount(n_swing, minlength=len(LEGS) + 1).astype(np.float64)
    frac = (hist / hist.sum()).tolist() if n_swing.size else [float('nan')] * (len(LEGS) + 1)
    pooled, per_pair = _lag_fits(ff, after_s)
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
