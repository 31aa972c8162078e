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

"""The ablation benchmark's output contract, at the smoke size (no timing is asserted)."""

import json
import pathlib
import subprocess
import sys

import pytest

from leg_controller.experiments.ablation import CONDITION_NAMES

pytestmark = pytest.mark.unit

REPO = pathlib.Path(__file__).resolve().parent.parent


def test_bench_ablation_smoke_writes_the_expected_json(tmp_path) -> None:
    out = tmp_path / 'ablation.json'
    res = subprocess.run([sys.executable, str(REPO / 'bench' / 'bench_ablation.py'), '--smoke',
                          '--out', str(out)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    data = json.loads(out.read_text(encoding='utf-8'))
    assert json.loads(res.stdout) == data  # stdout is the JSON (make bench captures it)
    assert [r['condition'] for r in data['summary']] == list(CONDITION_NAMES)
    assert data['timing']['tripod']['ratio_to_tripod'] == 1.0
    for name in CONDITION_NAMES:
        assert data['timing'][name]['cpu_s_per_walk'] > 0
        assert data['timing'][name]['wall_s_per_walk'] > 0
    for row in data['summary']:
        assert row['starts'] == 1 and row['vr_vp'] == 0.5
        assert row['commanded_speed_mm_s'] == 150.0
    assert 'ratio_to_tripod' in res.stderr  # the table
