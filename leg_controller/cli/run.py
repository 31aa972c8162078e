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

from leg_controller.app.options import CHECK_WAIT_S, DEFAULT_RESPAWN_MAX_RETRIES
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM, ParameterError, Params
from leg_controller.model.topology import LEGS
from leg_controller.runtime.modes import DEFAULT_MODE, DEFAULT_RATE_HZ, MODES
from leg_controller.runtime.multihost import discovery_environment
from leg_controller.tables import params_from_file

# The exit codes of ``hexapod run`` (shown by --help; the README lists them too).
EXIT_STATUS = """\
exit status:
  0    the run reached its end and no process died
  1    the run reached its end, but a leg or the recorder died on the way (survived:
       restarted, or walked on without it; the deaths and restarts are listed)
  2    the graph could not start or failed (bad option, a node did not come up, a
       lockstep stall); the message says why
  3    lockstep: a leg died, so the graph could not advance; stopped there, bag kept
       (a leg that got a neighbour's tick twice stops itself with exit code 3: a second
       graph publishes on its topics)
  4    refused to start: another graph runs on this ROS domain and namespace (its nodes
       are named); nothing was started. Choose another --domain-id or --namespace
  5    a lockstep bag holds a tick of a leg more than once: another graph on the same
       domain and namespace published on these topics (the run is not one robot's)
  6    lockstep: the bag lacks messages the legs published (the recorder did not store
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


def _retries(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = -2
    if n < -1:
        raise argparse.ArgumentTypeError(f'{text!r}: expected a whole number >= 0 (-1: forever)')
    return n


def _namespace(text: str) -> str:
    from leg_controller.topics import normalise_namespace
    try:
        return normalise_namespace(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _legs(text: str) -> Any:
    from leg_controller.runtime.multihost import parse_legs
    try:
        return parse_legs(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _discovery(text: str) -> Any:
    from leg_controller.runtime.multihost import parse_discovery
    try:
        return parse_discovery(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


MULTIHOST = """\
several computers (one graph, same ROS_DOMAIN_ID; see the README):
  host A: hexapod run --legs L1,L2,L3 --discovery subnet --ticks 4000 --out bags/walk
  host B: hexapod run --legs R1,R2,R3 --discovery subnet --ticks 4000 --remote-recorder
  or a host that only records: hexapod run --only-recorder --discovery subnet --ticks 4000
