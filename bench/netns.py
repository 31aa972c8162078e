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

"""Three "computers" on one machine: Linux network namespaces joined by a bridge.

:class:`Network` builds a namespace holding a Linux bridge and ``HOSTS`` host namespaces,
each joined to the bridge by a veth pair, with addresses that exist only inside those
namespaces (``10.77.0.1``... ``/24``; each namespace also has its own loopback). Names carry
the process id and a random part, so parallel runs do not collide; :meth:`Network.remove`
kills what still runs inside and deletes them (the veths and the bridge go with them).
Used by test/test_graph_multihost.py and bench/bench_multihost.py. Needs root (CAP_NET_ADMIN)
and ``ip`` (iproute2): :func:`why_no_namespaces` says why not.
"""

import os
import secrets
import shutil
import signal
import subprocess
import sys
from typing import Any, List

HOSTS = 3
SUBNET = '10.77.0'


def ip(*args: str, check: bool = True) -> Any:
    """Run ``ip ARGS`` (iproute2); return the CompletedProcess (``check``: raise on failure)."""
    return subprocess.run(['ip', *args], capture_output=True, text=True, check=check,
                          timeout=30)


def why_no_namespaces() -> str:
    """Return why network namespaces cannot be used here ('' when they can)."""
    if not sys.platform.startswith('linux'):
        return 'network namespaces need Linux'
    if shutil.which('ip') is None:
        return "no 'ip' command (Debian package iproute2; tools/bootstrap.sh installs it)"
    if os.geteuid() != 0:
        return 'creating network namespaces needs root (CAP_NET_ADMIN)'
    probe = f'lcprobe{os.getpid()}'
    made = ip('netns', 'add', probe, check=False)
    if made.returncode != 0:
        return f'ip netns add failed: {made.stderr.strip()}'
    ip('netns', 'del', probe, check=False)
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
        ip('netns', 'add', br)
        ip('-n', br, 'link', 'add', 'br0', 'type', 'bridge')
        # multicast (subnet discovery) reaches every port, snooping or not
        ip('-n', br, 'link', 'set', 'br0', 'type', 'bridge', 'mcast_snooping', '0')
        ip('-n', br, 'link', 'set', 'br0', 'up')
        for i, (host, address) in enumerate(zip(self.hosts, self.addresses), 1):
            ip('netns', 'add', host)
            outer, inner = f'{self.prefix}o{i}', f'{self.prefix}i{i}'  # <= 15 characters
            ip('link', 'add', inner, 'netns', host, 'type', 'veth', 'peer', 'name', outer,
                'netns', br)
            ip('-n', br, 'link', 'set', outer, 'master', 'br0', 'up')
            ip('-n', host, 'link', 'set', 'lo', 'up')
            ip('-n', host, 'addr', 'add', f'{address}/24', 'dev', inner)
            ip('-n', host, 'link', 'set', inner, 'up')
            ip('-n', host, 'route', 'add', '224.0.0.0/4', 'dev', inner)

    def remove(self) -> None:
        """Kill what still runs in the namespaces, then delete them (veths go with them)."""
        for ns in [*self.hosts, self.bridge]:
            pids = ip('netns', 'pids', ns, check=False).stdout.split()
            for pid in pids:
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except (OSError, ValueError):
                    pass
            ip('netns', 'del', ns, check=False)

    def run(self, host: int, args: List[str]) -> Any:
        """Start ``hexapod run --mode lockstep --no-summary ARGS`` in host namespace ``host``.

        ``host`` counts from 0; output (stdout and stderr) on the Popen's ``stdout``.
        """
        return subprocess.Popen(
            ['ip', 'netns', 'exec', self.hosts[host], sys.executable, '-m',
             'leg_controller.cli', 'run', '--mode', 'lockstep', '--no-summary', *args],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)

    def peers(self, host: int) -> str:
        """Return ``peers=ADDR;ADDR`` naming every host but ``host`` (``--discovery``)."""
        return 'peers=' + ';'.join(a for i, a in enumerate(self.addresses) if i != host)
