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

"""Throughput, memory and scaling of the model core.

Measures in one run on this machine, single-threaded:

* six-leg ticks per second of the batch simulator :func:`leg_controller.model.simulate` at
  N = 1, 1 000 and 10 000 runs (one tick = one update of all six legs of one run);
* the baseline: a plain-Python per-leg loop of the same model, six
  :class:`~leg_controller.model.LegController` steps per tick, each fed its neighbours'
  snapshots of the previous tick (what the leg nodes compute), and the ratios to it;
* memory per simulated tick at N = 10 000: bytes of the returned Trajectory arrays per
  (run, tick), the tracemalloc peak during ``simulate``, and the peak-RSS growth of a fresh
  child process running the same simulation;
* linearity: time and traced memory at several N (fixed T) and several T (fixed N), with
  the fitted exponent ``b`` of ``cost ~ a * size**b`` (1 = linear).

Timing: each configuration is run once to warm up, then ``repeats`` times; the reported
rate uses the best (smallest) CPU time of the process (``time.process_time``), which is the
most robust figure on a shared machine; the median CPU rate and the best wall-clock rate
are reported alongside. Pure NumPy elementwise code, no BLAS: ``OPENBLAS_CORETYPE`` and BLAS
thread settings are irrelevant here.

Usage: ``python bench/bench_model.py [--quick] [--smoke] [--out build/bench/model.json]``.
The JSON goes to stdout (``make bench`` captures it) and to ``--out`` if given; the table
goes to stderr.
"""

import argparse
import math
import os
from pathlib import Path
import platform
import subprocess
import sys
import time
import tracemalloc
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from leg_controller.model import (
    LegController, LEGS, LegSnapshot, neighbours, Params, random_initial_positions, simulate)

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchio import emit  # noqa: E402,I100 - the bench directory is not a package

TARGET_N1_TICKS_S = 40_000.0
TARGET_N10000_TICKS_S = 5_000_000.0


def _timed(fn: Callable[[], Any], repeats: int) -> Dict[str, float]:
    """Run ``fn`` once to warm up, then ``repeats`` times; return best/median seconds."""
    fn()
    cpu: List[float] = []
    wall: List[float] = []
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        result = fn()
        c1, w1 = time.process_time(), time.perf_counter()
        del result
        cpu.append(c1 - c0)
        wall.append(w1 - w0)
    return {'cpu_best_s': min(cpu), 'cpu_median_s': float(np.median(cpu)),
            'wall_best_s': min(wall), 'wall_median_s': float(np.median(wall))}


def _rates(times: Dict[str, float], ticks: float) -> Dict[str, float]:
    """Turn the times of ``ticks`` six-leg ticks into ticks per second."""
    return {
        'ticks_per_s': ticks / times['cpu_best_s'],
        'ticks_per_s_cpu_median': ticks / times['cpu_median_s'],
        'ticks_per_s_wall_best': ticks / times['wall_best_s'],
        'us_per_tick': times['cpu_best_s'] * 1e6 / ticks,
    }


def per_leg_loop(params: Params, x0: np.ndarray, steps: int) -> np.ndarray:
    """Step six LegControllers in lockstep (the baseline); return positions, shape (T, 6)."""
    ctrls = [LegController(leg, params, float(x0[i])) for i, leg in enumerate(LEGS)]
    roles = [neighbours(leg) for leg in LEGS]
    out = np.empty((steps + 1, 6))
    out[0] = [c.state.position_mm for c in ctrls]
    for k in range(1, steps + 1):
        prev: Dict[str, LegSnapshot] = {c.leg: c.state for c in ctrls}
        for c, nb in zip(ctrls, roles):
            c.step({role: prev[n] if n else None for role, n in nb.items()})
        out[k] = [c.state.position_mm for c in ctrls]
    return out


