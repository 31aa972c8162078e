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

"""Realtime legs: rate, CPU per leg against a bare rclpy timer node, recorder losses.

At each rate of ``--rates`` (200 and 1000 Hz): six ``leg_node`` processes, the recorder and
the passive :class:`~leg_controller.nodes.monitor.Monitor` (fed by the recorder's status,
as in ``hexapod run``), started by the same :class:`leg_controller.app.bringup.Graph` as
``hexapod run`` uses. Over a window after a warm-up: CPU per process (% of one core), ticks
per second per leg and the period's p50/p99 (from the bag's publish times), the legs' own
p50/p99 age of the neighbour states they used (their last ``/diagnostics`` report in the
window), and the messages the recorder lost: legs stopped first (SIGINT), the recorder
drained and stopped with SIGINT, then the ``metadata.yaml`` counts compared with what the
legs published (``tick + 1`` states per leg, the last tick as each leg logs it when it
stops; every state but tick 0 carries the shifts of its tick). In the same window a bare
rclpy timer node (``bench/timer_peer.py``: wakes at ``rate_hz``, publishes one message) is
the CPU baseline: ``leg_cpu_over_bare_timer`` (% of a core) and
``leg_cpu_per_tick_over_bare_timer`` (CPU per tick reached); the same node on the
EventsExecutor (``timer_peer.py --events``) beside it shows what the executor alone costs
(``bare_timer_events_cpu_percent_of_core``). (Measurement 3 of the former
``bench_graph.py``.)

Usage: ``python bench/bench_realtime.py [--quick] [--rates 200,1000] [--window-s S]
[--executor E] [--transport udp|rmw] [--domain-base D] [--keep DIR]``. JSON on stdout, a
table and progress on stderr; exit code 1 when a measurement failed.
"""

import argparse
import os
from pathlib import Path
import re
import sys
import time
from typing import Any, Dict, List, Optional

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from graph_probe import (  # noqa: E402,I100 - the bench directory is not a package
    gaps_by_phase, median, percentile, process_cpu_s, process_runqueue_wait_s,
    read_leg_messages, rounded)
from graphbench import (  # noqa: E402
    add_common_arguments, add_leg_arguments, BENCH_DIR, CONNECT_TIMEOUT_S, finish, human_table,
    load_average, new_result, open_session, report, Session, SHARED_MACHINE_NOTE)

from leg_controller.app.bringup import Graph  # noqa: E402,I100,I202
from leg_controller.app.options import RunOptions  # noqa: E402
from leg_controller.model.topology import LEGS  # noqa: E402

LOST_TARGET = 0
"""Target: the recorder loses no message in realtime mode."""
REALTIME_RATES_HZ = (200.0, 1000.0)
WARMUP_S = 1.0
"""Realtime: time after all legs are heard from before the window opens."""
DRAIN_TIMEOUT_S = 30.0


def _leg_diagnostics() -> Any:
    """Return a callback storing the legs' last /diagnostics values, and its store."""
    store: Dict[str, Dict[str, Any]] = {}

    def on_diagnostics(msg: Any) -> None:
        for status in msg.status:
            if status.name.startswith('leg_controller: leg_'):
                leg = status.name.rsplit('_', 1)[-1]
                values = {kv.key: kv.value for kv in status.values}
                values['_received_ns'] = time.time_ns()
                values['_level'] = int.from_bytes(status.level, 'little') \
                    if isinstance(status.level, bytes) else int(status.level)
                store[leg] = values

    return on_diagnostics, store


class RecorderSettled:
    """Condition: the recorder's counts reached ``expected`` and stopped moving.

    The monitor runs in this busy process and may lag the recorder, so reaching the
    monitor's counts alone does not mean the recorder has taken everything queued for it;
    its counts must also be unchanged for ``stable_s`` (its status comes every 0.5 s).
    Counts unchanged for ``give_up_s`` end the wait too (messages that never came).
    """

    def __init__(self, monitor: Any, expected: Dict[str, int], stable_s: float = 2.0,
                 give_up_s: float = 5.0) -> None:
        self._monitor = monitor
        self._expected = expected
        self._stable_s = stable_s
        self._give_up_s = give_up_s
        self._last: Optional[Dict[str, int]] = None
        self._since = time.monotonic()

    def __call__(self) -> bool:
        counts = self._monitor.recorder_counts()
        now = time.monotonic()
        if counts != self._last:
            self._last, self._since = counts, now
            return False
        stable = now - self._since
        reached = all(counts.get(t, 0) >= n for t, n in self._expected.items())
        return (reached and stable >= self._stable_s) or stable >= self._give_up_s


