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

"""How the reference model answers a stalled leg: overlapping ipsilateral swings afterwards.

On the 2-core VM this project is measured on, every process stalls for 20-150 ms about once
a second; a realtime leg that simply went on after such a stall would be shifted against
its neighbours by the stall (the realtime pacing of ``model.scheduling.realtime_steps``
exists to prevent exactly that: it bounds the shift to ``max_lead_ticks``). This benchmark asks
whether the model itself, without any communication delay, keeps adjacent ipsilateral legs
from swinging together after such a shift. Six
:class:`~leg_controller.model.controller.LegController` objects (the per-leg code of the
nodes) are stepped in lockstep, each fed its neighbours' states of the previous tick (this
equals :func:`leg_controller.model.simulate`); at a random tick between 4 s and 6 s one
random leg stops for ``F`` ticks (its neighbours keep using its frozen state) and then
goes on where it stopped. Counted: overlap episodes of adjacent
ipsilateral pairs (at least 3 ticks with both in swing) from the freeze to 7 s after it.

Second part (``stale``): how old a neighbour's state may be when a leg uses it. A realtime
leg that is behind the clock computes up to ``max_lead_ticks`` ticks ahead of the newest
state it heard from a neighbour, so at worst every tick uses neighbour states that many
ticks old. Here every leg is fed, at every tick, its neighbours' states ``D`` ticks old
(``D`` = 1 is the reference simulator) from seeded random starts (each initial position
moved by a normal draw of sd 3 mm, clipped to +-9 mm); counted: overlap episodes from 3 s to
10 s.

Usage: ``python bench/bench_stall.py [--quick] [--smoke] [--seed S] [--out FILE]``. JSON on
stdout (``make bench`` captures it) and in ``--out``; the table on stderr.
"""

import argparse
from pathlib import Path
import sys
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from leg_controller.model import LEGS, Params
from leg_controller.model.controller import LegController
from leg_controller.model.metrics import IPSI_PAIRS, overlap_counts
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM
from leg_controller.model.topology import neighbours
from leg_controller.model.trajectory import Trajectory

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchio import emit  # noqa: E402,I100 - the bench directory is not a package

AFTER_FREEZE_S = 7.0
MIN_TICKS = 3


def overlaps_after_freeze(params: Params, leg: str, at_tick: int, frozen_ticks: int) -> int:
    """Return the ipsilateral overlap episodes from ``at_tick`` on, ``leg`` frozen meanwhile."""
    controllers = {g: LegController(g, params, DEFAULT_INITIAL_POSITIONS_MM[i])
                   for i, g in enumerate(LEGS)}
    total = at_tick + frozen_ticks + int(round(AFTER_FREEZE_S / params.dt_s))
    rows = []
    for k in range(total):
        previous = {g: c.state for g, c in controllers.items()}
        for g, c in controllers.items():
            if g == leg and at_tick <= k < at_tick + frozen_ticks:
                continue
            c.step({role: (previous[n] if n else None) for role, n in neighbours(g).items()})
        if k >= at_tick:
            rows.append([controllers[g].state for g in LEGS])
    traj = Trajectory(
        position=np.array([[s.position_mm for s in r] for r in rows]),
        phase=np.array([[int(s.swing) for s in r] for r in rows], dtype=np.uint8),
        pep_threshold=np.array([[s.pep_threshold_mm for s in r] for r in rows]),
        aep_threshold=np.array([[s.aep_threshold_mm for s in r] for r in rows]),
        dt=params.dt_s)
    return sum(overlap_counts(traj, min_ticks=MIN_TICKS, pairs=IPSI_PAIRS).values())


STALE_WALK_S = 10.0
STALE_SKIP_S = 3.0


def overlaps_with_stale_neighbours(params: Params, delay_ticks: int, seed: int) -> int:
    """Return the overlap episodes when every leg uses neighbour states ``delay_ticks`` old."""
    rng = np.random.default_rng(seed)
    start = np.clip(np.asarray(DEFAULT_INITIAL_POSITIONS_MM) + rng.normal(0.0, 3.0, 6),
                    -9.0, 9.0)
    controllers = {g: LegController(g, params, float(start[i])) for i, g in enumerate(LEGS)}
    history: List[Dict[str, Any]] = []
    skip = int(round(STALE_SKIP_S / params.dt_s))
    rows = []
    for k in range(int(round(STALE_WALK_S / params.dt_s))):
        history.append({g: c.state for g, c in controllers.items()})
        old = history[max(0, len(history) - delay_ticks)]
        for g, c in controllers.items():
            c.step({role: (old[n] if n else None) for role, n in neighbours(g).items()})
        if k >= skip:
            rows.append([controllers[g].state for g in LEGS])
        del history[:-delay_ticks]
    traj = Trajectory(
        position=np.array([[s.position_mm for s in r] for r in rows]),
        phase=np.array([[int(s.swing) for s in r] for r in rows], dtype=np.uint8),
        pep_threshold=np.array([[s.pep_threshold_mm for s in r] for r in rows]),
        aep_threshold=np.array([[s.aep_threshold_mm for s in r] for r in rows]),
        dt=params.dt_s)
    return sum(overlap_counts(traj, min_ticks=MIN_TICKS, pairs=IPSI_PAIRS).values())


