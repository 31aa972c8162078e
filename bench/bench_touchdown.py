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

"""What sensory touch-down does on the simulated body: a closed-loop walk, off and on.

:func:`leg_controller.experiments.closedloop.run_closed_loop` (six LegControllers -> the bridge's
joint path -> MuJoCo -> foot contacts -> the legs; default robot description, the leg
nodes' default start, no ROS) at each speed ``vr / vp`` for ``--duration`` s, with:

* ``off``: ``touchdown_from_contact`` false (the default: the open-loop walk);
* ``on``: true, ``min_swing_progress`` 0.5 (the default);
* ``on_progress_0``: true, ``min_swing_progress`` 0 (contact at lift-off counts).

Per condition: the body numbers of the ablation experiment after ``--after`` s (speed,
slip, falls, margin), the swings (count, mean/min/max duration), swings ended by contact
before the AEP threshold, stance contact-loss episodes, the fraction of stance ticks whose
foot had no contact, and ``replay_equal``: ``simulate()`` given the contacts the legs used
reproduces their trajectory bit for bit. Deterministic (no random numbers); the wall time
is reported but is not the point.

Usage: ``python bench/bench_touchdown.py [--speeds 0.5] [--duration 10] [--quick]
[--smoke] [--out F]``. The JSON goes to stdout (and ``--out``), the table to stderr.
"""

import argparse
import os
from pathlib import Path
import sys
import time
from typing import Any, Dict, List

import numpy as np

from leg_controller.experiments.closedloop import closed_loop_numbers, run_closed_loop
from leg_controller.kinematics.description import default_description
from leg_controller.model import Params, simulate
from leg_controller.model.metrics import jsonable
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM
from leg_controller.sim.physics import HexapodPhysics

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchio import emit  # noqa: E402,I100 - the bench directory is not a package

CONDITIONS = {'off': {}, 'on': {'touchdown_from_contact': True},
              'on_progress_0': {'touchdown_from_contact': True, 'min_swing_progress': 0.0}}


def one(ratio: float, changes: Dict[str, Any], steps: int, after_s: float) -> Dict[str, Any]:
    """Walk one condition; return its numbers."""
    desc = default_description()
    params = Params(retraction_ratio=ratio, **changes)
    t0 = time.perf_counter()
    run = run_closed_loop(HexapodPhysics(desc), params, DEFAULT_INITIAL_POSITIONS_MM, steps)
    wall = time.perf_counter() - t0
    replay = simulate(params, steps=steps, initial_positions=DEFAULT_INITIAL_POSITIONS_MM,
                      contacts=run.contacts)
    row = closed_loop_numbers(run, desc, params, after_s=after_s)
    row['replay_equal'] = all(np.array_equal(getattr(replay, f), getattr(run.trajectory, f))
                              for f in ('position', 'phase', 'pep_threshold', 'aep_threshold'))
    row['wall_s'] = wall
    return row


def main(argv: List[str]) -> int:
    """Run the conditions; print the table to stderr and the JSON to stdout."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--speeds', type=float, nargs='+', default=[0.5], help='vr / vp')
    parser.add_argument('--duration', type=float, default=10.0, help='walk (s)')
    parser.add_argument('--after', type=float, default=2.0, help='measure after (s)')
    parser.add_argument('--quick', action='store_true', help='3 s walks, measured after 1 s')
    parser.add_argument('--smoke', action='store_true', help='1 s walks (tests)')
    parser.add_argument('--out', type=Path, default=None, help='also write the JSON here')
    args = parser.parse_args(argv)
    duration, after = ((1.0, 0.2) if args.smoke else (3.0, 1.0) if args.quick
                       else (args.duration, args.after))
    steps = int(round(duration / Params().dt_s))
    rows = []
    for ratio in args.speeds:
        for name, changes in CONDITIONS.items():
            row = {'condition': name, 'vr_vp': ratio}
            row.update(one(ratio, changes, steps, after))
            rows.append(row)
    result = {'bench': 'touchdown', 'duration_s': duration, 'after_s': after,
              'load_average_1min': os.getloadavg()[0], 'runs': jsonable(rows)}
    cols = [('condition', 's', 14), ('vr_vp', '.1f', 5), ('speed_mm_s', '.1f', 10),
            ('commanded_speed_mm_s', '.0f', 6), ('slip_mean_mm_s', '.1f', 9),
            ('slip_p95_mm_s', '.0f', 7), ('fell', '', 5), ('swings', 'd', 6),
            ('swing_mean_s', '.3f', 8), ('swing_min_s', '.3f', 8),
            ('contact_touchdowns', 'd', 8), ('stance_contact_losses', 'd', 7),
            ('stance_ticks_without_contact', '.3f', 8), ('replay_equal', '', 6)]
    heads = ['condition', 'vr/vp', 'speed mm/s', 'cmd', 'slip mm/s', 'slip95', 'fell',
             'swings', 'swing s', 'min s', 'by cont', 'losses', 'no cont', 'replay']
    lines = [' '.join(f'{h:>{w}}' for h, (_k, _f, w) in zip(heads, cols))]
    for row in rows:
        lines.append(' '.join(f'{str(row[k]) if not f else format(row[k], f):>{w}}'
                              for k, f, w in cols))
    emit(result, '\n'.join(lines), args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
