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
      custom_data: {key: value} or null
      ros_distro: jazzy

The text is written by PyYAML's safe dumper (block style, keys in the order above);
the QoS maps come from :func:`leg_controller.bag.qos_yaml.qos_dicts`.
"""

from dataclasses import dataclass, field
import errno
import os
from pathlib import Path
from typing import Any, Dict, List, Sequence

import yaml

from leg_controller.bag.qos_yaml import qos_dicts, QosLike

METADATA_VERSION = 9
"""rosbag2 metadata version of Jazzy."""

ROS_DISTRO = 'jazzy'

_DUMPER = getattr(yaml, 'CSafeDumper', yaml.SafeDumper)


@dataclass
class TopicInfo:
    """One topic of ``topics_with_message_count``."""

    name: str
    type: str
    offered_qos_profiles: Sequence[QosLike]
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


def metadata_dict(info: BagInfo) -> Dict[str, Any]:
    """Return the ``metadata.yaml`` content of ``info`` as plain data."""
    # new maps at each use: PyYAML writes a map used twice as an anchor and an alias
    def duration() -> Dict[str, int]:
        return {'nanoseconds': int(info.duration_ns)}

    def start() -> Dict[str, int]:
        return {'nanoseconds_since_epoch': int(info.starting_time_ns)}

    topics = [{
        'topic_metadata': {
            'name': topic.name,
            'type': topic.type,
            'serialization_format': topic.serialization_format,
            'offered_qos_profiles': qos_dicts(topic.offered_qos_profiles),
            'type_description_hash': topic.type_description_hash,
        },
        'message_count': int(topic.message_count),
    } for topic in info.topics]
    return {'rosbag2_bagfile_information': {
        'version': METADATA_VERSION,
        'storage_identifier': 'mcap',
        'duration': duration(),
        'starting_time': start(),
        'message_count': info.message_count,
        'topics_with_message_count': topics,
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [info.file_name],
        'files': [{'path': info.file_name, 'starting_time': start(), 'duration': duration(),
                   'message_count': info.message_count}],
        'custom_data': {str(k): str(v) for k, v in info.custom_data.items()} or None,
        'ros_distro': ROS_DISTRO,
    }}


def render_metadata(info: BagInfo) -> str:
    """Return the text of ``metadata.yaml`` for ``info``."""
    # yaml.safe_dump's dumper, in C (libyaml) when PyYAML has it: the same text, many times
    # faster, and the writer rewrites this file after every chunk. width: no folding of
    # long custom_data strings.
    return str(yaml.dump(metadata_dict(info), Dumper=_DUMPER, sort_keys=False,
                         allow_unicode=True, width=2 ** 20))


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
