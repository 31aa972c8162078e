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

"""Gait events and what is measured on them: the one engine of every gait source.

Every source of a walk is a :class:`Footfalls`: per leg, the ticks of its lift-offs
(swing onsets) and touch-downs at a time resolution ``dt_s``. A simulated or recorded
trajectory gives them through its phase transitions (:func:`from_phase`: a lift-off is a
tick ``k >= 1`` with ``phase[k-1] == 0`` and ``phase[k] == 1``, a touch-down the reverse);
a footfall table (:mod:`leg_controller.analysis.footfalls`) and the simulator's summary mode
(:class:`leg_controller.model.gaitstats.FootfallBatch`) give them directly. The functions
below are the only implementation of the step measures; :mod:`leg_controller.model.metrics`
(``GaitMetrics``, one run) and :mod:`leg_controller.model.gaitstats` (statistics pooled
over recordings) both call them.

Definitions (MODEL.md, "What the model must reproduce"):

- step period: time between consecutive lift-offs of one leg;
- swing duration: from a lift-off to the next touch-down; stance duration: from a
  touch-down to the next lift-off;
- duty factor: stance ticks over cycle ticks between the first and the last counted
  lift-off of the leg (whole cycles only; per cycle, its stance is from the touch-down
  after its lift-off to the next lift-off);
- phase of leg B relative to leg A: ``(tB - tA) / (tA' - tA)`` for each lift-off ``tB`` of
  B, where ``tA`` is A's last lift-off at or before ``tB`` and ``tA'`` A's next one, so the
  phase is in [0, 1); summarised on the circle (:func:`circular_stats`);
- ipsilateral lag: the numerator of the ipsilateral phase in s, ``tB - tA``, against the
  caudal leg's period at that step.

``after_s`` drops the transient: only lift-offs at ``>= after_s`` start counted periods,
swings, cycles and phases (the reference cycle of a phase may start earlier), and only
touch-downs at ``>= after_s`` start counted stances.
"""

from dataclasses import dataclass
import math
from typing import Dict, List, Sequence, Tuple

import numpy as np
import numpy.typing as npt

from leg_controller.model.topology import LEGS, NUM_LEGS

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]

IPSI_PAIRS: Tuple[Tuple[str, str], ...] = (
    ('L3', 'L2'), ('L2', 'L1'), ('R3', 'R2'), ('R2', 'R1'))
"""Adjacent ipsilateral pairs as (A, B) = (caudal, rostral): phase of B relative to A."""
CONTRA_PAIRS: Tuple[Tuple[str, str], ...] = (('L1', 'R1'), ('L2', 'R2'), ('L3', 'R3'))
"""Contralateral pairs as (A, B) = (left, right): phase of B relative to A."""
ADJACENT_PAIRS: Tuple[Tuple[str, str], ...] = IPSI_PAIRS + CONTRA_PAIRS
"""All seven adjacent pairs (A, B)."""


class FootfallError(ValueError):
    """Footfall input that cannot be read: missing columns, overlapping events, no steps."""


def pair_key(a: str, b: str) -> str:
    """Return the key ``'B/A'`` of the phase of leg ``b`` relative to leg ``a``."""
    return f'{b}/{a}'


def first_tick(dt_s: float, after_s: float) -> int:
    """Return the first tick at time ``>= after_s`` (ticks of ``dt_s``)."""
    if after_s < 0.0 or not math.isfinite(after_s):
        raise ValueError(f'after_s must be a finite time >= 0 s, got {after_s}')
    return int(math.ceil(after_s / dt_s - 1e-9))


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


def transitions(phase: npt.NDArray[np.uint8]) -> Tuple[List[IntArray], List[IntArray]]:
    """Return per leg the ticks of the 0 -> 1 (lift-off) and 1 -> 0 (touch-down) changes.

    ``phase`` has shape (T, 6), 0 stance and 1 swing; tick 0 is never an event.
    """
    d = np.diff(phase.astype(np.int8), axis=0)
    lift = [np.flatnonzero(d[:, j] == 1).astype(np.int64) + 1 for j in range(d.shape[1])]
    down = [np.flatnonzero(d[:, j] == -1).astype(np.int64) + 1 for j in range(d.shape[1])]
    return lift, down


def from_phase(phase: npt.NDArray[np.uint8], dt_s: float, label: str = '',
               speed_mm_s: float = float('nan')) -> Footfalls:
    """Return the footfalls of one run's phases (shape (T, 6)), see :func:`transitions`."""
    lift, down = transitions(phase)
    return Footfalls(tuple(lift), tuple(down), float(dt_s), label, speed_mm_s)


def next_after(events: npt.NDArray[np.integer], starts: npt.NDArray[np.integer]) -> IntArray:
    """For each start, the first event strictly after it, or -1 (both sorted ticks)."""
    idx = np.searchsorted(events, starts, side='right')
    out = np.full(np.shape(starts), -1, dtype=np.int64)
    ok = idx < events.size
    out[ok] = events[idx[ok]]
    return out


def lift_offs(ff: Footfalls, after_s: float = 0.0) -> List[IntArray]:
    """Return per leg the lift-off ticks at ``>= after_s``."""
    k0 = first_tick(ff.dt_s, after_s)
    return [lo[lo >= k0] for lo in ff.lift_off]


