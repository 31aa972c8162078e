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

"""The package's layers (``.importlinter``) hold, and no import cycle exists.

Both read every import statement of a module, also one inside a function (grimp, the
graph behind import-linter, parses the whole syntax tree), so a function-level import
cannot hide a cycle or a layer violation.
"""

import pathlib
import subprocess
import sys
from typing import Dict, Iterable, List, Set

import grimp
import pytest

pytestmark = pytest.mark.unit

REPO = pathlib.Path(__file__).resolve().parent.parent
LINT_IMPORTS = pathlib.Path(sys.executable).with_name('lint-imports')


def strongly_connected(modules: Iterable[str],
                       imported_by: Dict[str, Set[str]]) -> List[List[str]]:
    """Return every import cycle: the strongly connected sets of two or more modules."""
    index: Dict[str, int] = {}
    low: Dict[str, int] = {}
    stack: List[str] = []
    on_stack: Set[str] = set()
    cycles: List[List[str]] = []
    for root in sorted(modules):
        if root in index:
            continue
        # Iterative Tarjan: (module, iterator over what it imports).
        work = [(root, iter(sorted(imported_by.get(root, ()))))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            v, children = work[-1]
            advanced = False
            for w in children:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(imported_by.get(w, ())))))
                    advanced = True
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            if advanced:
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[v])
            if low[v] == index[v]:
                component = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    component.append(w)
                    if w == v:
                        break
                if len(component) > 1:
                    cycles.append(sorted(component))
    return cycles


def _package_graph() -> Dict[str, Set[str]]:
    graph = grimp.build_graph('leg_controller', cache_dir=None)
    return {m: set(graph.find_modules_directly_imported_by(m)) for m in graph.modules}


def test_the_cycle_finder_finds_a_cycle_and_nothing_else():
    imports = {'a': {'b'}, 'b': {'c'}, 'c': {'a', 'd'}, 'd': set(), 'e': {'d'}}
    assert strongly_connected(imports, imports) == [['a', 'b', 'c']]
    assert strongly_connected(['d', 'e'], {'e': {'d'}}) == []


def test_grimp_sees_imports_inside_functions():
    graph = grimp.build_graph('leg_controller', cache_dir=None)
    # cli.run imports the run application only when the subcommand runs.
    details = graph.get_import_details(importer='leg_controller.cli.run',
                                       imported='leg_controller.app.bringup')
    assert details, 'the function-level import of leg_controller.app.bringup is not seen'


def test_no_import_cycle_in_the_package():
    imports = _package_graph()
    cycles = strongly_connected(imports, imports)
    assert cycles == [], 'import cycles (module level or inside functions): ' + '; '.join(
        ' <-> '.join(c) for c in cycles)


def test_the_layer_contract_holds():
    if not LINT_IMPORTS.exists():
        pytest.fail(f'{LINT_IMPORTS} is missing: run make bootstrap (import-linter)')
    result = subprocess.run([str(LINT_IMPORTS), '--config', str(REPO / '.importlinter'),
                             '--no-cache'], cwd=REPO, capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'Contracts: 3 kept, 0 broken.' in result.stdout


def test_the_layer_contract_rejects_an_upward_import(tmp_path):
    """A copy of the contract on a small package with one import up a layer is broken."""
    pkg = tmp_path / 'toy'
    (pkg / 'model').mkdir(parents=True)
    (pkg / 'nodes').mkdir()
    for init in (pkg, pkg / 'model', pkg / 'nodes'):
        (init / '__init__.py').write_text('')
    (pkg / 'nodes' / 'node.py').write_text('from toy.model import core\n')
    (pkg / 'model' / 'core.py').write_text('def f():\n    from toy.nodes import node\n')
    config = tmp_path / '.importlinter'
    config.write_text('[importlinter]\nroot_package = toy\n\n'
                      '[importlinter:contract:layers]\nname = toy layers\ntype = layers\n'
                      'containers = toy\nlayers =\n    nodes\n    model\n')
    result = subprocess.run([str(LINT_IMPORTS), '--config', str(config), '--no-cache'],
                            cwd=tmp_path, capture_output=True, text=True, timeout=120,
                            env={'PYTHONPATH': str(tmp_path), 'PATH': '/usr/bin:/bin'})
    assert result.returncode == 1, result.stdout + result.stderr
    assert 'toy.model.core -> toy.nodes.node' in result.stdout
