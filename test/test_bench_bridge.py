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

"""The bridge benchmark's output contract, at tiny sizes (no timing is asserted)."""

import json
import pathlib
import subprocess
import sys

import pytest

pytestmark = pytest.mark.node

REPO = pathlib.Path(__file__).resolve().parent.parent


def test_bench_bridge_smoke_writes_the_expected_json(tmp_path):
    out = tmp_path / 'bridge.json'
    res = subprocess.run([sys.executable, str(REPO / 'bench' / 'bench_bridge.py'), '--smoke',
                          '--out', str(out)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    data = json.loads(out.read_text(encoding='utf-8'))
    assert json.loads(res.stdout) == data  # stdout is the JSON (make bench captures it)
    compute = data['compute']
    assert compute['bridge']['cpu_us_best'] > 0 and compute['model_tick']['cpu_us_best'] > 0
    assert compute['ratio_bridge_to_model_tick'] > 0
    graph = data['graph']
    assert graph['commands_per_s'] > 0
    assert 0 <= graph['latency_p50_ms'] <= graph['latency_p99_ms']
    assert graph['clamped_targets'] == 0
    assert 'latency p50' in res.stderr  # the table
