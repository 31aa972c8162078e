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

"""Fit the model's parameters to target gait statistics with a population optimiser.

A candidate is a value for each free parameter (a scalar name such as ``m1_shift_mm`` or
one element of a list, ``m3_contra_strength[1]``) within its search range
(:data:`SEARCH_RANGES`, always inside the parameter's :data:`SPECS` range). Its score is
:func:`leg_controller.analysis.objective.distance` between the target and the statistics
of ``starts`` runs from random starts (the same starts, relative to each candidate's [PEP,
AEP], for every candidate), pooled after a settling time. A whole generation is one call
of the batch simulator in summary mode (one :class:`Params` per run). The optimiser is
SciPy's differential evolution with vectorised evaluation.
"""

from dataclasses import dataclass, field
import math
import re
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

from leg_controller.analysis.objective import distance, Target
from leg_controller.model import gaitstats
from leg_controller.model.params import ParameterError, Params, SPECS
from leg_controller.model.simulator import simulate
from leg_controller.model.topology import NUM_LEGS

SEARCH_RANGES: Dict[str, Tuple[float, float]] = {
    'aep_mm': (4.0, 16.0),
    'pep_mm': (-16.0, -4.0),
    'min_stroke_mm': (0.0, 10.0),
    'protraction_velocity_mm_s': (30.0, 300.0),
    'retraction_ratio': (0.1, 2.0),
    'retraction_scale': (0.5, 2.0),
    'm1_shift_mm': (0.0, 20.0),
    'm1_contra_shift_mm': (0.0, 10.0),
    'm2_shift_mm': (0.0, 12.0),
    'm2_onset_mm': (0.0, 6.0),
    'm2_width_mm': (0.5, 10.0),
    'm2_contra_strength': (0.0, 3.0),
    'm3_ipsi_gain': (0.0, 2.0),
    'm3_width': (0.02, 1.0),
    'm3_inhibition': (0.0, 1.0),
    'm3_contra_strength': (0.0, 3.0),
    'contra_po_floor': (0.0, 1.0),
    'target_gap_mm': (-5.0, 10.0),
    'target_fixed_mm': (0.0, 20.0),
}
"""Search range of every fittable parameter (for lists: of each element)."""

DEFAULT_FREE: Tuple[str, ...] = (
    'protraction_velocity_mm_s', 'retraction_ratio', 'm1_shift_mm', 'm2_shift_mm',
    'm3_ipsi_gain', 'm1_contra_shift_mm', 'm3_contra_strength[0]', 'm3_contra_strength[1]',
    'm3_contra_strength[2]')
"""The free parameters when none are named: the speeds and every mechanism's strength."""

UNIDENTIFIABLE_SPREAD = 0.15
"""A parameter whose final-population SD exceeds this fraction of its range is flagged."""
MIN_DISTANCE_RISE = 1.0
"""A parameter is flagged unless moving it by 10 % of its range (either way) from the
fitted value raises the distance by at least this much (one squared z-score on average)."""

_NAME = re.compile(r'^([a-z0-9_]+)(?:\[(\d+)\])?$')


@dataclass(frozen=True)
class FreeParameter:
    """One free parameter: name, list element (or None) and search range."""

    name: str
    index: Optional[int]
    low: float
    high: float

    @property
    def label(self) -> str:
        """Return ``name`` or ``name[i]``."""
        return self.name if self.index is None else f'{self.name}[{self.index}]'