"""


def register(subparsers: Any) -> None:
    """Add ``hexapod run``."""
    p = subparsers.add_parser(
        'run', help='run the six leg nodes and the recorder, then summarise the gait',
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=MULTIHOST + '\n' + EXIT_STATUS,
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
    p.add_argument('--mode', choices=MODES, default=DEFAULT_MODE)
    g = p.add_mutually_exclusive_group()
    g.add_argument('--ticks', type=_positive_int, help='number of model ticks')
    g.add_argument('--duration', type=_positive_float, metavar='S',
                   help='walking time in s (lockstep: simulated, realtime: wall clock)')
    p.add_argument('--rate-hz', type=_positive_float, default=DEFAULT_RATE_HZ,
                   help=f'realtime tick rate (default {DEFAULT_RATE_HZ:g})')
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
    p.add_argument('--no-recorder', '--no-record', dest='no_record', action='store_true',
                   help='start no recorder on this host (--no-record is the same)')
    hosts = p.add_argument_group('several computers')
    hosts.add_argument('--legs', type=_legs, metavar='L1,L2,...',
                       help='start only these legs here (names from L1 L2 L3 R1 R2 R3; '
                            'default all six); the others run on other hosts')
    hosts.add_argument('--only-recorder', action='store_true',
                       help='start no legs here, only the recorder of a graph whose legs run '
                            'on other hosts; it records until all six legs reached --ticks '
                            '(lockstep), or for --duration after it heard all six and until '
                            'they fall silent (realtime)')
    hosts.add_argument('--remote-recorder', action='store_true',
                       help='another host records this graph (--only-recorder, or with its '
                            'legs): no recorder here, and lockstep legs here wait for that '
                            'recorder to subscribe before tick 0')
    hosts.add_argument('--discovery', type=_discovery, metavar='localhost|subnet|peers=H;H',
                       help='how the nodes find each other: localhost (this computer only; '
                            'the default unless ROS_AUTOMATIC_DISCOVERY_RANGE is set), subnet '
                            '(multicast on the local network), peers=HOST;HOST (this computer '
                            'and these hosts by unicast); sets ROS_AUTOMATIC_DISCOVERY_RANGE '
                            'and ROS_STATIC_PEERS')
    p.add_argument('--executor', choices=('auto', 'events', 'single'), default='auto',
                   help='rclpy executor of the legs (default auto: the C++ EventsExecutor)')
    p.add_argument('--transport', choices=('udp', 'rmw'), default='udp',
                   help='transport of the leg processes: udp (default: UDPv4 only, also on '
                        'one host, so that a killed leg cannot stall its neighbours), rmw '
                        '(the choice of rmw: shared memory on one host; about 5 %% faster '
                        'in lockstep, but see README "Known limits")')
    p.add_argument('--no-summary', action='store_true', help='skip the gait summary')
    p.add_argument('--respawn', action='store_true',
                   help='realtime: restart a leg process that dies (as ROS launch respawn)')
    p.add_argument('--respawn-delay', type=_non_negative_float, default=1.0, metavar='S',
                   help='wait S seconds before restarting a dead leg or recorder (default 1)')
    p.add_argument('--respawn-max-retries', type=_retries, default=DEFAULT_RESPAWN_MAX_RETRIES,
                   metavar='N',
                   help='restart a dead leg or recorder at most N times in the run, then go on '
                        f'without it (default {DEFAULT_RESPAWN_MAX_RETRIES}: a process that '
                        'dies in a loop is not restarted forever; -1: forever)')
    p.add_argument('--check-wait', type=_non_negative_float, default=CHECK_WAIT_S, metavar='S',
                   help='before starting, look S seconds for another graph on this domain '
                        'and namespace (legs, recorder, or a hexapod run starting) and refuse '
                        'to start if there is one (exit 4); discovery on one host takes well '
                        'under a second, a loaded or networked one may need more (default '
                        '%(default)s; 0 skips the look)')
    add_sim_arguments(p)
    p.set_defaults(func=run)


def _cmd_vel(text: str) -> List[float]:
    try:
        values = [float(v) for v in text.split(',')]
    except ValueError:
        values = []
    if len(values) != 2 or not all(v == v and abs(v) != float('inf') for v in values):
        raise argparse.ArgumentTypeError(
            f'{text!r}: expected VX,WZ: 2 comma-separated finite numbers (m/s, rad/s)')
    return values


def add_sim_arguments(p: argparse.ArgumentParser) -> None:
    """Add the options of the simulated body (``--sim`` ...)."""
    g = p.add_argument_group('simulated body (MuJoCo)')
    g.add_argument('--sim', action='store_true',
                   help='also start hexapod_bridge and hexapod_sim: the legs walk the '
                        'simulated hexapod; the bag holds joint_states, odom, foot contacts '
                        'and the joint commands, and the summary adds the body. Lockstep '
                        '(default): the simulator steps once per command (deterministic); '
                        '--mode realtime: on its timer at --rate-hz')
    g.add_argument('--sim-time', action='store_true',
                   help='with --sim --mode realtime: the simulator publishes /clock and the '
                        'legs and the bridge run on it (use_sim_time): a machine that cannot '
                        'keep up walks slower, not worse; --duration is then simulated time')
    g.add_argument('--cmd-vel', type=_cmd_vel, metavar='VX,WZ',
                   help='with --sim: body velocity (m/s forward, rad/s left) published on '
                        'cmd_vel as a geometry_msgs/Twist (default: vr of the params)')
    g.add_argument('--description', type=Path, metavar='FILE',
                   help='with --sim: robot description YAML of bridge, simulator and legs '
                        '(default config/hexapod.yaml)')


def exit_status(result: Any, duplicates: bool = False) -> int:
    """Return the exit status of a finished run (:data:`EXIT_STATUS`) from its RunResult.

    ``duplicates``: a lockstep bag of the run holds a tick more than once.
    """
    if result.interrupted:
        return 130
    if duplicates:
        return 5
    if result.stopped_early:
        return 3
    if result.shortfall:
        return 6
    return 1 if any(e.kind == 'died' for e in result.events) else 0


def run(args: argparse.Namespace) -> int:
    """Run the graph; print the bag location and the summary."""
    from leg_controller.app.options import RunError, RunOptions
    from leg_controller.app.bringup import run_graph, shortfall_message
    from leg_controller.app.graph_check import GraphOccupied
    from leg_controller.nodes.leg_node import EXIT_TICK_CONFLICT

    if args.ticks is None and args.duration is None:
        args.duration = 20.0
    if args.only_recorder and args.legs is not None:
        print('hexapod run: --only-recorder starts no legs; drop --legs', file=sys.stderr)
        return 2
    if args.only_recorder and (args.no_record or args.remote_recorder):
        print('hexapod run: --only-recorder records here; drop --no-recorder/--remote-recorder',
              file=sys.stderr)
        return 2
    legs = () if args.only_recorder else (args.legs or LEGS)
    record = not (args.no_record or args.remote_recorder)
    opts = RunOptions(params_file=args.params, mode=args.mode, ticks=args.ticks,
                      duration_s=args.duration, rate_hz=args.rate_hz,
                      initial_positions_mm=args.initial, initial_phases=args.initial_phase,
                      out_dir=args.out, domain_id=args.domain_id,
                      single_process=args.single_process, record=record, legs=legs,
                      remote_recorder=args.remote_recorder,
                      executor=args.executor, transport=args.transport,
                      namespace=args.namespace,
                      respawn=args.respawn, respawn_delay_s=args.respawn_delay,
                      respawn_max_retries=args.respawn_max_retries,
                      check_wait_s=args.check_wait,
                      sim=args.sim, sim_time=args.sim_time,
                      cmd_vel=tuple(args.cmd_vel) if args.cmd_vel else None,
                      description_file=args.description)
    # This process's own participant (the monitor) discovers as its children do.
    if args.discovery is not None:
        _set_environment(discovery_environment(*args.discovery))
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    try:
        result = run_graph(opts)
    except GraphOccupied as exc:
        print(f'hexapod run: {exc}', file=sys.stderr)
        return 4
    except (RunError, ParameterError) as exc:
        print(f'hexapod run: {exc}', file=sys.stderr)
        return 2
    print(f'ticks reached: {", ".join(f"{k} {v}" for k, v in sorted(result.ticks.items()))}')
    deaths = [e for e in result.events if e.kind == 'died']
    if result.events:
        print(f'deaths and restarts ({len(deaths)} died, '
              f'{len(result.events) - len(deaths)} restarted):')
        for event in result.events:
            conflict = event.code == EXIT_TICK_CONFLICT and event.name.startswith('leg_')
            print(f'  {event.describe()}' + (": a neighbour's tick came twice (another graph "
                                             'on this domain and namespace?)' if conflict else ''))
    if result.stopped_early:
        print(f'stopped early: {result.stopped_early}')
    if result.shortfall:
        print(f'hexapod run: {shortfall_message(result.bag_dir, result.shortfall)}',
              file=sys.stderr)
    if result.bag_dir is None:
        print('bag: none on this host (' + ('another host records this graph)'
                                            if args.remote_recorder else '--no-recorder)'))
        return exit_status(result)
    duplicates = _report_duplicates(result.bags)
    status = exit_status(result, duplicates)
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


def _report_duplicates(bags: List[Path]) -> bool:
    """Say (on stderr) which lockstep bags hold a tick twice; return True if any does."""
    from leg_controller.bag.reader import BagError, describe_duplicates, duplicate_ticks
    found = False
    for bag in bags:
        try:
            duplicates = duplicate_ticks(bag)
        except BagError:  # the summary says what is wrong with it
            continue
        if duplicates:
            found = True
            print(f'hexapod run: error: {bag}: {describe_duplicates(duplicates)}',
                  file=sys.stderr)
    return found


def _set_environment(changes: Any) -> None:
    """Apply ``{name: value}`` to this process's environment (None: unset it)."""
    for name, value in changes.items():
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value


def _print_summary(bag: Path, params_file: Any, after_s: float) -> None:
    """Print the gait summary of ``bag`` (or why there is none)."""
    try:
        from leg_controller.analysis.summary import format_summary, load_bag
        from leg_controller.model.metrics import compute_gait_metrics
        traj, _ = load_bag(bag)
        params = params_from_file(params_file) if params_file else Params()
        gm = compute_gait_metrics(traj, geometry=params, after_s=after_s)
        print(format_summary(gm, str(bag)))
    except Exception as exc:  # noqa: BLE001 - the run itself succeeded; say why not
        print(f'hexapod run: no summary of {bag}: {exc}', file=sys.stderr)
    try:
        from leg_controller.analysis.body import body_of_bag, format_body
        body = body_of_bag(bag, params_from_file(params_file) if params_file else None,
                           after_s=after_s)
        if body is not None:
            print(format_body(body))
    except Exception as exc:  # noqa: BLE001 - as above
        print(f'hexapod run: no body summary of {bag}: {exc}', file=sys.stderr)
