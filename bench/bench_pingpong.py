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

"""The graph benchmarks' physical reference: a bare rclpy ping-pong between two processes.

Round trips per second between this process and ``bench/pingpong_peer.py``
(``std_msgs/UInt64``, reliable), three repeats each, median reported: with the
SingleThreadedExecutor at the start (``pingpong``), with rclpy's EventsExecutor on both ends
(``pingpong_events_executor``) and with the SingleThreadedExecutor again at the end
(``pingpong_end``: the load may have changed). One lockstep tick needs one message hop (a
leg computes tick k when its neighbours' tick k-1 has arrived), so the lockstep rate can at
best be about twice the round-trip rate; ``bench_lockstep.py`` runs this reference before
and after its own runs. (Measurement 1 of the former ``bench_graph.py``.)

Usage: ``python bench/bench_pingpong.py [--quick] [--round-trips N] [--domain-base D]``.
JSON on stdout, a table and progress on stderr; exit code 1 when a measurement failed.
"""

import argparse
import os
from pathlib import Path
import sys
import time
from typing import Any, Dict, List, Optional

sys.path.insert(0, str(Path(__file__).resolve().parent))

from graph_probe import median, process_cpu_s, rounded  # noqa: E402,I100 - not a package
from graphbench import (  # noqa: E402
    add_common_arguments, BENCH_DIR, CONNECT_TIMEOUT_S, finish, human_table, new_result,
    open_session, report, require_positive, Session, SHARED_MACHINE_NOTE)

from leg_controller.app.bringup import Graph, spin_until  # noqa: E402,I100,I202

HOP_NOTE = ('One lockstep tick needs one message hop, so about twice the ping-pong '
            'round-trip rate is the latency ceiling of a message-driven lockstep graph here '
            '(ratio_to_pingpong 2.0); cpu_bound_ceiling_ticks_per_s is the CPU ceiling.')
REPEATS = 3
"""Repeats of each ping-pong measurement (the median is reported)."""
TABLE_KEYS = ('pingpong', 'pingpong_events_executor', 'pingpong_end')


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


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--round-trips``."""
    parser.add_argument('--round-trips', type=int, default=None,
                        help='ping-pong round trips per repeat (2000; --quick 300)')


def apply_defaults(args: argparse.Namespace) -> None:
    """Fill in ``round_trips`` from ``--quick``."""
    args.round_trips = args.round_trips or (300 if args.quick else 2000)


def measure_start(run: Session, args: argparse.Namespace, result: Dict[str, Any]) -> None:
    """Measure ``pingpong`` (the reference before the other measurements)."""
    result['pingpong'] = run.guarded('pingpong', lambda: measure_pingpong(
        run.domain(), args.round_trips, REPEATS, run.fresh('pingpong')))


def measure_events(run: Session, args: argparse.Namespace, result: Dict[str, Any]) -> None:
    """Measure ``pingpong_events_executor`` (both ends on rclpy's EventsExecutor)."""
    result['pingpong_events_executor'] = run.guarded(
        'pingpong (EventsExecutor)', lambda: measure_pingpong(
            run.domain(), args.round_trips, REPEATS, run.fresh('pingpong_events'), events=True))


def measure_end(run: Session, args: argparse.Namespace, result: Dict[str, Any]) -> None:
    """Measure ``pingpong_end`` (the reference after the other measurements)."""
    result['pingpong_end'] = run.guarded('pingpong at the end', lambda: measure_pingpong(
        run.domain(), args.round_trips, REPEATS, run.fresh('pingpong_end')))


def reference(result: Dict[str, Any]) -> Optional[float]:
    """Set and return ``pingpong_reference_round_trips_per_s``: start and end, median."""
    value = rounded(median([result.get(k, {}).get('round_trips_per_s')
                            for k in ('pingpong', 'pingpong_end')]))
    result['pingpong_reference_round_trips_per_s'] = value
    return value


def table_lines(result: Dict[str, Any]) -> List[str]:
    """Return the table lines of the ping-pong entries."""
    lines = []
    for key in TABLE_KEYS:
        if key in result:
            pp = result[key]
            lines.append(f'  {key:<24} {pp.get("round_trips_per_s")} round trips/s '
                         f'(rtt {pp.get("rtt_us")} us)')
    return lines


def run(args: argparse.Namespace) -> Dict[str, Any]:
    """Measure start, EventsExecutor and end; return the JSON document."""
    with open_session(args) as bench:
        result = new_result('pingpong', args, {'pingpong_round_trips': args.round_trips,
                                               'pingpong_repeats': REPEATS})
        measure_start(bench, args, result)
        measure_events(bench, args, result)
        measure_end(bench, args, result)
        reference(result)
        return finish(result, bench, [], [SHARED_MACHINE_NOTE, HOP_NOTE])


def main(argv: Optional[List[str]] = None) -> int:
    """Parse the options, run, print JSON on stdout and a table on stderr."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_common_arguments(parser, 'short runs (smoke test): 300 round trips per repeat')
    add_arguments(parser)
    args = parser.parse_args(argv)
    apply_defaults(args)
    require_positive(parser, args, ['round_trips'])
    return report(lambda: run(args),
                  lambda result: human_table('ping-pong benchmark', result, table_lines(result)))


if __name__ == '__main__':
    sys.exit(main())
