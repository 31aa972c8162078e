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

"""Section 5.2 of the paper, measured and reported (MODEL.md: "report, not required").

With the left legs retracting faster than the right ones, the paper finds that the segment
with the strongest contralateral coupling makes the fewest overlapping contralateral
swings. :func:`run_section52` runs many random starts (one batch per condition) and counts,
per run, the overlapping-swing episodes of each contralateral pair (L1/R1, L2/R2, L3/R3;
episodes of at least :data:`MIN_TICKS` ticks after the first :data:`AFTER_S` s,
:func:`leg_controller.model.metrics.overlap_counts_batch`).

Conditions: left 0 %, 5 % and 10 % faster (``retraction_scale`` = (s, s, s, 1, 1, 1)), each
with the contralateral strengths front-strongest (1.0, 0.5, 0.25) and rear-strongest
(0.25, 0.5, 1.0); the other parameters are those given (the defaults: ``vr/vp = 0.5``).
Starts are uniform random positions in ``[pep_mm, aep_mm]``, all legs in stance, from
``simulate(..., seed=seed)``: the same starts for every condition. Deterministic for equal
arguments. ``hexapod experiment section52`` runs it.
"""

import json
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np

from leg_controller.model import Params, simulate
from leg_controller.model.metrics import overlap_counts_batch

PAIRS: Tuple[Tuple[str, str], ...] = (('L1', 'R1'), ('L2', 'R2'), ('L3', 'R3'))
"""The contralateral pairs, front to rear."""
SEGMENTS: Tuple[str, ...] = ('front', 'middle', 'rear')
STRENGTHS: Dict[str, Tuple[float, float, float]] = {
    'front-strongest': (1.0, 0.5, 0.25), 'rear-strongest': (0.25, 0.5, 1.0)}
"""``m3_contra_strength`` of each condition, by name."""
LEFT_FASTER: Tuple[float, ...] = (0.0, 0.05, 0.10)
"""How much faster the left legs retract (fraction)."""
AFTER_S = 5.0
"""Episodes are counted after this time of each run."""
MIN_TICKS = 3
"""An episode is at least this many ticks with both legs of a pair in swing."""
DEFAULT_SEED = 52
SIZES: Dict[str, Dict[str, int]] = {
    'default': {'runs': 400, 'steps': 12000},
    'quick': {'runs': 100, 'steps': 6000},
    'smoke': {'runs': 4, 'steps': 1200},
}
"""Random starts per condition and ticks per run, by size (``--quick``, ``--smoke``)."""

Progress = Callable[[int, int, str], None]


def measure(params: Params, runs: int, steps: int, seed: int) -> Dict[str, Any]:
    """Simulate ``runs`` random starts and count contralateral overlaps per segment."""
    if steps * params.dt_s <= AFTER_S:
        raise ValueError(f'steps {steps} of {params.dt_s} s end before the counting starts '
                         f'({AFTER_S:g} s)')
    traj = simulate(params, steps=steps, batch=runs, seed=seed)
    minutes = (steps * params.dt_s - AFTER_S) / 60.0
    per_segment: Dict[str, Any] = {}
    for seg, (a, b) in zip(SEGMENTS, PAIRS):
        counts = overlap_counts_batch(traj, a, b, min_ticks=MIN_TICKS, after_s=AFTER_S)
        per_segment[seg] = {
            'pair': f'{a}/{b}',
            'mean_per_run': float(counts.mean()),
            'per_minute': float(counts.mean() / minutes),
            'median_per_run': float(np.median(counts)),
            'runs_without_overlap': float(np.mean(counts == 0)),
            'total': int(counts.sum()),
        }
    means = [per_segment[s]['mean_per_run'] for s in SEGMENTS]
    strengths = params.m3_contra_strength
    least = SEGMENTS[int(np.argmin(means))]
    strongest = SEGMENTS[int(np.argmax(strengths))]
    tied = sum(1 for m in means if m == min(means)) > 1
    return {
        'retraction_scale': list(params.retraction_scale),
        'm3_contra_strength': list(strengths),
        'segments': per_segment,
        'least_overlaps': 'tie' if tied else least,
        'strongest_coupling': strongest,
        'strongest_overlaps_least': (not tied) and least == strongest,
    }


