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

"""Leg transports compared under kills, restarts and freezes: shared memory against UDPv4.

For each leg transport (``leg_node --transport``: ``udp``, the default, UDPv4 only; ``rmw``,
rmw_fastrtps' choice on one host, shared memory plus UDP), one realtime graph at 200 Hz:
six legs, the recorder and an observer (``bench/graph_observer.py``) both with rmw's own
choice, as ``hexapod run`` starts them (``--recorder-transport udp``: the recorder with the
legs' UDP-only profile). Then ``--trials`` times each, alternating:

- kill: SIGKILL of L2; counted: how long after the kill (and after L2's last state the
  observer has) each neighbour reported it absent on ``/diagnostics``; the longest silence
  of any other leg in the 2 s after the kill (a neighbour blocked in a send to the dead
  process stops ticking); after a restart
  (``--restart-delay``): when every neighbour reports the new L2 present and when L2 hears
  all its neighbours, and how many of the new L2's first states the recorder and the
  observer miss (the states the new process published before the first one each of them
  has: from the new process's log line ``joining the neighbours at tick J``, after which
  it publishes tick J + 1, J + 2, ...);
- freeze: SIGSTOP of L2 for 0.5 s or 2 s (alternately), then SIGCONT; counted: live
  neighbours any leg reported absent in the 3 s after SIGCONT (there should be none) and
  when the neighbours hear L2 again.

Usage: ``python bench/bench_transport.py [--trials N] [--transports udp,rmw] [--smoke]
[--out FILE]``. JSON on stdout (the bags and logs stay in ``--work``), a table on stderr.
Takes about 13 s per kill and 5 s per freeze and loads both cores: ``make bench`` runs the
default 20 trials per transport (about 12 minutes); ``--quick`` 5, ``--smoke`` 1.
"""

import argparse
import os
from pathlib import Path
import re
import signal
import sys
import time
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

BENCH_DIR = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCH_DIR))

from benchio import emit  # noqa: E402,I100 - the bench directory is not a package
from graph_observer import Collector, now_s  # noqa: E402

from leg_controller.app.bringup import Graph  # noqa: E402,I100,I202
from leg_controller.bag.reader import leg_states_from_bag  # noqa: E402
from leg_controller.model.topology import LEGS  # noqa: E402
from leg_controller.nodes.transport import (  # noqa: E402
    profile_path, transport_environment, UDP_LOCALHOST_PROFILE)

RATE_HZ = 200.0
ROLE_OF_L2 = {'L1': 'caudal', 'L3': 'rostral', 'R2': 'contra'}
"""The neighbours of the leg that is killed and frozen, and the role L2 has for each."""
JOIN_LINE = re.compile(r'\[(\d+\.\d+)\] \[leg_L2\]: joining the neighbours at tick (\d+)')


def recorder_environment(graph: Graph, transport: str) -> Dict[str, Optional[str]]:
    """Return the environment changes that give the recorder ``transport`` (as a leg's)."""
    if transport == 'rmw':
        return {}
    path = profile_path()
    if not os.path.exists(path):
        with open(path, 'w', encoding='utf-8') as stream:
            stream.write(UDP_LOCALHOST_PROFILE)
    return transport_environment(transport, graph.env, path)


def start_graph(graph: Graph, transport: str, bag_dir: Path,
                recorder_transport: str = 'rmw') -> Collector:
    """Start the observer, the recorder and six legs on ``transport``; wait for all."""
    col = Collector(graph.create_node('transport_bench_observer'))
    saved = dict(graph.env)
    for name, value in recorder_environment(graph, recorder_transport).items():
        if value is None:
            graph.env.pop(name, None)
        else:
            graph.env[name] = value
    try:
        graph.start_recorder(bag_dir, {'mode': 'realtime', 'dt_s': repr(1.0 / RATE_HZ),
                                       'legs': ' '.join(LEGS), 'tool': 'bench_transport'})
    finally:
        graph.env.clear()
        graph.env.update(saved)
    if not graph.spin_until(lambda: col.recorder is not None, 60.0):
        raise RuntimeError('the recorder did not report: ' + graph.tail('recorder'))
    for leg in LEGS:
        graph.start_node('leg_node', f'leg_{leg}', {'leg': leg, 'mode': 'realtime',
                                                    'rate_hz': RATE_HZ},
                         before_ros_args=['--transport', transport])
    if not graph.spin_until(lambda: all(col.states[leg] for leg in LEGS), 60.0):
        raise RuntimeError(f'legs heard: {[g for g in LEGS if col.states[g]]} only')
    graph.spin_for(3.0)
    return col


def longest_silence_s(col: Collector, leg: str, t0: float, t1: float) -> float:
    """Return the longest gap between ``leg``'s states (by stamp) within ``[t0, t1]``."""
    stamps = [t0] + [t for t, _k, _p in col.states[leg] if t0 <= t <= t1] + [t1]
    return float(np.max(np.diff(stamps)))


