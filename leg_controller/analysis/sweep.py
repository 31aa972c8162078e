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

"""Parameter sweeps: a grid of parameter values times N random starts, batch-simulated.

A ``--vary`` spec is ``name=start:stop:count`` (``count`` evenly spaced values from
``start`` to ``stop`` inclusive) where ``name`` is a numeric field of
:class:`~leg_controller.model.params.Params`, or ``name[i]=...`` for element ``i`` of a
list field (e.g. ``m3_contra_strength[0]``). At every grid point the same N random starts
(one seed) run as one batch; the metrics are averaged over the runs, after a transient.

Metrics per grid point (:data:`SWEEP_METRICS`): fraction of ticks statically stable, the
smallest and the mean stability margin (mm), overlapping-swing episodes per run of the
ipsilateral and the contralateral pairs, mean step period (s), mean duty factor, circular
mean of the ipsilateral phase (rostral relative to caudal) and circular spread of the
contralateral phase, and the fraction of runs labelled tripod, tetrapod, wave, irregular.
"""

import csv
from dataclasses import dataclass
import itertools
import math
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from leg_controller.analysis import style
from leg_controller.model import metrics, stability
from leg_controller.model.params import Params, SPECS
from leg_controller.model.simulator import simulate

SWEEP_METRICS: Tuple[str, ...] = (
    'stable_fraction', 'min_margin_mm', 'mean_margin_mm', 'ipsi_overlaps', 'contra_overlaps',
    'period_s', 'duty_factor', 'ipsi_phase', 'contra_phase_spread', 'tripod_fraction',
    'tetrapod_fraction', 'wave_fraction', 'irregular_fraction')
"""Metric columns of the sweep CSV, any of which the heatmap can show."""
METRIC_LABELS = {
    'stable_fraction': 'fraction of ticks statically stable',
    'min_margin_mm': 'smallest stability margin (mm)',
    'mean_margin_mm': 'mean stability margin (mm)',
    'ipsi_overlaps': 'ipsilateral overlapping swings per run',
    'contra_overlaps': 'contralateral overlapping swings per run',
    'period_s': 'mean step period (s)',
    'duty_factor': 'mean duty factor',
    'ipsi_phase': 'ipsilateral phase (rostral rel. caudal)',
    'contra_phase_spread': 'contralateral phase spread (1 - R)',
    'tripod_fraction': 'fraction of runs: tripod',
    'tetrapod_fraction': 'fraction of runs: tetrapod',
    'wave_fraction': 'fraction of runs: wave',
    'irregular_fraction': 'fraction of runs: irregular',
}
"""Axis / colour-bar label of each metric."""


class SweepError(ValueError):
    """A bad --vary spec or metric name (the message lists what is allowed)."""


@dataclass(frozen=True)
class Vary:
    """One swept parameter: ``name`` (and ``index`` for a list field) over ``values``."""

    name: str
    index: Optional[int]
    values: Tuple[float, ...]

    @property
    def label(self) -> str:
        """Return ``name`` or ``name[i]``."""
        return self.name if self.index is None else f'{self.name}[{self.index}]'

    def apply(self, params: Params, value: float) -> Params:
        """Return ``params`` with this parameter set to ``value`` (validated by Params)."""
        if self.index is None:
            return params.replace(**{self.name: float(value)})
        current = list(getattr(params, self.name))
        current[self.index] = float(value)
        return params.replace(**{self.name: tuple(current)})


def numeric_names() -> List[str]:
    """Return the names that ``--vary`` accepts (list fields with ``[i]``)."""
    out = []
    for name, spec in SPECS.items():
        if spec.kind == 'float':
            out.append(name)
        elif spec.kind == 'floats':
            out.append(f'{name}[0..{spec.length - 1}]')
    return out


