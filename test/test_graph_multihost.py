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

"""One lockstep hexapod spread over three "computers": Linux network namespaces.

The test builds its own network: a namespace holding a Linux bridge and three host
namespaces, each joined to the bridge by a veth pair, with addresses that exist only inside
those namespaces (10.77.0.1-3/24; each namespace also has its own loopback). Names carry
this process's id and a random part, so parallel runs do not collide, and everything is
removed at the end, also on failure (the processes left in a namespace are killed first).
Host 1 runs ``hexapod run --legs L1,L2,L3 --remote-recorder``, host 2 the right legs, host 3
``--only-recorder``; the bag must equal ``simulate()`` bit for bit (the helpers of
test_graph_lockstep.py), with ``--discovery subnet`` and with ``--discovery peers=...``.
With the default (localhost) discovery nothing crosses: the legs and the bring-up must say
what they wait for. Without network namespaces (not root, no ``ip``, no CAP_NET_ADMIN) the
graph tests are skipped with the reason.
"""

import os
from pathlib import Path
import secrets
import shutil
import signal
import subprocess
import sys
import time
from typing import Dict, List

import numpy as np
import pytest

from leg_controller.model import Params, random_initial_positions
from test_graph_lockstep import assert_bag_equals_simulation

TICKS = 1000
HOSTS = 3
SUBNET = '10.77.0'


