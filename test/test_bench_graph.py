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

"""The graph benchmarks print one JSON document on stdout, nothing else.

``bench/bench_graph.py`` was split into ``bench_pingpong.py``, ``bench_lockstep.py``,
``bench_realtime.py`` and ``bench_micro.py`` (shared code in ``bench/graphbench.py``); the
old script is a deprecated wrapper with the old flags and document. Only the cheap
measurements (ping-pong and micro costs) run here, so the check stays fast; the structure
of the document (machine info, targets, notes) is the same in a full run, and the lockstep
and realtime targets are checked on a document where nothing was measured. No timing is
asserted: the numbers depend on the machine and its load.
"""

import importlib
import json
import os
import pathlib
import subprocess
import sys
from typing import Any, Dict, List

import pytest

pytestmark = pytest.mark.graph

REPO = pathlib.Path(__file__).resolve().parent.parent


def _run(script: str, *args: str) -> subprocess.CompletedProcess:
    domain = int(os.environ['ROS_DOMAIN_ID'])
    return subprocess.run(
        [sys.executable, str(REPO / 'bench' / script), '--quick', '--domain-base', str(domain),
         *args], capture_output=True, text=True, timeout=120, cwd=REPO)


def _check_head(doc: Dict[str, Any], benchmark: str) -> None:
    assert doc['benchmark'] == benchmark and doc['quick'] is True
    for key in ('nproc', 'python', 'loadavg_before', 'loadavg_after'):
        assert key in doc['machine'], key
    assert doc['failed'] == []
    assert all('met' in t for t in doc['targets'])
    assert doc['notes']


def _check_pingpong(doc: Dict[str, Any]) -> None:
    for key in ('pingpong', 'pingpong_end'):
        assert doc[key]['round_trips_per_s'] > 0, doc[key]
        assert len(doc[key]['repeats']) == 3
    assert doc['pingpong_reference_round_trips_per_s'] > 0


def test_quick_pingpong_prints_json_with_the_expected_keys() -> None:
    proc = _run('bench_pingpong.py')
    assert proc.returncode == 0, proc.stderr[-3000:]
    doc = json.loads(proc.stdout)  # stdout is exactly one JSON document
    _check_head(doc, 'pingpong')
    _check_pingpong(doc)
    assert doc['pingpong_events_executor']['executor'] == 'EventsExecutor'
    assert 'ping-pong benchmark' in proc.stderr  # the human table goes to stderr


def test_quick_micro_prints_json_with_the_expected_keys() -> None:
    proc = _run('bench_micro.py')
    assert proc.returncode == 0, proc.stderr[-3000:]
    doc = json.loads(proc.stdout)
    _check_head(doc, 'micro')
    assert doc['micro']['local_hop_us'] > 0
    assert doc['micro']['leg_tick_python_us'] > 0
    assert 'micro benchmark' in proc.stderr


def _bench_module(name: str) -> Any:
    sys.path.insert(0, str(REPO / 'bench'))
    try:
        return importlib.import_module(name)
    finally:
        sys.path.remove(str(REPO / 'bench'))


def test_lockstep_and_realtime_targets_are_listed_unmeasured() -> None:
    doc: Dict[str, Any] = {'lockstep': {}, 'realtime': {'200_hz': {'error': 'x'}}}
    targets: List[Dict[str, Any]] = (_bench_module('bench_lockstep').targets(doc)
                                     + _bench_module('bench_realtime').targets(doc))
    names = [t['name'] for t in targets]
    assert any('lockstep' in n for n in names) and any('realtime 200_hz' in n for n in names)
    assert all(t['met'] is None for t in targets)


def test_old_script_keeps_its_flags_and_document_with_a_deprecation() -> None:
    proc = _run('bench_graph.py', '--only', 'micro')
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert 'bench_graph.py is deprecated' in proc.stderr
    doc = json.loads(proc.stdout)
    _check_head(doc, 'graph')
    assert doc['micro']['local_hop_us'] > 0
    assert doc['pingpong'] == {} and doc['lockstep'] == {} and doc['realtime'] == {}
    names = [t['name'] for t in doc['targets']]
    assert any('lockstep' in n for n in names)
    assert 'graph benchmark' in proc.stderr
    bad = _run('bench_graph.py', '--only', 'pingpong,nonsense')
    assert bad.returncode == 2 and 'unknown nonsense' in bad.stderr