def run_section52(base: Optional[Params] = None, *, runs: int, steps: int,
                  seed: int = DEFAULT_SEED,
                  progress: Optional[Progress] = None) -> Dict[str, Any]:
    """Measure every condition on top of ``base`` (the defaults); return the JSON-able result."""
    if runs < 1 or steps < 1:
        raise ValueError(f'runs and steps must be >= 1 (got {runs}, {steps})')
    base = Params() if base is None else base
    conditions: List[Dict[str, Any]] = []
    total = len(LEFT_FASTER) * len(STRENGTHS)
    for faster in LEFT_FASTER:
        scale = 1.0 + faster
        for name, strengths in STRENGTHS.items():
            p = base.replace(retraction_scale=(scale,) * 3 + (1.0,) * 3,
                             m3_contra_strength=strengths)
            row = measure(p, runs, steps, seed)
            row['left_faster'] = faster
            row['strengths_name'] = name
            conditions.append(row)
            if progress is not None:
                progress(len(conditions), total, f'left {faster * 100:.0f} % faster, {name}')
    return {
        'benchmark': 'section_5_2',
        'what': 'overlapping contralateral swings per segment with unequal left/right '
                'retraction speeds (paper section 5.2; MODEL.md: report, not required)',
        'runs_per_condition': runs, 'steps': steps, 'dt_s': base.dt_s,
        'after_s': AFTER_S, 'min_ticks': MIN_TICKS, 'seed': seed,
        'starts': 'uniform random positions in [pep_mm, aep_mm], all legs in stance',
        'conditions': conditions,
    }


def _strengths_cell(c: Mapping[str, Any]) -> str:
    return f'{c["strengths_name"]} {tuple(c["m3_contra_strength"])}'


def format_table(result: Mapping[str, Any]) -> str:
    """Format the result as a plain-text table."""
    lines = [f'section 5.2: contralateral overlap episodes per run ({result["runs_per_condition"]}'
             f' random starts, {result["steps"] * result["dt_s"]:.0f} s, counted after '
             f'{result["after_s"]:.0f} s, >= {result["min_ticks"]} ticks)',
             f'{"left faster":>11} {"strengths":<26}{"front":>8}{"middle":>8}{"rear":>8}'
             f'  least     strongest-least?']
    for c in result['conditions']:
        seg = c['segments']
        lines.append(f'{c["left_faster"] * 100:>10.0f}% '
                     f'{_strengths_cell(c):<26}'
                     f'{seg["front"]["mean_per_run"]:>8.2f}{seg["middle"]["mean_per_run"]:>8.2f}'
                     f'{seg["rear"]["mean_per_run"]:>8.2f}  {c["least_overlaps"]:<9} '
                     f'{"yes" if c["strongest_overlaps_least"] else "no"}')
    return '\n'.join(lines)


def format_markdown(result: Mapping[str, Any]) -> str:
    """Format the result as a Markdown table (mean overlap episodes per run)."""
    lines = ['| left faster | strengths | front | middle | rear | least | strongest least |',
             '| ---: | --- | ---: | ---: | ---: | --- | --- |']
    for c in result['conditions']:
        seg = c['segments']
        lines.append(f'| {c["left_faster"] * 100:.0f} % | {_strengths_cell(c)} | '
                     f'{seg["front"]["mean_per_run"]:.2f} | {seg["middle"]["mean_per_run"]:.2f}'
                     f' | {seg["rear"]["mean_per_run"]:.2f} | {c["least_overlaps"]} | '
                     f'{"yes" if c["strongest_overlaps_least"] else "no"} |')
    return '\n'.join(lines)


def write_json(result: Mapping[str, Any], path: Union[str, Path]) -> Path:
    """Write the result as JSON to ``path``."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, 'w', encoding='utf-8') as handle:
        json.dump(result, handle, indent=2)
        handle.write('\n')
    return out


def write_markdown(result: Mapping[str, Any], path: Union[str, Path]) -> Path:
    """Write :func:`format_markdown` of the result to ``path``."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, 'w', encoding='utf-8') as handle:
        handle.write(format_markdown(result) + '\n')
    return out
