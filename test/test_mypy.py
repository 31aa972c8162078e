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

"""Static type check of the pure layers with the [mypy] configuration of setup.cfg."""

import pathlib
import subprocess
import sys
from typing import List

import pytest

pytestmark = pytest.mark.slow

REPO = pathlib.Path(__file__).resolve().parent.parent
TYPED_PACKAGES = ['leg_controller/schema.py', 'leg_controller/model', 'leg_controller/topics.py',
                  'leg_controller/kinematics', 'leg_controller/sim', 'leg_controller/bag',
                  'leg_controller/analysis', 'leg_controller/runtime',
                  'leg_controller/experiments', 'leg_controller/tables.py',
                  'leg_controller/supervisor.py']
"""Everything below the nodes (the pure layers of .importlinter) and the supervisor."""


def _mypy(paths: List[str]) -> 'subprocess.CompletedProcess[str]':
    return subprocess.run(
        [sys.executable, '-m', 'mypy', '--config-file', str(REPO / 'setup.cfg'),
         '--cache-dir', str(REPO / 'build' / 'mypy_cache'), *paths],
        cwd=REPO, capture_output=True, text=True, timeout=280)


def test_model_is_fully_typed() -> None:
    result = _mypy(TYPED_PACKAGES)
    assert result.returncode == 0, f'mypy:\n{result.stdout}{result.stderr}'


def test_mypy_config_rejects_untyped_code(tmp_path: pathlib.Path) -> None:
    bad = tmp_path / 'untyped.py'
    bad.write_text(
        'def half(x):\n'
        '    return x / 2\n\n\n'
        'def count() -> int:\n'
        "    return 'three'  # type: ignore\n"
        "\n\nVALUE: int = 'x'  # type: ignore[assignment]\n"
        'OTHER: int = 1  # type: ignore\n',
        encoding='utf-8')
    result = _mypy([str(bad)])
    assert result.returncode != 0
    assert 'Function is missing a type annotation' in result.stdout
    assert 'Unused "type: ignore" comment' in result.stdout
