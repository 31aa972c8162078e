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

"""The touch-down benchmark's output contract, at its smoke size (1 s walks)."""

import json
import pathlib
import subprocess
import sys

import pytest

pytestmark = pytest.mark.unit

REPO = pathlib.Path(__file__).resolve().parent.parent


def test_bench_touchdown_smoke_writes_the_expected_json(tmp_path) -> None:
    out = tmp_path / 'touchdown.json'
    res = subprocess.run([sys.executable, str(REPO / 'bench' / 'bench_touchdown.py'),
                          '--smoke', '--out', str(out)], capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    data = json.loads(out.read_text(encoding='utf-8'))
    assert json.loads(res.stdout) == data  # stdout is the JSON (make bench captures it)
    runs = {row['condition']: row for row in data['runs']}
    assert set(runs) == {'off', 'on', 'on_progress_0'}
    for row in runs.values():
        assert row['replay_equal'] is True  # simulate(contacts=) reproduces the legs
        assert row['swings'] > 0 and row['speed_mm_s'] == row['speed_mm_s']  # not NaN
    assert runs['off']['contact_touchdowns'] == 0  # off: only the threshold ends swings
    # progress 0: contact at lift-off ends nearly every swing
    assert runs['on_progress_0']['contact_touchdowns'] > 0.9 * runs['on_progress_0']['swings']
    assert 'replay' in res.stderr  # the table
