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

The test builds its own network (bench/netns.py): a namespace holding a Linux bridge and
three host namespaces, each joined to the bridge by a veth pair, with addresses that exist
only inside those namespaces (10.77.0.1-3/24). Names carry this process's id and a random
part, so parallel runs do not collide, and everything is removed at the end, also on
failure (the processes left in a namespace are killed first).
Host 1 runs ``hexapod run --legs L1,L2,L3 --remote-recorder``, host 2 the right legs, host 3
``--only-recorder``; the bag must equal ``simulate()`` bit for bit (the helpers of
test_graph_lockstep.py), with ``--discovery subnet`` and with ``--discovery peers=...``.
With the default (localhost) discovery nothing crosses: the legs and the bring-up must say
what they wait for. Without network namespaces (not root, no ``ip``, no CAP_NET_ADMIN) the
graph tests are skipped with the reason.
"""

from pathlib import Path
import signal
import subprocess
import sys
import threading
from typing import Dict, List

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / 'bench'))

from leg_controller.model import Params, random_initial_positions  # noqa: E402,I100
from netns import ip, Network, why_no_namespaces  # noqa: E402,I100,I201
from bag_rig import assert_bag_equals_simulation  # noqa: E402,I100

pytestmark = pytest.mark.graph

TICKS = 1000


@pytest.fixture
def network():
    """Yield a fresh :class:`Network`; remove it afterwards whatever happened."""
    reason = why_no_namespaces()
    if reason:
        print(f'skipping the network-namespace tests: {reason}', file=sys.stderr)
        pytest.skip(reason)
    net = Network()
    try:
        net.create()
        yield net
    finally:
        net.remove()
    assert not [ns for ns in ip('netns', 'list').stdout.split() if ns.startswith(net.prefix)]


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


@pytest.mark.timeout(900)
@pytest.mark.parametrize('discovery', ['subnet', 'peers'])
def test_three_hosts_equal_simulator(network, tmp_path, discovery):
    x0 = random_initial_positions(Params(), 1, seed=11)[0]
    common = ['--ticks', str(TICKS), '--initial=' + ','.join(repr(float(v)) for v in x0)]

    def where(host: int) -> List[str]:
        return ['--discovery', discovery if discovery == 'subnet' else network.peers(host)]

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


class _Output:
    """All the output of a process, read by a thread of its own as it comes.

    The process must never block on a full pipe: a waiting bring-up and its legs log every
    5 s, and a pipe that nobody reads fills (64 KiB) and stalls them, also in their
    shutdown after Ctrl-C.
    """

    def __init__(self, proc: subprocess.Popen) -> None:
        self._lines: List[str] = []
        self._changed = threading.Condition()
        self._thread = threading.Thread(target=self._read, args=(proc,), daemon=True)
        self._thread.start()

    def _read(self, proc: subprocess.Popen) -> None:
        for line in proc.stdout:
            with self._changed:
                self._lines.append(line)
                self._changed.notify_all()
        with self._changed:
            self._lines.append('')  # the end of the output
            self._changed.notify_all()

    def wait_for(self, wanted: List[str], timeout_s: float) -> str:
        """Return the output once every string of ``wanted`` was seen (or the timeout)."""
        with self._changed:
            self._changed.wait_for(lambda: all(w in ''.join(self._lines) for w in wanted)
                                   or (self._lines and self._lines[-1] == ''), timeout_s)
            return ''.join(self._lines)

    def text(self, timeout_s: float = 10.0) -> str:
        """Return all the output, after the process closed it (or the timeout)."""
        self._thread.join(timeout_s)
        with self._changed:
            return ''.join(self._lines)


@pytest.mark.timeout(300)
def test_localhost_discovery_crosses_nothing_and_says_what_it_waits_for(network, tmp_path):
    procs = {
        'left': network.run(0, ['--ticks', '50', '--legs', 'L1,L2,L3', '--remote-recorder']),
        'recorder': network.run(2, ['--ticks', '50', '--only-recorder',
                                    '--out', str(tmp_path / 'bag')]),
    }
    outputs = {name: _Output(proc) for name, proc in procs.items()}
    try:
        left = outputs['left'].wait_for([
            # a leg: its contralateral neighbour is on another host, and so is the recorder
            '[leg_L1]: waiting to start (tick 0): no publisher on /legs/R1/state '
            '(0 publishers matched)',
            '/legs/L1/state has ', ' subscribers (neighbours, monitor(s), recorder)',
            # the bring-up
            'not discovered on any host: R1 R2 R3; no recorder subscribed yet',
        ], 120.0)
        recorder = outputs['recorder'].wait_for([
            'not discovered on any host: L1 L2 L3 R1 R2 R3'], 60.0)
    finally:
        _stop(procs)
    assert 'waiting to start (tick 0): no publisher on /legs/R1/state' in left, left
    assert 'not discovered on any host: R1 R2 R3; no recorder subscribed yet' in left, left
    assert 'subscribers (neighbours, monitor(s), recorder); a neighbour or the recorder on ' \
        'another host needs the same ROS_DOMAIN_ID' in left, left
    assert 'discovery LOCALHOST' in left
    assert 'not discovered on any host: L1 L2 L3 R1 R2 R3' in recorder, recorder
    for name, proc in procs.items():  # Ctrl-C ends each run cleanly (exit 130)
        assert proc.returncode == 130, f'{name} exited {proc.returncode}:\n' \
            + outputs[name].text()[-4000:]