def run_stale(delays: Sequence[int], runs: int) -> List[Dict[str, Any]]:
    """Measure every neighbour-state age over ``runs`` seeded starts (seeds 0..runs-1)."""
    params = Params()
    rows = []
    for delay in delays:
        counts = [overlaps_with_stale_neighbours(params, delay, seed) for seed in range(runs)]
        rows.append({'delay_ticks': delay, 'overlaps_per_run': counts,
                     'runs_with_overlap': int(sum(c > 0 for c in counts))})
    return rows


def run(freezes_ms: Sequence[float], runs: int, seed: int) -> Dict[str, Any]:
    """Measure every freeze length over ``runs`` seeded (leg, tick) draws."""
    params = Params()
    rng = np.random.default_rng(seed)
    draws = [(LEGS[int(rng.integers(len(LEGS)))],
              int(rng.integers(int(4.0 / params.dt_s), int(6.0 / params.dt_s))))
             for _ in range(runs)]
    rows: List[Dict[str, Any]] = []
    for freeze_ms in freezes_ms:
        ticks = int(round(freeze_ms * 1e-3 / params.dt_s))
        counts = [overlaps_after_freeze(params, leg, at, ticks) for leg, at in draws]
        rows.append({'freeze_ms': freeze_ms, 'freeze_ticks': ticks, 'overlaps_per_run': counts,
                     'runs_with_overlap': int(sum(c > 0 for c in counts)),
                     'mean_per_run': float(np.mean(counts))})
    return {'benchmark': 'stall',
            'what': 'ipsilateral overlap episodes in the reference model after one leg '
                    'freezes (a stalled realtime process that does not catch up)',
            'runs_per_freeze': runs, 'seed': seed, 'dt_s': params.dt_s,
            'counted_s_after_freeze': AFTER_FREEZE_S, 'min_ticks': MIN_TICKS,
            'start': 'DEFAULT_INITIAL_POSITIONS_MM, all legs in stance; vr/vp = 0.5',
            'freezes': rows}


def add_stale(result: Dict[str, Any], delays: Sequence[int], runs: int) -> Dict[str, Any]:
    """Add the ``stale`` part (see the module doc) to ``result``; return it."""
    result['stale'] = {'runs_per_delay': runs, 'walk_s': STALE_WALK_S,
                       'counted_after_s': STALE_SKIP_S, 'delays': run_stale(delays, runs)}
    return result


def table(result: Dict[str, Any]) -> str:
    """Format the result as a plain-text table."""
    lines = [f'stall: ipsilateral overlap episodes in the {result["counted_s_after_freeze"]:g} s '
             f'after one leg froze ({result["runs_per_freeze"]} seeded draws of leg and time)',
             f'{"freeze":>8} {"runs with overlap":>18} {"mean per run":>13}']
    for row in result['freezes']:
        lines.append(f'{row["freeze_ms"]:>6.0f} ms {row["runs_with_overlap"]:>12}/'
                     f'{result["runs_per_freeze"]:<5} {row["mean_per_run"]:>13.2f}')
    stale = result.get('stale')
    if stale:
        lines.append(f'stale neighbour states: runs with an overlap (3-10 s) of '
                     f'{stale["runs_per_delay"]} seeded starts')
        lines += [f'{row["delay_ticks"]:>6} ticks old {row["runs_with_overlap"]:>8}'
                  for row in stale['delays']]
    return '\n'.join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Parse the arguments, run, print the table (stderr) and the JSON (stdout)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--quick', action='store_true', help='fewer draws')
    parser.add_argument('--smoke', action='store_true', help='tiny sizes (output check only)')
    parser.add_argument('--seed', type=int, default=1, help='seed of the (leg, tick) draws')
    parser.add_argument('--out', type=Path, default=None, help='also write the JSON here')
    args = parser.parse_args(argv)
    if args.smoke:
        freezes, runs, delays, stale_runs = (0.0, 150.0), 1, (1, 5), 1
    elif args.quick:
        freezes, runs, delays, stale_runs = (0.0, 50.0, 150.0), 8, (1, 4, 5), 8
    else:
        freezes, runs = (0.0, 20.0, 50.0, 100.0, 150.0, 200.0), 24
        delays, stale_runs = (1, 2, 3, 4, 5, 6), 16
    result = add_stale(run(freezes, runs, args.seed), delays, stale_runs)
    emit(result, table(result), args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