def logged_last_tick(log: str) -> int:
    """Return the last tick a leg logged at its end (``leg_node.STOPPED_AT``), or -1."""
    from leg_controller.nodes.leg_node import STOPPED_AT

    found = re.findall(re.escape(STOPPED_AT) + r' (\d+)', log)
    return int(found[-1]) if found else -1


def _float(values: Dict[str, Any], key: str) -> Optional[float]:
    try:
        return rounded(float(values[key]), 3)
    except (KeyError, ValueError):
        return None


def measure_realtime(rate_hz: float, window_s: float, domain: int, work: Path,
                     executor: Optional[str] = None,
                     transport: Optional[str] = None) -> Dict[str, Any]:
    """Run six realtime leg processes, the recorder and a Monitor; see the module doc."""
    import yaml

    from diagnostic_msgs.msg import DiagnosticArray  # noqa: I100 - a ROS message package
    from std_msgs.msg import UInt64
    from timer_peer import TIMER_EVENTS_TOPIC, TIMER_QOS, TIMER_TOPIC

    from leg_controller.nodes.qos import DIAGNOSTICS_QOS
    from leg_controller.topics import DIAGNOSTICS, resolve, state_topic

    opts = RunOptions(mode='realtime', rate_hz=rate_hz, duration_s=window_s,
                      **({'executor': executor} if executor else {}),
                      **({'transport': transport} if transport else {}))
    bag_dir = work / 'bag'
    custom = {'mode': 'realtime', 'dt_s': repr(1.0 / rate_hz), 'legs': ' '.join(LEGS),
              'tool': 'bench_realtime'}
    load_before = load_average()
    entry: Dict[str, Any] = {'rate_hz': rate_hz, 'domain_id': domain,
                             'leg_executor': opts.executor,
                             'leg_transport': opts.transport,
                             'loadavg_before': load_before}
    with Graph(domain_id=domain, log_dir=work) as graph:
        # as hexapod run's: progress from the recorder, no state subscription of its own
        monitor = graph.add_monitor(from_recorder=True)
        on_diag, leg_diag = _leg_diagnostics()
        probe = graph.create_node('bench_realtime_diagnostics')
        probe.create_subscription(DiagnosticArray, DIAGNOSTICS, on_diag, DIAGNOSTICS_QOS)
        bare_tick = {'n': 0, 'events': 0}
        probe.create_subscription(UInt64, TIMER_TOPIC,
                                  lambda m: bare_tick.__setitem__('n', int(m.data)), TIMER_QOS)
        probe.create_subscription(UInt64, TIMER_EVENTS_TOPIC,
                                  lambda m: bare_tick.__setitem__('events', int(m.data)),
                                  TIMER_QOS)
        graph.start_recorder(bag_dir, custom)
        if not graph.spin_until(monitor.recorder_ready, 30.0):
            raise RuntimeError('the recorder did not report: ' + graph.tail('recorder'))
        graph.start_legs(opts)
        graph.start('bare_timer', [sys.executable, str(BENCH_DIR / 'timer_peer.py'),
                                   repr(rate_hz)])
        graph.start('bare_timer_events', [sys.executable, str(BENCH_DIR / 'timer_peer.py'),
                                          repr(rate_hz), '--events'])
        if not graph.spin_until(monitor.all_connected, CONNECT_TIMEOUT_S):
            raise RuntimeError(f'legs heard from: {sorted(monitor.heard())} only')
        leg_topics = [monitor.topic(g) for g in LEGS]
        entry['recorder_had_every_topic'] = graph.spin_until(
            lambda: len(leg_diag) == 6 and all(
                monitor.recorder_counts().get(t, 0) > 0 for t in leg_topics), 30.0)
        graph.spin_for(WARMUP_S)
        pids = graph.pids()
        pids['bench_process'] = os.getpid()
        cpu0 = {n: process_cpu_s(p) for n, p in pids.items()}
        wait0 = {n: process_runqueue_wait_s(p) for n, p in pids.items()}
        bare0, bare_events0 = bare_tick['n'], bare_tick['events']
        t0_ns = time.time_ns()
        graph.spin_for(window_s)
        bare1, bare_events1 = bare_tick['n'], bare_tick['events']
        cpu1 = {n: process_cpu_s(p) for n, p in pids.items()}
        wait1 = {n: process_runqueue_wait_s(p) for n, p in pids.items()}
        t1_ns = time.time_ns()
        wall_s = (t1_ns - t0_ns) * 1e-9
        entry['window_s'] = round(wall_s, 3)
        entry['cpu_percent_of_core'] = {
            n: rounded(100.0 * (cpu1[n] - cpu0[n]) / wall_s) for n in pids
            if cpu0[n] is not None and cpu1[n] is not None}
        entry['runqueue_wait_percent'] = {
            n: rounded(100.0 * (wait1[n] - wait0[n]) / wall_s) for n in pids
            if wait0[n] is not None and wait1[n] is not None}
        diag = {leg: dict(v) for leg, v in leg_diag.items()}
        entry['bare_timer_ticks_per_s'] = rounded((bare1 - bare0) / wall_s)
        entry['bare_timer_events_ticks_per_s'] = rounded((bare_events1 - bare_events0) / wall_s)
        entry['bare_timer_events_cpu_percent_of_core'] = entry['cpu_percent_of_core'].get(
            'bare_timer_events')
        graph.stop_children(['bare_timer', 'bare_timer_events'])
        # legs first (each logs its last tick); the recorder's counts settle, then it stops
        codes = graph.stop_children([f'leg_{leg}' for leg in LEGS])
        entry['leg_exit_codes'] = {leg: codes[f'leg_{leg}'] for leg in LEGS}
        last_ticks = {leg: logged_last_tick(graph.tail(f'leg_{leg}', 10)) for leg in LEGS}
        expected = monitor.expected_counts()
        drain_t0 = time.monotonic()
        drained = graph.spin_until(RecorderSettled(monitor, expected), DRAIN_TIMEOUT_S)
        entry['recorder_drain_s'] = round(time.monotonic() - drain_t0, 2)
        entry['recorder_drained'] = drained
        entry['recorder_exit_code'] = graph.stop_children(['recorder'])['recorder']

    metadata = yaml.safe_load((bag_dir / 'metadata.yaml').read_text())
    info = metadata['rosbag2_bagfile_information']
    counts = {t['topic_metadata']['name']: int(t['message_count'])
              for t in info['topics_with_message_count']}
    msgs = read_leg_messages(sorted(bag_dir.glob('*.mcap'))[0], LEGS)
    entry['ipsilateral_overlaps_after_3s'] = ipsilateral_overlaps(bag_dir, rate_hz)
    legs: Dict[str, Any] = {}
    totals = {'published': 0, 'recorded': 0, 'before_subscribed': 0, 'lost_in_gaps': 0,
              'lost_at_end': 0}
    for leg in LEGS:
        m = msgs[leg]
        # the newest tick: the leg's own (logged at its end), or the bag's states
        final = max([last_ticks.get(leg, -1)]
                    + ([int(m.state_ticks[-1])] if m.state_ticks.size else []))
        rec_s = counts.get(resolve(state_topic(leg)), 0)
        # a leg that joined its neighbours' numbering skipped ticks it never published
        # (leg_node reports how many on /diagnostics; joins happen at start-up)
        skipped = int(diag.get(leg, {}).get('ticks_skipped_by_joins', 0) or 0)
        published = (final + 1) - skipped
        before = gaps = at_end = 0
        gap_phase = {'before_window': 0, 'in_window': 0, 'after_window': 0}
        # states carry ticks 0..final; a tick's state carries that tick's shifts
        heartbeats = 0
        for ticks, recorded, lowest, pub in ((m.state_ticks, rec_s, 0, m.state_publish_ns),):
            # a leg that waits for a neighbour repeats its state now and then (same tick):
            # a heartbeat, not a tick; losses are counted over distinct ticks
            ticks, first = np.unique(ticks, return_index=True)
            pub = pub[first]
            count = recorded - m.state_ticks.size + ticks.size
            heartbeats += m.state_ticks.size - ticks.size
            for k, v in gaps_by_phase(ticks, pub, t0_ns, t1_ns).items():
                gap_phase[k] += v
            if ticks.size == 0:
                at_end += final - lowest + 1
                continue
            kind_before = int(ticks[0]) - lowest
            kind_gaps = int(ticks[-1]) - int(ticks[0]) + 1 - count
            not_published = min(skipped, kind_gaps)  # the join's jump inside the bag
            kind_gaps -= not_published
            gap_phase['before_window'] -= not_published
            kind_before -= min(skipped - not_published, kind_before)  # ... or before it
            before += kind_before
            gaps += kind_gaps
            at_end += final - int(ticks[-1])
        lost_after = gaps + at_end
        in_window = (m.state_publish_ns >= t0_ns) & (m.state_publish_ns <= t1_ns)
        periods_ms = np.diff(m.state_publish_ns[in_window]) * 1e-6
        d = diag.get(leg, {})
        legs[leg] = {
            'cpu_percent_of_core': entry['cpu_percent_of_core'].get(f'leg_{leg}'),
            'ticks_per_s': rounded(int(np.count_nonzero(in_window)) / wall_s),
            'period_ms_p50': rounded(percentile(periods_ms, 50.0), 3),
            'period_ms_p99': rounded(percentile(periods_ms, 99.0), 3),
            'neighbour_age_p50_ms': _float(d, 'neighbour_age_p50_ms'),
            'neighbour_age_p99_ms': _float(d, 'neighbour_age_p99_ms'),
            'neighbour_age_ms_by_role': {
                k[:-len('_age_ms')]: _float(d, k) for k in d if k.endswith('_age_ms')},
            'diagnostics_level': d.get('_level'),
            'diagnostics_age_at_window_end_s': rounded(
                (t1_ns - d['_received_ns']) * 1e-9, 2) if d else None,
            'final_tick': final, 'published': published, 'ticks_skipped_by_joins': skipped,
            'heartbeats_recorded': heartbeats,
            'recorded': rec_s,
            'recorded_ticks_without_shifts': int(np.setdiff1d(
                m.state_ticks[m.state_ticks > 0], m.step_ticks).size),
            'missed_before_recorder_subscribed': before,
            'lost_after_recorder_subscribed': lost_after,
            'lost_in_gaps': gaps, 'lost_in_gaps_by_phase': gap_phase, 'lost_at_end': at_end,
            'metadata_counts_match_mcap': bool(rec_s == m.state_ticks.size),
            'last_tick_logged': last_ticks.get(leg)}
        totals['published'] += published
        totals['recorded'] += rec_s
        totals['before_subscribed'] += before
        totals['lost_in_gaps'] += gaps
        for k, v in gap_phase.items():
            totals[f'gaps_{k}'] = totals.get(f'gaps_{k}', 0) + v
        totals['lost_at_end'] += at_end
    leg_cpu = [v['cpu_percent_of_core'] for v in legs.values()]
    bare_cpu = entry['cpu_percent_of_core'].get('bare_timer')
    bare_rate = entry.get('bare_timer_ticks_per_s')
    leg_rate = median([v['ticks_per_s'] for v in legs.values()])
    if bare_cpu and bare_rate and leg_rate:
        entry['bare_timer_cpu_percent_of_core'] = bare_cpu
        entry['leg_cpu_over_bare_timer'] = rounded(median(leg_cpu) / bare_cpu, 2)
        entry['leg_cpu_per_tick_over_bare_timer'] = rounded(
            (median(leg_cpu) / leg_rate) / (bare_cpu / bare_rate), 2)
    bare_events_cpu = entry.get('bare_timer_events_cpu_percent_of_core')
    if bare_events_cpu:
        entry['leg_cpu_over_bare_timer_events'] = rounded(median(leg_cpu) / bare_events_cpu, 2)
    entry.update({
        'legs': legs,
        'leg_cpu_percent_of_core_median': rounded(median(leg_cpu)),
        'leg_cpu_percent_of_core_max': rounded(max(v for v in leg_cpu if v is not None)),
        'recorder_cpu_percent_of_core': entry['cpu_percent_of_core'].get('recorder'),
        'monitor_process_cpu_percent_of_core': entry['cpu_percent_of_core'].get(
            'bench_process'),
        'ticks_per_s_median': rounded(median([v['ticks_per_s'] for v in legs.values()])),
        'ticks_per_s_min': rounded(min(v['ticks_per_s'] for v in legs.values())),
        'period_ms_p99_max': rounded(max(v['period_ms_p99'] or 0.0 for v in legs.values()), 3),
        'neighbour_age_p50_ms_median': rounded(median(
            [v['neighbour_age_p50_ms'] for v in legs.values()]), 3),
        'neighbour_age_p99_ms_max': rounded(max(
            (v['neighbour_age_p99_ms'] for v in legs.values()
             if v['neighbour_age_p99_ms'] is not None), default=float('nan')), 3),
        'messages_published': totals['published'],
        'messages_recorded': totals['recorded'],
        'messages_missed_before_recorder_subscribed': totals['before_subscribed'],
        'messages_lost': totals['lost_in_gaps'] + totals['lost_at_end'],
        'messages_lost_in_gaps': totals['lost_in_gaps'],
        'messages_lost_in_gaps_by_phase': {
            k: totals.get(f'gaps_{k}', 0) for k in ('before_window', 'in_window',
                                                    'after_window')},
        'messages_lost_at_end': totals['lost_at_end'],
        'messages_lost_definition': 'published after the recorder first received the '
                                    'topic, minus recorded (metadata.yaml counts); in_gaps: '
                                    'ticks missing between the first and last recorded, '
                                    'at_end: ticks after the last recorded (published just '
                                    'before the legs stopped, never delivered)',
        'loadavg_after': load_average()})
    return entry


