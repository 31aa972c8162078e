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

"""The sim benchmark's output contract, at tiny sizes (no timing is asserted)."""

import json
import pathlib
import subprocess
import sys

import pytest

pytestmark = pytest.mark.node

REPO = pathlib.Path(__file__).resolve().parent.parent


def test_bench_sim_smoke_writes_the_expected_json(tmp_path) -> None:
    out = tmp_path / 'sim.json'
    res = subprocess.run([sys.executable, str(REPO / 'bench' / 'bench_sim.py'), '--smoke',
                          '--out', str(out)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    data = json.loads(out.read_text(encoding='utf-8'))
    assert json.loads(res.stdout) == data  # stdout is the JSON (make bench captures it)
    assert set(data['steps']) == {'0.001', '0.002'}
    for row in data['steps'].values():
        assert row['physics']['ratio_to_physics'] == 1.0
        for name in ('physics', 'physics_and_readings', 'open_loop'):
            r = row[name]
            assert r['rtf'] > 0 and r['rtf_wall_best'] > 0
            # every configuration simulates the same walk
            assert r['simulated_s'] == row['physics']['simulated_s']
    node = data['node']
    assert node['commands'] > 0 and node['rtf_wall'] > 0
    assert node['same_joints_as_open_loop'] is True   # the node steps what the core steps
    assert 'RTF (cpu)' in res.stderr  # the table