def kill_trial(graph: Graph, col: Collector, delay_s: float) -> Dict[str, Any]:
    """SIGKILL L2, restart it after ``delay_s``; return what the module doc lists."""
    graph.kill('leg_L2', signal.SIGKILL)
    t_kill = now_s()
    graph.spin_for(2.0)
    last_l2 = max(t for t, _k, _p in col.states['L2'] if t <= t_kill + 0.1)
    out: Dict[str, Any] = {'kind': 'kill'}
    out['absent_reported_after_s'] = {}
    out['absent_reported_after_kill_s'] = {}
    for leg, role in ROLE_OF_L2.items():
        absent = [t for t, f in col.presence[leg] if t > last_l2 and not f.get(role, True)]
        out['absent_reported_after_s'][leg] = round(absent[0] - last_l2, 3) if absent else None
        # from the kill: the observer may not have heard a restarted L2's last states
        out['absent_reported_after_kill_s'][leg] = (
            round(absent[0] - t_kill, 3) if absent else None)
    out['longest_silence_of_others_s'] = round(max(
        longest_silence_s(col, leg, t_kill, t_kill + 2.0) for leg in LEGS if leg != 'L2'), 3)
    graph.spin_for(max(0.0, delay_s - 2.0))
    n_before = len(col.states['L2'])
    graph.restart('leg_L2')
    t_start = now_s()
    rejoined: Dict[str, float] = {}

    def all_rejoined() -> bool:
        for leg, role in ROLE_OF_L2.items():
            if leg not in rejoined:
                t = next((t for t, f in col.presence[leg] if t > t_start and f.get(role)), None)
                if t is None:
                    return False
                rejoined[leg] = t
        hears = next((t for t, f in col.presence['L2'] if t > t_start and len(f) == 3
                      and all(f.values())), None)
        if hears is None:
            return False
        rejoined['L2 hears all'] = hears
        return True

    ok = graph.spin_until(all_rejoined, 20.0)
    out['rejoined'] = ok
    out['rejoined_after_start_s'] = {k: round(v - t_start, 3) for k, v in rejoined.items()}
    graph.spin_for(2.0)
    out['restart_time_s'] = t_start
    join = out['join_tick'] = first_join_tick(graph.tail('leg_L2', 200))
    joined = [k for _t, k, _p in col.states['L2'][n_before:] if join is not None and k > join]
    out['observer_first_tick'] = min(joined) if joined else None
    return out


def first_join_tick(log: str) -> Optional[int]:
    """Return the tick the newest L2 process first joined its neighbours at (from its log)."""
    newest = log.rsplit('[leg_L2]: leg L2 (realtime)', 1)[-1]
    joins = JOIN_LINE.findall(newest)
    return int(joins[0][1]) if joins else None


def freeze_trial(graph: Graph, col: Collector, freeze_s: float) -> Dict[str, Any]:
    """SIGSTOP L2 for ``freeze_s``; return the live neighbours reported absent afterwards."""
    pid = graph.pids()['leg_L2']
    os.kill(pid, signal.SIGSTOP)
    graph.spin_for(freeze_s)
    os.kill(pid, signal.SIGCONT)
    t_cont = now_s()
    graph.spin_for(3.0)
    wrong = []
    for leg in LEGS:
        for t, flags in col.presence[leg]:
            if t > t_cont:
                wrong += [f'{leg}:{r}' for r, ok in flags.items()
                          if not ok and not (ROLE_OF_L2.get(leg) == r)]
    back = {}
    for leg, role in ROLE_OF_L2.items():
        t = next((t for t, f in col.presence[leg] if t > t_cont and f.get(role)), None)
        back[leg] = round(t - t_cont, 3) if t is not None else None
    return {'kind': 'freeze', 'freeze_s': freeze_s, 'live_reported_absent': sorted(set(wrong)),
            'heard_again_after_s': back}


def recorder_misses(bag_dir: Path, kills: List[Dict[str, Any]]) -> None:
    """Fill in, per kill, how many of the new L2's first states the bag lacks."""
    states = leg_states_from_bag(bag_dir)['L2']
    stamps = states['stamp_ns'] * 1e-9
    ticks = states['tick']
    for trial in kills:
        join = trial.get('join_tick')
        # the new process counts from 0 until it joins at J, then publishes J + 1, ...
        after = ticks[(stamps > trial['restart_time_s']) & (ticks > (join or 0))]
        if join is None or after.size == 0:
            trial['recorder_first_tick'] = None
            trial['recorder_missed_first_states'] = None
            continue
        first = int(after.min())
        trial['recorder_first_tick'] = first
        trial['recorder_missed_first_states'] = first - (join + 1)
        obs = trial['observer_first_tick']
        trial['observer_missed_first_states'] = None if obs is None else obs - (join + 1)


