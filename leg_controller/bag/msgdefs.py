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

"""Full ``ros2msg`` schema text of a message type, built from the installed ``.msg`` files.

The text is what rosbag2's MCAP storage plugin stores as a schema: the ``.msg`` file of the
type verbatim, then, depth first, for every type it depends on that has not appeared yet, a
newline, a line of 80 ``=``, a line ``MSG: <pkg>/<Type>`` and that type's
``.msg`` text, recursively. The dependencies of one file are visited in sorted order of
their names (rosbag2 keeps them in a ``std::set``). A field type without a package refers to
the same package, except ``Header``, which means ``std_msgs/Header``. The fields are read
with ``rosbags``' ``.msg`` parser.

``rosbags`` also generates a ``ros2msg`` text from its type store (``generate_msgdef``), but
not this one: it drops the comments (units and meanings of our fields) and orders the
dependencies by first use, while rosbag2 keeps each file verbatim in sorted order. Its
``hash_rihs01`` agrees with the ``RIHS01`` hash that rosidl installs (tested), which is read
here from the ``.json`` next to the ``.msg`` file, so no type store is needed.

``.msg`` files are found as ``<share>/<pkg>/msg/<Type>.msg``, where ``<share>`` is the
package's share directory from ``ament_index_python`` when importable, otherwise the
``share`` folder of each prefix in ``AMENT_PREFIX_PATH`` and of the running interpreter's
prefix (a venv with the ROS wheels is such a prefix).
"""

import functools
import json
import os
from pathlib import Path
import re
import sys
from typing import Any, cast, Dict, List, Optional, Set, Tuple

from rosbags.interfaces import Nodetype
from rosbags.typesys import get_types_from_msg, TypesysError
from rosbags.typesys.msg import denormalize_msgtype

SEPARATOR = '=' * 80
"""The line between two definitions in a ``ros2msg`` schema."""

_TYPE_NAME = re.compile(r'^([A-Za-z][A-Za-z0-9_]*)/(?:msg/)?([A-Za-z][A-Za-z0-9_]*)$')


class MessageDefinitionError(LookupError):
    """A type name is malformed or its ``.msg`` file (or a dependency's) cannot be found."""


def split_type_name(type_name: str) -> Tuple[str, str]:
    """Return ``(package, Type)`` of ``pkg/msg/Type`` or ``pkg/Type``."""
    match = _TYPE_NAME.match(type_name)
    if match is None:
        raise MessageDefinitionError(
            f'message type {type_name!r} is not of the form pkg/msg/Type or pkg/Type')
    return match.group(1), match.group(2)


def _share_candidates(package: str) -> List[Path]:
    """Return the share directories of ``package`` that may hold its ``msg`` folder."""
    candidates: List[Path] = []
    try:
        from ament_index_python.packages import get_package_share_directory
        from ament_index_python.packages import PackageNotFoundError
    except ImportError:  # no ament index: fall back to the prefix search below
        pass
    else:
        try:
            candidates.append(Path(get_package_share_directory(package)))
        except (PackageNotFoundError, ValueError, OSError):
            pass  # not in the index, or AMENT_PREFIX_PATH unset (OSError)
    prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    prefixes.append(sys.prefix)
    for prefix in prefixes:
        candidates.append(Path(prefix) / 'share' / package)
    return candidates


@functools.lru_cache(maxsize=None)
def find_msg_file(package: str, type_base: str) -> Path:
    """Return the path of ``<package>/msg/<type_base>.msg``; raise if it is not installed."""
    tried = []
    for share in _share_candidates(package):
        path = share / 'msg' / f'{type_base}.msg'
        if path.is_file():
            return path
        tried.append(str(path))
    raise MessageDefinitionError(
        f'no definition of {package}/msg/{type_base}: none of {", ".join(tried)} exists '
        '(is the package installed and AMENT_PREFIX_PATH set?)')


def field_types(text: str, package: str) -> Set[str]:
    """Return the message types the fields of a ``.msg`` text use, as rosbag2 names them.

    The text is parsed by ``rosbags``' ``.msg`` parser (constants, comments, arrays, bounds;
    a type without a package is of ``package``, ``Header`` is ``std_msgs/Header``); names
    are returned without ``/msg/`` (``std_msgs/Header``), as rosbag2 writes them.

    Raises:
        MessageDefinitionError: the text is not a valid ``.msg`` definition.

    """
    try:
        parsed = get_types_from_msg(text, f'{package}/msg/Parsed')
    except TypesysError as exc:
        raise MessageDefinitionError(f'not a valid .msg definition of package {package}: '
                                     f'{exc}') from None
    types: Set[str] = set()
    for _constants, fields in parsed.values():
        for _name, desc in fields:
            node, arg = cast(Tuple[Nodetype, Any], desc)
            if node in (Nodetype.ARRAY, Nodetype.SEQUENCE):  # arg: (element type, size)
                node, arg = arg[0]
            if node == Nodetype.NAME:
                types.add(denormalize_msgtype(str(arg)))
    return types


def _read(type_name: str) -> Tuple[str, str]:
    """Return ``(package, text)`` of the ``.msg`` file of ``type_name``."""
    package, base = split_type_name(type_name)
    return package, find_msg_file(package, base).read_text(encoding='utf-8')


@functools.lru_cache(maxsize=None)
def message_definition(type_name: str) -> str:
    """Return the full ``ros2msg`` schema text of ``type_name`` (``pkg/msg/Type``).

    Raises:
        MessageDefinitionError: the name is malformed or a definition is not installed.

    """
    seen: Set[str] = set()

    def append(name: str, depth: int) -> str:
        if depth > 50:
            raise MessageDefinitionError(f'definition of {type_name} nests deeper than 50')
        package, text = _read(name)
        result = text
        for dependency in sorted(field_types(text, package)):
            if dependency in seen:
                continue
            seen.add(dependency)
            result += f'\n{SEPARATOR}\nMSG: {dependency}\n' + append(dependency, depth + 1)
        return result

    return append(type_name, 0)


@functools.lru_cache(maxsize=None)
def type_description_hash(type_name: str) -> str:
    """Return the ``RIHS01_...`` hash of ``type_name`` from its installed ``.json``, or ''.

    rosidl writes ``<share>/<pkg>/msg/<Type>.json`` next to the ``.msg`` file; its
    ``type_hashes`` list starts with the type itself. A missing or unreadable file gives ''
    (rosbag2 also writes '' when it does not know the hash).
    """
    package, base = split_type_name(type_name)
    try:
        path = find_msg_file(package, base).with_suffix('.json')
        data = json.loads(path.read_text(encoding='utf-8'))
    except (MessageDefinitionError, OSError, ValueError):
        return ''
    wanted = f'{package}/msg/{base}'
    hashes: Optional[List[Dict[str, str]]] = data.get('type_hashes')
    for entry in hashes or []:
        if entry.get('type_name') == wanted:
            return str(entry.get('hash_string', ''))
    return ''
