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

"""Soak benchmark: minutes of realtime walking with the recorder (JSON on stdout).

Six ``leg_node`` processes at ``--rate-hz`` (200), the recorder and the passive
:class:`~leg_controller.nodes.monitor.Monitor` (in this process), started and stopped by
:class:`leg_controller.app.bringup.Graph` in the order ``hexapod run`` uses (recorder, legs;
at the end legs first, the recorder once it holds what the monitor saw), walking for
``--duration`` seconds (600).

Memory: the resident set (``VmRSS`` of ``/proc/<pid>/status``) of every process (the six
legs, the recorder, this process with the monitor) every ``--sample-period-s`` (10 s) from
the moment all legs are heard. Growth = last sample over the sample at ``--baseline-s``
(60 s, the end of the first minute), target below :data:`GROWTH_LIMIT_PERCENT`.

Messages: a leg publishes one ``LegState`` per tick on ``legs/<ID>/state`` (the threshold
shifts of the step that made it are fields of it) and logs at exit how many states it
published and how many of them were steps (``stepped`` true: made by a model tick, not tick
0 or a waiting leg's repeat); it reports both running counts on ``/diagnostics`` each second
(``states_published``, ``steps_published``), which the recorder stores in the bag too. Two
kinds are checked per leg, both on the state topic: ``states`` (every message) and
``steps`` (the states with ``stepped`` true, counted from the bag by decoding every
state: the project's reader decodes each message anyway for its tick, so reading the flag
costs nothing more). For every leg and kind, with the first of the leg's ``/diagnostics``
reports in the bag that was published after the recorder had received that leg's first
state (so the recorder was subscribed by then): the bag must hold exactly ``final -
at_report`` of that leg's messages of that kind published after the report (publish time,
the system clock of both) and exactly ``at_report`` before it, so every message the leg
published: a realtime leg's writer replays its last seconds to a recorder that subscribes
late (:func:`leg_controller.nodes.qos.realtime_publisher_qos`). The bag is read with the
project's reader (every message decoded: ticks, ``stepped`` and publish times) and with
``rosbags`` (state counts from the connections and by iterating, undecoded); both and
``metadata.yaml`` must agree on each state topic's count. The steps have only the
project's reader (rosbags would need the message type registered to decode ``stepped``).

Exit code 1 when a check failed or the graph could not run; the JSON is printed anyway.
"""

import argparse
import contextlib
import os
from pathlib import Path
import re
import sys
import tempfile
import time
import traceback
from typing import Any, Dict, List, Mapping, Optional, Sequence

import numpy as np

BENCH_DIR = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCH_DIR))

from benchio import emit  # noqa: E402,I100 - the bench directory is not a package
from graphbench import load_average  # noqa: E402

from leg_controller.model.topology import LEGS  # noqa: E402,I100,I202

DEFAULT_DURATION_S = 600.0
SAMPLE_PERIOD_S = 10.0
BASELINE_S = 60.0
"""Memory growth is measured from the sample at this time after start (the first minute)."""
GROWTH_LIMIT_PERCENT = 5.0
"""Target: resident memory grows by less than this after the first minute."""
CONNECT_TIMEOUT_S = 60.0
RECORDER_TIMEOUT_S = 30.0
DRAIN_TIMEOUT_S = 60.0
PUBLISHED_LINE = re.compile(
    r'published (?P<states>\d+) states \((?P<steps>\d+) steps\), last tick (?P<tick>-?\d+)')
"""The line a leg logs at exit (``leg_controller.nodes.leg_node.main``)."""
KINDS = ('states', 'steps')
"""What is counted per leg: every state, and the states a model tick made (``stepped``)."""
LOWEST_TICK = {'states': 0, 'steps': 1}
"""The first tick of each kind: tick 0 is the initial state, not a step."""


def log(text: str) -> None:
    """Write a progress line to stderr."""
    sys.stderr.write(f'[bench_soak] {text}\n')
    sys.stderr.flush()


# -- pure helpers (test/test_bench_soak.py) ---------------------------------------------------
def read_rss_kib(pid: int) -> Optional[int]:
    """Return ``VmRSS`` of ``pid`` in KiB (``/proc/<pid>/status``), None if it is gone."""
    try:
        with open(f'/proc/{pid}/status', encoding='ascii', errors='replace') as stream:
            for line in stream:
                if line.startswith('VmRSS:'):
                    return int(line.split()[1])
    except (OSError, ValueError, IndexError):
        return None
    return None


