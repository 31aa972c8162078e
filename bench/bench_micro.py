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

"""What one message and one leg tick cost in Python, and one hop inside one process.

Microseconds of ``LegState`` serialization and deserialization (rclpy), the leg node's
conversions and model step of one tick of L2 (three neighbours; no ROS calls), the live
gait label ``run_graph`` recomputes after every ``spin_once``, one publish, and one
publish-to-callback hop inside one process (one node, DDS loopback and the executor). Best
of three timed loops each. (Measurement 4 of the former ``bench_graph.py``.)

Usage: ``python bench/bench_micro.py [--quick] [--domain-base D]``. JSON on stdout, a
table and progress on stderr; exit code 1 when the measurement failed.
"""

import argparse
from pathlib import Path
import sys
import time
from typing import Any, Callable, Dict, List, Optional

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from graphbench import (  # noqa: E402,I100 - the bench directory is not a package
    add_common_arguments, finish, human_table, new_result, open_session, report, Session,
    SHARED_MACHINE_NOTE)

from leg_controller.app.bringup import Graph, spin_until  # noqa: E402,I100,I202
from leg_controller.model.topology import LEGS  # noqa: E402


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


def apply_defaults(args: argparse.Namespace) -> None:
    """Fill in ``micro_n`` (calls per timed loop) from ``--quick``."""
    args.micro_n = 500 if args.quick else 3000


def measure(run: Session, args: argparse.Namespace, result: Dict[str, Any]) -> None:
    """Measure into ``result['micro']``."""
    result['micro'] = run.guarded('micro', lambda: measure_micro(run.domain(), args.micro_n))


def notes(result: Dict[str, Any]) -> List[str]:
    """Return the notes of the micro costs."""
    out = []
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
    return out


def table_lines(result: Dict[str, Any]) -> List[str]:
    """Return one table line per micro cost (microseconds)."""
    micro = result.get('micro', {})
    if 'error' in micro:
        return [f'  micro ERROR {micro["error"][:60]}']
    return [f'  {key:<28} {value} us' for key, value in micro.items() if key.endswith('_us')]


def run(args: argparse.Namespace) -> Dict[str, Any]:
    """Measure the micro costs; return the JSON document."""
    with open_session(args) as bench:
        result = new_result('micro', args, {'micro_calls_per_loop': args.micro_n})
        measure(bench, args, result)
        return finish(result, bench, [], [SHARED_MACHINE_NOTE] + notes(result))


def main(argv: Optional[List[str]] = None) -> int:
    """Parse the options, run, print JSON on stdout and a table on stderr."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_common_arguments(parser, 'short loops (smoke test): 500 calls instead of 3000')
    args = parser.parse_args(argv)
    apply_defaults(args)
    return report(lambda: run(args), lambda result: human_table(
        'micro benchmark', result, table_lines(result)))


if __name__ == '__main__':
    sys.exit(main())
