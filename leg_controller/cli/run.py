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

"""``hexapod run``: start the six legs and the recorder, walk, stop, summarise."""

import argparse
import os
from pathlib import Path
import sys
from typing import Any, List

from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM, ParameterError

# The exit codes of ``hexapod run`` (shown by --help; the README lists them too).
EXIT_STATUS = """\
exit status:
  0    the run reached its end and no process died
  1    the run reached its end, but a leg or the recorder died on the way (survived:
       restarted, or walked on without it; the deaths and restarts are listed)
  2    the graph could not start or failed (bad option, a node did not come up, a
       lockstep stall); the message says why
  3    lockstep: a leg died, so the graph could not advance; stopped there, bag kept
  4    lockstep: the bag lacks messages the legs published (the recorder did not store
       them all before it was stopped); the message names the topics and the counts
  130  interrupted (Ctrl-C); the bag holds what was published until then
"""


def _floats6(text: str) -> List[float]:
    try:
        values = [float(v) for v in text.split(',')]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f'{text!r}: expected 6 comma-separated numbers (mm), order L1,L2,L3,R1,R2,R3'
        ) from None
    if len(values) != 6:
        raise argparse.ArgumentTypeError(
            f'{text!r}: expected 6 values (L1,L2,L3,R1,R2,R3), got {len(values)}')
    return values


def _phases6(text: str) -> List[int]:
    parts = text.split(',')
    if len(parts) != 6 or any(p.strip() not in ('0', '1') for p in parts):
        raise argparse.ArgumentTypeError(
            f'{text!r}: expected 6 comma-separated phases, 0 stance or 1 swing')
    return [int(p) for p in parts]


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        v = 0
    if v < 1:
        raise argparse.ArgumentTypeError(f'{text!r}: expected a positive whole number')
    return v


def _positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        v = float('nan')
    if not v > 0.0 or v == float('inf'):
        raise argparse.ArgumentTypeError(f'{text!r}: expected a positive number')
    return v


def _non_negative_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        v = float('nan')
    if not v >= 0.0 or v == float('inf'):
        raise argparse.ArgumentTypeError(f'{text!r}: expected a number of seconds >= 0')
    return v


