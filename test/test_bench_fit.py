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

"""The fit benchmark's output contract, at tiny sizes (no timing is asserted)."""

import json
import pathlib
import subprocess
import sys

import pytest

pytestmark = pytest.mark.unit

REPO = pathlib.Path(__file__).resolve().parent.parent


def test_bench_fit_smoke_writes_the_expected_json(tmp_path):
    out = tmp_path / 'fit.json'
    res = subprocess.run([sys.executable, str(REPO / 'bench' / 'bench_fit.py'), '--smoke',
                          '--out', str(out)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    data = json.loads(out.read_text(encoding='utf-8'))
    assert json.loads(res.stdout) == data
    thr = data['throughput']
    assert thr['per_run_summary_first_call']['run_ticks_per_s_cpu'] > 0
    assert thr['per_run_summary_first_call']['events'] > 0
    assert thr['ratio_cpu'] > 0
    assert data['memory']['bytes_per_run'] > 0
    assert data['fit']['evaluations'] > 0
    assert data['fit']['distance'][1] <= data['fit']['distance'][0]
    assert set(data['targets']) == {'run_ticks_per_s', 'memory_100k_runs_30s', 'fit_wall_s'}
    assert 'run-ticks/s' in res.stderr
