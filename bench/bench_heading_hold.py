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

"""What the heading hold does to a straight walk of the simulated hexapod, and what it costs.

Walks the default robot closed loop without ROS
(:func:`leg_controller.experiments.closedloop.hold_trial`: six leg controllers with the stance
speeds of a Twist as body velocity, the bridge's joint path, MuJoCo, odometry yaw fed back
through the heading hold) straight ahead at ``vr / vp`` 0.5 and 1.0 (``linear.x`` 0.15 and
0.30 m/s), with the hold off and on (its default gain, 8 /s, and limit, 0.3 rad/s; the
legs' default ``max_speed_ratio`` 1.0), from the legs' default start and from random starts
(``np.random.default_rng(seed)``, six positions uniform in ``[pep_mm, aep_mm]``, all
stance; the same starts for every arm). Per walk: yaw drift (end minus start, degrees),
largest yaw deviation, lateral drift across the start heading (mm), forward speed over
the commanded ``1000 * linear.x``. Per arm: the mean of the absolute drifts. Timing: CPU
seconds per walk; ``ratio_to_off`` is the hold's over the walks without it (same run).

Usage: ``python bench/bench_heading_hold.py [--quick] [--smoke] [--seed N] [--out FILE]``
(default: 3 starts, 20 s walks; ``--quick``: 1 start, 10 s; ``--smoke``: 1 start, 0.5 only,
1 s, for the test). The JSON goes to stdout and to ``--out``; the table to stderr.
"""

import argparse
from pathlib import Path
import platform
import sys
import time
from typing import Any, Dict, List, Optional

import numpy as np

from leg_controller.experiments.closedloop import hold_trial
from leg_controller.kinematics.description import default_description
from leg_controller.kinematics.heading import DEFAULT_GAIN_PER_S
from leg_controller.model import Params

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchio import emit  # noqa: E402,I100 - the bench directory is not a package

SIZES: Dict[str, Dict[str, Any]] = {
    'default': {'starts': 3, 'duration_s': 20.0, 'speeds': (0.5, 1.0)},
    'quick': {'starts': 1, 'duration_s': 10.0, 'speeds': (0.5, 1.0)},
    'smoke': {'starts': 1, 'duration_s': 1.0, 'speeds': (0.5,)},
}
"""Run sizes by option."""

KEYS = ('yaw_drift_deg', 'max_abs_yaw_deg', 'lateral_drift_mm', 'speed_ratio')


def run(size: Dict[str, Any], seed: int) -> Dict[str, Any]:
    """Walk every speed and arm from every start; return walks, summary and timing."""
    desc, params = default_description(), Params()
    rng = np.random.default_rng(seed)
    starts: List[Optional[List[float]]] = [None] + [
        rng.uniform(params.pep_mm, params.aep_mm, 6).tolist() for _ in range(size['starts'] - 1)]
    steps = int(round(size['duration_s'] / params.dt_s))
    walks: List[Dict[str, Any]] = []
    summary: List[Dict[str, Any]] = []
    cpu: Dict[str, List[float]] = {'off': [], 'on': []}
    for ratio in size['speeds']:
        for arm, gain in (('off', None), ('on', DEFAULT_GAIN_PER_S)):
            rows = []
            for i, start in enumerate(starts):
                c0 = time.process_time()
                r = hold_trial(desc, params, ratio, gain_per_s=gain, steps=steps,
                               initial_positions_mm=start)
                cpu[arm].append(time.process_time() - c0)
                rows.append(r)
                walks.append({'vr_vp': ratio, 'hold': arm, 'start': i, **r})
            summary.append({
                'vr_vp': ratio, 'hold': arm, 'walks': len(rows),
                'mean_abs_yaw_drift_deg': float(np.mean([abs(r['yaw_drift_deg']) for r in rows])),
                'mean_max_abs_yaw_deg': float(np.mean([r['max_abs_yaw_deg'] for r in rows])),
                'mean_abs_lateral_drift_mm': float(np.mean([abs(r['lateral_drift_mm'])
                                                            for r in rows])),
                'mean_speed_ratio': float(np.mean([r['speed_ratio'] for r in rows])),
                'falls': int(sum(bool(r['fell']) for r in rows)),
                'speed_limited_fraction': float(np.mean([r['speed_limited_periods'] / (steps + 1)
                                                         for r in rows]))})
    off = float(np.mean(cpu['off']))
    timing = {arm: {'cpu_s_per_walk': float(np.mean(v)), 'ratio_to_off': float(np.mean(v)) / off}
              for arm, v in cpu.items()}
    return {'walks': walks, 'summary': summary, 'timing': timing}


def main(argv: List[str]) -> int:
    """Run the benchmark; print the table to stderr and the JSON to stdout."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--quick', action='store_true', help='1 start, 10 s walks')
    parser.add_argument('--smoke', action='store_true', help='one speed, 1 s walks (tests)')
    parser.add_argument('--seed', type=int, default=1, help='seed of the random starts')
    parser.add_argument('--out', type=Path, default=None, help='also write the JSON here')
    args = parser.parse_args(argv)
    key = 'smoke' if args.smoke else 'quick' if args.quick else 'default'
    size = SIZES[key]
    measured = run(size, args.seed)
    result = {'benchmark': 'heading_hold', 'size': key, 'python': platform.python_version(),
              'seed': args.seed, 'gain_per_s': DEFAULT_GAIN_PER_S, **size,
              'speeds': list(size['speeds']), **measured}
    lines = [f'{"vr/vp":>5} {"hold":>4} {"walks":>5} {"|yaw| deg":>9} {"max|yaw|":>8} '
             f'{"|lat| mm":>8} {"speed":>6} {"limited":>7}']
    for s in measured['summary']:
        lines.append(f'{s["vr_vp"]:5.1f} {s["hold"]:>4} {s["walks"]:5d} '
                     f'{s["mean_abs_yaw_drift_deg"]:9.2f} {s["mean_max_abs_yaw_deg"]:8.2f} '
                     f'{s["mean_abs_lateral_drift_mm"]:8.1f} {s["mean_speed_ratio"]:6.3f} '
                     f'{s["speed_limited_fraction"]:7.2f}')
    for arm, t in measured['timing'].items():
        lines.append(f'hold {arm}: {t["cpu_s_per_walk"]:.2f} cpu s/walk, ratio_to_off '
                     f'{t["ratio_to_off"]:.2f}')
    emit(result, '\n'.join(lines), args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
