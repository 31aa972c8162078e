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

"""``metadata.yaml`` of a bag directory, in the layout rosbag2 for Jazzy writes (version 9).

Layout (keys in rosbag2's order)::

    rosbag2_bagfile_information:
      version: 9
      storage_identifier: mcap
      duration: {nanoseconds}            # last minus first log time
      starting_time: {nanoseconds_since_epoch}   # first log time
      message_count
      topics_with_message_count:         # one entry per topic
        - topic_metadata: {name, type, serialization_format: cdr,
                           offered_qos_profiles: [ ...maps... ], type_description_hash}
          message_count
      compression_format: ''             # chunk compression is inside the MCAP file
      compression_mode: ''
      relative_file_paths: [<name>_0.mcap]
      files: [{path, starting_time, duration, message_count}]
      custom_data: {key: value} or ~
      ros_distro: jazzy

The text is emitted here (block style, two-space indentation like yaml-cpp), so the writer
needs no YAML library; strings are quoted whenever a plain scalar would read back as
something else.
"""

from dataclasses import dataclass, field
import errno
import os
from pathlib import Path
import re
from typing import Dict, List, Sequence

from leg_controller.bag.qos_yaml import qos_lines, QosDict

METADATA_VERSION = 9
"""rosbag2 metadata version of Jazzy."""

ROS_DISTRO = 'jazzy'

_PLAIN = re.compile(r'^[A-Za-z_/][A-Za-z0-9_./:+-]*$')
_RESERVED = frozenset(('true', 'false', 'yes', 'no', 'on', 'off', 'null', 'y', 'n'))


def yaml_string(value: str) -> str:
    """Return ``value`` as a YAML scalar that reads back as exactly this string."""
    if _PLAIN.match(value) and value.lower() not in _RESERVED:
        return value
    out = ['"']
    for char in value:
        if char == '"':
            out.append('\\"')
        elif char == '\\':
            out.append('\\\\')
        elif char == '\n':
            out.append('\\n')
        elif char == '\t':
            out.append('\\t')
        elif not char.isprintable():
            code = ord(char)
            out.append(f'\\u{code:04x}' if code <= 0xFFFF else f'\\U{code:08x}')
        else:
            out.append(char)
    out.append('"')
    return ''.join(out)


@dataclass
class TopicInfo:
    """One topic of ``topics_with_message_count``."""

    name: str
    type: str
    offered_qos_profiles: List[QosDict]
    type_description_hash: str = ''
    message_count: int = 0
    serialization_format: str = 'cdr'


@dataclass
class BagInfo:
    """What ``metadata.yaml`` says (times in ns)."""

    file_name: str
    topics: List[TopicInfo]
    starting_time_ns: int = 0
    duration_ns: int = 0
    custom_data: Dict[str, str] = field(default_factory=dict)

    @property
    def message_count(self) -> int:
        """Return the total message count of all topics."""
        return sum(topic.message_count for topic in self.topics)


def _indent(lines: Sequence[str], spaces: int) -> List[str]:
    pad = ' ' * spaces
    return [pad + line for line in lines]


def render_metadata(info: BagInfo) -> str:
    """Return the text of ``metadata.yaml`` for ``info``."""
    lines = ['rosbag2_bagfile_information:']
    body = [
        f'version: {METADATA_VERSION}',
        'storage_identifier: mcap',
        'duration:',
        f'  nanoseconds: {int(info.duration_ns)}',
        'starting_time:',
        f'  nanoseconds_since_epoch: {int(info.starting_time_ns)}',
        f'message_count: {info.message_count}',
    ]
    if info.topics:
        body.append('topics_with_message_count:')
        for topic in info.topics:
            entry = [
                '- topic_metadata:',
                f'    name: {yaml_string(topic.name)}',
                f'    type: {yaml_string(topic.type)}',
                f'    serialization_format: {yaml_string(topic.serialization_format)}',
            ]
            qos = qos_lines(topic.offered_qos_profiles)
            if qos:
                entry.append('    offered_qos_profiles:')
                entry.extend(_indent(qos, 6))
            else:
                entry.append('    offered_qos_profiles: []')
            entry.append(f'    type_description_hash: {yaml_string(topic.type_description_hash)}')
            entry.append(f'  message_count: {int(topic.message_count)}')
            body.extend(_indent(entry, 2))
    else:
        body.append('topics_with_message_count: []')
    body += [
        'compression_format: ""',
        'compression_mode: ""',
        'relative_file_paths:',
        f'  - {yaml_string(info.file_name)}',
        'files:',
        f'  - path: {yaml_string(info.file_name)}',
        '    starting_time:',
        f'      nanoseconds_since_epoch: {int(info.starting_time_ns)}',
        '    duration:',
        f'      nanoseconds: {int(info.duration_ns)}',
        f'    message_count: {info.message_count}',
    ]
    if info.custom_data:
        body.append('custom_data:')
        for key, value in info.custom_data.items():
            body.append(f'  {yaml_string(str(key))}: {yaml_string(str(value))}')
    else:
        body.append('custom_data: ~')
    body.append(f'ros_distro: {ROS_DISTRO}')
    lines.extend(_indent(body, 2))
    return '\n'.join(lines) + '\n'


def write_metadata(directory: Path, info: BagInfo) -> Path:
    """Write ``<directory>/metadata.yaml`` atomically (temp file + rename); return its path."""
    path = Path(directory) / 'metadata.yaml'
    tmp = path.with_name('.metadata.yaml.tmp')
    data = render_metadata(info).encode('utf-8')
    try:
        with open(tmp, 'wb') as stream:
            stream.write(data)
            stream.flush()
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        # A full disk has no room for a second copy; the old file's blocks are enough for
        # the new text if it is not longer than what they hold: overwrite in place then.
        if exc.errno != errno.ENOSPC or not path.exists() \
                or len(data) > os.stat(path).st_blocks * 512:
            raise
        with open(path, 'r+b') as stream:
            stream.write(data)
            stream.truncate()
            stream.flush()
    return path