def parse_vary(text: str) -> Vary:
    """Parse ``name=start:stop:count`` (or ``name[i]=...``); raise SweepError when bad."""
    allowed = ', '.join(numeric_names())
    if '=' not in text:
        raise SweepError(f'--vary {text!r}: expected name=start:stop:count')
    lhs, rhs = text.split('=', 1)
    lhs = lhs.strip()
    index: Optional[int] = None
    name = lhs
    if lhs.endswith(']') and '[' in lhs:
        name, idx = lhs[:-1].split('[', 1)
        try:
            index = int(idx)
        except ValueError:
            raise SweepError(f'--vary {text!r}: index {idx!r} is not an integer') from None
    spec = SPECS.get(name)
    if spec is None or spec.kind not in ('float', 'floats'):
        raise SweepError(f'--vary {text!r}: unknown numeric parameter {name!r}; allowed: '
                         f'{allowed}')
    if spec.kind == 'floats':
        if index is None or not 0 <= index < spec.length:
            raise SweepError(f'--vary {text!r}: {name} is a list of {spec.length}; give '
                             f'{name}[i] with i in 0..{spec.length - 1}')
    elif index is not None:
        raise SweepError(f'--vary {text!r}: {name} is a single number, not a list')
    parts = rhs.split(':')
    if len(parts) != 3:
        raise SweepError(f'--vary {text!r}: range must be start:stop:count, e.g. 0.2:1.0:5')
    try:
        start, stop = float(parts[0]), float(parts[1])
        count = int(parts[2])
    except ValueError:
        raise SweepError(f'--vary {text!r}: start and stop must be numbers and count an '
                         f'integer, e.g. 0.2:1.0:5') from None
    if not (math.isfinite(start) and math.isfinite(stop)) or count < 1:
        raise SweepError(f'--vary {text!r}: need finite start, stop and count >= 1')
    values = tuple(float(v) for v in np.linspace(start, stop, count))
    return Vary(name, index, values)


def _run_metrics(traj: Any, params: Params, after_s: float,
                 min_ticks: int) -> Dict[str, float]:
    k0 = int(math.ceil(after_s / traj.dt - 1e-9))
    geom = stability.StabilityGeometry.from_params(params)
    margin = stability.stability_margin_mm(traj.position[:, k0:], traj.phase[:, k0:], geom)
    n = traj.position.shape[0]
    ipsi = sum(metrics.overlap_counts_batch(traj, a, b, min_ticks, after_s)
               for a, b in metrics.IPSI_PAIRS)
    contra = sum(metrics.overlap_counts_batch(traj, a, b, min_ticks, after_s)
                 for a, b in metrics.CONTRA_PAIRS)
    periods: List[npt.NDArray[np.float64]] = []
    duty: List[float] = []
    ipsi_phase: List[npt.NDArray[np.float64]] = []
    contra_phase: List[npt.NDArray[np.float64]] = []
    labels: List[str] = []
    for i in range(n):
        run = traj.run(i)
        periods.extend(metrics.step_periods_s(run, after_s))
        duty.extend(float(d) for d in metrics.duty_factors(run, after_s) if np.isfinite(d))
        ph = metrics.pair_phases(run, after_s)
        ipsi_phase.extend(ph[metrics.pair_key(a, b)] for a, b in metrics.IPSI_PAIRS)
        contra_phase.extend(ph[metrics.pair_key(a, b)] for a, b in metrics.CONTRA_PAIRS)
        labels.append(metrics.gait_label(run, after_s))
    per = np.concatenate(periods) if periods else np.zeros(0)
    finite = margin[np.isfinite(margin)]
    out = {
        'stable_fraction': float(np.mean(margin > 0.0)) if margin.size else math.nan,
        'min_margin_mm': float(np.min(margin)) if margin.size else math.nan,
        'mean_margin_mm': float(np.mean(finite)) if finite.size else math.nan,
        'ipsi_overlaps': float(np.mean(ipsi)),
        'contra_overlaps': float(np.mean(contra)),
        'period_s': float(np.mean(per)) if per.size else math.nan,
        'duty_factor': float(np.mean(duty)) if duty else math.nan,
        'ipsi_phase': metrics.circular_stats(np.concatenate(ipsi_phase)).mean,
        'contra_phase_spread': metrics.circular_stats(np.concatenate(contra_phase)).spread,
    }
    for label in metrics.GAIT_LABELS:
        out[f'{label}_fraction'] = labels.count(label) / float(n)
    return out


