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

"""Make a bag whole again after its writer was killed (``hexapod recover BAG``).

A killed :class:`~leg_controller.bag.writer.BagWriter` leaves an MCAP file whose closed
chunks are complete but which lacks the last chunk, the summary and the footer. ``recover``
reads the file front to back, keeps every schema, channel and message up to the first
incomplete record, and writes a complete bag of them in place: the new MCAP file (same
name) and a new ``metadata.yaml`` with the true counts, keeping the ``custom_data`` of the
``metadata.yaml`` the writer left behind. The damaged file is kept next to it as
``<name>.mcap.damaged`` (not listed in ``metadata.yaml``, so readers ignore it).
"""

from dataclasses import dataclass
import os
from pathlib import Path
import shutil
import tempfile
from typing import Dict, List, Tuple, Union

from leg_controller.bag.reader import _locate, BagError, check_mcap_complete
from leg_controller.bag.writer import BagWriter, RESERVE_NAME


@dataclass(frozen=True)
class RecoveryReport:
    """What :func:`recover` found and did."""

    bag_dir: Path
    mcap_path: Path
    was_complete: bool
    message_count: int
    topic_counts: Dict[str, int]
    damaged_copy: Union[Path, None]


def read_complete_records(mcap_path: Path) -> Tuple[dict, dict, List[tuple], str]:
    """Return the schemas, channels and messages of the complete part of an MCAP file.

    Returns:
        ``(schemas by id, channels by id, [(channel_id, log_time, publish_time, data)],
        reason the reading stopped or '')``.

    """
    from mcap.exceptions import McapError
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader

    schemas: dict = {}
    channels: dict = {}
    messages: List[tuple] = []
    reason = ''
    with open(mcap_path, 'rb') as stream:
        try:
            for record in StreamReader(stream, validate_crcs=True).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message):
                    messages.append((record.channel_id, record.log_time, record.publish_time,
                                     record.data))
        except (McapError, EOFError, ValueError, OSError) as exc:
            reason = f'{type(exc).__name__}: {exc}'
        except Exception as exc:  # noqa: B902 - zstd and struct errors of a cut-off chunk
            reason = f'{type(exc).__name__}: {exc}'
    return schemas, channels, messages, reason


def recover(bag_dir: Union[str, 'os.PathLike[str]'], *,
            chunk_duration_s: float = 1.0) -> RecoveryReport:
    """Rewrite a killed bag's MCAP file from its complete chunks; return what was kept.

    A bag whose file is already complete is left untouched (``was_complete`` True).

    Raises:
        BagError: the path is not a bag, or the file is not MCAP at all.

    """
    directory, mcap_path, metadata = _locate(Path(bag_dir))
    try:
        check_mcap_complete(mcap_path, directory)
    except BagError as exc:
        if 'truncated' not in str(exc):
            raise
    else:
        from leg_controller.bag.reader import read_bag

        bag = read_bag(directory)
        return RecoveryReport(directory, mcap_path, True, bag.message_count, dict(bag.counts),
                              None)
    (directory / RESERVE_NAME).unlink(missing_ok=True)  # a killed writer's reserve: free it
    schemas, channels, messages, _ = read_complete_records(mcap_path)
    custom = {str(k): str(v) for k, v in (metadata.get('custom_data') or {}).items()}
    stem = mcap_path.name[:-len('_0.mcap')] if mcap_path.name.endswith('_0.mcap') \
        else mcap_path.stem
    counts: Dict[str, int] = {}
    with tempfile.TemporaryDirectory(dir=directory, prefix='.recover-') as tmp:
        out_dir = Path(tmp) / 'bag'
        with BagWriter(out_dir, chunk_duration_s=chunk_duration_s, custom_data=custom,
                       basename=stem) as writer:
            for channel in channels.values():
                schema = schemas.get(channel.schema_id)
                if schema is None:
                    continue
                writer.add_topic(channel.topic, schema.name,
                                 channel.metadata.get('offered_qos_profiles', ''),
                                 schema.data.decode('utf-8'),
                                 channel.metadata.get('topic_type_hash', ''))
                counts[channel.topic] = 0
            for channel_id, log_time, publish_time, data in messages:
                channel = channels.get(channel_id)
                if channel is None or channel.topic not in counts:
                    continue
                writer.write(channel.topic, data, log_time, publish_time)
                counts[channel.topic] += 1
        damaged = mcap_path.with_name(mcap_path.name + '.damaged')
        os.replace(mcap_path, damaged)
        shutil.move(str(out_dir / writer.file_name), str(directory / writer.file_name))
        os.replace(out_dir / 'metadata.yaml', directory / 'metadata.yaml')
    return RecoveryReport(directory, directory / writer.file_name, False,
                          sum(counts.values()), counts, damaged)
