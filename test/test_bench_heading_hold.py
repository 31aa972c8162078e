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

"""The heading-hold benchmark's output contract, at the smoke size (no timing is asserted)."""

import json
import pathlib
import subprocess
import sys

import pytest

pytestmark = pytest.mark.unit

REPO = pathlib.Path(__file__).resolve().parent.parent


def test_bench_heading_hold_smoke_writes_the_expected_json(tmp_path) -> None:
    out = tmp_path / 'heading_hold.json'
    res = subprocess.run([sys.executable, str(REPO / 'bench' / 'bench_heading_hold.py'),
                          '--smoke', '--out', str(out)], capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    data = json.loads(out.read_text(encoding='utf-8'))
    assert json.loads(res.stdout) == data  # stdout is the JSON (make bench captures it)
    assert [(s['vr_vp'], s['hold']) for s in data['summary']] == [(0.5, 'off'), (0.5, 'on')]
    assert data['timing']['off']['ratio_to_off'] == 1.0
    assert data['timing']['on']['cpu_s_per_walk'] > 0
    for walk in data['walks']:
        assert walk['commanded_speed_mm_s'] == 150.0 and not walk['fell']
    assert 'ratio_to_off' in res.stderr  # the table
