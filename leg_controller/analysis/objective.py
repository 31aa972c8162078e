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

"""The fit objective: a target of gait statistics and the distance of a model to it.

A target (a statistics YAML, or the statistics of measured footfalls) names some of
:data:`~leg_controller.model.gaitstats.STAT_KEYS`, each with a mean and an SD;
:func:`distance` is the mean over them of the squared z-score of the model's mean (phases
on the circle). ``hexapod stats --model`` and ``hexapod fit`` (:mod:`leg_controller.analysis.fit`)
score with it.
"""

from dataclasses import dataclass
import math
from pathlib import Path
from typing import Any, Dict, List, Mapping, Tuple, Union

import numpy as np
import yaml

from leg_controller.model.events import FootfallError
from leg_controller.model.gaitstats import GaitStatistics, STAT_KEYS
from leg_controller.model.topology import NUM_LEGS

PHASE_KEYS = frozenset({'ipsi_phase', 'contra_phase'})
"""Statistics that are phases (compared on the circle)."""

DEFAULT_SD: Dict[str, float] = {
    'period_s': 0.1, 'swing_s': 0.05, 'stance_s': 0.1, 'duty': 0.05, 'ipsi_phase': 0.1,
    'contra_phase': 0.1, 'lag_slope': 0.2, 'lag_intercept_s': 0.05, 'legs_in_swing': 0.05,
    'speed_mm_s': 5.0}
"""The weight (as an SD) of a target statistic given without ``sd``."""

YAML_META_KEYS = frozenset({'source', 'note'})
"""Free-text keys a statistics YAML may carry besides :data:`STAT_KEYS`."""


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