def _ip(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(['ip', *args], capture_output=True, text=True, check=check,
                          timeout=30)


def _why_no_namespaces() -> str:
    """Return why network namespaces cannot be used here ('' when they can)."""
    if not sys.platform.startswith('linux'):
        return 'network namespaces need Linux'
    if shutil.which('ip') is None:
        return "no 'ip' command (Debian package iproute2; tools/bootstrap.sh installs it)"
    if os.geteuid() != 0:
        return 'creating network namespaces needs root (CAP_NET_ADMIN)'
    probe = f'lcprobe{os.getpid()}'
    made = _ip('netns', 'add', probe, check=False)
    if made.returncode != 0:
        return f'ip netns add failed: {made.stderr.strip()}'
    _ip('netns', 'del', probe, check=False)
    return ''


class Network:
    """A bridge namespace and ``HOSTS`` host namespaces on it (see the module docstring)."""

    def __init__(self) -> None:
        self.prefix = f'lc{os.getpid() % 100000}{secrets.token_hex(2)}'
        self.bridge = f'{self.prefix}br'
        self.hosts = [f'{self.prefix}h{i}' for i in range(1, HOSTS + 1)]
        self.addresses = [f'{SUBNET}.{i}' for i in range(1, HOSTS + 1)]

    def create(self) -> None:
        br = self.bridge
        _ip('netns', 'add', br)
        _ip('-n', br, 'link', 'add', 'br0', 'type', 'bridge')
        # multicast (subnet discovery) reaches every port, snooping or not
        _ip('-n', br, 'link', 'set', 'br0', 'type', 'bridge', 'mcast_snooping', '0')
        _ip('-n', br, 'link', 'set', 'br0', 'up')
        for i, (host, address) in enumerate(zip(self.hosts, self.addresses), 1):
            _ip('netns', 'add', host)
            outer, inner = f'{self.prefix}o{i}', f'{self.prefix}i{i}'  # <= 15 characters
            _ip('link', 'add', inner, 'netns', host, 'type', 'veth', 'peer', 'name', outer,
                'netns', br)
            _ip('-n', br, 'link', 'set', outer, 'master', 'br0', 'up')
            _ip('-n', host, 'link', 'set', 'lo', 'up')
            _ip('-n', host, 'addr', 'add', f'{address}/24', 'dev', inner)
            _ip('-n', host, 'link', 'set', inner, 'up')
            _ip('-n', host, 'route', 'add', '224.0.0.0/4', 'dev', inner)

    def remove(self) -> None:
        """Kill what still runs in the namespaces, then delete them (veths go with them)."""
        for ns in [*self.hosts, self.bridge]:
            pids = _ip('netns', 'pids', ns, check=False).stdout.split()
            for pid in pids:
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except (OSError, ValueError):
                    pass
            _ip('netns', 'del', ns, check=False)

    def run(self, host: int, args: List[str]) -> subprocess.Popen:
        """Start ``hexapod run ARGS`` in host namespace ``host`` (0-based)."""
        return subprocess.Popen(
            ['ip', 'netns', 'exec', self.hosts[host], sys.executable, '-m',
             'leg_controller.cli', 'run', '--mode', 'lockstep', '--no-summary', *args],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


@pytest.fixture
def network():
    """Yield a fresh :class:`Network`; remove it afterwards whatever happened."""
    reason = _why_no_namespaces()
    if reason:
        print(f'skipping the network-namespace tests: {reason}', file=sys.stderr)
        pytest.skip(reason)
    net = Network()
    try:
        net.create()
        yield net
    finally:
        net.remove()
    assert not [ns for ns in _ip('netns', 'list').stdout.split() if ns.startswith(net.prefix)]


def _stop(procs: Dict[str, subprocess.Popen]) -> None:
    """Interrupt runs still going (hexapod run then stops its own children), then kill."""
    for proc in procs.values():
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
    for proc in procs.values():
        try:
            proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def _peers(net: Network, host: int) -> str:
    return 'peers=' + ';'.join(a for i, a in enumerate(net.addresses) if i != host)


@pytest.mark.timeout(900)
@pytest.mark.parametrize('discovery', ['subnet', 'peers'])
def test_three_hosts_equal_simulator(network, tmp_path, discovery):
    x0 = random_initial_positions(Params(), 1, seed=11)[0]
    common = ['--ticks', str(TICKS), '--initial=' + ','.join(repr(float(v)) for v in x0)]

    def where(host: int) -> List[str]:
        return ['--discovery', discovery if discovery == 'subnet' else _peers(network, host)]

    bag = tmp_path / 'bag'
    procs = {
        'left': network.run(0, [*common, *where(0), '--legs', 'L1,L2,L3',
                                '--remote-recorder']),
        'right': network.run(1, [*common, *where(1), '--legs', 'R1,R2,R3',
                                 '--remote-recorder']),
        'recorder': network.run(2, [*common, *where(2), '--only-recorder', '--out', str(bag)]),
    }
    outputs = {}
    try:
        for name, proc in procs.items():
            outputs[name], _ = proc.communicate(timeout=600)
    finally:
        _stop(procs)
    for name, proc in procs.items():
        assert proc.returncode == 0, f'{name}:\n{outputs.get(name)}'
    assert f'ticks reached: L1 {TICKS}, L2 {TICKS}, L3 {TICKS}\n' in outputs['left']
    assert f'ticks reached: R1 {TICKS}, R2 {TICKS}, R3 {TICKS}\n' in outputs['right']
    for side in ('left', 'right'):
        assert 'bag: none on this host (another host records this graph)' in outputs[side]
    assert f'bag: {bag}' in outputs['recorder']
    assert_bag_equals_simulation(bag, x0, TICKS)


def _read_until(proc: subprocess.Popen, wanted: List[str], timeout_s: float) -> str:
    """Return the output of ``proc`` up to the line that completes ``wanted`` (all seen)."""
    seen, lines = set(), []
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and len(seen) < len(wanted):
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        seen |= {w for w in wanted if w in line}
    return ''.join(lines)


@pytest.mark.timeout(300)
def test_localhost_discovery_crosses_nothing_and_says_what_it_waits_for(network, tmp_path):
    procs = {
        'left': network.run(0, ['--ticks', '50', '--legs', 'L1,L2,L3', '--remote-recorder']),
        'recorder': network.run(2, ['--ticks', '50', '--only-recorder',
                                    '--out', str(tmp_path / 'bag')]),
    }
    try:
        left = _read_until(procs['left'], [
            # a leg: its contralateral neighbour is on another host, and so is the recorder
            '[leg_L1]: waiting to start (tick 0): no publisher on /legs/R1/state '
            '(0 publishers matched)',
            '/legs/L1/influence has 0 of 1 subscribers (recorder)',
            # the bring-up
            'not discovered on any host: R1 R2 R3; no recorder subscribed yet',
        ], 120.0)
        recorder = _read_until(procs['recorder'], [
            'not discovered on any host: L1 L2 L3 R1 R2 R3'], 60.0)
    finally:
        _stop(procs)
    assert 'waiting to start (tick 0): no publisher on /legs/R1/state' in left, left
    assert 'not discovered on any host: R1 R2 R3; no recorder subscribed yet' in left, left
    assert 'discovery LOCALHOST' in left
    assert 'not discovered on any host: L1 L2 L3 R1 R2 R3' in recorder, recorder
    assert procs['left'].returncode == 130 and procs['recorder'].returncode == 130
