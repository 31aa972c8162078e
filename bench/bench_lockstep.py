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

"""The lockstep graph's rate against the same run's rclpy ping-pong.

:func:`leg_controller.app.bringup.run_graph` in lockstep with six leg processes plus the
recorder (``multi_process``), the same with ``single_process``, and (diagnostic) six
processes without the recorder; when no ``--executor`` is forced, both recorded graphs once
with each other leg executor, and when no ``--transport`` is forced, the six processes once
with each other transport. Ticks per second from the bag's publish times (the last leg's
tick 0, when all six are connected, to the last leg's last tick), CPU of every process over
that window (``/proc/<pid>/stat``), the hop delay (a leg's tick k minus the latest of its
neighbours' ticks k-1) and whether the bag holds every message. The ping-pong of
``bench_pingpong.py`` runs before and after as the reference: ``ratio_to_pingpong`` is the
ticks/s over the median of the two round-trip rates. (Measurement 2 of the former
``bench_graph.py``.)

Usage: ``python bench/bench_lockstep.py [--quick] [--ticks N] [--repeats N]
[--round-trips N] [--executor E] [--transport udp|rmw] [--domain-base D] [--keep DIR]``.
JSON on stdout, a table and progress on stderr; exit code 1 when a measurement failed.
"""

import argparse
import os
from pathlib import Path
import sys
import time
from typing import Any, Dict, List, Optional

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_pingpong  # noqa: E402,I100 - the bench directory is not a package
from graph_probe import (  # noqa: E402
    CpuSampler, median, percentile, read_leg_messages, rounded)
from graphbench import (  # noqa: E402
    add_common_arguments, add_leg_arguments, finish, human_table, load_average, new_result,
    open_session, ProgressTap, report, require_positive, Session, SHARED_MACHINE_NOTE)

from leg_controller.app.bringup import Graph, run_graph  # noqa: E402,I100,I202
from leg_controller.app.options import RunOptions  # noqa: E402
from leg_controller.model.topology import LEGS, senders  # noqa: E402

LOCKSTEP_TARGET_TICKS_PER_S = 1000.0
"""Target: at least 1000 lockstep ticks/s with six processes and the recorder (2 cores)."""
LOCKSTEP_TARGET_RATIO = 0.2
"""Target: lockstep ticks/s at least this fraction of the same run's ping-pong round trips/s."""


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


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--ticks`` and ``--repeats``."""
    parser.add_argument('--ticks', type=int, default=None, help='lockstep ticks (2000)')
    parser.add_argument('--repeats', type=int, default=None,
                        help='repeats of each recorded lockstep run, median reported (2)')


def apply_defaults(args: argparse.Namespace) -> None:
    """Fill in ``ticks`` and ``repeats`` from ``--quick``."""
    args.ticks = args.ticks or (200 if args.quick else 2000)
    args.repeats = args.repeats or (1 if args.quick else 2)


def measure(run: Session, args: argparse.Namespace, result: Dict[str, Any]) -> None:
    """Run every graph of :func:`lockstep_plan` into ``result['lockstep']``."""
    result.setdefault('lockstep', {})
    for name, single, record, repeats, executor, transport in lockstep_plan(args):
        runs = []
        for i in range(repeats):
            runs.append(run.guarded(f'lockstep {name} #{i + 1}', lambda i=i: (
                measure_lockstep(args.ticks, run.domain(), run.fresh(f'{name}_{i}'),
                                 single_process=single, record=record,
                                 executor=executor, transport=transport))))
        result['lockstep'][name] = summarize_lockstep(runs)


def add_ratios(result: Dict[str, Any], reference: Optional[float]) -> None:
    """Set every entry's ``ratio_to_pingpong`` (None without a reference)."""
    for entry in result.get('lockstep', {}).values():
        if 'ticks_per_s' in entry:
            entry['ratio_to_pingpong'] = rounded(entry['ticks_per_s'] / reference, 3) \
                if reference else None


def targets(result: Dict[str, Any]) -> List[Dict[str, Any]]:
    """Return the lockstep targets with their values (``met`` None: not measured)."""
    out = []
    lockstep = result.get('lockstep', {})
    multi = lockstep.get('multi_process', {})
    value = multi.get('ticks_per_s')
    out.append({'name': 'lockstep six processes + recorder, ticks/s',
                'target': f'>= {LOCKSTEP_TARGET_TICKS_PER_S:g}', 'value': value,
                'met': None if value is None else value >= LOCKSTEP_TARGET_TICKS_PER_S})
    ratio = multi.get('ratio_to_pingpong')
    out.append({'name': 'lockstep six processes + recorder, ticks/s over the same-run '
                        'ping-pong round trips/s', 'target': f'>= {LOCKSTEP_TARGET_RATIO:g}',
                'value': ratio, 'met': None if ratio is None else ratio >= LOCKSTEP_TARGET_RATIO})
    for name in ('multi_process', 'single_process'):
        complete = lockstep.get(name, {}).get('bag_complete')
        out.append({'name': f'lockstep {name} bag holds every message', 'target': 'true',
                    'value': complete, 'met': complete})
    return out


def notes(result: Dict[str, Any]) -> List[str]:
    """Return the lockstep notes computed from the numbers."""
    out = []
    for name, entry in result.get('lockstep', {}).items():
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
    return out


def table_lines(result: Dict[str, Any]) -> List[str]:
    """Return the table lines of the lockstep entries."""
    lines = []
    for name, entry in result.get('lockstep', {}).items():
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
    return lines


def run(args: argparse.Namespace) -> Dict[str, Any]:
    """Ping-pong, every lockstep graph, ping-pong again; return the JSON document."""
    with open_session(args) as bench:
        result = new_result('lockstep', args, {
            'lockstep_ticks': args.ticks, 'lockstep_repeats': args.repeats,
            'pingpong_round_trips': args.round_trips})
        result['lockstep'] = {}
        bench_pingpong.measure_start(bench, args, result)
        measure(bench, args, result)
        bench_pingpong.measure_end(bench, args, result)
        add_ratios(result, bench_pingpong.reference(result))
        return finish(result, bench, targets(result),
                      [SHARED_MACHINE_NOTE, bench_pingpong.HOP_NOTE] + notes(result))


def main(argv: Optional[List[str]] = None) -> int:
    """Parse the options, run, print JSON on stdout and a table on stderr."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_common_arguments(parser, 'short runs (smoke test): 200 ticks, one repeat, 300 round '
                                 'trips of ping-pong')
    add_arguments(parser)
    bench_pingpong.add_arguments(parser)
    add_leg_arguments(parser)
    args = parser.parse_args(argv)
    apply_defaults(args)
    bench_pingpong.apply_defaults(args)
    require_positive(parser, args, ['ticks', 'repeats', 'round_trips'])
    return report(lambda: run(args), lambda result: human_table(
        'lockstep benchmark', result,
        bench_pingpong.table_lines(result) + table_lines(result)))


if __name__ == '__main__':
    sys.exit(main())