def rss_growth(times_s: Sequence[float], rss_kib: Sequence[Optional[float]], baseline_s: float,
               limit_percent: float = GROWTH_LIMIT_PERCENT) -> Dict[str, Any]:
    """Return the growth of one process's resident memory after ``baseline_s``.

    Args:
        times_s: sample times (s since start), rising.
        rss_kib: the samples (KiB); None where the process was gone.
        baseline_s: the first sample at or after this time is the baseline.
        limit_percent: growth at or above this fails.

    Returns:
        ``baseline_rss_kib`` (the first-minute value), ``final_rss_kib`` (the last sample),
        ``max_rss_kib_after_baseline``, ``growth_percent`` (final over baseline),
        ``slope_kib_per_min`` (least squares from the baseline on), ``passed`` (None when
        there is no sample at or after the baseline, or the process was gone at a sample).

    """
    t = np.asarray(times_s, dtype=np.float64)
    if t.size != len(rss_kib):
        raise ValueError(f'{t.size} sample times but {len(rss_kib)} samples')
    if t.size > 1 and np.any(np.diff(t) <= 0):
        raise ValueError('sample times must rise')
    after = np.flatnonzero(t >= baseline_s)
    out: Dict[str, Any] = {'baseline_s': float(baseline_s), 'baseline_rss_kib': None,
                           'final_rss_kib': None, 'max_rss_kib_after_baseline': None,
                           'growth_percent': None, 'slope_kib_per_min': None,
                           'samples_after_baseline': int(after.size), 'passed': None}
    if after.size == 0:
        return out
    values = [rss_kib[i] for i in after]
    if any(v is None for v in values):
        out['gone_at_s'] = float(t[after[[v is None for v in values].index(True)]])
        return out
    v = np.asarray(values, dtype=np.float64)
    base, final = float(v[0]), float(v[-1])
    growth = 100.0 * (final - base) / base
    out.update({'baseline_rss_kib': int(base), 'final_rss_kib': int(final),
                'max_rss_kib_after_baseline': int(v.max()),
                'growth_percent': round(growth, 2), 'passed': bool(growth < limit_percent)})
    if v.size >= 2:
        out['slope_kib_per_min'] = round(float(np.polyfit(t[after] / 60.0, v, 1)[0]), 1)
    return out


def parse_published_line(text: str) -> Optional[Dict[str, int]]:
    """Return ``states``, ``steps`` and ``tick`` of the last exit line in a leg's log."""
    found = list(PUBLISHED_LINE.finditer(text))
    if not found:
        return None
    return {k: int(v) for k, v in found[-1].groupdict().items()}


def count_check(publish_ns: Sequence[int], report_ns: Optional[int],
                published_at_report: Optional[int],
                published_final: Optional[int]) -> Dict[str, Any]:
    """Compare one leg's messages of one kind in the bag with what the leg says it published.

    Args:
        publish_ns: publish times (ns) of that leg's messages of that kind in the bag.
        report_ns: stamp of a ``/diagnostics`` report of the leg (its clock, ns) taken when
            the recorder was subscribed already; None when there is none.
        published_at_report: the count of that report.
        published_final: the count at exit.

    Returns:
        ``recorded``, ``published``, ``not_recorded`` (published - recorded),
        ``after_report`` / ``expected_after_report``, ``before_report``, and ``passed``:
        every message published after the report is in the bag and none more, and so is
        every message published before it (``at_report``), none more.

    """
    p = np.asarray(publish_ns, dtype=np.int64)
    out: Dict[str, Any] = {'recorded': int(p.size), 'published': published_final,
                           'not_recorded': None, 'after_report': None,
                           'expected_after_report': None, 'before_report': None,
                           'passed': False}
    if published_final is None:
        out['why'] = 'the leg did not report its count at exit'
        return out
    out['not_recorded'] = published_final - int(p.size)
    if report_ns is None or published_at_report is None:
        out['why'] = 'no /diagnostics report of the leg after the recorder had subscribed'
        return out
    after = int(np.count_nonzero(p > report_ns))
    out.update({'after_report': after, 'expected_after_report':
                published_final - published_at_report, 'before_report': int(p.size) - after})
    out['passed'] = bool(after == published_final - published_at_report
                         and p.size - after == published_at_report)
    if after < published_final - published_at_report:
        out['why'] = 'messages published after the report are missing from the bag'
    elif after > published_final - published_at_report or p.size - after > published_at_report:
        out['why'] = 'the bag holds more messages than the leg published'
    elif not out['passed']:
        out['why'] = (f'{published_at_report - (p.size - after)} messages published before '
                      'the report (before the recorder subscribed?) are missing from the bag')
    return out