def parse_free(names: Sequence[str]) -> List[FreeParameter]:
    """Return the free parameters named (``name`` or ``name[i]``), with their ranges."""
    out: List[FreeParameter] = []
    for raw in names:
        m = _NAME.match(raw.strip())
        if not m or m.group(1) not in SEARCH_RANGES:
            raise ParameterError(f'free parameter {raw!r} is not fittable; allowed: '
                                 f'{", ".join(SEARCH_RANGES)} (lists as name[i])')
        name, idx = m.group(1), m.group(2)
        spec = SPECS[name]
        if spec.kind == 'floats':
            if idx is None or not 0 <= int(idx) < spec.length:
                raise ParameterError(f'free parameter {raw!r}: {name} is a list of '
                                     f'{spec.length}; name one element as {name}[0] .. '
                                     f'{name}[{spec.length - 1}]')
        elif idx is not None:
            raise ParameterError(f'free parameter {raw!r}: {name} is not a list')
        lo, hi = SEARCH_RANGES[name]
        if spec.low is not None:
            lo = max(lo, spec.low + (1e-9 if spec.low_open else 0.0))
        if spec.high is not None:
            hi = min(hi, spec.high)
        fp = FreeParameter(name, None if idx is None else int(idx), lo, hi)
        if any(f.label == fp.label for f in out):
            raise ParameterError(f'free parameter {fp.label} named twice')
        out.append(fp)
    if not out:
        raise ParameterError('no free parameter given')
    return out


def at_bound(fp: FreeParameter, value: float) -> bool:
    """Return True when ``value`` lies within 1 % of the range from one of its bounds."""
    margin = 0.01 * (fp.high - fp.low)
    return bool(value <= fp.low + margin or value >= fp.high - margin)


def parse_fixed(text: str) -> List[Tuple[FreeParameter, float]]:
    """Parse ``NAME=VALUE,...`` (names as for :func:`parse_free`) into (parameter, value)."""
    out = []
    for item in (t.strip() for t in text.split(',') if t.strip()):
        name, sep, value = item.partition('=')
        if not sep:
            raise ParameterError(f'fixed parameter {item!r} must be NAME=VALUE')
        try:
            v = float(value)
        except ValueError:
            raise ParameterError(f'fixed parameter {item!r}: {value!r} is not a number') from None
        out.append((parse_free([name])[0], v))
    return out


def apply(base: Params, free: Sequence[FreeParameter], values: Sequence[float],
          speed_mm_s: Optional[float] = None) -> Params:
    """Return ``base`` with the free parameters set to ``values`` (validated).

    ``speed_mm_s``: set ``retraction_ratio = speed / protraction_velocity`` (the stance
    speed ``vr`` of a leg with ``retraction_scale`` 1 is then the walking speed).
    """
    changes: Dict[str, Any] = {}
    for fp, v in zip(free, values):
        if fp.index is None:
            changes[fp.name] = float(v)
        else:
            cur = list(changes.get(fp.name, getattr(base, fp.name)))
            cur[fp.index] = float(v)
            changes[fp.name] = tuple(cur)
    p = base.replace(**changes)
    if speed_mm_s is not None:
        p = p.replace(retraction_ratio=speed_mm_s / p.protraction_velocity_mm_s)
    return p


def current_values(base: Params, free: Sequence[FreeParameter]) -> npt.NDArray[np.float64]:
    """Return the values of the free parameters in ``base``."""
    return np.array([getattr(base, f.name) if f.index is None
                     else getattr(base, f.name)[f.index] for f in free], dtype=np.float64)


@dataclass
class FitSettings:
    """How candidates are simulated and scored.

    Attributes:
        duration_s: simulated time per run (s).
        settle_s: transient ignored before the statistics (s).
        starts: random starts per candidate (statistics pooled over them).
        seed: seed of the starts and of the optimiser.
        speed_factors: per start, a factor on the candidate's ``retraction_ratio`` (so
            the starts walk at different speeds, as an animal does between steps and
            trials); None for all at the candidate's own speed.

    """

    duration_s: float = 20.0
    settle_s: float = 4.0
    starts: int = 3
    seed: int = 0
    speed_factors: Optional[Tuple[float, ...]] = None


def speed_factors(starts: int, relative_sd: float) -> Tuple[float, ...]:
    """Return ``starts`` factors ``1 + relative_sd * z`` at the normal quantiles ``z``.

    ``z`` are the quantiles at ``(s + 0.5) / starts``: mean 1 and (for many starts) SD
    ``relative_sd``, the same for every candidate.
    """
    from statistics import NormalDist
    z = [NormalDist().inv_cdf((s + 0.5) / starts) for s in range(starts)]
    out = tuple(1.0 + relative_sd * v for v in z)
    if min(out) <= 0.0:
        raise ParameterError(f'speed SD {relative_sd:.3g} of the mean is too large for '
                             f'{starts} starts (a start would walk at speed <= 0)')
    return out


