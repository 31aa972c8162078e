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

"""The node graph's benchmark (JSON on stdout, a table and progress on stderr).

Measured in one run on one machine, each measurement in its own ROS domain:

1. ``pingpong``: round trips per second of a bare rclpy ping-pong between this process and
   ``bench/pingpong_peer.py`` (``std_msgs/UInt64``, reliable): the physical reference. One
   lockstep tick needs one message hop (a leg computes tick k when its neighbours' tick k-1
   has arrived), so the lockstep rate can at best be about twice the round-trip rate.
2. ``lockstep``: :func:`leg_controller.app.bringup.run_graph` with six leg processes plus the
   recorder, the same with ``single_process``, and (diagnostic) six processes without the
   recorder. Ticks per second from the bag's publish times (the last leg's tick 0, when
   all six are connected, to the last leg's last tick), CPU of every process over that
   window (``/proc/<pid>/stat``), the hop delay (a leg's tick k minus the latest of its
   neighbours' ticks k-1) and whether the bag holds every message.
3. ``realtime`` at 200 and 1000 Hz (``--rates``): six ``leg_node`` processes, the recorder
   and the passive :class:`~leg_controller.nodes.monitor.Monitor` (fed by the recorder's
   status, as in ``hexapod run``), started by the same
   :class:`leg_controller.app.bringup.Graph` as ``hexapod run`` uses. Over a
   window after a warm-up: CPU per process (% of one core), ticks per second per leg and
   the period's p50/p99 (from the bag's publish times), the legs' own p50/p99 age of the
   neighbour states they used (their last ``/diagnostics`` report in the window), and the
   messages the recorder lost: legs stopped first (SIGINT), the recorder drained and
   stopped with SIGINT, then the ``metadata.yaml`` counts compared with what the legs
   published (``tick + 1`` states per leg, the last tick as each leg logs it when it
   stops; every state but tick 0 carries the shifts of its tick). In the same window a
   bare rclpy timer node (``bench/timer_peer.py``: wakes at ``rate_hz``, publishes one
   message) is the CPU baseline: ``leg_cpu_over_bare_timer`` (% of a core) and
   ``leg_cpu_per_tick_over_bare_timer`` (CPU per tick reached); the same node on the
   EventsExecutor (``timer_peer.py --events``) beside it shows what the executor alone
   costs (``bare_timer_events_cpu_percent_of_core``).
4. ``micro``: what one message and one leg tick cost in Python (serialization, the node's
   conversions and model step, one publish-to-callback hop inside one process).

``--quick`` runs everything short (a smoke run for the test). Exit code 1 when a
measurement failed (its entry then holds ``error``); the JSON is printed in any case.
"""

import argparse
import contextlib
import json
import os
from pathlib import Path
import platform
import re
import sys
import tempfile
import time
import traceback
from typing import Any, Callable, Dict, Iterator, List, Optional, TextIO

import numpy as np

BENCH_DIR = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCH_DIR))

from graph_probe import (  # noqa: E402,I100 - the bench directory is not a package
    CpuSampler, gaps_by_phase, median, percentile, process_cpu_s, process_runqueue_wait_s,
    read_leg_messages, rounded)

from leg_controller.app.bringup import Graph, run_graph, spin_until  # noqa: E402,I100,I202
from leg_controller.app.options import RunOptions  # noqa: E402
from leg_controller.model.topology import LEGS, senders  # noqa: E402

LOCKSTEP_TARGET_TICKS_PER_S = 1000.0
"""Target: at least 1000 lockstep ticks/s with six processes and the recorder (2 cores)."""
LOCKSTEP_TARGET_RATIO = 0.2
"""Target: lockstep ticks/s at least this fraction of the same run's ping-pong round trips/s."""
LOST_TARGET = 0
"""Target: the recorder loses no message in realtime mode."""
REALTIME_RATES_HZ = (200.0, 1000.0)
WARMUP_S = 1.0
"""Realtime: time after all legs are heard from before the window opens."""
DRAIN_TIMEOUT_S = 30.0
CONNECT_TIMEOUT_S = 60.0


def log(text: str) -> None:
    """Write a progress line to stderr."""
    sys.stderr.write(f'[bench_graph] {text}\n')
    sys.stderr.flush()


