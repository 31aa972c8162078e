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

"""Per-run parameters, summary mode and the fit: throughput, memory, wall time.

Measures, each simulation in a fresh child process (so the first call pays its
allocations, as an optimiser's first generation does):

* run-ticks per second (one tick of all six legs of one run) of a batch of N runs with one
  :class:`Params` per run (all different) in summary mode, first call; the baseline in the
  same run is the same batch with one shared :class:`Params` returning the full
  :class:`Trajectory` (the simulator as it was), and the ratio to it;
* memory per run in summary mode: peak-RSS growth (``VmHWM``) of a child simulating N runs
  of ``seconds`` s, divided by N, and the projection to 100 000 runs (linear in N; the
  events grow with the steps, the working arrays with N), without and with the N
  :class:`Params` objects themselves;
* wall time of ``fit.fit`` on the Aretaon flat trials with the default free set and
  ``--generations`` generations (``--no-fit`` skips it).

Usage: ``python bench/bench_fit.py [--quick] [--smoke] [--no-fit] [--out FILE]``; the JSON
goes to stdout, the table to stderr.
"""

import argparse
import json
from pathlib import Path
import subprocess
import sys
import time
from typing import Any, Dict

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchio import emit  # noqa: E402,I100 - the bench directory is not a package

REPO = Path(__file__).resolve().parent.parent
TARGET_RUN_TICKS_S = 5_000_000.0
TARGET_MEMORY_100K_BYTES = 4 * 2 ** 30
TARGET_FIT_S = 600.0

_CHILD = """
import json, sys, time
import numpy as np
from leg_controller.model import Params, simulate
def hwm():
    with open('/proc/self/status') as f:
        return [int(ln.split()[1]) * 1024 for ln in f if ln.startswith('VmHWM')][0]
n, steps, mode = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
rng = np.random.default_rng(0)
r_start = hwm()
if mode == 'per_run':
    params = [Params(retraction_ratio=float(r), m1_shift_mm=float(m))
              for r, m in zip(rng.uniform(0.3, 1.0, n), rng.uniform(2.0, 10.0, n))]
else:
    params = Params()
r0 = hwm()
w0, c0 = time.perf_counter(), time.process_time()
out = simulate(params, steps=steps, batch=n, seed=1, summary=(mode == 'per_run'))
w1, c1 = time.perf_counter(), time.process_time()
events = int(out.ticks.size) if mode == 'per_run' else 0
print(json.dumps({'wall_s': w1 - w0, 'cpu_s': c1 - c0, 'rss_growth_bytes': hwm() - r0,
                  'rss_growth_with_params_bytes': hwm() - r_start, 'events': events}))
"""


def child(n: int, steps: int, mode: str) -> Dict[str, Any]:
    """Run one simulation in a fresh interpreter and return its measurements."""
    res = subprocess.run([sys.executable, '-c', _CHILD, str(n), str(steps), mode],
                         capture_output=True, text=True, timeout=3600, check=True)
    out: Dict[str, Any] = json.loads(res.stdout.strip().splitlines()[-1])
    return out