def _unit_starts(settings: FitSettings) -> npt.NDArray[np.float64]:
    return np.random.default_rng(settings.seed).uniform(0.0, 1.0, (settings.starts, NUM_LEGS))


def evaluate(candidates: Sequence[Optional[Params]], settings: FitSettings,
             ) -> List[Optional[gaitstats.GaitStatistics]]:
    """Return the pooled statistics of each candidate (None for an invalid one).

    All valid candidates times ``starts`` runs are one call of the batch simulator.
    """
    valid = [i for i, c in enumerate(candidates) if c is not None]
    out: List[Optional[gaitstats.GaitStatistics]] = [None] * len(candidates)
    if not valid:
        return out
    unit = _unit_starts(settings)
    runs: List[Params] = []
    x0 = []
    for i in valid:
        c = candidates[i]
        if c is None:
            continue
        for s in range(settings.starts):
            if settings.speed_factors is None:
                runs.append(c)
            else:
                runs.append(c.replace(
                    retraction_ratio=c.retraction_ratio * settings.speed_factors[s]))
            x0.append(c.pep_mm + unit[s] * (c.aep_mm - c.pep_mm))
    steps = int(round(settings.duration_s / runs[0].dt_s))
    batch = simulate(runs, steps=steps, initial_positions=np.array(x0), summary=True)
    for k, i in enumerate(valid):
        recs = [batch.run(k * settings.starts + s) for s in range(settings.starts)]
        out[i] = gaitstats.gait_statistics(recs, after_s=settings.settle_s)
    return out


def statistic_values(stats: Optional[gaitstats.GaitStatistics], keys: Sequence[str],
                     ) -> Dict[str, Any]:
    """Return ``{key: mean}`` (NaN for a missing candidate) for :func:`distance`."""
    out: Dict[str, Any] = {}
    for k in keys:
        if stats is None:
            out[k] = [math.nan] * (NUM_LEGS + 1) if k == 'legs_in_swing' else math.nan
        else:
            out[k] = stats.value(k)
    return out


FAILED_DISTANCE = 1.0e6
"""Score of a candidate that is invalid or whose legs do not all step."""


@dataclass
class FitResult:
    """What :func:`fit` found."""

    free: List[FreeParameter]
    default: Params
    fitted: Params
    default_distance: float
    fitted_distance: float
    default_stats: Optional[gaitstats.GaitStatistics]
    fitted_stats: Optional[gaitstats.GaitStatistics]
    generations: int
    evaluations: int
    wall_s: float
    population_sd: Dict[str, float]
    sensitivity: Dict[str, float]
    identifiable: Dict[str, bool]
    history: List[float] = field(default_factory=list)


