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

"""Lockstep ticks/s of one hexapod over three network namespaces against one host.

Baseline (same run, same machine): ``hexapod run --ticks N`` with the six legs and the
recorder on one host. Multi-host: the legs L1-L3 in one namespace, R1-R3 in a second, the
recorder (``--only-recorder``) in a third, joined by veth pairs and a bridge
(bench/netns.py), with ``--discovery subnet`` or ``peers``. The rate is read from the bag:
``N`` divided by the recorder's log time from the first tick-0 state to the last tick-N
state, so start-up and shutdown are left out. Both bags are checked to hold every tick.
Needs root and ``ip`` (iproute2); otherwise the JSON says why it did not run. The load
average of the machine is reported (the graph is CPU-bound, so it matters).
"""

import argparse
import os
from pathlib import Path
import subprocess
import sys
import tempfile
from typing import Any, Dict, List, Optional, Sequence

sys.path.insert(0, str(Path(__file__).resolve().parent))

from benchio import emit  # noqa: E402,I100
from netns import Network, why_no_namespaces  # noqa: E402,I100


def bag_rate(bag: Path, ticks: int) -> Dict[str, Any]:
    """Return ticks/s between the first tick-0 and the last tick-``ticks`` state of ``bag``."""
    from rosbags.highlevel import AnyReader

    first, last, seen = None, None, {}
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic.endswith('/state')]
        for conn, log_ns, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            seen[msg.leg] = seen.get(msg.leg, 0) + 1
            if msg.tick == 0:
                first = log_ns if first is None else min(first, log_ns)
            if msg.tick == ticks:
                last = log_ns if last is None else max(last, log_ns)
    complete = len(seen) == 6 and all(n == ticks + 1 for n in seen.values())
    if first is None or last is None or last <= first:
        return {'complete': complete, 'ticks_per_s': None}
    return {'complete': complete, 'ticks_per_s': ticks / ((last - first) * 1e-9)}


def one_host(out: Path, ticks: int) -> Dict[str, Any]:
    """Run the whole graph on this host; return its rate."""
    proc = subprocess.run([sys.executable, '-m', 'leg_controller.cli', 'run', '--ticks',
                           str(ticks), '--no-summary', '--out', str(out)],
                          capture_output=True, text=True, timeout=900)
    if proc.returncode != 0:
        return {'error': proc.stdout[-2000:] + proc.stderr[-2000:]}
    return bag_rate(out, ticks)


def three_hosts(out: Path, ticks: int, discovery: str) -> Dict[str, Any]:
    """Run the graph over three namespaces; return its rate."""
    net = Network()
    procs: List[Any] = []
    try:
        net.create()

        def where(host: int) -> List[str]:
            return ['--discovery', discovery if discovery == 'subnet' else net.peers(host)]

        common = ['--ticks', str(ticks)]
        procs = [net.run(0, [*common, *where(0), '--legs', 'L1,L2,L3', '--remote-recorder']),
                 net.run(1, [*common, *where(1), '--legs', 'R1,R2,R3', '--remote-recorder']),
                 net.run(2, [*common, *where(2), '--only-recorder', '--out', str(out)])]
        outputs = [p.communicate(timeout=900)[0] for p in procs]
        if any(p.returncode != 0 for p in procs):
            return {'error': '\n'.join(o[-1500:] for o in outputs)}
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
        net.remove()
    return bag_rate(out, ticks)


def table(result: Dict[str, Any]) -> str:
    """Return a short human-readable table of ``result``."""
    if 'skipped' in result:
        return f'bench_multihost: skipped: {result["skipped"]}'
    lines = [f'lockstep, {result["ticks"]} ticks, load average {result["load_before"]} -> '
             f'{result["load_after"]}']
    for name in ('one_host', 'three_hosts'):
        r = result[name]
        lines.append(f'  {name:12s} ' + (f'{r["ticks_per_s"]:.0f} ticks/s, complete '
                                         f'{r["complete"]}' if r.get('ticks_per_s') else
                                         str(r)[:300]))
    if result.get('ratio') is not None:
        lines.append(f'  three hosts / one host: {result["ratio"]:.2f}')
    return '\n'.join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the benchmark; print the table (stderr) and the JSON (stdout)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--ticks', type=int, default=2000, help='lockstep ticks (default 2000)')
    parser.add_argument('--discovery', choices=('subnet', 'peers'), default='subnet')
    parser.add_argument('--smoke', action='store_true', help='200 ticks (output check only)')
    parser.add_argument('--out', type=Path, default=None, help='also write the JSON here')
    args = parser.parse_args(argv)
    ticks = 200 if args.smoke else args.ticks
    reason = why_no_namespaces()
    if reason:
        result: Dict[str, Any] = {'skipped': reason}
        emit(result, table(result), args.out)
        return 0
    load_before = [round(v, 2) for v in os.getloadavg()]
    with tempfile.TemporaryDirectory(prefix='bench_multihost_') as tmp:
        one = one_host(Path(tmp) / 'one', ticks)
        three = three_hosts(Path(tmp) / 'three', ticks, args.discovery)
    result = {'ticks': ticks, 'discovery': args.discovery, 'load_before': load_before,
              'load_after': [round(v, 2) for v in os.getloadavg()],
              'one_host': one, 'three_hosts': three,
              'ratio': (three['ticks_per_s'] / one['ticks_per_s']
                        if three.get('ticks_per_s') and one.get('ticks_per_s') else None)}
    emit(result, table(result), args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
