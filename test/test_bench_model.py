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

"""The model benchmark's output contract, at tiny sizes (no timing is asserted)."""

import json
import pathlib
import subprocess
import sys

import pytest

pytestmark = pytest.mark.unit

REPO = pathlib.Path(__file__).resolve().parent.parent


def test_bench_model_smoke_writes_the_expected_json(tmp_path):
    out = tmp_path / 'model.json'
    res = subprocess.run([sys.executable, str(REPO / 'bench' / 'bench_model.py'), '--smoke',
                          '--out', str(out)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    data = json.loads(out.read_text(encoding='utf-8'))
    assert json.loads(res.stdout) == data  # stdout is the JSON (make bench captures it)
    thr = data['throughput']
    assert set(thr['simulator']) == {'1', '10', '100'}
    for row in thr['simulator'].values():
        assert row['ticks_per_s'] > 0 and row['ratio_to_per_leg_loop'] > 0
    assert thr['per_leg_loop']['ticks_per_s'] > 0
    assert thr['per_leg_loop']['bit_equal_to_simulator'] is True
    mem = data['memory']
    assert mem['trajectory_bytes_per_run_tick'] == 6 * (3 * 8 + 1)
    assert mem['tracemalloc_peak_bytes_per_run_tick'] >= mem['trajectory_bytes_per_run_tick']
    for key in ('over_batch', 'over_steps'):
        assert {'time_exponent', 'memory_exponent', 'points'} <= set(data['linearity'][key])
    assert len(data['targets']) == 2 and all('met' in t for t in data['targets'].values())
    assert 'ticks/s' in res.stderr  # the table
