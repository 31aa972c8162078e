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

"""``bench/bench_transport.py --smoke`` on the default transport: one kill, one freeze.

No timing is asserted (the numbers depend on the machine and its load): the kill must be
seen (every neighbour reports L2 absent), the document must have its keys, and the
summary's counts must agree with the trials.
"""

import json
import subprocess
import sys

import pytest

pytestmark = [pytest.mark.graph, pytest.mark.alone]


def test_smoke_counts_one_kill_and_one_freeze(repo_root, tmp_path) -> None:  # noqa: ANN001
    proc = subprocess.run(
        [sys.executable, str(repo_root / 'bench' / 'bench_transport.py'), '--smoke',
         '--transports', 'udp', '--work', str(tmp_path)],
        capture_output=True, text=True, timeout=240, cwd=repo_root)
    assert proc.returncode == 0, proc.stderr[-3000:]
    doc = json.loads(proc.stdout)
    assert doc['benchmark'] == 'transport' and doc['trials'] == 1
    (run,) = doc['runs']
    assert run['transport'] == 'udp' and run['recorder_transport'] == 'rmw'
    kill, freeze = run['trials']
    assert kill['kind'] == 'kill' and freeze['kind'] == 'freeze'
    assert set(kill['absent_reported_after_s']) == {'L1', 'L3', 'R2'}
    assert all(v is not None for v in kill['absent_reported_after_s'].values()), kill
    # measured outcomes (a loaded machine may delay a rejoin, the recorder may not hear the
    # new process within the trial): the counts must agree with the trial
    summary = run['summary']
    assert summary['restarts_not_rejoined_in_20_s'] == int(not kill['rejoined'])
    missed = kill['recorder_missed_first_states']
    assert summary['recorder_missed_unknown'] == int(missed is None)
    if missed is not None:
        assert missed >= 0 and kill['recorder_first_tick'] == kill['join_tick'] + 1 + missed
    assert summary['kills'] == 1 and summary['freezes'] == 1
    assert summary['absence_reports'] == 3
    assert 'transport under kills and freezes' in proc.stderr