def first_report_after(reports: Sequence[Mapping[str, Any]], after_ns: int) -> Optional[
        Mapping[str, Any]]:
    """Return the first report (by ``stamp_ns``) stamped strictly after ``after_ns``."""
    later = [r for r in reports if r['stamp_ns'] > after_ns]
    return min(later, key=lambda r: r['stamp_ns']) if later else None


# -- the run ----------------------------------------------------------------------------------
def existing_legs(graph: Any, wait_s: float = 2.0) -> List[str]:
    """Return leg topics already on the domain (another graph would mix into this one)."""
    probe = graph.create_node('bench_soak_probe')
    graph.spin_for(wait_s)
    return sorted(t for t, _ in probe.get_topic_names_and_types() if '/legs/' in t)


def run_soak(args: argparse.Namespace, work: Path) -> Dict[str, Any]:
    """Walk, sample memory, stop; return the run's raw data (see the module doc)."""
    from leg_controller.app.bringup import Graph
    from leg_controller.app.options import RunOptions

    opts = RunOptions(mode='realtime', rate_hz=args.rate_hz, duration_s=args.duration)
    bag_dir = work / 'bag'
    custom = {'mode': 'realtime', 'dt_s': repr(1.0 / args.rate_hz), 'legs': ' '.join(LEGS),
              'tool': 'bench_soak'}
    entry: Dict[str, Any] = {'domain_id': args.domain_id, 'bag_dir': str(bag_dir)}
    with Graph(domain_id=args.domain_id, log_dir=work) as graph:
        others = existing_legs(graph)
        if others:
            raise RuntimeError(f'domain {args.domain_id} has leg topics already ({others[:3]}'
                               '...): another graph runs there; choose --domain-id')
        monitor = graph.add_monitor(from_recorder=True)
        graph.start_recorder(bag_dir, custom, policy={'on_exit': 'continue'})
        if not graph.spin_until(monitor.recorder_ready, RECORDER_TIMEOUT_S):
            raise RuntimeError('the recorder did not report: ' + graph.tail('recorder'))
        graph.start_legs(opts, on_exit='continue')
        if not graph.spin_until(monitor.all_connected, CONNECT_TIMEOUT_S):
            raise RuntimeError(f'legs heard from: {sorted(monitor.heard())} only')
        pids = graph.pids()
        pids['bench_process'] = os.getpid()
        names = list(pids)
        t0 = time.monotonic()
        times: List[float] = []
        loads: List[float] = []
        rss: Dict[str, List[Optional[int]]] = {n: [] for n in names}

        def sample() -> None:
            times.append(round(time.monotonic() - t0, 3))
            loads.append(round(os.getloadavg()[0], 2))
            for n in names:
                rss[n].append(read_rss_kib(pids[n]))

        sample()
        end = t0 + args.duration
        next_at = t0 + args.sample_period_s
        while True:
            graph.spin_until(lambda: time.monotonic() >= min(next_at, end), args.duration + 60)
            if time.monotonic() >= end - 1e-3:
                break
            sample()
            if len(times) % 6 == 1:
                log(f't = {times[-1]:.0f} s, load {loads[-1]}, RSS MiB ' + ' '.join(
                    f'{n}={(v[-1] or 0) / 1024:.1f}' for n, v in rss.items()))
            next_at += args.sample_period_s
        sample()  # the final sample, still walking
        entry['walk_s'] = round(time.monotonic() - t0, 2)
        entry['events'] = [e.describe() for e in graph.events]
        codes = graph.stop_children([f'leg_{leg}' for leg in LEGS])
        drain_t0 = time.monotonic()
        entry['recorder_drained'] = graph.spin_until(
            lambda: monitor.recorder_has(monitor.expected_counts()), DRAIN_TIMEOUT_S,
            check=False)
        entry['recorder_drain_s'] = round(time.monotonic() - drain_t0, 2)
        codes.update(graph.stop_children(['recorder']))
        entry['exit_codes'] = codes
        entry['monitor_received_states'] = {
            leg: monitor.expected_counts().get(monitor.topic(leg), 0) for leg in LEGS}
    entry['samples'] = {'t_s': times, 'loadavg_1min': loads, 'rss_kib': rss}
    entry['leg_exit_counts'] = {
        leg: parse_published_line((work / f'leg_{leg}.log').read_text(errors='replace'))
        for leg in LEGS}
    return entry


