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

"""What a run of the ablation experiment costs on this machine (a timing benchmark).

The experiment itself (the science: what each mechanism buys the body) is
``hexapod experiment ablation`` (:mod:`leg_controller.experiments.ablation`; 5 starts,
10 s walks); this bench times it. It runs
:func:`~leg_controller.experiments.ablation.run_ablation` (every condition, the three
speeds) at a reduced size, one condition at a time, and reports the CPU time (of the
process: the walk is single-threaded) and wall time of one walk, with the summary rows of
the walks it timed (speed ratio, slip, falls, margins, unstable fractions, overlaps,
drift). The baseline of the timing is the fixed tripod condition of the same run (same
walks through the same physics, no model): ``ratio_to_tripod`` is the CPU time of a
condition's walks over the tripod's, i.e. what the model adds.

Usage: ``python bench/bench_ablation.py [--quick] [--smoke] [--out build/bench/ablation.json]``
(default: 2 starts, 6 s walks measured after 2 s; ``--quick``: 1 start, 4 s after 1 s;
``--smoke``: one speed, 1 s walks, for the test). The JSON goes to stdout and to ``--out``;
the table goes to stderr.
"""

import argparse
from pathlib import Path
import platform
import sys
import time
from typing import Any, Dict, List

from leg_controller.experiments import ablation
from leg_controller.kinematics.description import default_description
from leg_controller.model import metrics, Params

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchio import emit  # noqa: E402,I100 - the bench directory is not a package

SIZES: Dict[str, Dict[str, Any]] = {
    'default': {'starts': 2, 'duration_s': 6.0, 'after_s': 2.0, 'speeds': ablation.SPEED_RATIOS},
    'quick': {'starts': 1, 'duration_s': 4.0, 'after_s': 1.0, 'speeds': ablation.SPEED_RATIOS},
    'smoke': {'starts': 1, 'duration_s': 1.0, 'after_s': 0.5, 'speeds': (0.5,)},
}
"""Run sizes by option."""


def _timed_runs(size: Dict[str, Any]) -> Dict[str, Any]:
    desc = default_description()
    base = Params()
    rows: List[Dict[str, Any]] = []
    seconds: Dict[str, float] = {}
    wall: Dict[str, float] = {}
    for name in ablation.CONDITION_NAMES:
        t0 = time.process_time()
        w0 = time.perf_counter()
        result = ablation.run_ablation(desc, base, speeds=size['speeds'], conditions=[name],
                                       starts=size['starts'], seed=0,
                                       duration_s=size['duration_s'], after_s=size['after_s'])
        seconds[name] = time.process_time() - t0
        wall[name] = time.perf_counter() - w0
        rows.extend(result.summary)
    walks = len(size['speeds']) * size['starts']
    timing = {name: {'cpu_s_per_walk': s / walks, 'wall_s_per_walk': wall[name] / walks,
                     'ratio_to_tripod': s / seconds['tripod']}
              for name, s in seconds.items()}
    return {'rows': rows, 'timing': timing, 'walks_per_condition': walks}


def main(argv: List[str]) -> int:
    """Run the benchmark; print the table to stderr and the JSON to stdout."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--quick', action='store_true', help='1 start, 4 s walks')
    parser.add_argument('--smoke', action='store_true', help='one speed, 1 s walks (tests)')
    parser.add_argument('--out', type=Path, default=None, help='also write the JSON here')
    args = parser.parse_args(argv)
    key = 'smoke' if args.smoke else 'quick' if args.quick else 'default'
    size = SIZES[key]
    measured = _timed_runs(size)
    result = {'benchmark': 'ablation', 'size': key, 'python': platform.python_version(),
              'starts': size['starts'], 'duration_s': size['duration_s'],
              'after_s': size['after_s'], 'speeds': list(size['speeds']),
              'summary': metrics.jsonable(measured['rows']), 'timing': measured['timing'],
              'walks_per_condition': measured['walks_per_condition']}
    lines = [ablation.format_table(measured['rows']), '',
             f'{"condition":<14} {"cpu s/walk":>10} {"wall s/walk":>11} {"ratio_to_tripod":>16}']
    for name, t in measured['timing'].items():
        lines.append(f'{name:<14} {t["cpu_s_per_walk"]:10.2f} {t["wall_s_per_walk"]:11.2f} '
                     f'{t["ratio_to_tripod"]:16.2f}')
    emit(result, '\n'.join(lines), args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