def ipsilateral_overlaps(bag_dir: Path, rate_hz: float) -> Dict[str, Any]:
    """Return overlapping ipsilateral swings in the bag after its first 3 s (the test's rule).

    The bag is read with the project's reader on a time grid of one nominal tick (each
    leg's latest state at each grid time, by header stamp); an episode is 3 or more grid
    ticks with both legs of an adjacent ipsilateral pair in swing.
    """
    from leg_controller.bag.reader import trajectory_from_bag
    from leg_controller.model.metrics import IPSI_PAIRS, overlap_counts

    traj = trajectory_from_bag(bag_dir, align='time', dt_s=1.0 / rate_hz)
    counts = overlap_counts(traj, min_ticks=3, after_s=3.0, pairs=IPSI_PAIRS)
    return {'total': sum(counts.values()), 'by_pair': counts,
            'grid_ticks_after_3s': max(0, traj.ticks - int(round(3.0 * rate_hz)))}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--rates`` and ``--window-s``."""
    parser.add_argument('--window-s', type=float, default=None,
                        help='realtime measuring window per rate (10 s; --quick 2 s)')
    parser.add_argument('--rates', default=None,
                        help='comma-separated realtime rates in Hz (default 200,1000)')


def apply_defaults(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Fill in ``window_s`` from ``--quick`` and parse ``rates``; fail the parse if bad."""
    args.window_s = args.window_s or (2.0 if args.quick else 10.0)
    try:
        args.rates = tuple(float(r) for r in args.rates.split(',')) if args.rates \
            else REALTIME_RATES_HZ
    except ValueError:
        parser.error(f'--rates {args.rates!r} is not a comma-separated list of numbers')
    if not all(r > 0 for r in args.rates):
        parser.error('--rates must all be > 0')
    if args.window_s <= 0:
        parser.error('--window-s must be > 0')


