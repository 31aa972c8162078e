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

"""Deprecated: the four graph benchmarks in one run, as ``bench_graph.py`` was until 0.2.0.

``bench_graph.py`` is split into one script per measurement: ``bench_pingpong.py`` (the
rclpy ping-pong reference), ``bench_lockstep.py`` (lockstep graphs, with the ping-pong of
the same run before and after), ``bench_realtime.py`` (realtime legs against a bare timer
node) and ``bench_micro.py`` (micro costs); what they share is in ``graphbench.py``. This
wrapper keeps the old flags (``--only pingpong,lockstep,realtime,micro``, ``--rates``, ...)
and the old JSON document (``"benchmark": "graph"``) for one release: it runs the selected
measurements in one process, in the old order (ping-pong, ping-pong on the EventsExecutor,
lockstep, realtime, micro, ping-pong at the end). ``make bench`` does not run it (it runs
the four scripts). It will be removed in the release after 0.2.0.
"""

import argparse
from pathlib import Path
import sys
from typing import Any, Dict, List, Optional

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_lockstep  # noqa: E402,I100 - the bench directory is not a package
import bench_micro  # noqa: E402
import bench_pingpong  # noqa: E402
import bench_realtime  # noqa: E402
from graphbench import (  # noqa: E402
    add_common_arguments, add_leg_arguments, finish, human_table, new_result, open_session,
    report, require_positive, SHARED_MACHINE_NOTE)

PARTS = ('pingpong', 'lockstep', 'realtime', 'micro')
DEPRECATION = ('bench_graph.py is deprecated and will be removed after 0.2.0: it is split '
               'into bench/bench_pingpong.py, bench/bench_lockstep.py, '
               'bench/bench_realtime.py and bench/bench_micro.py (see bench/README.md); '
               'running the selected parts in one process as before.')


def run(args: argparse.Namespace) -> Dict[str, Any]:
    """Run the selected measurements in the old order; return the old JSON document."""
    only = set(args.only.split(',')) if args.only else set(PARTS)
    with open_session(args) as bench:
        result = new_result('graph', args, {
            'lockstep_ticks': args.ticks, 'lockstep_repeats': args.repeats,
            'realtime_window_s': args.window_s, 'realtime_warmup_s': bench_realtime.WARMUP_S,
            'pingpong_round_trips': args.round_trips})
        result.update({'lockstep': {}, 'realtime': {}})
        if 'pingpong' in only:
            bench_pingpong.measure_start(bench, args, result)
            bench_pingpong.measure_events(bench, args, result)
        else:
            result['pingpong'] = {}
        if 'lockstep' in only:
            bench_lockstep.measure(bench, args, result)
        if 'realtime' in only:
            bench_realtime.measure(bench, args, result)
        if 'micro' in only:
            bench_micro.measure(bench, args, result)
        if 'pingpong' in only:
            bench_pingpong.measure_end(bench, args, result)
        bench_lockstep.add_ratios(result, bench_pingpong.reference(result))
        return finish(result, bench,
                      bench_lockstep.targets(result) + bench_realtime.targets(result),
                      [SHARED_MACHINE_NOTE, bench_pingpong.HOP_NOTE]
                      + bench_lockstep.notes(result) + bench_micro.notes(result)
                      + bench_realtime.notes(result))


def table(result: Dict[str, Any]) -> str:
    """Return the old table: ping-pong, lockstep and realtime lines, the targets."""
    lines = (bench_pingpong.table_lines(result) + bench_lockstep.table_lines(result)
             + bench_realtime.table_lines(result))
    return human_table('graph benchmark', result, lines)


def main(argv: Optional[List[str]] = None) -> int:
    """Parse the old options, run, print JSON on stdout and a table on stderr."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_common_arguments(parser, 'short runs (smoke test): 200 ticks, 2 s windows, one repeat')
    bench_lockstep.add_arguments(parser)
    bench_realtime.add_arguments(parser)
    bench_pingpong.add_arguments(parser)
    add_leg_arguments(parser)
    parser.add_argument('--only', default=None,
                        help='comma-separated subset of ' + ','.join(PARTS))
    args = parser.parse_args(argv)
    unknown = set(args.only.split(',')) - set(PARTS) if args.only else set()
    if unknown:
        parser.error(f'--only: unknown {",".join(sorted(unknown))} (of {",".join(PARTS)})')
    sys.stderr.write(f'[bench_graph] {DEPRECATION}\n')
    bench_lockstep.apply_defaults(args)
    bench_realtime.apply_defaults(parser, args)
    bench_pingpong.apply_defaults(args)
    bench_micro.apply_defaults(args)
    require_positive(parser, args, ['ticks', 'repeats', 'round_trips'])
    return report(lambda: run(args), table)


if __name__ == '__main__':
    sys.exit(main())
