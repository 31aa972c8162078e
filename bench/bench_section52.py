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
swings. This script runs many random starts (one batch per condition) and counts, per run,
the overlapping-swing episodes of each contralateral pair (L1/R1, L2/R2, L3/R3; episodes of
at least 3 ticks after the first 5 s, :func:`leg_controller.model.metrics.overlap_counts_batch`).

Conditions: left 0 %, 5 % and 10 % faster (``retraction_scale`` = (s, s, s, 1, 1, 1)), each
with the contralateral strengths front-strongest (1.0, 0.5, 0.25) and rear-strongest
(0.25, 0.5, 1.0); other parameters are the defaults (``vr/vp = 0.5``).

Usage: ``python bench/bench_section52.py [--quick] [--smoke] [--out FILE]``. JSON on stdout
(``make bench`` captures it) and in ``--out``; the table on stderr.
"""

import argparse
from pathlib import Path
import sys
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from leg_controller.model import Params, simulate
from leg_controller.model.metrics import overlap_counts_batch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchio import emit  # noqa: E402,I100 - the bench directory is not a package

PAIRS: Tuple[Tuple[str, str], ...] = (('L1', 'R1'), ('L2', 'R2'), ('L3', 'R3'))
SEGMENTS = ('front', 'middle', 'rear')
STRENGTHS = {'front-strongest': (1.0, 0.5, 0.25), 'rear-strongest': (0.25, 0.5, 1.0)}
LEFT_FASTER = (0.0, 0.05, 0.10)
AFTER_S = 5.0
MIN_TICKS = 3


def measure(params: Params, runs: int, steps: int, seed: int) -> Dict[str, Any]:
    """Simulate ``runs`` random starts and count contralateral overlaps per segment."""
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


def run(runs: int, steps: int, seed: int) -> Dict[str, Any]:
    """Measure every condition; return the JSON-able result."""
    base = Params()
    conditions: List[Dict[str, Any]] = []
    for faster in LEFT_FASTER:
        scale = 1.0 + faster
        for name, strengths in STRENGTHS.items():
            p = base.replace(retraction_scale=(scale,) * 3 + (1.0,) * 3,
                             m3_contra_strength=strengths)
            row = measure(p, runs, steps, seed)
            row['left_faster'] = faster
            row['strengths_name'] = name
            conditions.append(row)
    return {
        'benchmark': 'section_5_2',
        'what': 'overlapping contralateral swings per segment with unequal left/right '
                'retraction speeds (paper section 5.2; MODEL.md: report, not required)',
        'runs_per_condition': runs, 'steps': steps, 'dt_s': base.dt_s,
        'after_s': AFTER_S, 'min_ticks': MIN_TICKS, 'seed': seed,
        'starts': 'uniform random positions in [pep_mm, aep_mm], all legs in stance',
        'conditions': conditions,
    }


def table(result: Dict[str, Any]) -> str:
    """Format the result as a plain-text table."""
    lines = [f'section 5.2: contralateral overlap episodes per run ({result["runs_per_condition"]}'
             f' random starts, {result["steps"] * result["dt_s"]:.0f} s, counted after '
             f'{result["after_s"]:.0f} s, >= {result["min_ticks"]} ticks)',
             f'{"left faster":>11} {"strengths":<26}{"front":>8}{"middle":>8}{"rear":>8}'
             f'  least     strongest-least?']
    for c in result['conditions']:
        seg = c['segments']
        lines.append(f'{c["left_faster"] * 100:>10.0f}% '
                     f'{c["strengths_name"] + " " + str(tuple(c["m3_contra_strength"])):<26}'
                     f'{seg["front"]["mean_per_run"]:>8.2f}{seg["middle"]["mean_per_run"]:>8.2f}'
                     f'{seg["rear"]["mean_per_run"]:>8.2f}  {c["least_overlaps"]:<9} '
                     f'{"yes" if c["strongest_overlaps_least"] else "no"}')
    return '\n'.join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Parse the arguments, run, print the table (stderr) and the JSON (stdout)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--quick', action='store_true', help='fewer runs, shorter runs')
    parser.add_argument('--smoke', action='store_true', help='tiny sizes (output check only)')
    parser.add_argument('--seed', type=int, default=52, help='seed of the random starts')
    parser.add_argument('--out', type=Path, default=None, help='also write the JSON here')
    args = parser.parse_args(argv)
    if args.smoke:
        runs, steps = 4, 1200
    elif args.quick:
        runs, steps = 100, 6000
    else:
        runs, steps = 400, 12000
    result = run(runs, steps, args.seed)
    emit(result, table(result), args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