@contextlib.contextmanager
def stdout_to_stderr() -> Iterator[TextIO]:
    """Send file descriptor 1 (ours and our children's) to stderr; yield the real stdout."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    real = os.fdopen(saved, 'w')
    try:
        yield real
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        real.close()


class ProgressTap:
    """The ``stream`` of :func:`run_graph`: forwards to stderr, notes when ``done:`` came."""

    def __init__(self, target: TextIO) -> None:
        self._target = target
        self.done_ns: Optional[int] = None

    def isatty(self) -> bool:
        return False

    def write(self, text: str) -> int:
        if self.done_ns is None and text.startswith('done:'):
            self.done_ns = time.time_ns()
        self._target.write('  ' + text)
        return len(text)

    def flush(self) -> None:
        self._target.flush()


def load_average() -> List[float]:
    """Return the 1, 5 and 15 minute load averages."""
    return [round(v, 2) for v in os.getloadavg()]


# -- 1. ping-pong ---------------------------------------------------------------------------
def measure_pingpong(domain: int, round_trips: int, repeats: int, work: Path,
                     events: bool = False) -> Dict[str, Any]:
    """Return the round-trip rate between this process and an echo peer (median of repeats).

    Both ends spin a SingleThreadedExecutor, or with ``events`` rclpy's EventsExecutor.
    """
    from std_msgs.msg import UInt64

    from pingpong_peer import PING_TOPIC, PINGPONG_QOS, PONG_TOPIC

    state = {'n': 0, 'target': 0}
    with Graph(domain_id=domain, executor='events' if events else 'single',
               log_dir=work) as graph:
        peer = graph.start('pingpong_peer', [sys.executable, str(BENCH_DIR / 'pingpong_peer.py'),
                                             *(['--events'] if events else [])])
        node = graph.create_node('bench_pingpong')
        pub = node.create_publisher(UInt64, PING_TOPIC, PINGPONG_QOS)

        def on_pong(msg: UInt64) -> None:
            if msg.data == state['n']:
                state['n'] += 1
                if state['n'] < state['target']:
                    pub.publish(UInt64(data=state['n']))

        node.create_subscription(UInt64, PONG_TOPIC, on_pong, PINGPONG_QOS)
        state['target'] = 1
        deadline = time.monotonic() + CONNECT_TIMEOUT_S
        while state['n'] < 1:  # resend the first ping until the peer answers
            if time.monotonic() > deadline:
                raise RuntimeError('the ping-pong peer did not answer: '
                                   + graph.tail('pingpong_peer'))
            pub.publish(UInt64(data=0))
            graph.spin_until(lambda: state['n'] >= 1, 0.1)
        warmup = max(50, round_trips // 10)
        state['target'] = state['n'] + warmup
        pub.publish(UInt64(data=state['n']))
        graph.spin_until(lambda: state['n'] >= state['target'], 60.0)
        runs = []
        for _ in range(repeats):
            state['target'] = state['n'] + round_trips
            cpu_peer0, cpu_self0 = process_cpu_s(peer.pid), process_cpu_s(os.getpid())
            t0 = time.perf_counter()
            pub.publish(UInt64(data=state['n']))
            if not spin_until(graph.executor, lambda: state['n'] >= state['target'], 120.0):
                raise RuntimeError('ping-pong stalled (a message lost on a reliable topic?)')
            elapsed = time.perf_counter() - t0
            cpu_peer, cpu_self = process_cpu_s(peer.pid), process_cpu_s(os.getpid())
            runs.append({'round_trips_per_s': round(round_trips / elapsed, 1),
                         'rtt_us': round(elapsed / round_trips * 1e6, 1),
                         'peer_cpu_us_per_round_trip': rounded(
                             (cpu_peer - cpu_peer0) / round_trips * 1e6),
                         'bench_cpu_us_per_round_trip': rounded(
                             (cpu_self - cpu_self0) / round_trips * 1e6)})
    return {'message': 'std_msgs/msg/UInt64, reliable, depth 10', 'domain_id': domain,
            'executor': 'EventsExecutor' if events else 'SingleThreadedExecutor',
            'round_trips': round_trips, 'repeats': runs,
            'round_trips_per_s': rounded(median([r['round_trips_per_s'] for r in runs])),
            'rtt_us': rounded(median([r['rtt_us'] for r in runs])),
            'peer_cpu_us_per_round_trip': rounded(median(
                [r['peer_cpu_us_per_round_trip'] for r in runs]))}


# -- 2. lockstep ----------------------------------------------------------------------------
def hop_delays_us(states: Dict[str, Any], ticks: int) -> np.ndarray:
    """Return, over legs and ticks 1..N, a tick's publish time minus its inputs' latest (us)."""
    pub = {leg: m.state_publish_ns for leg, m in states.items()}
    out = []
    for leg in LEGS:
        inputs = np.max(np.stack([pub[n][:ticks] for n in senders(leg)]), axis=0)
        out.append((pub[leg][1:ticks + 1] - inputs) * 1e-3)
    return np.concatenate(out)


def measure_lockstep(ticks: int, domain: int, work: Path, *, single_process: bool,
                     record: bool, executor: Optional[str] = None,
                     transport: Optional[str] = None) -> Dict[str, Any]:
    """Run :func:`run_graph` in lockstep and return its rate, CPU and bag completeness."""
    marks: Dict[str, Any] = {}

    def on_ready(graph: Graph) -> None:
        marks['ready_ns'] = time.time_ns()
        pids = graph.pids()
        pids['bench_process'] = os.getpid()
        marks['sampler'] = CpuSampler(pids).start()

    tap = ProgressTap(sys.stderr)
    load_before = load_average()
    out_dir = work / 'bag'
    t0 = time.monotonic()
    opts = RunOptions(mode='lockstep', ticks=ticks, out_dir=out_dir, domain_id=domain,
                      single_process=single_process, record=record,
                      **({'executor': executor} if executor else {}),
                      **({'transport': transport} if transport else {}))
    result = run_graph(opts, stream=tap, on_ready=on_ready)
    total_s = time.monotonic() - t0
    returned_ns = time.time_ns()
    sampler: CpuSampler = marks['sampler']
    sampler.stop()
    if min(result.ticks.values()) < ticks or len(result.ticks) != len(LEGS):
        raise RuntimeError(f'the run ended early: ticks {result.ticks}')
    entry: Dict[str, Any] = {
        'domain_id': domain, 'leg_executor': opts.executor,
        'leg_transport': 'in process' if single_process else opts.transport,
        'ticks': ticks, 'legs_as': 'one process' if single_process
        else 'six processes', 'recorder': record, 'loadavg_before': load_before,
        'run_graph_total_s': round(total_s, 2),
        'ready_to_return_s': round((returned_ns - marks['ready_ns']) * 1e-9, 2)}
    done_ns = tap.done_ns or returned_ns
    entry['ticks_per_s_monitor'] = rounded(ticks / ((done_ns - marks['ready_ns']) * 1e-9))
    window = (marks['ready_ns'], done_ns)
    if record:
        mcap = sorted(Path(result.bag_dir).glob('*.mcap'))[0]
        msgs = read_leg_messages(mcap, LEGS)
        states_ok = all(list(m.state_ticks) == list(range(ticks + 1)) for m in msgs.values())
        steps_ok = all(list(m.step_ticks) == list(range(1, ticks + 1))
                       for m in msgs.values())
        recorded = sum(m.state_ticks.size for m in msgs.values())
        expected = len(LEGS) * (ticks + 1)
        entry.update({'bag_messages_expected': expected, 'bag_messages_recorded': recorded,
                      'bag_complete': bool(states_ok and steps_ok and recorded == expected)})
        if states_ok:
            start_ns = max(int(m.state_publish_ns[0]) for m in msgs.values())
            end_ns = max(int(m.state_publish_ns[ticks]) for m in msgs.values())
            window = (start_ns, end_ns)
            entry['ticks_per_s'] = rounded(ticks / ((end_ns - start_ns) * 1e-9))
            entry['ticks_per_s_source'] = 'bag publish times (all connected to last tick)'
            hops = hop_delays_us(msgs, ticks)
            entry['hop_delay_us'] = {'p50': rounded(percentile(hops, 50.0)),
                                     'p90': rounded(percentile(hops, 90.0)),
                                     'p99': rounded(percentile(hops, 99.0))}
    if 'ticks_per_s' not in entry:
        entry['ticks_per_s'] = entry['ticks_per_s_monitor']
        entry['ticks_per_s_source'] = 'on_ready to the monitor seeing the last tick'
    wall_s = (window[1] - window[0]) * 1e-9
    cpu = sampler.percent_of_core(*window)
    entry['window_s'] = round(wall_s, 3)
    entry['cpu_percent_of_core'] = cpu
    total_cpu_s = sum(sampler.cpu_s(n, *window) for n in sampler.pids)
    entry['cpu_total_percent_of_core'] = rounded(100.0 * total_cpu_s / wall_s)
    entry['cpu_ms_per_tick'] = {n: rounded(sampler.cpu_s(n, *window) / ticks * 1e3, 3)
                                for n in sampler.pids}
    entry['cpu_ms_per_tick_total'] = rounded(total_cpu_s / ticks * 1e3, 3)
    entry['runqueue_wait_percent'] = sampler.percent_of_core(*window, kind='wait')
    entry['runqueue_wait_total_percent'] = rounded(sum(entry['runqueue_wait_percent'].values()))
    cpus = len(os.sched_getaffinity(0))
    # None: the window held no CPU sample (a quick run that ended before the sampler's first)
    entry['cpu_bound_ceiling_ticks_per_s'] = (rounded(cpus / (total_cpu_s / ticks))
                                              if total_cpu_s > 0.0 else None)
    entry['cpu_bound_ceiling_what'] = (f'ticks/s if all {cpus} cores did nothing but this '
                                       'graph at its measured CPU per tick')
    entry['loadavg_after'] = load_average()
    return entry


# -- 3. realtime ----------------------------------------------------------------------------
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
              'tool': 'bench_graph'}
    load_before = load_average()
    entry: Dict[str, Any] = {'rate_hz': rate_hz, 'domain_id': domain,
                             'leg_executor': opts.executor,
                             'leg_transport': opts.transport,
                             'loadavg_before': load_before}
    with Graph(domain_id=domain, log_dir=work) as graph:
        # as hexapod run's: progress from the recorder, no state subscription of its own
        monitor = graph.add_monitor(from_recorder=True)
        on_diag, leg_diag = _leg_diagnostics()
        probe = graph.create_node('bench_graph_diagnostics')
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


# -- 4. micro costs -------------------------------------------------------------------------
def _per_call_us(fn: Callable[[], Any], n: int) -> float:
    best = float('inf')
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n * 1e6)
    return round(best, 2)


def measure_micro(domain: int, n: int) -> Dict[str, Any]:
    """Return microseconds of serialization, one leg tick's Python work and one local hop."""
    from rclpy.serialization import deserialize_message, serialize_message

    from coordinator_msgs.msg import LegState
    from leg_controller.model.controller import LegController
    from leg_controller.model.params import Params
    from leg_controller.model.topology import neighbours
    from leg_controller.nodes.conversions import (
        msg_to_snapshot, snapshot_to_cdr, snapshot_to_msg, stamp_from_ns)
    from leg_controller.nodes.qos import LEG_STATE_QOS

    params = Params()
    roles = {r: g for r, g in neighbours('L2').items() if g is not None}
    ctrl = LegController('L2', params, 0.0)
    nb_msgs = {r: snapshot_to_msg(LegController(g, params, 5.0).state, stamp_from_ns(0))
               for r, g in roles.items()}
    state_bytes = serialize_message(nb_msgs['caudal'])
    result = ctrl.step({r: msg_to_snapshot(m) for r, m in nb_msgs.items()})
    step_msg = snapshot_to_msg(result.state, stamp_from_ns(0), result=result)

    def leg_tick() -> None:
        res = ctrl.step({r: msg_to_snapshot(m) for r, m in nb_msgs.items()})
        snapshot_to_cdr(res.state, 0, res)

    out: Dict[str, Any] = {
        'serialize_legstate_us': _per_call_us(lambda: serialize_message(nb_msgs['caudal']), n),
        'deserialize_legstate_us': _per_call_us(
            lambda: deserialize_message(state_bytes, LegState), n),
        'serialize_legstate_step_us': _per_call_us(lambda: serialize_message(step_msg), n),
        'pack_legstate_step_us': _per_call_us(
            lambda: snapshot_to_cdr(result.state, 0, result), n),
        'leg_tick_python_us': _per_call_us(leg_tick, n),
        'leg_tick_python_what': 'L2 (3 neighbours): 3 msg_to_snapshot, LegController.step, '
                                'snapshot_to_cdr with the shifts (no ROS calls)'}
    from leg_controller.model.metrics import classify_swing_counts
    from leg_controller.nodes.monitor import RECENT_TICKS

    rows = [[(k // 7 + j) % 2 for j in range(len(LEGS))] for k in range(RECENT_TICKS)]

    def progress_label() -> None:  # what run_graph's loop does after every spin_once
        phases = np.array(rows, dtype=np.uint8).reshape(-1, len(LEGS))
        if np.array(rows, dtype=np.uint8).reshape(-1, len(LEGS)).shape[0] >= 50:
            classify_swing_counts(phases)

    out['progress_label_us'] = _per_call_us(progress_label, max(50, n // 20))
    out['progress_label_what'] = (
        f'Monitor.recent_phases() twice ({RECENT_TICKS} rows) and classify_swing_counts: '
        'run_graph computes the live gait label after every spin_once')
    with Graph(domain_id=domain) as graph:
        node, executor = graph.create_node('bench_micro'), graph.executor
        got = {'n': 0}
        pub = node.create_publisher(LegState, 'bench/local', LEG_STATE_QOS)
        node.create_subscription(LegState, 'bench/local',
                                 lambda _m: got.__setitem__('n', got['n'] + 1), LEG_STATE_QOS)
        spin_until(executor, lambda: pub.get_subscription_count() > 0, 30.0)
        msg = nb_msgs['caudal']
        out['publish_legstate_us'] = _per_call_us(lambda: pub.publish(msg), 200)
        spin_until(executor, lambda: got['n'] >= 600, 30.0)
        count = max(200, n // 4)
        start = got['n']
        t0 = time.perf_counter()
        for i in range(count):
            pub.publish(msg)
            spin_until(executor, lambda i=i: got['n'] >= start + i + 1, 10.0)
        out['local_hop_us'] = round((time.perf_counter() - t0) / count * 1e6, 1)
        out['local_hop_what'] = 'publish a LegState and spin_once until its callback ran, ' \
                                'one node, one process (DDS loopback + executor)'
    return out


# -- report ---------------------------------------------------------------------------------
def machine_info() -> Dict[str, Any]:
    """Return what the numbers depend on."""
    import rclpy

    return {'nproc': os.cpu_count(), 'cpus_usable': len(os.sched_getaffinity(0)),
            'python': platform.python_version(), 'platform': platform.platform(),
            'rmw_implementation': rclpy.get_rmw_implementation_identifier(),
            'ros_automatic_discovery_range': os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE'),
            'loadavg_before': load_average()}


def targets(result: Dict[str, Any]) -> List[Dict[str, Any]]:
    """Return every target with its value and whether it is met (None: not measured)."""
    out = []
    multi = result['lockstep'].get('multi_process', {})
    value = multi.get('ticks_per_s')
    out.append({'name': 'lockstep six processes + recorder, ticks/s',
                'target': f'>= {LOCKSTEP_TARGET_TICKS_PER_S:g}', 'value': value,
                'met': None if value is None else value >= LOCKSTEP_TARGET_TICKS_PER_S})
    ratio = multi.get('ratio_to_pingpong')
    out.append({'name': 'lockstep six processes + recorder, ticks/s over the same-run '
                        'ping-pong round trips/s', 'target': f'>= {LOCKSTEP_TARGET_RATIO:g}',
                'value': ratio, 'met': None if ratio is None else ratio >= LOCKSTEP_TARGET_RATIO})
    for name in ('multi_process', 'single_process'):
        complete = result['lockstep'].get(name, {}).get('bag_complete')
        out.append({'name': f'lockstep {name} bag holds every message', 'target': 'true',
                    'value': complete, 'met': complete})
    for key, entry in result['realtime'].items():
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


def human_table(result: Dict[str, Any]) -> str:
    """Return a short table of the main numbers."""
    lines = ['', 'graph benchmark'
             f' (nproc {result["machine"]["nproc"]}, load {result["machine"]["loadavg_before"]}'
             f' -> {result["machine"].get("loadavg_after")})']
    for key in ('pingpong', 'pingpong_events_executor', 'pingpong_end'):
        pp = result.get(key, {})
        lines.append(f'  {key:<24} {pp.get("round_trips_per_s")} round trips/s '
                     f'(rtt {pp.get("rtt_us")} us)')
    for name, entry in result['lockstep'].items():
        if not isinstance(entry, dict) or 'ticks_per_s' not in entry:
            if isinstance(entry, dict) and 'error' in entry:
                lines.append(f'  lockstep {name:<24} ERROR {entry["error"][:60]}')
            continue
        lines.append(f'  lockstep {name:<34} {entry["ticks_per_s"]:>8} ticks/s  '
                     f'(x{entry.get("ratio_to_pingpong")} of ping-pong)  cpu '
                     f'{entry.get("cpu_total_percent_of_core")}% = '
                     f'{entry.get("cpu_ms_per_tick_total")} ms/tick (ceiling '
                     f'{entry.get("cpu_bound_ceiling_ticks_per_s")})  hop p50 '
                     f'{entry.get("hop_delay_us", {}).get("p50")} us  complete '
                     f'{entry.get("bag_complete")}')
    for key, entry in result['realtime'].items():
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
    for t in result['targets']:
        verdict = 'not measured' if t['met'] is None else ('MET' if t['met'] else 'MISSED')
        lines.append(f'  target {t["name"]}: {t["target"]} -> {t["value"]} {verdict}')
    return '\n'.join(lines) + '\n'


def notes(result: Dict[str, Any]) -> List[str]:
    """Return interpretation notes computed from the numbers."""
    out = ['The machine may be shared with other work: compare loadavg_before/after and '
           'runqueue_wait_percent (time runnable threads waited for a core, summed over a '
           "process's threads) of each entry before comparing numbers across runs.",
           'One lockstep tick needs one message hop, so about twice the ping-pong '
           'round-trip rate is the latency ceiling of a message-driven lockstep graph here '
           '(ratio_to_pingpong 2.0); cpu_bound_ceiling_ticks_per_s is the CPU ceiling.']
    for name, entry in result['lockstep'].items():
        if 'cpu_ms_per_tick' not in entry:
            continue
        per = entry['cpu_ms_per_tick']
        legs = sum(v for k, v in per.items() if k.startswith('leg_'))
        parts = [f'legs {legs:.2f}'] if legs else []
        parts += [f'{k} {v:.2f}' for k, v in per.items() if not k.startswith('leg_')]
        out.append(
            f'lockstep {name}: {entry["ticks_per_s"]} ticks/s, '
            f'{entry["cpu_ms_per_tick_total"]} ms CPU per tick ({", ".join(parts)}; '
            'bench_process is the monitor, plus the six nodes in single_process) at '
            f'{entry["cpu_total_percent_of_core"]}% of one core of '
            f'{result["machine"]["cpus_usable"] * 100}%: CPU ceiling '
            f'{entry["cpu_bound_ceiling_ticks_per_s"]} ticks/s.')
    target_ms = result['machine']['cpus_usable'] * 1e3 / LOCKSTEP_TARGET_TICKS_PER_S
    out.append(f'{LOCKSTEP_TARGET_TICKS_PER_S:g} ticks/s on {result["machine"]["cpus_usable"]}'
               f' cores needs at most {target_ms:g} ms of CPU per tick for all processes '
               'together (and a hop delay below 1 ms).')
    micro = result.get('micro', {})
    if 'local_hop_us' in micro and 'leg_tick_python_us' in micro:
        out.append(f'micro: one publish-to-callback hop in one process ~{micro["local_hop_us"]} '
                   f'us (SingleThreadedExecutor), the Python work of one leg tick '
                   f'~{micro["leg_tick_python_us"]} us, LegState (de)serialization '
                   f'{micro["serialize_legstate_us"]}/{micro["deserialize_legstate_us"]} us; '
                   'per tick the graph delivers 26 messages (14 between legs, 12 to the '
                   'recorder; the monitor takes its progress from the recorder) and publishes '
                   '12.')
    if 'progress_label_us' in micro:
        out.append(f'micro: run_graph recomputes the live gait label after every spin_once '
                   f'(~{micro["progress_label_us"]} us each), i.e. up to once per message '
                   'the monitor receives (12 per tick), on the thread that runs the six legs '
                   'in single_process.')
    for key, entry in result['realtime'].items():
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


def lockstep_plan(args: argparse.Namespace) -> List[Any]:
    """Return ``(name, single_process, record, repeats, executor, transport)`` of each run.

    The three main runs with the default (or ``--executor``, ``--transport``) leg executor
    and transport, and, when none was forced, both graphs once with each other executor and
    the six processes once with each other transport.
    """
    from leg_controller.nodes.leg_node import EXECUTORS
    from leg_controller.nodes.transport import TRANSPORTS

    ex, tr = args.executor, args.transport
    plan: List[Any] = [('multi_process', False, True, args.repeats, ex, tr),
                       ('single_process', True, True, args.repeats, ex, tr),
                       ('multi_process_no_recorder', False, False, 1, ex, tr)]
    default = RunOptions().executor
    if ex is None:
        for other in EXECUTORS:
            if other != default:
                plan += [(f'multi_process_{other}_executor', False, True, 1, other, tr),
                         (f'single_process_{other}_executor', True, True, 1, other, tr)]
    if tr is None:
        used = RunOptions().transport
        plan += [(f'multi_process_{other}_transport', False, True, 1, ex, other)
                 for other in TRANSPORTS if other != used]
    return plan


def summarize_lockstep(runs: List[Dict[str, Any]]) -> Dict[str, Any]:
    """Return the median run of ``runs`` with every repeat's rate."""
    ok = [r for r in runs if 'error' not in r]
    if not ok:
        return runs[0]
    summary = dict(sorted(ok, key=lambda r: r['ticks_per_s'])[len(ok) // 2])
    summary['ticks_per_s_repeats'] = [r['ticks_per_s'] for r in ok]
    summary['ticks_per_s'] = rounded(median([r['ticks_per_s'] for r in ok]))
    return summary


def run(args: argparse.Namespace) -> Dict[str, Any]:
    """Run every measurement; return the JSON document."""
    base = args.domain_base if args.domain_base is not None else 101 + (os.getpid() % 12) * 10
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    result: Dict[str, Any] = {'benchmark': 'graph', 'quick': bool(args.quick),
                              'machine': machine_info(), 'settings': {
                                  'lockstep_ticks': args.ticks, 'lockstep_repeats':
                                  args.repeats, 'realtime_window_s': args.window_s,
                                  'realtime_warmup_s': WARMUP_S,
                                  'pingpong_round_trips': args.round_trips},
                              'lockstep': {}, 'realtime': {}}
    failed = []

    def guarded(name: str, fn: Callable[[], Dict[str, Any]]) -> Dict[str, Any]:
        log(f'{name} ... (load {load_average()})')
        t0 = time.monotonic()
        try:
            value = fn()
        except Exception as exc:  # noqa: B902 - one failed measurement must not hide others
            traceback.print_exc(file=sys.stderr)
            failed.append(name)
            return {'error': f'{type(exc).__name__}: {exc}'}
        log(f'{name} done in {time.monotonic() - t0:.1f} s')
        return value

    with contextlib.ExitStack() as stack:
        if args.keep is not None:
            work = Path(args.keep)
            work.mkdir(parents=True, exist_ok=False)
        else:
            work = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix='bench_graph_')))
        only = set(args.only.split(',')) if args.only else {
            'pingpong', 'lockstep', 'realtime', 'micro'}

        def fresh(name: str) -> Path:
            path = work / name
            path.mkdir()
            return path

        result['pingpong'] = guarded('pingpong', lambda: measure_pingpong(
            base, args.round_trips, 3, fresh('pingpong'))) if 'pingpong' in only else {}
        if 'pingpong' in only:
            result['pingpong_events_executor'] = guarded(
                'pingpong (EventsExecutor)', lambda: measure_pingpong(
                    base + 1, args.round_trips, 3, fresh('pingpong_events'), events=True))
        domain = base + 2
        for name, single, record, repeats, executor, transport in (
                lockstep_plan(args) if 'lockstep' in only else ()):
            runs = []
            for i in range(repeats):
                runs.append(guarded(f'lockstep {name} #{i + 1}', lambda d=domain, i=i: (
                    measure_lockstep(args.ticks, d, fresh(f'{name}_{i}'),
                                     single_process=single, record=record,
                                     executor=executor, transport=transport))))
                domain += 1
            result['lockstep'][name] = summarize_lockstep(runs)
        for rate in args.rates if 'realtime' in only else ():
            key = f'{rate:g}_hz'
            result['realtime'][key] = guarded(f'realtime {key}', lambda r=rate, d=domain: (
                measure_realtime(r, args.window_s, d, fresh(f'realtime_{r:g}'), args.executor,
                                 args.transport)))
            domain += 1
        if 'micro' in only:
            result['micro'] = guarded('micro', lambda: measure_micro(domain, args.micro_n))
        if 'pingpong' in only:
            result['pingpong_end'] = guarded('pingpong at the end', lambda: measure_pingpong(
                domain + 1, args.round_trips, 3, fresh('pingpong_end')))
    reference = median([result.get(k, {}).get('round_trips_per_s')
                        for k in ('pingpong', 'pingpong_end')])
    result['pingpong_reference_round_trips_per_s'] = rounded(reference)
    for entry in result['lockstep'].values():
        if 'ticks_per_s' in entry:
            entry['ratio_to_pingpong'] = rounded(entry['ticks_per_s'] / reference, 3) \
                if reference else None
    result['machine']['loadavg_after'] = load_average()
    result['targets'] = targets(result)
    result['notes'] = notes(result)
    result['failed'] = failed
    return result


def main(argv: Optional[List[str]] = None) -> int:
    """Parse the options, run, print JSON on stdout and a table on stderr."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--quick', action='store_true',
                        help='short runs (smoke test): 200 ticks, 2 s windows, one repeat')
    parser.add_argument('--ticks', type=int, default=None, help='lockstep ticks (2000)')
    parser.add_argument('--repeats', type=int, default=None,
                        help='repeats of each recorded lockstep run, median reported (2)')
    parser.add_argument('--window-s', type=float, default=None,
                        help='realtime measuring window per rate (10 s)')
    parser.add_argument('--round-trips', type=int, default=None,
                        help='ping-pong round trips per repeat (2000)')
    parser.add_argument('--domain-base', type=int, default=None,
                        help='first ROS_DOMAIN_ID (the bench uses about 10 from there)')
    parser.add_argument('--executor', default=None,
                        help="the legs' executor (RunOptions.executor; default: run_graph's)")
    parser.add_argument('--transport', default=None, choices=('udp', 'rmw'),
                        help="the legs' transport (RunOptions.transport; default: run_graph's)")
    parser.add_argument('--rates', default=None,
                        help='comma-separated realtime rates in Hz (default 200,1000)')
    parser.add_argument('--only', default=None,
                        help='comma-separated subset of pingpong,lockstep,realtime,micro')
    parser.add_argument('--keep', type=Path, default=None,
                        help='keep bags and logs in this new directory (default: a temporary '
                             'directory, removed)')
    args = parser.parse_args(argv)
    quick = args.quick
    args.ticks = args.ticks or (200 if quick else 2000)
    args.repeats = args.repeats or (1 if quick else 2)
    args.window_s = args.window_s or (2.0 if quick else 10.0)
    args.round_trips = args.round_trips or (300 if quick else 2000)
    args.micro_n = 500 if quick else 3000
    try:
        args.rates = tuple(float(r) for r in args.rates.split(',')) if args.rates \
            else REALTIME_RATES_HZ
    except ValueError:
        parser.error(f'--rates {args.rates!r} is not a comma-separated list of numbers')
    if not all(r > 0 for r in args.rates):
        parser.error('--rates must all be > 0')
    for name in ('ticks', 'repeats', 'round_trips'):
        if getattr(args, name) < 1:
            parser.error(f'--{name.replace("_", "-")} must be >= 1')
    if args.window_s <= 0:
        parser.error('--window-s must be > 0')
    with stdout_to_stderr() as real_stdout:
        result = run(args)
        sys.stderr.write(human_table(result))
        real_stdout.write(json.dumps(result, indent=2) + '\n')
        real_stdout.flush()
    return 1 if result['failed'] else 0


if __name__ == '__main__':
    sys.exit(main())