def fit(target: Target, base: Params, free: Sequence[FreeParameter], *,
        settings: Optional[FitSettings] = None, generations: int = 30,
        budget_s: Optional[float] = None, popsize: int = 8,
        speed_from_target: bool = False,
        progress: Optional[Callable[[int, float, float], None]] = None) -> FitResult:
    """Fit the free parameters of ``base`` to ``target``.

    Args:
        target: the statistics to match.
        base: values of the parameters that are not free (and the starting point).
        free: the free parameters (see :func:`parse_free`).
        settings: simulation settings of a candidate.
        generations: most generations of differential evolution.
        budget_s: stop after the generation that exceeds this wall time (s), if given.
        popsize: population size per free parameter (SciPy's ``popsize``).
        speed_from_target: set ``retraction_ratio`` from the target's ``speed_mm_s``.
        progress: called after every generation with (generation, best distance, s).

    """
    from scipy.optimize import differential_evolution  # type: ignore[import-untyped]
    settings = settings or FitSettings()
    keys = target.keys()
    speed = None
    if speed_from_target:
        if 'speed_mm_s' not in target.values:
            raise ParameterError('--speed-from-target needs speed_mm_s in the target')
        if any(f.name == 'retraction_ratio' for f in free):
            raise ParameterError('retraction_ratio cannot be free with --speed-from-target '
                                 '(it is set from the target speed)')
        speed = float(target.values['speed_mm_s'][0])
    score_keys = [k for k in keys if not (speed is not None and k == 'speed_mm_s')]
    score_target = Target({k: target.values[k] for k in score_keys}, target.source)
    free = list(free)
    bounds = [(f.low, f.high) for f in free]
    evaluations = 0

    def candidate(values: Any) -> Optional[Params]:
        try:
            return apply(base, free, values, speed)
        except ParameterError:
            return None

    def score(stats: List[Optional[gaitstats.GaitStatistics]]) -> npt.NDArray[np.float64]:
        d = np.array([float(distance(score_target, statistic_values(s, score_keys)))
                      for s in stats])
        return np.where(np.isfinite(d), d, FAILED_DISTANCE)

    best_seen = [math.inf]

    def objective(x: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        nonlocal evaluations
        cols = x.T if x.ndim == 2 else x[None, :]
        cands = [candidate(c) for c in cols]
        evaluations += len(cands)
        d = score(evaluate(cands, settings))
        best_seen[0] = min(best_seen[0], float(np.min(d)))
        return d

    start = current_values(base, free)
    start = np.clip(start, [b[0] for b in bounds], [b[1] for b in bounds])
    default_params = candidate(start) or base
    default_stats = evaluate([default_params], settings)[0]
    default_distance = float(score([default_stats])[0])
    t0 = time.perf_counter()
    history: List[float] = []

    def callback(xk: Any, convergence: Any = None) -> bool:
        # the (xk, convergence) form works with every SciPy that has vectorized=True
        history.append(best_seen[0])
        elapsed = time.perf_counter() - t0
        if progress is not None:
            progress(len(history), history[-1], elapsed)
        return budget_s is not None and elapsed > budget_s

    result = differential_evolution(
        objective, bounds, vectorized=True, updating='deferred', popsize=popsize,
        maxiter=int(generations), seed=settings.seed, polish=False, x0=start, tol=1e-3,
        callback=callback, init='latinhypercube')
    best = np.asarray(result.x, dtype=np.float64)
    fitted = candidate(best) or base
    fitted_stats = evaluate([fitted], settings)[0]
    fitted_distance = float(score([fitted_stats])[0])
    pop = np.asarray(result.population)
    energies = np.asarray(result.population_energies)
    # members close to the best: within the best distance plus one (in squared z units)
    close = pop[energies <= float(np.min(energies)) + 1.0]
    spread = np.std(close, axis=0) if close.shape[0] > 1 else np.zeros(len(free))
    # sensitivity: distance change for +-10 % of the range around the best, one batch
    probes: List[Optional[Params]] = []
    for j, f in enumerate(free):
        for sign in (-1.0, 1.0):
            v = best.copy()
            v[j] = np.clip(v[j] + sign * 0.1 * (f.high - f.low), f.low, f.high)
            probes.append(candidate(v))
    probe_d = score(evaluate(probes, settings))
    sensitivity = {f.label: float(min(probe_d[2 * j], probe_d[2 * j + 1]) - fitted_distance)
                   for j, f in enumerate(free)}
    pop_sd = {f.label: float(spread[j]) for j, f in enumerate(free)}
    identifiable = {f.label: bool(spread[j] <= UNIDENTIFIABLE_SPREAD * (f.high - f.low)
                                  and sensitivity[f.label] >= MIN_DISTANCE_RISE)
                    for j, f in enumerate(free)}
    return FitResult(free, default_params, fitted, default_distance, fitted_distance,
                     default_stats, fitted_stats, len(history), evaluations,
                     time.perf_counter() - t0, pop_sd, sensitivity, identifiable, history)


def comparison(target: Target, stats: Dict[str, Optional[gaitstats.GaitStatistics]],
               ) -> Dict[str, Dict[str, Any]]:
    """Return per target key the target mean and sd and each named model's value."""
    out: Dict[str, Dict[str, Any]] = {}
    for k in target.keys():
        mean, sd = target.values[k]
        row: Dict[str, Any] = {'target': mean, 'target_sd': sd}
        for name, st in stats.items():
            row[name] = statistic_values(st, [k])[k]
        out[k] = row
    return out
