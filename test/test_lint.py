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

"""ament-style lint of the repository: flake8, pep257 and copyright headers.

The same checks as ament_flake8, ament_pep257 and ament_copyright, run with the venv's
tools because the ament_lint packages are not published as wheels:

* flake8 with ament_flake8's configuration (in setup.cfg: 99 columns, Google import order
  via flake8-import-order, single quotes via flake8-quotes, ament's ignore list).
* pydocstyle with ament_pep257's "ament" convention (``--ignore`` D100-D107, D203, D212,
  D404) plus D213, D406 and D407. D212/D213 are a mutually exclusive pair: ament ignores
  D212 and so demands the summary on the second line, while this project puts it on the
  first line as PEP 257's own examples do. D406/D407 are numpydoc section underlines; the
  project writes Google-style ``Args:``/``Returns:`` sections.
* Every .py file in leg_controller/, test/, bench/, launch/, tools/ and setup.py starts
  (after an optional shebang line) with the licence header in .license_header.txt.

Self-tests run each checker on a deliberately bad file, so a checker that silently stopped
working (a missing plugin, a wrong config path) fails here instead of passing everything.
"""

import os
import pathlib
import subprocess
import sys
from typing import Iterator, List

import pydocstyle
import pytest

pytestmark = pytest.mark.slow

REPO = pathlib.Path(__file__).resolve().parent.parent
EXCLUDED_DIRS = {'.venv', 'build', 'install', 'log', '__pycache__', '.git', '.mypy_cache'}
HEADER_DIRS = ('leg_controller', 'test', 'bench', 'launch', 'tools')
PEP257_IGNORE = [
    'D100', 'D101', 'D102', 'D103', 'D104', 'D105', 'D106', 'D107', 'D203', 'D212', 'D404',
    'D213', 'D406', 'D407',
]


def _python_files(root: pathlib.Path) -> Iterator[pathlib.Path]:
    """Yield the .py files below ``root``, skipping venv, build and hidden folders."""
    for directory, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(
            d for d in dirnames if d not in EXCLUDED_DIRS and not d.startswith('.'))
        for name in sorted(filenames):
            if name.endswith('.py'):
                yield pathlib.Path(directory) / name


def _flake8(paths: List[str], cwd: pathlib.Path) -> 'subprocess.CompletedProcess[str]':
    return subprocess.run(
        [sys.executable, '-m', 'flake8', '--config', str(REPO / 'setup.cfg'),
         '--no-show-source', *paths],
        cwd=cwd, capture_output=True, text=True, timeout=240)


def _pep257_errors(paths: List[pathlib.Path]) -> List[str]:
    return [
        f'{error.filename}:{error.line} {error.code} {error.short_desc}'
        if isinstance(error, pydocstyle.Error) else f'{error}'
        for error in pydocstyle.check([str(p) for p in paths], ignore=PEP257_IGNORE)
    ]


def _header_problem(path: pathlib.Path, header: str) -> str:
    """Return '' if ``path`` starts with ``header`` (after a shebang), else a reason."""
    text = path.read_text(encoding='utf-8')
    if not text:
        return ''  # an empty file carries no code to license (ament_copyright skips it too)
    if text.startswith('#!'):
        text = text.split('\n', 1)[1] if '\n' in text else ''
    if not text.startswith(header):
        return f'{path}: does not start with the header of .license_header.txt'
    return ''


def test_flake8() -> None:
    result = _flake8(['.'], REPO)
    assert result.returncode == 0, f'flake8 found problems:\n{result.stdout}{result.stderr}'


def test_pep257() -> None:
    errors = _pep257_errors(list(_python_files(REPO)))
    assert not errors, 'pep257 problems:\n' + '\n'.join(errors)


def test_copyright_headers() -> None:
    header = (REPO / '.license_header.txt').read_text(encoding='utf-8')
    files = [REPO / 'setup.py']
    for name in HEADER_DIRS:
        if (REPO / name).is_dir():
            files.extend(_python_files(REPO / name))
    problems = [p for p in (_header_problem(f, header) for f in files) if p]
    assert len(files) > 5
    assert not problems, '\n'.join(problems)


def test_checkers_catch_violations(tmp_path: pathlib.Path) -> None:
    bad = tmp_path / 'bad_module.py'
    bad.write_text(
        '"""no period, double quotes"""\n'
        'import sys\n'
        'import os\n'
        'from leg_controller import qos\n'
        'import numpy\n\n'
        'NAME = "double"\n'
        f'LONG = {"1" * 100}\n\n\n'
        'def f():\n'
        '    """does things"""\n'
        '    return sys, os, numpy, qos\n',
        encoding='utf-8')
    result = _flake8([str(bad)], tmp_path)
    for code in ('Q000', 'E501', 'I100', 'I201', 'D400'):
        assert f' {code} ' in result.stdout, f'flake8 no longer reports {code}:\n{result.stdout}'

    pep257_codes = {e.split()[1] for e in _pep257_errors([bad])}
    assert {'D400', 'D403'} <= pep257_codes

    header = (REPO / '.license_header.txt').read_text(encoding='utf-8')
    assert _header_problem(bad, header)
    good = tmp_path / 'good.py'
    good.write_text('#!/usr/bin/env python3\n' + header + '\n"""Fine."""\n', encoding='utf-8')
    assert not _header_problem(good, header)