def bench_throughput(params: Params, sizes: Sequence[Tuple[int, int]], repeats: int,
                     baseline_steps: int) -> Dict[str, Any]:
    """Ticks per second of the simulator at each (N, steps) and of the per-leg loop."""
    rows: Dict[str, Any] = {}
    for n, steps in sizes:
        x0 = random_initial_positions(params, n, seed=1)
        times = _timed(lambda: simulate(params, steps=steps, initial_positions=x0), repeats)
        rows[str(n)] = {'batch': n, 'steps': steps, **times, **_rates(times, n * steps)}
    x0 = random_initial_positions(params, 1, seed=1)[0]
    base_times = _timed(lambda: per_leg_loop(params, x0, baseline_steps), max(1, repeats // 2))
    baseline = {'steps': baseline_steps, **base_times, **_rates(base_times, baseline_steps)}
    # sanity: the baseline computes exactly what the simulator computes
    same = bool(np.array_equal(per_leg_loop(params, x0, 200),
                               simulate(params, steps=200, initial_positions=x0).position))
    baseline['bit_equal_to_simulator'] = same
    for row in rows.values():
        row['ratio_to_per_leg_loop'] = row['ticks_per_s'] / baseline['ticks_per_s']
    return {'simulator': rows, 'per_leg_loop': baseline}


def _trajectory_bytes(n: int, steps: int) -> int:
    """Return the bytes of the four Trajectory arrays of a run of (n, steps)."""
    ticks = steps + 1
    per_leg = 3 * np.dtype(np.float64).itemsize + np.dtype(np.uint8).itemsize
    return n * ticks * 6 * per_leg


def traced_peak_bytes(params: Params, n: int, steps: int) -> int:
    """Return the tracemalloc peak (bytes) of one ``simulate`` of (n, steps)."""
    x0 = random_initial_positions(params, n, seed=1)
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        tr = simulate(params, steps=steps, initial_positions=x0)
        peak = tracemalloc.get_traced_memory()[1] - base
        del tr
    finally:
        tracemalloc.stop()
    return int(peak)


def rss_growth_bytes(n: int, steps: int) -> Optional[int]:
    """Return the peak-RSS growth (bytes) of ``simulate`` in a fresh child process."""
    # VmHWM of /proc/self/status, not getrusage's ru_maxrss: Linux carries ru_maxrss over
    # fork + exec, so a child of this (large) process would start at the parent's peak.
    code = ('import sys\n'
            'from leg_controller.model import Params, random_initial_positions, simulate\n'
            'def hwm():\n'
            '    with open("/proc/self/status") as f:\n'
            '        return [int(ln.split()[1]) * 1024 for ln in f if ln.startswith("VmHWM")][0]\n'
            'p = Params(); x0 = random_initial_positions(p, int(sys.argv[1]), seed=1)\n'
            'simulate(p, steps=5, initial_positions=x0[:1])\n'
            'r0 = hwm()\n'
            'tr = simulate(p, steps=int(sys.argv[2]), initial_positions=x0)\n'
            'print(hwm() - r0)\n')
    try:
        res = subprocess.run([sys.executable, '-c', code, str(n), str(steps)],
                             capture_output=True, text=True, timeout=600, check=True)
        return int(res.stdout.strip().splitlines()[-1])
    except (subprocess.SubprocessError, ValueError, IndexError, OSError):
        return None


def bench_memory(params: Params, n: int, steps: int) -> Dict[str, Any]:
    """Memory per simulated (run, tick) at batch ``n``."""
    ticks = n * (steps + 1)
    arrays = _trajectory_bytes(n, steps)
    peak = traced_peak_bytes(params, n, steps)
    rss = rss_growth_bytes(n, steps)
    return {
        'batch': n, 'steps': steps,
        'trajectory_bytes': arrays,
        'trajectory_bytes_per_run_tick': arrays / ticks,
        'tracemalloc_peak_bytes': peak,
        'tracemalloc_peak_bytes_per_run_tick': peak / ticks,
        'rss_growth_bytes': rss,
        'rss_growth_bytes_per_run_tick': None if rss is None else rss / ticks,
    }


def fit_exponent(sizes: Sequence[float], costs: Sequence[float]) -> float:
    """Return ``b`` of the least-squares fit ``log cost = log a + b log size``."""
    b, _ = np.polyfit(np.log(np.asarray(sizes, dtype=np.float64)),
                      np.log(np.asarray(costs, dtype=np.float64)), 1)
    return float(b)


def bench_linearity(params: Params, ns: Sequence[int], n_steps: int, ts: Sequence[int],
                    t_batch: int, repeats: int) -> Dict[str, Any]:
    """Time and traced memory over N (fixed steps) and over steps (fixed N)."""
    def series(configs: Sequence[Tuple[int, int]], key: int) -> Dict[str, Any]:
        points = []
        for n, steps in configs:
            x0 = random_initial_positions(params, n, seed=1)
            times = _timed(lambda: simulate(params, steps=steps, initial_positions=x0),
                           repeats)
            points.append({'batch': n, 'steps': steps, 'cpu_best_s': times['cpu_best_s'],
                           'tracemalloc_peak_bytes': traced_peak_bytes(params, n, steps)})
        sizes = [c[key] for c in configs]
        return {
            'points': points,
            'time_exponent': fit_exponent(sizes, [p['cpu_best_s'] for p in points]),
            'memory_exponent': fit_exponent(sizes, [p['tracemalloc_peak_bytes']
                                                    for p in points]),
        }

    return {'over_batch': series([(n, n_steps) for n in ns], 0),
            'over_steps': series([(t_batch, t) for t in ts], 1)}


def machine() -> Dict[str, Any]:
    """Describe the machine and the software."""
    cpu = platform.processor()
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as f:
            for line in f:
                if line.startswith('model name'):
                    cpu = line.split(':', 1)[1].strip()
                    break
    except OSError:
        pass
    return {'cpu': cpu, 'cores': os.cpu_count(), 'python': platform.python_version(),
            'numpy': np.__version__}


def table(result: Dict[str, Any]) -> str:
    """Format the result as a plain-text table."""
    thr = result['throughput']
    base = thr['per_leg_loop']
    lines = ['model core benchmark (six-leg ticks per second, one core; rate from the best '
             'CPU time of the repeats)',
             f'{"what":<34}{"ticks/s":>14}{"median":>14}{"wall best":>14}{"x loop":>9}']
    for key, row in thr['simulator'].items():
        lines.append(f'{"simulate, N = " + key:<34}{row["ticks_per_s"]:>14,.0f}'
                     f'{row["ticks_per_s_cpu_median"]:>14,.0f}'
                     f'{row["ticks_per_s_wall_best"]:>14,.0f}'
                     f'{row["ratio_to_per_leg_loop"]:>9.1f}')
    lines.append(f'{"per-leg loop (6 x LegController)":<34}{base["ticks_per_s"]:>14,.0f}'
                 f'{base["ticks_per_s_cpu_median"]:>14,.0f}'
                 f'{base["ticks_per_s_wall_best"]:>14,.0f}{1.0:>9.1f}')
    lines.append(f'per-leg loop bit-equal to simulate: {base["bit_equal_to_simulator"]}')
    for name, t in result['targets'].items():
        lines.append(f'target {name}: {t["target_ticks_per_s"]:,.0f} ticks/s -> measured '
                     f'{t["measured_ticks_per_s"]:,.0f}: {"met" if t["met"] else "NOT met"}')
    mem = result['memory']
    rss = mem['rss_growth_bytes_per_run_tick']
    lines.append(f'memory at N = {mem["batch"]}, {mem["steps"]} steps: trajectory '
                 f'{mem["trajectory_bytes_per_run_tick"]:.0f} B per (run, tick), tracemalloc '
                 f'peak {mem["tracemalloc_peak_bytes_per_run_tick"]:.0f} B, RSS growth '
                 + ('n/a' if rss is None else f'{rss:.0f} B'))
    lin = result['linearity']
    for key, label in (('over_batch', 'N'), ('over_steps', 'T')):
        s = lin[key]
        pts = ', '.join(f'{p["batch"] if label == "N" else p["steps"]}:'
                        f'{p["cpu_best_s"] * 1e3:.0f} ms' for p in s['points'])
        lines.append(f'linearity in {label}: time exponent {s["time_exponent"]:.3f}, memory '
                     f'exponent {s["memory_exponent"]:.3f}  ({pts})')
    lines.append('no BLAS is used: OPENBLAS_CORETYPE / BLAS threads are irrelevant')
    return '\n'.join(lines)


def run(quick: bool, smoke: bool) -> Dict[str, Any]:
    """Run every measurement and return the JSON-able result."""
    params = Params()
    if smoke:
        sizes = [(1, 50), (10, 20), (100, 10)]
        repeats, baseline_steps, mem = 1, 20, (100, 10)
        lin = dict(ns=[20, 40, 80], n_steps=10, ts=[10, 20, 40], t_batch=20, repeats=1)
    elif quick:
        sizes = [(1, 2000), (1000, 200), (10000, 60)]
        repeats, baseline_steps, mem = 3, 300, (10000, 60)
        lin = dict(ns=[2000, 4000, 8000], n_steps=50, ts=[100, 200, 400], t_batch=1000,
                   repeats=2)
    else:
        sizes = [(1, 8000), (1000, 1000), (10000, 300)]
        repeats, baseline_steps, mem = 7, 2000, (10000, 300)
        lin = dict(ns=[2000, 4000, 8000, 16000], n_steps=150, ts=[250, 500, 1000, 2000],
                   t_batch=1000, repeats=3)
    load0 = list(os.getloadavg())
    result: Dict[str, Any] = {
        'benchmark': 'model_core',
        'mode': 'smoke' if smoke else ('quick' if quick else 'full'),
        'timing': 'warm-up run, then repeats; ticks_per_s from the best process CPU time, '
                  'also the median CPU time and the best wall time',
        'params': 'Params() defaults (synchronous order, vr/vp = 0.5)',
        'blas': 'not used (elementwise NumPy only): OPENBLAS_CORETYPE is irrelevant',
        'machine': machine(),
    }
    result['throughput'] = bench_throughput(params, sizes, repeats, baseline_steps)
    result['memory'] = bench_memory(params, *mem)
    result['linearity'] = bench_linearity(params, **lin)
    sim = result['throughput']['simulator']
    n_small, n_big = str(sizes[0][0]), str(sizes[-1][0])
    result['targets'] = {
        f'N={n_small}': {'target_ticks_per_s': TARGET_N1_TICKS_S,
                         'measured_ticks_per_s': sim[n_small]['ticks_per_s'],
                         'met': sim[n_small]['ticks_per_s'] >= TARGET_N1_TICKS_S},
        f'N={n_big}': {'target_ticks_per_s': TARGET_N10000_TICKS_S,
                       'measured_ticks_per_s': sim[n_big]['ticks_per_s'],
                       'met': sim[n_big]['ticks_per_s'] >= TARGET_N10000_TICKS_S},
    }
    # load averages before and after: the machine may be shared with other work
    result['machine']['load_average_before'] = load0
    result['machine']['load_average_after'] = list(os.getloadavg())
    return result


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Parse the arguments, run, print the table (stderr) and the JSON (stdout)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--quick', action='store_true', help='smaller sizes, fewer repeats')
    parser.add_argument('--smoke', action='store_true',
                        help='tiny sizes (seconds; checks the output only, not the speed)')
    parser.add_argument('--out', type=Path, default=None, help='also write the JSON here')
    args = parser.parse_args(argv)
    result = _jsonable(run(args.quick, args.smoke))
    emit(result, table(result), args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