def read_the_bag(bag_dir: Path) -> Dict[str, Any]:
    """Return per-leg publish times and ticks per kind, the legs' reports, readers' counts."""
    import yaml
    from rosbags.highlevel import AnyReader

    from leg_controller.bag.reader import read_bag
    from leg_controller.topics import DIAGNOSTICS, resolve, state_topic

    topic_of = {resolve(state_topic(leg)): leg for leg in LEGS}
    leg_of_id = {f'/leg_{leg}': leg for leg in LEGS}
    bag = read_bag(bag_dir)
    publish: Dict[str, Dict[str, List[int]]] = {leg: {k: [] for k in KINDS} for leg in LEGS}
    ticks: Dict[str, Dict[str, List[int]]] = {leg: {k: [] for k in KINDS} for leg in LEGS}
    reports: Dict[str, List[Dict[str, Any]]] = {leg: [] for leg in LEGS}
    iterated: Dict[str, int] = {}
    t0 = time.monotonic()
    for m in bag.messages(list(topic_of) + [DIAGNOSTICS], log_time_order=False):
        iterated[m.topic] = iterated.get(m.topic, 0) + 1
        if m.topic == DIAGNOSTICS:
            for status in m.message.status:
                leg = leg_of_id.get(status.hardware_id)
                if leg is None:
                    continue
                values = {kv.key: kv.value for kv in status.values}
                stamp = m.message.header.stamp
                reports[leg].append({'stamp_ns': int(stamp.sec) * 1_000_000_000
                                     + int(stamp.nanosec),
                                     **{k: int(values[f'{k}_published']) for k in KINDS
                                        if f'{k}_published' in values}})
            continue
        leg = topic_of[m.topic]
        kinds = KINDS if m.message.stepped else KINDS[:1]
        for kind in kinds:
            publish[leg][kind].append(int(m.publish_time_ns))
            ticks[leg][kind].append(int(m.message.tick))
    read_s = time.monotonic() - t0
    metadata = yaml.safe_load((bag_dir / 'metadata.yaml').read_text())
    meta_counts = {t['topic_metadata']['name']: int(t['message_count'])
                   for t in metadata['rosbag2_bagfile_information']['topics_with_message_count']}
    t1 = time.monotonic()
    rb_conn: Dict[str, int] = {}
    rb_iter: Dict[str, int] = {}
    with AnyReader([bag_dir]) as reader:
        conns = [c for c in reader.connections if c.topic in topic_of]
        for c in conns:
            rb_conn[c.topic] = rb_conn.get(c.topic, 0) + int(c.msgcount)
        for c, _t, _raw in reader.messages(connections=conns):
            rb_iter[c.topic] = rb_iter.get(c.topic, 0) + 1
    rosbags_s = time.monotonic() - t1
    counts = {t: {'metadata_yaml': meta_counts.get(t, 0), 'reader_summary': bag.counts.get(t, 0),
                  'reader_iterated': iterated.get(t, 0), 'rosbags_connections': rb_conn.get(t, 0),
                  'rosbags_iterated': rb_iter.get(t, 0)} for t in topic_of}
    return {'publish_ns': publish, 'ticks': ticks, 'reports': reports, 'counts': counts,
            'topic_of': topic_of, 'read_s': round(read_s, 1), 'rosbags_s': round(rosbags_s, 1),
            'total_messages': bag.message_count}


def tick_summary(ticks: Sequence[int], lowest: int) -> Dict[str, Any]:
    """Return first/last tick, repeated ticks (heartbeats) and holes of one topic's ticks."""
    t = np.unique(np.asarray(ticks, dtype=np.int64))
    if t.size == 0:
        return {'first': None, 'last': None, 'repeats': 0, 'holes': 0}
    return {'first': int(t[0]), 'last': int(t[-1]), 'repeats': int(len(ticks) - t.size),
            'holes': int(t[-1] - t[0] + 1 - t.size), 'before_first': int(t[0]) - lowest}


