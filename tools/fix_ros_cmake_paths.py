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

"""Point the ROS wheels' CMake exports at this interpreter's Python and NumPy headers.

The ``ros-*`` message wheels ship ``share/<pkg>/cmake/*_rosidl_generator_pyExport.cmake``
files whose ``INTERFACE_INCLUDE_DIRECTORIES`` still name the machine that built them
(``/opt/python/cp311-cp311/include/python3.11`` and ``.../numpy/_core/include``). CMake's
generate step fails on those missing directories when an interface package (such as
``coordinator_msgs``) links against them. This script rewrites every such entry to
``sysconfig``'s include directory and ``numpy.get_include()`` of the running interpreter.

It is idempotent (a rewritten file is left as it is) and must run again after any
``pip install`` that adds or reinstalls a message wheel; ``tools/bootstrap.sh`` runs it
every time. Run it with the venv's interpreter: ``.venv/bin/python tools/fix_ros_cmake_paths.py``.
"""

import argparse
import pathlib
import re
import sys
import sysconfig
from typing import List, Optional

import numpy

_PROPERTY_RE = re.compile(r'(INTERFACE_INCLUDE_DIRECTORIES\s+")([^"]*)(")')
_PYTHON_INCLUDE_RE = re.compile(r'.*/include/python\d+\.\d+[a-z]*/?$')
_NUMPY_INCLUDE_RE = re.compile(r'.*/numpy/(_core|core)/include/?$')


def _rewrite_entry(entry: str, python_include: str, numpy_include: str) -> str:
    """Return ``entry`` mapped to this interpreter's header directory if it names one."""
    if _PYTHON_INCLUDE_RE.match(entry):
        return python_include
    if _NUMPY_INCLUDE_RE.match(entry):
        return numpy_include
    return entry


def fix_file(path: pathlib.Path, python_include: str, numpy_include: str) -> bool:
    """Rewrite the include directories in one export file; return True if it changed."""
    text = path.read_text(encoding='utf-8')

    def _replace(match: 're.Match[str]') -> str:
        entries = match.group(2).split(';')
        fixed = [_rewrite_entry(e, python_include, numpy_include) for e in entries]
        return match.group(1) + ';'.join(fixed) + match.group(3)

    new_text = _PROPERTY_RE.sub(_replace, text)
    if new_text == text:
        return False
    path.write_text(new_text, encoding='utf-8')
    return True


def main(argv: Optional[List[str]] = None) -> int:
    """Fix every ``*_rosidl_generator_pyExport.cmake`` below ``<prefix>/share``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        '--prefix', type=pathlib.Path, default=pathlib.Path(sys.prefix),
        help='ROS prefix (the venv) whose share/ holds the exports (default: sys.prefix)')
    args = parser.parse_args(argv)
    python_include = sysconfig.get_paths()['include']
    numpy_include = numpy.get_include()
    if not (pathlib.Path(python_include) / 'Python.h').is_file():
        print(f'error: {python_include}/Python.h not found: install the Python development '
              'headers (Debian: apt-get install python3.11-dev)', file=sys.stderr)
        return 1
    share = args.prefix / 'share'
    if not share.is_dir():
        print(f'error: {share} does not exist: is {args.prefix} a venv with the ROS wheels?',
              file=sys.stderr)
        return 1
    changed = 0
    checked = 0
    for path in sorted(share.glob('*/cmake/*_rosidl_generator_pyExport.cmake')):
        checked += 1
        if fix_file(path, python_include, numpy_include):
            changed += 1
    print(f'fix_ros_cmake_paths: {checked} export files checked, {changed} rewritten '
          f'(python: {python_include}, numpy: {numpy_include})')
    return 0


if __name__ == '__main__':
    sys.exit(main())