def _namespace(text: str) -> str:
    from leg_controller.topics import normalise_namespace
    try:
        return normalise_namespace(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def register(subparsers: Any) -> None:
    """Add ``hexapod run``."""
    p = subparsers.add_parser(
        'run', help='run the six leg nodes and the recorder, then summarise the gait',
        formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EXIT_STATUS,
        description='Start six leg_node processes (or six nodes in one process) and the '
                    'recorder, walk, stop cleanly and print where the bag is and a summary. '
                    'A leg or recorder process that dies while walking is reported at once. '
                    'A dead leg is restarted with --respawn (realtime), or the others walk '
                    'on without it; in lockstep the run stops there (the bag is kept). A '
                    'dead recorder is restarted into the next bag of the run, OUT_1, OUT_2, '
                    '... next to OUT, and its killed bag is recovered (as hexapod recover '
                    'does) before the run ends, so every bag opens in rosbags.')
    p.add_argument('--params', type=Path, help='ROS 2 params file (default: the model '
                   'defaults, as in config/stick_insect.yaml)')
    p.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep')
    g = p.add_mutually_exclusive_group()
    g.add_argument('--ticks', type=_positive_int, help='number of model ticks')
    g.add_argument('--duration', type=_positive_float, metavar='S',
                   help='walking time in s (lockstep: simulated, realtime: wall clock)')
    p.add_argument('--rate-hz', type=_positive_float, default=200.0,
                   help='realtime tick rate (default 200)')
    p.add_argument('--initial', type=_floats6, metavar='x1,..,x6',
                   default=list(DEFAULT_INITIAL_POSITIONS_MM),
                   help='initial positions in mm, L1,L2,L3,R1,R2,R3')
    p.add_argument('--initial-phase', type=_phases6, metavar='p1,..,p6',
                   default=[0] * 6, help='initial phases, 0 stance / 1 swing')
    p.add_argument('--out', type=Path, help='bag directory (default bags/run_<date>_<time>)')
    p.add_argument('--domain-id', type=int, help='ROS_DOMAIN_ID for the whole graph')
    p.add_argument('--namespace', type=_namespace, default='', metavar='NAME',
                   help='run the whole graph (legs, recorder, monitor) under /NAME: its '
                        'topics are /NAME/legs/<ID>/state ..., so graphs with different '
                        'namespaces share a domain without hearing each other')
    p.add_argument('--single-process', action='store_true',
                   help='six nodes on one executor in this process instead of six processes')
    p.add_argument('--no-record', action='store_true', help='do not start the recorder')
    p.add_argument('--executor', choices=('auto', 'events', 'single'), default='auto',
                   help='rclpy executor of the legs (default auto: the C++ EventsExecutor '
                        'in lockstep, the SingleThreadedExecutor in realtime)')
    p.add_argument('--no-summary', action='store_true', help='skip the gait summary')
    p.add_argument('--respawn', action='store_true',
                   help='realtime: restart a leg process that dies (as ROS launch respawn)')
    p.add_argument('--respawn-delay', type=_non_negative_float, default=1.0, metavar='S',
                   help='wait S seconds before restarting a dead leg or recorder (default 1)')
    p.set_defaults(func=run)


def exit_status(result: Any) -> int:
    """Return the exit status of a finished run (:data:`EXIT_STATUS`) from its RunResult."""
    if result.interrupted:
        return 130
    if result.stopped_early:
        return 3
    if result.shortfall:
        return 4
    return 1 if any(e.kind == 'died' for e in result.events) else 0


def run(args: argparse.Namespace) -> int:
    """Run the graph; print the bag location and the summary."""
    from leg_controller.bringup import RunError, run_graph, RunOptions, shortfall_message

    if args.ticks is None and args.duration is None:
        args.duration = 20.0
    opts = RunOptions(params_file=args.params, mode=args.mode, ticks=args.ticks,
                      duration_s=args.duration, rate_hz=args.rate_hz,
                      initial_positions_mm=args.initial, initial_phases=args.initial_phase,
                      out_dir=args.out, domain_id=args.domain_id,
                      single_process=args.single_process, record=not args.no_record,
                      executor=args.executor, namespace=args.namespace,
                      respawn=args.respawn, respawn_delay_s=args.respawn_delay)
    # This process's own participant (the monitor) discovers as its children do.
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    try:
        result = run_graph(opts)
    except (RunError, ParameterError) as exc:
        print(f'hexapod run: {exc}', file=sys.stderr)
        return 2
    print(f'ticks reached: {", ".join(f"{k} {v}" for k, v in sorted(result.ticks.items()))}')
    deaths = [e for e in result.events if e.kind == 'died']
    if result.events:
        print(f'deaths and restarts ({len(deaths)} died, '
              f'{len(result.events) - len(deaths)} restarted):')
        for event in result.events:
            print(f'  {event.describe()}')
    if result.stopped_early:
        print(f'stopped early: {result.stopped_early}')
    if result.shortfall:
        print(f'hexapod run: {shortfall_message(result.bag_dir, result.shortfall)}',
              file=sys.stderr)
    status = exit_status(result)
    if result.bag_dir is None:
        return status
    print(f'bag: {result.bag_dir}' if len(result.bags) < 2 else
          f'bags: {", ".join(str(b) for b in result.bags)} (the recorder was restarted)')
    if result.recorder_counts:
        total = sum(result.recorder_counts.values())
        print(f'recorded {total} messages on {len(result.recorder_counts)} topics'
              + (' (last bag)' if len(result.bags) > 1 else ''))
    if not args.no_summary:
        for bag in result.bags:
            _print_summary(bag, args.params, result.after_s if bag == result.bags[0] else 0.0)
    return status


def _print_summary(bag: Path, params_file: Any, after_s: float) -> None:
    """Print the gait summary of ``bag`` (or why there is none)."""
    try:
        from leg_controller.analysis.summary import format_summary, load_bag
        from leg_controller.model.metrics import compute_gait_metrics
        from leg_controller.model.params import Params
        traj, _ = load_bag(bag)
        params = Params.from_yaml(params_file) if params_file else Params()
        gm = compute_gait_metrics(traj, geometry=params, after_s=after_s)
        print(format_summary(gm, str(bag)))
    except Exception as exc:  # noqa: BLE001 - the run itself succeeded; say why not
        print(f'hexapod run: no summary of {bag}: {exc}', file=sys.stderr)