def check_counts(run: Dict[str, Any], bag: Dict[str, Any]) -> Dict[str, Any]:
    """Return the per-leg comparison of the bag with the legs' own counts."""
    from leg_controller.topics import resolve, state_topic

    out: Dict[str, Any] = {}
    for leg in LEGS:
        final = run['leg_exit_counts'].get(leg) or {}
        pub = bag['publish_ns'][leg]
        # the recorder had subscribed to the state topic once it had a message of it
        subscribed_ns = min(pub['states']) if pub['states'] else None
        report = first_report_after(bag['reports'][leg], subscribed_ns) \
            if subscribed_ns is not None else None
        leg_out: Dict[str, Any] = {
            'final_tick': final.get('tick'),
            'report_after_subscription_s': None if report is None or subscribed_ns is None
            else round((report['stamp_ns'] - subscribed_ns) * 1e-9, 3),
            'reports_in_bag': len(bag['reports'][leg])}
        readers = bag['counts'][resolve(state_topic(leg))]
        for kind in KINDS:
            c = count_check(pub[kind], None if report is None else report['stamp_ns'],
                            None if report is None else report.get(kind), final.get(kind))
            c['ticks'] = tick_summary(bag['ticks'][leg][kind], LOWEST_TICK[kind])
            c['last_tick_is_final'] = c['ticks']['last'] == final.get('tick')
            if kind == 'states':
                # every reader counts the topic's messages; steps are the project reader's
                c['readers'] = readers
                c['readers_agree'] = len(set(readers.values())) == 1 and \
                    readers['reader_iterated'] == c['recorded']
                c['passed'] = bool(c['passed'] and c['readers_agree'])
            c['passed'] = bool(c['passed'] and c['last_tick_is_final'])
            leg_out[kind] = c
        leg_out['passed'] = all(leg_out[k]['passed'] for k in KINDS)
        out[leg] = leg_out
    return out


def summarize(run: Dict[str, Any], bag: Optional[Dict[str, Any]],
              baseline_s: float) -> Dict[str, Any]:
    """Return the memory table, the count table and the verdicts."""
    samples = run['samples']
    memory = {n: rss_growth(samples['t_s'], v, baseline_s) for n, v in
              samples['rss_kib'].items()}
    result: Dict[str, Any] = {'memory': memory,
                              'memory_passed': all(m['passed'] for m in memory.values())}
    if bag is not None:
        counts = check_counts(run, bag)
        result['messages'] = counts
        result['messages_passed'] = all(v['passed'] for v in counts.values())
        # the steps are states too: the messages are the states
        result['messages_published'] = sum(
            (v['states']['published'] or 0) for v in counts.values())
        result['messages_recorded'] = sum(v['states']['recorded'] for v in counts.values())
        result['messages_not_recorded_at_start'] = sum(
            (v['states']['not_recorded'] or 0) for v in counts.values())
        result['steps_published'] = sum((v['steps']['published'] or 0) for v in counts.values())
        result['steps_recorded'] = sum(v['steps']['recorded'] for v in counts.values())
    return result


def human_table(result: Dict[str, Any]) -> str:
    """Return the main numbers as a short table."""
    lines = ['', f'soak benchmark: {result["settings"]["duration_s"]:g} s at '
             f'{result["settings"]["rate_hz"]:g} Hz (load {result["loadavg_before"]} -> '
             f'{result.get("loadavg_after")})']
    for name, m in result.get('memory', {}).items():
        lines.append(f'  RSS {name:<14} first minute {m["baseline_rss_kib"]} KiB  final '
                     f'{m["final_rss_kib"]} KiB  growth {m["growth_percent"]} %  slope '
                     f'{m["slope_kib_per_min"]} KiB/min  '
                     f'{"pass" if m["passed"] else "FAIL" if m["passed"] is False else "n/a"}')
    for leg, v in result.get('messages', {}).items():
        parts = []
        for k in KINDS:
            c = v[k]
            parts.append(f'{k} {c["recorded"]}/{c["published"]} (after report '
                         f'{c["after_report"]}/{c["expected_after_report"]})')
        lines.append(f'  {leg} final tick {v["final_tick"]}: ' + ', '.join(parts)
                     + f'  {"pass" if v["passed"] else "FAIL"}')
    if 'messages_published' in result:
        lines.append(f'  messages: {result["messages_recorded"]} of '
                     f'{result["messages_published"]} published states are in the bag '
                     f'({result["messages_not_recorded_at_start"]} before the recorder '
                     f'subscribed); steps {result["steps_recorded"]} of '
                     f'{result["steps_published"]}')
    lines.append(f'  failed: {result["failed"] or "nothing"}')
    return '\n'.join(lines) + '\n'