def run_transport(transport: str, trials: int, delay_s: float, work: Path,
                  recorder_transport: str = 'rmw') -> Dict[str, Any]:
    """Run the kill and freeze trials on one leg transport; return the per-trial records."""
    load0 = os.getloadavg()[0]
    bag_dir = work / f'bag_{transport}'
    records: List[Dict[str, Any]] = []
    with Graph(log_dir=work / f'logs_{transport}') as graph:
        col = start_graph(graph, transport, bag_dir, recorder_transport)
        for i in range(trials):
            records.append(kill_trial(graph, col, delay_s))
            records.append(freeze_trial(graph, col, 0.5 if i % 2 == 0 else 2.0))
            print(f'{transport} trial {i + 1}/{trials}: {records[-2]["absent_reported_after_s"]}'
                  f' silence {records[-2]["longest_silence_of_others_s"]} s, freeze '
                  f'{records[-1]["live_reported_absent"]}', file=sys.stderr, flush=True)
    recorder_misses(bag_dir, [r for r in records if r['kind'] == 'kill'])
    return {'transport': transport, 'recorder_transport': recorder_transport,
            'loadavg_before': round(load0, 2),
            'loadavg_after': round(os.getloadavg()[0], 2), 'trials': records,
            'summary': summarize(records)}


def summarize(records: List[Dict[str, Any]]) -> Dict[str, Any]:
    """Return the counts over the trials of one transport."""
    kills = [r for r in records if r['kind'] == 'kill']
    freezes = [r for r in records if r['kind'] == 'freeze']
    reports = [v for r in kills for v in r['absent_reported_after_kill_s'].values()]
    late = [v for v in reports if v is None or v > 0.30]
    missed = [r.get('recorder_missed_first_states') for r in kills]
    missed_known = [m for m in missed if m is not None]
    return {
        'kills': len(kills), 'freezes': len(freezes),
        'absence_reports': len(reports),
        'absence_reported_later_than_0.3_s_or_never': len(late),
        'absence_report_s_max': max((v for v in reports if v is not None), default=None),
        'kills_with_another_leg_silent_over_0.2_s': sum(
            r['longest_silence_of_others_s'] > 0.2 for r in kills),
        'longest_silence_of_others_s_max': max(
            (r['longest_silence_of_others_s'] for r in kills), default=None),
        'restarts_not_rejoined_in_20_s': sum(not r['rejoined'] for r in kills),
        'rejoin_all_s_max': max((max(r['rejoined_after_start_s'].values()) for r in kills
                                 if r['rejoined']), default=None),
        'restarts_recorder_missed_first_states': sum(m > 0 for m in missed_known),
        'recorder_missed_first_states_max': max(missed_known, default=None),
        'recorder_missed_unknown': len(missed) - len(missed_known),
        'freezes_with_live_neighbour_reported_absent': sum(
            bool(r['live_reported_absent']) for r in freezes),
    }


def table(result: Dict[str, Any]) -> str:
    """Format the summaries as plain text."""
    lines = [f'transport under kills and freezes ({result["trials"]} kills + '
             f'{result["trials"]} freezes each)']
    for run in result['runs']:
        lines.append(f'{run["transport"]:>4} legs, {run["recorder_transport"]} recorder '
                     f'(load {run["loadavg_before"]}-'
                     f'{run["loadavg_after"]}): ' + ', '.join(
                         f'{k} {v}' for k, v in run['summary'].items()))
    return '\n'.join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Parse the arguments, run every transport, print the table and the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--trials', type=int, default=20,
                        help='kills (and as many freezes) per transport (default 20)')
    parser.add_argument('--transports', default='udp,rmw', help='comma-separated')
    parser.add_argument('--restart-delay', type=float, default=3.0,
                        help='seconds from a kill to the restart (default 3)')
    parser.add_argument('--recorder-transport', choices=('rmw', 'udp'), default='rmw',
                        help="the recorder's (default rmw, as hexapod run starts it; udp: "
                             "the legs' UDP-only profile)")
    parser.add_argument('--quick', action='store_true', help='5 trials each')
    parser.add_argument('--smoke', action='store_true', help='one trial each')
    parser.add_argument('--out', type=Path, default=None, help='also write the JSON here')
    parser.add_argument('--work', type=Path,
                        default=BENCH_DIR.parent / 'build' / 'bench_transport',
                        help='where the bags and process logs stay (a dated directory in it)')
    args = parser.parse_args(argv)
    trials = 1 if args.smoke else 5 if args.quick else args.trials
    if trials < 1:
        parser.error(f'--trials {trials}: must be at least 1')
    transports = [t for t in args.transports.split(',') if t]
    bad = [t for t in transports if t not in ('udp', 'rmw')]
    if bad:
        parser.error(f'--transports: {", ".join(bad)} not in udp, rmw')
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', str(1 + os.getpid() % 100))
    work = args.work / time.strftime('%Y%m%d_%H%M%S')
    for transport in transports:
        (work / f'logs_{transport}').mkdir(parents=True)
    runs = [run_transport(t, trials, args.restart_delay, work, args.recorder_transport)
            for t in transports]
    for run in runs:
        for trial in run['trials']:
            trial.pop('restart_time_s', None)
    result = {'benchmark': 'transport', 'rate_hz': RATE_HZ, 'trials': trials, 'work': str(work),
              'restart_delay_s': args.restart_delay, 'runs': runs}
    emit(result, table(result), args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
