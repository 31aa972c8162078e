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

"""The test suite's own rules: tiers, no test file importing another, xdist domains.

Every test has exactly one tier marker (pytest.ini registers them, test/conftest.py refuses
a test without one: the hook is run here on small test files in a pytest of its own, with
the repository's pytest.ini and conftest.py); test files share rigs through helper modules
(bag_rig.py, leg_rig.py, ...), never by importing each other; under pytest-xdist every
worker has a ROS domain of its own.
"""

import ast
import json
import os
from pathlib import Path
import shutil
import subprocess
import sys
from typing import List

import pytest

pytestmark = pytest.mark.unit

TEST_DIR = Path(__file__).resolve().parent


def _pytest_on(tmp_path: Path, files: dict, *args: str,
               **env_vars: str) -> subprocess.CompletedProcess:
    """Run pytest (collection only unless ``args`` say otherwise) on ``files`` in ``tmp_path``.

    The directory gets the repository's pytest.ini and test/conftest.py, so the rules under
    test are the real ones.
    """
    shutil.copy(TEST_DIR.parent / 'pytest.ini', tmp_path / 'pytest.ini')
    shutil.copy(TEST_DIR / 'conftest.py', tmp_path / 'conftest.py')
    for name, text in files.items():
        (tmp_path / name).write_text(text, encoding='utf-8')
    env = {k: v for k, v in os.environ.items()
           if not k.startswith('PYTEST_') and k != 'ROS_DOMAIN_ID_OF_RUN'}
    env.update(env_vars)
    return subprocess.run([sys.executable, '-m', 'pytest', '-p', 'no:randomly',
                           '-o', 'testpaths=.', *args], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=120)


def test_an_unmarked_test_fails_the_collection_naming_it(tmp_path):
    proc = _pytest_on(tmp_path, {
        'test_marked.py': 'import pytest\npytestmark = pytest.mark.unit\n'
                          'def test_fine():\n    pass\n',
        'test_unmarked.py': 'def test_forgotten():\n    pass\n'
                            'def test_forgotten_too():\n    pass\n',
    }, '--collect-only', '-q')
    out = proc.stdout + proc.stderr
    assert proc.returncode == pytest.ExitCode.USAGE_ERROR, out
    assert 'every test needs exactly one tier marker (unit, node, graph, slow)' in out
    assert 'test_unmarked.py::test_forgotten: no tier marker' in out
    assert 'test_unmarked.py::test_forgotten_too: no tier marker' in out
    assert 'test_fine' not in out.split('every test needs')[1]
    # and nothing runs: the same files without --collect-only
    proc = _pytest_on(tmp_path, {}, '-q')
    assert proc.returncode == pytest.ExitCode.USAGE_ERROR, proc.stdout + proc.stderr
    assert 'passed' not in proc.stdout


def test_two_tiers_at_one_level_fail_and_a_test_mark_replaces_the_files_tier(tmp_path):
    proc = _pytest_on(tmp_path, {
        'test_two.py': 'import pytest\npytestmark = [pytest.mark.unit, pytest.mark.slow]\n'
                       'def test_both():\n    pass\n',
    }, '--collect-only', '-q')
    out = proc.stdout + proc.stderr
    assert proc.returncode == pytest.ExitCode.USAGE_ERROR, out
    assert 'test_two.py::test_both: several tier markers (slow, unit)' in out

    (tmp_path / 'test_two.py').unlink()
    check = ('def tiers(request):\n'
             '    return [m.name for m in request.node.iter_markers()\n'
             '            if m.name in ("unit", "node", "graph", "slow")]\n')
    mixed = ('import pytest\npytestmark = pytest.mark.unit\n' + check
             + 'def test_pure(request):\n    assert tiers(request) == ["unit"]\n'
             '@pytest.mark.graph\ndef test_processes(request):\n'
             '    assert tiers(request) == ["graph"]\n'
             '@pytest.mark.parametrize("x", [1, pytest.param(2, marks=pytest.mark.node)])\n'
             'def test_param(request, x):\n'
             '    assert tiers(request) == ["unit" if x == 1 else "node"]\n')
    proc = _pytest_on(tmp_path, {'test_mixed.py': mixed}, '-q')
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert '4 passed' in proc.stdout
    proc = _pytest_on(tmp_path, {}, '-v', '-m', 'node or graph')  # what -m sees
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert sorted(line.split()[0] for line in proc.stdout.splitlines()
                  if line.startswith('test_mixed.py::')) == [
        'test_mixed.py::test_param[2]', 'test_mixed.py::test_processes']


def test_an_unregistered_marker_is_an_error(tmp_path):
    proc = _pytest_on(tmp_path, {
        'test_typo.py': 'import pytest\npytestmark = pytest.mark.unti\n'
                        'def test_a():\n    pass\n',
    }, '--collect-only', '-q')
    assert proc.returncode != 0
    assert "'unti' not found in `markers` configuration option" in proc.stdout + proc.stderr


def _imported_modules(path: Path) -> List[str]:
    """Return every module ``path`` imports, at any level (inside functions too)."""
    names = []
    for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'), str(path))):
        if isinstance(node, ast.Import):
            names.extend(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            names.append(node.module)
    return names


def test_no_test_file_imports_another():
    test_modules = {p.stem for p in TEST_DIR.glob('test_*.py')}
    offenders = [f'{p.name} imports {name}' for p in sorted(TEST_DIR.glob('*.py'))
                 for name in _imported_modules(p) if name.split('.')[0] in test_modules]
    assert len(test_modules) > 50
    assert not offenders, 'share rigs through a helper module or conftest.py instead:\n' \
        + '\n'.join(offenders)


def test_the_import_check_sees_imports_inside_functions(tmp_path):
    f = tmp_path / 'test_x.py'
    f.write_text('import os\n\ndef test_a():\n    from test_y import rig  # noqa\n')
    assert _imported_modules(f) == ['os', 'test_y']


def test_xdist_workers_get_ros_domains_of_their_own(tmp_path):
    probe = ('import json, os, pytest, time\npytestmark = pytest.mark.unit\n'
             '@pytest.mark.parametrize("i", range(4))\n'
             'def test_domain(i):\n'
             '    time.sleep(0.3)  # both workers get tests\n'
             '    with open(f"domain_{i}.json", "w") as f:\n'
             '        json.dump([os.environ["PYTEST_XDIST_WORKER"],'
             ' os.environ["ROS_DOMAIN_ID"]], f)\n')
    # the run's domain (here the caller's), then 10 further per worker, modulo 100 in 1..100
    proc = _pytest_on(tmp_path, {'test_probe.py': probe}, '-q', '-n', '2', ROS_DOMAIN_ID='95')
    assert proc.returncode == 0, proc.stdout + proc.stderr
    seen = dict(json.loads(p.read_text()) for p in tmp_path.glob('domain_*.json'))
    assert seen == {'gw0': '95', 'gw1': '5'}