def run(args: argparse.Namespace) -> Dict[str, Any]:
    """Run the soak and the checks; return the JSON document."""
    import platform

    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    baseline_s = args.baseline_s if args.baseline_s < args.duration else args.duration / 3.0
    result: Dict[str, Any] = {
        'benchmark': 'soak', 'settings': {
            'duration_s': args.duration, 'rate_hz': args.rate_hz,
            'sample_period_s': args.sample_period_s, 'baseline_s': baseline_s,
            'growth_limit_percent': GROWTH_LIMIT_PERCENT},
        'machine': {'nproc': os.cpu_count(), 'python': platform.python_version(),
                    'ros_automatic_discovery_range':
                        os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE')},
        'loadavg_before': load_average()}
    failed: List[str] = []
    with contextlib.ExitStack() as stack:
        if args.keep is not None:
            work = Path(args.keep)
            work.mkdir(parents=True, exist_ok=False)
        else:
            work = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix='bench_soak_')))
        try:
            raw = run_soak(args, work)
        except Exception as exc:  # noqa: B902 - the JSON says what failed
            traceback.print_exc(file=sys.stderr)
            result.update({'error': f'{type(exc).__name__}: {exc}', 'failed': ['run'],
                           'loadavg_after': load_average()})
            return result
        result['loadavg_at_end_of_walk'] = raw['samples']['loadavg_1min'][-1]
        result['run'] = {k: v for k, v in raw.items() if k != 'samples'}
        result['samples'] = raw['samples']
        bag = None
        try:
            log('reading the bag ...')
            bag = read_the_bag(Path(raw['bag_dir']))
            result['bag'] = {'total_messages': bag['total_messages'],
                             'project_reader_s': bag['read_s'], 'rosbags_s': bag['rosbags_s']}
        except Exception as exc:  # noqa: B902
            traceback.print_exc(file=sys.stderr)
            result['bag'] = {'error': f'{type(exc).__name__}: {exc}'}
            failed.append('bag')
        result.update(summarize(raw, bag, baseline_s))
    if not result['memory_passed']:
        failed.append('memory')
    if bag is not None and not result['messages_passed']:
        failed.append('messages')
    if raw['events'] or any(c != 0 for c in raw['exit_codes'].values()):
        failed.append('processes')
    result['failed'] = failed
    result['loadavg_after'] = load_average()
    return result


def main(argv: Optional[List[str]] = None) -> int:
    """Parse the options, run, print JSON on stdout and a table on stderr."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration', type=float, default=None,
                        help=f'seconds of walking (default {DEFAULT_DURATION_S:g})')
    parser.add_argument('--quick', action='store_true', help='60 s of walking')
    parser.add_argument('--smoke', action='store_true',
                        help='15 s of walking, samples each 2 s, baseline at 5 s')
    parser.add_argument('--rate-hz', type=float, default=200.0, help='leg rate (200)')
    parser.add_argument('--sample-period-s', type=float, default=None,
                        help=f'memory sampling period (default {SAMPLE_PERIOD_S:g} s)')
    parser.add_argument('--baseline-s', type=float, default=None,
                        help=f'growth is measured from the sample at this time (default '
                             f'{BASELINE_S:g} s; a third of the duration if that is shorter)')
    parser.add_argument('--domain-id', type=int, default=None,
                        help='ROS_DOMAIN_ID (default: 170 + pid % 60)')
    parser.add_argument('--keep', type=Path, default=None,
                        help='keep the bag and the logs in this new directory')
    parser.add_argument('--out', type=Path, default=None, help='also write the JSON here')
    args = parser.parse_args(argv)
    if args.duration is None:
        args.duration = 15.0 if args.smoke else 60.0 if args.quick else DEFAULT_DURATION_S
    if args.sample_period_s is None:
        args.sample_period_s = 2.0 if args.smoke else SAMPLE_PERIOD_S
    if args.baseline_s is None:
        args.baseline_s = 5.0 if args.smoke else BASELINE_S
    if args.domain_id is None:
        args.domain_id = 170 + os.getpid() % 60
    if not (args.duration > 0 and np.isfinite(args.duration)):
        parser.error('--duration must be a finite number > 0')
    if not (args.sample_period_s > 0 and args.rate_hz > 0):
        parser.error('--sample-period-s and --rate-hz must be > 0')
    if not 0 <= args.domain_id <= 232:
        parser.error('--domain-id must be in 0..232')
    result = run(args)
    emit(result, human_table(result), args.out)
    return 1 if result['failed'] else 0


if __name__ == '__main__':
    sys.exit(main())