def run_sweep(params: Params, varies: Sequence[Vary], *, starts: int, steps: int,
              seed: int = 0, after_s: float = 5.0, min_ticks: int = 3,
              progress: Optional[Callable[[int, int, str], None]] = None,
              ) -> List[Dict[str, float]]:
    """Run the grid; return one row per grid point: swept values, then SWEEP_METRICS.

    Every grid point is validated (``Params``) before anything runs, so a bad range fails
    fast with the parameter's own error. ``after_s`` must leave ticks to measure.
    """
    if not varies:
        raise SweepError('give at least one --vary name=start:stop:count')
    labels = [v.label for v in varies]
    if len(set(labels)) != len(labels):
        raise SweepError(f'each parameter may be varied once, got {", ".join(labels)}')
    if starts < 1 or steps < 1:
        raise SweepError(f'--starts and --steps must be >= 1, got {starts} and {steps}')
    if after_s >= steps * params.dt_s:
        raise SweepError(f'the transient after_s = {after_s:g} s is not shorter than the run '
                         f'({steps} steps = {steps * params.dt_s:g} s); give more --steps')
    grid = list(itertools.product(*(v.values for v in varies)))
    points = []
    for values in grid:
        p = params
        for vary, value in zip(varies, values):
            p = vary.apply(p, value)
        points.append(p)
    rows = []
    for i, (values, p) in enumerate(zip(grid, points)):
        if progress is not None:
            progress(i, len(grid), ', '.join(f'{lab}={val:g}' for lab, val in
                                             zip(labels, values)))
        traj = simulate(p, steps=int(steps), batch=int(starts), seed=seed)
        row: Dict[str, float] = {lab: float(val) for lab, val in zip(labels, values)}
        row.update(_run_metrics(traj, p, after_s, min_ticks))
        rows.append(row)
    if progress is not None:
        progress(len(grid), len(grid), 'done')
    return rows


def write_csv(rows: Sequence[Dict[str, float]], path: Union[str, Path]) -> Path:
    """Write the rows as CSV (header = keys of the first row) and return the path."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, 'w', newline='', encoding='utf-8') as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        for row in rows:
            writer.writerow({k: ('' if isinstance(v, float) and math.isnan(v) else repr(v))
                             for k, v in row.items()})
    return out


def check_metric(metric: str) -> str:
    """Return ``metric`` if it is a sweep metric, else raise SweepError listing them."""
    if metric not in SWEEP_METRICS:
        raise SweepError(f'unknown --metric {metric!r}; allowed: {", ".join(SWEEP_METRICS)}')
    return metric


def plot_sweep(rows: Sequence[Dict[str, float]], varies: Sequence[Vary], metric: str,
               path: Union[str, Path], *, title: str = '') -> Path:
    """Draw a line plot (one varied parameter) or a heatmap (first two; mean over others)."""
    check_metric(metric)
    fig = style.new_figure(7.0, 5.0)
    ax = fig.add_subplot(1, 1, 1)
    xs = np.array(varies[0].values)
    if len(varies) == 1:
        ys = np.array([r[metric] for r in rows])
        ax.plot(xs, ys, 'o-', color=style.LEG_COLOURS['L1'], label=METRIC_LABELS[metric])
        ax.set_xlabel(varies[0].label)
        ax.set_ylabel(METRIC_LABELS[metric])
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.legend(fontsize=8)
        fig.subplots_adjust(left=0.13, right=0.97, top=0.9, bottom=0.12)
    else:
        ys = np.array(varies[1].values)
        grid = np.full((ys.size, xs.size), 0.0)
        count = np.zeros_like(grid)
        for row in rows:
            i = int(np.argmin(np.abs(ys - row[varies[1].label])))
            j = int(np.argmin(np.abs(xs - row[varies[0].label])))
            grid[i, j] += row[metric]
            count[i, j] += 1
        grid = grid / np.maximum(count, 1)

        def edges(v: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
            if v.size == 1:
                return np.array([v[0] - 0.5, v[0] + 0.5])
            mid = (v[1:] + v[:-1]) / 2.0
            return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])

        mesh = ax.pcolormesh(edges(xs), edges(ys), grid, cmap='viridis', shading='flat')
        for i in range(ys.size):
            for j in range(xs.size):
                ax.text(xs[j], ys[i], f'{grid[i, j]:.2g}', ha='center', va='center',
                        fontsize=7, color='w' if grid[i, j] < np.nanmean(grid) else 'k')
        cbar = fig.colorbar(mesh, ax=ax)
        cbar.set_label(METRIC_LABELS[metric])
        ax.set_xlabel(varies[0].label)
        ax.set_ylabel(varies[1].label)
        fig.subplots_adjust(left=0.13, right=0.95, top=0.9, bottom=0.12)
    ax.set_title(title or METRIC_LABELS[metric], fontsize=10)
    return style.save_figure(fig, path)
