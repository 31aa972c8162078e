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

"""Real-time factor of the whole simulated graph: legs + bridge + simulator + recorder.

``hexapod run --sim`` (:func:`leg_controller.app.bringup.run_graph`) at 200 Hz control, one run
per configuration, in this process's machine:

* ``lockstep`` (the baseline): lockstep legs and bridge, the simulator stepping once per
  command. Nothing waits for a clock, so its RTF is what the graph can compute at most;
* ``realtime``: legs, bridge and simulator on wall-clock timers at 200 Hz;
* ``realtime_sim_time``: the same with ``--sim-time``: the simulator publishes ``/clock``,
  paced at real time, and legs and bridge run on it.

From each bag (the samples of the legs' walking window): the RTF is simulated seconds (one
control period per simulator sample) per wall second (the samples' receive times at the
recorder); ``speed_ratio`` is the body's forward speed over the commanded
``stride_scale * vr`` (header stamps: wall clock in ``realtime``, simulated time otherwise,
so a realtime graph that cannot keep up walks slower than commanded, while with
``--sim-time`` it walks correctly, only slower in wall time). Ratios are to the lockstep
RTF of the same run. The load average of the machine is reported (it is shared).

Usage: ``python bench/bench_sim_graph.py [--duration S] [--out FILE]`` (``--duration``:
walking time of each run, default 10 s; simulated time in lockstep and with --sim-time).
"""

import argparse
import os
from pathlib import Path
import platform
import sys
import tempfile
import time
from typing import Any, Dict

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchio import emit  # noqa: E402,I100 - the bench directory is not a package

RATE_HZ = 200.0
CONFIGS = {'lockstep': {'mode': 'lockstep'},
           'realtime': {'mode': 'realtime'},
           'realtime_sim_time': {'mode': 'realtime', 'sim_time': True}}


def measure(bag: Path, period_s: float, after_s: float) -> Dict[str, Any]:
    """Return the RTF, the sample rate and the body numbers of one run's bag."""
    from leg_controller.analysis.body import bag_namespace, body_of_bag, walking_window_ns
    from leg_controller.bag.reader import read_bag
    from leg_controller.topics import ODOM, resolve

    b = read_bag(bag)
    ns = bag_namespace(b)
    window = walking_window_ns(b, ns)
    if window is None:
        raise ValueError(f'{bag}: no leg states, so no walking window')
    log = []
    for m in b.messages([resolve(ODOM, ns)]):
        stamp = int(m.message.header.stamp.sec) * 1_000_000_000 + m.message.header.stamp.nanosec
        if window[0] <= stamp <= window[1]:
            log.append(m.log_time_ns)
    wall_s = (max(log) - min(log)) * 1e-9
    simulated_s = (len(log) - 1) * period_s
    body = body_of_bag(b, after_s=after_s) or {}
    return {'samples': len(log), 'simulated_s': simulated_s, 'wall_s': wall_s,
            'rtf': simulated_s / wall_s if wall_s > 0 else float('nan'),
            'speed_mm_s': body.get('speed_mm_s'),
            'commanded_speed_mm_s': body.get('commanded_speed_mm_s'),
            'speed_ratio': body.get('speed_ratio'), 'falls': body.get('falls'),
            'unstable_fraction': body.get('unstable_fraction')}


def run_config(name: str, duration_s: float, out_dir: Path, domain_id: int) -> Dict[str, Any]:
    """Run one configuration; return its numbers (and the load average around it)."""
    from leg_controller.app.bringup import run_graph, summary_after_s
    from leg_controller.app.options import RunOptions

    config = dict(CONFIGS[name])
    opts = RunOptions(mode=config['mode'], duration_s=duration_s, rate_hz=RATE_HZ,
                      out_dir=out_dir / name, domain_id=domain_id, sim=True,
                      sim_time=bool(config.get('sim_time', False)))
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    with open(os.devnull, 'w', encoding='utf-8') as quiet:
        result = run_graph(opts, stream=quiet)
    total_s = time.perf_counter() - t0
    row = measure(result.bag_dir, 1.0 / RATE_HZ, summary_after_s(duration_s))
    row.update({'run_wall_s': total_s, 'load_avg_1min_before': load0,
                'load_avg_1min_after': os.getloadavg()[0]})
    return row


def main() -> int:
    """Run the three configurations and emit the table and the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--duration', type=float, default=10.0, metavar='S')
    parser.add_argument('--domain-id', type=int, default=1 + os.getpid() % 100)
    parser.add_argument('--out', type=Path)
    args = parser.parse_args()
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    rows: Dict[str, Dict[str, Any]] = {}
    with tempfile.TemporaryDirectory(prefix='bench_sim_graph_') as tmp:
        for name in CONFIGS:
            rows[name] = run_config(name, float(args.duration), Path(tmp), args.domain_id)
    base = rows['lockstep']['rtf']
    for row in rows.values():
        row['rtf_ratio_to_lockstep'] = row['rtf'] / base if base else float('nan')
    result = {'rate_hz': RATE_HZ, 'duration_s': float(args.duration), 'configs': rows,
              'cpus': os.cpu_count(), 'python': platform.python_version()}
    lines = [f'{"config":<20} {"RTF":>6} {"/lockstep":>9} {"speed/cmd":>9} {"falls":>5} '
             f'{"load":>5}']
    for name, row in rows.items():
        ratio = row['speed_ratio']
        lines.append(f'{name:<20} {row["rtf"]:6.2f} {row["rtf_ratio_to_lockstep"]:9.2f} '
                     f'{ratio if ratio is not None else float("nan"):9.2f} '
                     f'{row["falls"] if row["falls"] is not None else "-":>5} '
                     f'{row["load_avg_1min_before"]:5.1f}')
    emit(result, '\n'.join(lines), args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
