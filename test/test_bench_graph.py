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

"""``bench/bench_graph.py --quick`` prints one JSON document on stdout, nothing else.

Only the cheap measurements (ping-pong and micro costs) run here, so the check stays fast;
the structure of the document (machine info, targets, notes) is the same in a full run.
No timing is asserted: the numbers depend on the machine and its load.
"""

import json
import os
import subprocess
import sys


def test_quick_bench_prints_json_with_the_expected_keys(repo_root) -> None:  # noqa: ANN001
    domain = int(os.environ['ROS_DOMAIN_ID'])
    proc = subprocess.run(
        [sys.executable, str(repo_root / 'bench' / 'bench_graph.py'), '--quick',
         '--only', 'pingpong,micro', '--domain-base', str(domain)],
        capture_output=True, text=True, timeout=120, cwd=repo_root)
    assert proc.returncode == 0, proc.stderr[-3000:]
    doc = json.loads(proc.stdout)  # stdout is exactly one JSON document
    assert doc['benchmark'] == 'graph' and doc['quick'] is True
    for key in ('nproc', 'python', 'loadavg_before', 'loadavg_after'):
        assert key in doc['machine'], key
    for key in ('pingpong', 'pingpong_end'):
        assert doc[key]['round_trips_per_s'] > 0, doc[key]
        assert len(doc[key]['repeats']) == 3
    assert doc['micro']['local_hop_us'] > 0
    names = [t['name'] for t in doc['targets']]
    assert any('lockstep' in n for n in names) and all('met' in t for t in doc['targets'])
    assert doc['failed'] == []
    assert 'graph benchmark' in proc.stderr  # the human table goes to stderr