def measure(run: Session, args: argparse.Namespace, result: Dict[str, Any]) -> None:
    """Measure every rate of ``args.rates`` into ``result['realtime']``."""
    result.setdefault('realtime', {})
    for rate in args.rates:
        key = f'{rate:g}_hz'
        result['realtime'][key] = run.guarded(f'realtime {key}', lambda r=rate: (
            measure_realtime(r, args.window_s, run.domain(), run.fresh(f'realtime_{r:g}'),
                             args.executor, args.transport)))


def targets(result: Dict[str, Any]) -> List[Dict[str, Any]]:
    """Return the realtime targets with their values (``met`` None: not measured)."""
    out = []
    for key, entry in result.get('realtime', {}).items():
        lost = entry.get('messages_lost')
        out.append({'name': f'realtime {key}: messages lost by the recorder',
                    'target': f'== {LOST_TARGET}', 'value': lost,
                    'met': None if lost is None else lost == LOST_TARGET})
        overlaps = entry.get('ipsilateral_overlaps_after_3s', {}).get('total')
        if key == '200_hz':  # the rate of test/test_graph_realtime.py
            out.append({'name': f'realtime {key}: ipsilateral overlaps after 3 s (with the '
                                'recorder and monitor)', 'target': '== 0', 'value': overlaps,
                        'met': None if overlaps is None else overlaps == 0})
            cpu = entry.get('leg_cpu_percent_of_core_median')
            out.append({'name': f'realtime {key}: leg CPU, % of a core (median; the bare '
                                f'timer node: {entry.get("bare_timer_cpu_percent_of_core")})',
                        'target': '<= 8', 'value': cpu,
                        'met': None if cpu is None else cpu <= 8.0})
    return out


