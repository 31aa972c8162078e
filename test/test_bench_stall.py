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

"""The stall benchmark's output contract, at tiny sizes, and its counting."""

import json
import pathlib
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / 'bench'))

from bench_stall import overlaps_after_freeze, overlaps_with_stale_neighbours  # noqa: E402,I100

from leg_controller.model import Params  # noqa: E402,I100

pytestmark = pytest.mark.unit


def test_bench_stall_smoke_writes_the_expected_json(tmp_path):
    out = tmp_path / 'stall.json'
    res = subprocess.run([sys.executable, str(REPO / 'bench' / 'bench_stall.py'), '--smoke',
                          '--out', str(out)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    data = json.loads(out.read_text(encoding='utf-8'))
    assert json.loads(res.stdout) == data
    assert [r['freeze_ms'] for r in data['freezes']] == [0.0, 150.0]
    assert data['freezes'][1]['freeze_ticks'] == 30
    assert 'runs with overlap' in res.stderr
    assert [r['delay_ticks'] for r in data['stale']['delays']] == [1, 5]
    assert 'stale neighbour states' in res.stderr


def test_a_150_ms_stall_of_one_leg_makes_the_reference_model_overlap():
    """The model limit behind the realtime test's tolerance (test_graph_realtime.py).

    Found by trying legs and start ticks: L1 frozen for 30 ticks (150 ms) from tick 800
    (4 s); the same walk undisturbed has no overlap.
    """
    params = Params()
    assert overlaps_after_freeze(params, 'L1', 800, 0) == 0
    assert overlaps_after_freeze(params, 'L1', 800, 30) >= 1


def test_neighbour_states_five_ticks_old_make_the_model_overlap_four_do_not():
    """The model limit behind ``max_lead_ticks`` = 4 (node_params.py, bench/README.md).

    Found by trying seeds (bench_stall.py's ``stale`` part, 16 and 48 starts): start seed
    2 walks without overlap with states 1 (the reference) or 4 ticks old, and overlaps
    with states 5 ticks old.
    """
    params = Params()
    assert overlaps_with_stale_neighbours(params, 1, 2) == 0
    assert overlaps_with_stale_neighbours(params, 4, 2) == 0
    assert overlaps_with_stale_neighbours(params, 5, 2) >= 1