def touch_downs(ff: Footfalls, after_s: float = 0.0) -> List[IntArray]:
    """Return per leg the touch-down ticks at ``>= after_s``."""
    k0 = first_tick(ff.dt_s, after_s)
    return [td[td >= k0] for td in ff.touch_down]


def periods_s(ff: Footfalls, after_s: float = 0.0) -> List[FloatArray]:
    """Return per leg the step periods in s (differences of consecutive lift-offs)."""
    return [np.diff(on).astype(np.float64) * ff.dt_s for on in lift_offs(ff, after_s)]


def swing_durations_s(ff: Footfalls, after_s: float = 0.0) -> List[FloatArray]:
    """Return per leg the durations in s of the completed swings starting at ``>= after_s``."""
    out = []
    for on, td in zip(lift_offs(ff, after_s), ff.touch_down):
        nxt = next_after(td, on)
        ok = nxt >= 0
        out.append((nxt[ok] - on[ok]).astype(np.float64) * ff.dt_s)
    return out


def stance_durations_s(ff: Footfalls, after_s: float = 0.0) -> List[FloatArray]:
    """Return per leg the durations in s of completed stances starting at ``>= after_s``.

    A stance starts at a touch-down; the stance a recording starts in is not counted.
    """
    out = []
    for td, on in zip(touch_downs(ff, after_s), ff.lift_off):
        nxt = next_after(on, td)
        ok = nxt >= 0
        out.append((nxt[ok] - td[ok]).astype(np.float64) * ff.dt_s)
    return out


def duty_cycles(ff: Footfalls, after_s: float = 0.0) -> List[Tuple[IntArray, IntArray]]:
    """Return per leg ``(stance ticks, cycle ticks)`` of each whole cycle at ``>= after_s``.

    A cycle runs from a counted lift-off to the next one; its stance from the touch-down
    after the lift-off to the next lift-off. Legs with fewer than two counted lift-offs
    have empty arrays.
    """
    out = []
    for on, td in zip(lift_offs(ff, after_s), ff.touch_down):
        if on.size < 2:
            empty = np.zeros(0, dtype=np.int64)
            out.append((empty, empty))
            continue
        out.append((on[1:] - next_after(td, on[:-1]), np.diff(on)))
    return out


def duty_factors(ff: Footfalls, after_s: float = 0.0) -> FloatArray:
    """Return per leg (6,) the stance fraction of the whole cycles (NaN: < 2 lift-offs)."""
    out = np.full(NUM_LEGS, np.nan)
    for j, (stance, cycle) in enumerate(duty_cycles(ff, after_s)):
        if cycle.size:
            out[j] = float(np.sum(stance)) / float(np.sum(cycle))
    return out


def relative_phase_events(onsets_a: npt.NDArray[np.integer], onsets_b: npt.NDArray[np.integer],
                          ) -> Tuple[FloatArray, FloatArray, npt.NDArray[np.intp]]:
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


def pair_phase_events(ff: Footfalls, a: str, b: str, after_s: float = 0.0,
                      ) -> Tuple[FloatArray, FloatArray, npt.NDArray[np.intp]]:
    """Return :func:`relative_phase_events` of leg ``b`` (lift-offs at ``>= after_s``) in ``a``."""
    on_b = lift_offs(ff, after_s)[LEGS.index(b)]
    return relative_phase_events(ff.lift_off[LEGS.index(a)], on_b)


def pair_phases(ff: Footfalls, after_s: float = 0.0,
                pairs: Sequence[Tuple[str, str]] = ADJACENT_PAIRS) -> Dict[str, FloatArray]:
    """Return ``{'B/A': phases}`` for each (A, B) of ``pairs`` (default: all adjacent)."""
    on_after = lift_offs(ff, after_s)
    return {pair_key(a, b): relative_phase_events(ff.lift_off[LEGS.index(a)],
                                                  on_after[LEGS.index(b)])[0]
            for a, b in pairs}


def ipsilateral_lags(ff: Footfalls, after_s: float = 0.0,
                     ) -> Dict[str, Tuple[FloatArray, FloatArray]]:
    """Return ``{'B/A': (lag in s, caudal period in s)}`` per ipsilateral pair, per step."""
    on_after = lift_offs(ff, after_s)
    out = {}
    for a, b in IPSI_PAIRS:
        phase, period, _ = relative_phase_events(ff.lift_off[LEGS.index(a)],
                                                 on_after[LEGS.index(b)])
        out[pair_key(a, b)] = (phase * period * ff.dt_s, period * ff.dt_s)
    return out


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
    """Return the circular mean, spread and angular std of ``phases`` (cycles).

    The mean is the angle of the mean unit vector ``exp(2 pi i phase)`` as a fraction of a
    cycle in [0, 1); ``R`` is that vector's length. ``scipy.stats.circmean`` and
    ``circstd`` (``low=0, high=1``) agree to rounding but not bit for bit (they sum sines and
    cosines separately; test/test_events.py pins the agreement), so this stays numpy.
    """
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


@dataclass(frozen=True)
class LagFit:
    """Ipsilateral lag against the caudal leg's period, with a least-squares line.

    Attributes:
        lag_s: lags in s, one per rostral swing onset, pooled over the ipsilateral pairs.
        period_s: the caudal leg's period in s at that step.
        slope: d lag / d period (NaN when fewer than 2 distinct periods).
        intercept_s: lag at zero period in s (NaN likewise).

    """

    lag_s: FloatArray
    period_s: FloatArray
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