def notes(result: Dict[str, Any]) -> List[str]:
    """Return the realtime notes computed from the numbers."""
    out = []
    for key, entry in result.get('realtime', {}).items():
        if 'messages_lost' in entry:
            out.append(f'realtime {key}: {entry["messages_lost_in_gaps"]} lost in gaps '
                       f'{entry["messages_lost_in_gaps_by_phase"]} (before_window: start-up '
                       'with processes still launching), '
                       f'{entry["messages_lost_at_end"]} lost at the end (published in the '
                       'last moments before the legs exited, never recorded), '
                       f'{entry["messages_missed_before_recorder_subscribed"]} published '
                       'before the recorder had subscribed (not counted as lost); leg exit '
                       f'codes {entry.get("leg_exit_codes")}.')
    return out


def table_lines(result: Dict[str, Any]) -> List[str]:
    """Return the table lines of the realtime entries."""
    lines = []
    for key, entry in result.get('realtime', {}).items():
        if 'error' in entry:
            lines.append(f'  realtime {key:<10} ERROR {entry["error"][:60]}')
            continue
        lines.append(f'  realtime {key:<10} ticks/s {entry["ticks_per_s_median"]} (min '
                     f'{entry["ticks_per_s_min"]})  leg cpu '
                     f'{entry["leg_cpu_percent_of_core_median"]}% (max '
                     f'{entry["leg_cpu_percent_of_core_max"]}%)  recorder '
                     f'{entry["recorder_cpu_percent_of_core"]}%  age p50 '
                     f'{entry["neighbour_age_p50_ms_median"]} ms p99 '
                     f'{entry["neighbour_age_p99_ms_max"]} ms  lost {entry["messages_lost"]}'
                     f'/{entry["messages_published"]}  ipsi overlaps '
                     f'{entry.get("ipsilateral_overlaps_after_3s", {}).get("total")}  bare '
                     f'timer {entry.get("bare_timer_cpu_percent_of_core")}% at '
                     f'{entry.get("bare_timer_ticks_per_s")}/s (on the EventsExecutor '
                     f'{entry.get("bare_timer_events_cpu_percent_of_core")}%): leg/bare '
                     f'x{entry.get("leg_cpu_over_bare_timer")} (per tick '
                     f'x{entry.get("leg_cpu_per_tick_over_bare_timer")})')
    return lines


def run(args: argparse.Namespace) -> Dict[str, Any]:
    """Measure every rate; return the JSON document."""
    with open_session(args) as bench:
        result = new_result('realtime', args, {
            'realtime_rates_hz': list(args.rates), 'realtime_window_s': args.window_s,
            'realtime_warmup_s': WARMUP_S})
        measure(bench, args, result)
        return finish(result, bench, targets(result), [SHARED_MACHINE_NOTE] + notes(result))


def main(argv: Optional[List[str]] = None) -> int:
    """Parse the options, run, print JSON on stdout and a table on stderr."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_common_arguments(parser, 'short runs (smoke test): 2 s windows')
    add_arguments(parser)
    add_leg_arguments(parser)
    args = parser.parse_args(argv)
    apply_defaults(parser, args)
    return report(lambda: run(args), lambda result: human_table(
        'realtime benchmark', result, table_lines(result)))


if __name__ == '__main__':
    sys.exit(main())