def main() -> int:
    """Run the benchmark and print its table and JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--quick', action='store_true', help='smaller sizes')
    ap.add_argument('--smoke', action='store_true', help='tiny sizes (seconds)')
    ap.add_argument('--no-fit', action='store_true', help='skip the fit wall time')
    ap.add_argument('--generations', type=int, default=None, help='fit generations')
    ap.add_argument('--out', type=Path, default=None)
    args = ap.parse_args()
    n, steps, mem_n, seconds, gens = 10_000, 1_000, 10_000, 30.0, 40
    if args.quick:
        steps, mem_n, seconds, gens = 400, 2_000, 30.0, 5
    if args.smoke:
        n, steps, mem_n, seconds, gens = 50, 40, 50, 1.0, 1
    if args.generations is not None:
        gens = args.generations
    per_run = child(n, steps, 'per_run')
    base = child(n, steps, 'shared')
    run_ticks = n * steps
    thr = {'n': n, 'steps': steps,
           'per_run_summary_first_call': {**per_run,
                                          'run_ticks_per_s_cpu': run_ticks / per_run['cpu_s'],
                                          'run_ticks_per_s_wall': run_ticks / per_run['wall_s']},
           'baseline_shared_params_trajectory_first_call': {
               **base, 'run_ticks_per_s_cpu': run_ticks / base['cpu_s'],
               'run_ticks_per_s_wall': run_ticks / base['wall_s']}}
    thr['ratio_cpu'] = base['cpu_s'] / per_run['cpu_s']
    mem_steps = int(round(seconds / 0.005))
    mem = child(mem_n, mem_steps, 'per_run')
    per_run_bytes = mem['rss_growth_bytes'] / mem_n
    with_params = mem['rss_growth_with_params_bytes'] / mem_n
    memory = {'n': mem_n, 'seconds': seconds, **mem, 'bytes_per_run': per_run_bytes,
              'projected_100k_bytes': per_run_bytes * 100_000,
              'bytes_per_run_with_params': with_params,
              'projected_100k_with_params_bytes': with_params * 100_000}
    result: Dict[str, Any] = {'throughput': thr, 'memory': memory}
    if not args.no_fit:
        sys.path.insert(0, str(REPO))
        from leg_controller.analysis import fit, objective
        from leg_controller.analysis.footfalls import read_footfall_csv
        from leg_controller.model import gaitstats, Params
        recs = read_footfall_csv(REPO / 'data' / 'aretaon_footfalls.csv', 'flat')
        target = objective.target_from_statistics(gaitstats.gait_statistics(recs))
        settings = fit.FitSettings(duration_s=20.0 if not args.smoke else 4.0,
                                   settle_s=4.0 if not args.smoke else 1.0)
        w0 = time.perf_counter()
        res = fit.fit(target, Params(), fit.parse_free(fit.DEFAULT_FREE), settings=settings,
                      generations=gens, popsize=8 if not args.smoke else 2)
        result['fit'] = {'generations': res.generations, 'evaluations': res.evaluations,
                         'wall_s': time.perf_counter() - w0,
                         'distance': [res.default_distance, res.fitted_distance]}
    result['targets'] = {
        'run_ticks_per_s': {'target': TARGET_RUN_TICKS_S,
                            'measured': thr['per_run_summary_first_call'][
                                'run_ticks_per_s_cpu'],
                            'met': thr['per_run_summary_first_call']['run_ticks_per_s_cpu']
                            >= TARGET_RUN_TICKS_S},
        'memory_100k_runs_30s': {'target': TARGET_MEMORY_100K_BYTES,
                                 'measured': memory['projected_100k_bytes']
                                 if seconds == 30.0 else None,
                                 'met': seconds == 30.0 and memory['projected_100k_bytes']
                                 <= TARGET_MEMORY_100K_BYTES},
    }
    if 'fit' in result:
        result['targets']['fit_wall_s'] = {'target': TARGET_FIT_S,
                                           'measured': result['fit']['wall_s'],
                                           'met': result['fit']['wall_s'] <= TARGET_FIT_S}
    pr = thr['per_run_summary_first_call']
    table = (f'per-run params, summary, first call: N={n} x {steps} ticks: '
             f'{pr["run_ticks_per_s_cpu"] / 1e6:.2f} M run-ticks/s CPU '
             f'({pr["run_ticks_per_s_wall"] / 1e6:.2f} M wall); baseline shared params '
             f'trajectory {thr["baseline_shared_params_trajectory_first_call"]["run_ticks_per_s_cpu"] / 1e6:.2f}'  # noqa: E501
             f' M; ratio {thr["ratio_cpu"]:.2f}\n'
             f'summary memory: {per_run_bytes:.0f} B/run for {seconds:g} s '
             f'({mem["events"] / mem_n:.0f} events/run) -> 100k runs '
             f'{memory["projected_100k_bytes"] / 2 ** 30:.2f} GiB '
             f'({memory["projected_100k_with_params_bytes"] / 2 ** 30:.2f} GiB with the '
             f'Params objects)')
    if 'fit' in result:
        table += (f'\nfit (Aretaon flat, default free set, {result["fit"]["generations"]} '
                  f'generations): {result["fit"]["wall_s"]:.0f} s wall')
    emit(result, table, args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
