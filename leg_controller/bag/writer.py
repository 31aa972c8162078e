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

"""``BagWriter``: a rosbag2-compatible bag directory (one MCAP file plus ``metadata.yaml``).

The MCAP file uses profile ``ros2``, one schema per message type (encoding ``ros2msg``, the
full text of the definition and its dependencies, see :mod:`leg_controller.bag.msgdefs`),
one channel per topic (message encoding ``cdr``, channel metadata ``offered_qos_profiles``
with the same profiles as ``metadata.yaml``), and compressed chunks.

Crash safety. A chunk is closed (compressed, written and handed to the OS with
``flush()``) as soon as its log-time span reaches ``chunk_duration_s``, when it grows past
``chunk_size_bytes``, on :meth:`BagWriter.poll` when the chunk is older than
``chunk_duration_s`` (so an idle stream does not hold data back), and on
:meth:`BagWriter.flush`. After SIGKILL the file holds every closed chunk: readable
with ``mcap.stream_reader``/``NonSeekingReader(..., log_time_order=False)`` and made whole
again with :func:`leg_controller.bag.repair.recover`. The OS file is not ``fsync``-ed: that
protects against a killed process, not against a power cut.

``metadata.yaml`` is written when the bag is opened (no messages yet, but the topics known
and ``custom_data``), rewritten after every closed chunk with the counts of the closed
chunks, and written for the last time by :meth:`BagWriter.close`. A killed bag therefore
still tells its readers what was recorded and with which settings (``custom_data``), and
``recover`` keeps that ``custom_data``.
"""

from dataclasses import dataclass
import errno
import io
import os
from pathlib import Path
import struct
from typing import Any, BinaryIO, Dict, List, Mapping, Optional, Union

from mcap.data_stream import ReadDataStream, RecordBuilder
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, ChunkIndex, DataEnd, Footer, Schema, Statistics
from mcap.writer import CompressionType, MCAP0_MAGIC, Writer

from leg_controller.bag.metadata import BagInfo, TopicInfo, write_metadata
from leg_controller.bag.msgdefs import message_definition as lookup_definition
from leg_controller.bag.msgdefs import type_description_hash as lookup_hash
from leg_controller.bag.qos_yaml import dump_qos_string, offered_profiles, QosLike

DEFAULT_CHUNK_SIZE_BYTES = 4 * 1024 * 1024
"""Upper bound of the uncompressed size of one chunk (about 4 MiB)."""

_COMPRESSION = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
                'none': CompressionType.NONE, '': CompressionType.NONE}

_RECORD_OVERHEAD_BYTES = 31
"""Bytes of an MCAP message record besides its data (opcode, length, ids and times)."""

LIBRARY = 'leg_controller BagWriter'

RESERVE_BYTES = 256 * 1024
"""Disk space a writer holds back (file ``.reserve`` in the bag directory, removed when the
bag is closed) so that a bag whose disk fills up can still be ended with its summary and
``metadata.yaml`` (:meth:`BagWriter.close_after_error`). It grows with the summary (one
index record per chunk): at least :data:`RESERVE_BYTES` plus twice the summary's size."""

_INDEX_BYTES_PER_TOPIC = 10
"""Bytes of a chunk index record per topic (channel id and offset); about 80 more each."""

RESERVE_NAME = '.reserve'


@dataclass
class _Topic:
    info: TopicInfo
    channel_id: int
    count: int = 0
    closed_count: int = 0


class BagWriter:
    """Write serialized (CDR) messages into a new rosbag2 bag directory.

    Args:
        directory: the bag directory to create (it may exist if it is empty).
        chunk_duration_s: close a chunk when its log-time span reaches this (s, > 0).
        chunk_size_bytes: close a chunk when its uncompressed size passes this (bytes, > 0).
        compression: chunk compression, ``'zstd'`` (default), ``'lz4'`` or ``'none'``.
        custom_data: string pairs for ``custom_data`` of ``metadata.yaml``.
        basename: file name stem; default the directory name (file ``<basename>_0.mcap``).
        reserve_bytes: disk space held back for ending the bag on a full disk (bytes, >= 0).

    Raises:
        ValueError: an argument is out of range, or the directory is not empty.

    """

    def __init__(self, directory: Union[str, os.PathLike], *, chunk_duration_s: float = 1.0,
                 chunk_size_bytes: int = DEFAULT_CHUNK_SIZE_BYTES, compression: str = 'zstd',
                 custom_data: Optional[Mapping[str, str]] = None,
                 basename: Optional[str] = None, reserve_bytes: int = RESERVE_BYTES) -> None:
        if not (chunk_duration_s > 0.0):
            raise ValueError(f'chunk_duration_s must be > 0 s, got {chunk_duration_s}')
        if not (int(chunk_size_bytes) > 0):
            raise ValueError(f'chunk_size_bytes must be > 0, got {chunk_size_bytes}')
        if compression not in _COMPRESSION:
            raise ValueError(f'compression must be one of zstd, lz4, none; got {compression!r}')
        self.directory = Path(directory)
        if self.directory.exists():
            if not self.directory.is_dir():
                raise ValueError(f'bag path {self.directory} exists and is not a directory')
            if any(self.directory.iterdir()):
                raise ValueError(f'bag directory {self.directory} exists and is not empty')
        if not int(reserve_bytes) >= 0:
            raise ValueError(f'reserve_bytes must be >= 0, got {reserve_bytes}')
        self.directory.mkdir(parents=True, exist_ok=True)
        self._reserve = self.directory / RESERVE_NAME
        self._reserve_bytes = int(reserve_bytes)
        self._reserved = 0
        self._hold_reserve(self._reserve_bytes)
        name = basename if basename else self.directory.resolve().name
        self.file_name = f'{name}_0.mcap'
        self.path = self.directory / self.file_name
        self._chunk_duration_ns = int(round(chunk_duration_s * 1e9))
        self._chunk_size_bytes = int(chunk_size_bytes)
        self._custom_data: Dict[str, str] = {
            str(k): str(v) for k, v in (custom_data or {}).items()}
        self._topics: Dict[str, _Topic] = {}
        self._schemas: Dict[str, int] = {}
        self._start_ns: Optional[int] = None
        self._end_ns: Optional[int] = None
        self._closed_start_ns: Optional[int] = None
        self._closed_end_ns: Optional[int] = None
        self._chunk_start_ns: Optional[int] = None
        self._chunk_bytes = 0
        self._chunk_count = 0
        self._closed = False
        self._complete_bytes = 0
        self._schema_records: List[Schema] = []
        self._channel_records: List[Channel] = []
        self._stream = open(self.path, 'wb')
        try:
            # Chunks are closed by this class (duration and size); the mcap writer's own
            # size limit is set out of reach.
            self._mcap = Writer(self._stream, chunk_size=2 ** 62,
                                compression=_COMPRESSION[compression])
            self._mcap.start(profile='ros2', library=LIBRARY)
            self._mcap.flush()
            self._complete_bytes = self._stream.tell()
            self._write_metadata(final=False)
        except BaseException:
            self._stream.close()
            raise

    # -- topics ---------------------------------------------------------------------------
    def add_topic(self, name: str, type_name: str,
                  offered_qos_yaml: Union[str, List[QosLike]] = '',
                  message_definition: Optional[str] = None,
                  type_description_hash: Optional[str] = None) -> None:
        """Register a topic before its first message.

        Args:
            name: topic name, e.g. ``/legs/L1/state``.
            type_name: ``pkg/msg/Type``.
            offered_qos_yaml: the publishers' offered profiles, as the rosbag2 YAML string
                or as a list of ``rosbags`` ``Qos``, rosbag2 maps or ``QoSProfile`` objects.
            message_definition: the ``ros2msg`` schema text; default: built from the
                installed ``.msg`` files.
            type_description_hash: ``RIHS01_...``; default: from the installed ``.json``.

        Raises:
            ValueError: the topic exists with another type, a QoS profile is malformed, or
                the writer is closed.

        """
        self._check_open()
        if name in self._topics:
            known = self._topics[name].info.type
            if known != type_name:
                raise ValueError(f'topic {name} is already recorded as {known}, not {type_name}')
            return
        profiles = offered_profiles(offered_qos_yaml)
        if type_name not in self._schemas:
            text = message_definition if message_definition is not None \
                else lookup_definition(type_name)
            self._schemas[type_name] = self._mcap.register_schema(
                name=type_name, encoding='ros2msg', data=text.encode('utf-8'))
            self._schema_records.append(Schema(id=self._schemas[type_name], name=type_name,
                                               encoding='ros2msg', data=text.encode('utf-8')))
        hash_string = type_description_hash if type_description_hash is not None \
            else lookup_hash(type_name)
        metadata = {'offered_qos_profiles': dump_qos_string(profiles)}
        if hash_string:
            metadata['topic_type_hash'] = hash_string
        channel_id = self._mcap.register_channel(
            topic=name, message_encoding='cdr', schema_id=self._schemas[type_name],
            metadata=metadata)
        self._channel_records.append(Channel(id=channel_id, schema_id=self._schemas[type_name],
                                             topic=name, message_encoding='cdr',
                                             metadata=metadata))
        self._topics[name] = _Topic(
            TopicInfo(name=name, type=type_name, offered_qos_profiles=profiles,
                      type_description_hash=hash_string), channel_id)

    @property
    def topics(self) -> Dict[str, str]:
        """Return the recorded topics and their types."""
        return {name: topic.info.type for name, topic in self._topics.items()}

    @property
    def message_counts(self) -> Dict[str, int]:
        """Return the number of messages written per topic (closed chunks or not)."""
        return {name: topic.count for name, topic in self._topics.items()}

    @property
    def chunk_count(self) -> int:
        """Return the number of chunks written so far."""
        return self._chunk_count

    # -- messages -------------------------------------------------------------------------
    def write(self, topic: str, data: bytes, log_time_ns: int,
              publish_time_ns: Optional[int] = None) -> None:
        """Append one serialized message; ``publish_time_ns`` defaults to the log time.

        Raises:
            KeyError: the topic was not added.
            ValueError: the writer is closed.

        """
        self._check_open()
        entry = self._topics.get(topic)
        if entry is None:
            raise KeyError(f'topic {topic} was not added to the bag (call add_topic first)')
        log_time_ns = int(log_time_ns)
        if self._chunk_start_ns is not None and (
                abs(log_time_ns - self._chunk_start_ns) >= self._chunk_duration_ns
                or self._chunk_bytes >= self._chunk_size_bytes):
            self._close_chunk()
        if self._chunk_start_ns is None:
            self._chunk_start_ns = log_time_ns
        entry.count += 1
        self._mcap.add_message(
            channel_id=entry.channel_id, log_time=log_time_ns, data=bytes(data),
            publish_time=int(log_time_ns if publish_time_ns is None else publish_time_ns),
            sequence=entry.count)
        self._chunk_bytes += len(data) + _RECORD_OVERHEAD_BYTES
        if self._start_ns is None or log_time_ns < self._start_ns:
            self._start_ns = log_time_ns
        if self._end_ns is None or log_time_ns > self._end_ns:
            self._end_ns = log_time_ns

    def poll(self, now_ns: int) -> bool:
        """Close the current chunk if it began ``chunk_duration_s`` or more before ``now_ns``.

        Call this periodically (the recorder does, every ``flush_period_s``) so that a chunk
        of a stream that went quiet still reaches the file. Return True if a chunk closed.
        """
        self._check_open()
        if self._chunk_start_ns is not None and \
                int(now_ns) - self._chunk_start_ns >= self._chunk_duration_ns:
            self._close_chunk()
            return True
        return False

    def flush(self) -> None:
        """Close the current chunk (if any), hand the file to the OS, refresh metadata.yaml."""
        self._check_open()
        if self._chunk_start_ns is not None:
            self._close_chunk()
        else:
            self._stream.flush()
            self._write_metadata(final=False)

    def close(self) -> None:
        """Write the last chunk, the summary and footer, and the final metadata.yaml.

        Idempotent: a second call does nothing.
        """
        if self._closed:
            return
        self._closed = True
        self._reserve.unlink(missing_ok=True)
        try:
            if self._chunk_start_ns is not None:
                self._chunk_count += 1
            self._mcap.finish()
            self._stream.flush()
        finally:
            self._stream.close()
        self._write_metadata(final=True)

    def close_after_error(self) -> int:
        """Close a bag whose file could not be written (a full disk), keeping what is whole.

        The space held back (``reserve_bytes``) is released, the MCAP file is cut back to
        the end of its last complete chunk and ended there with a summary of those chunks
        and a footer, and ``metadata.yaml`` gets their counts. The messages after the last
        complete chunk are lost. Call it after :meth:`write`, :meth:`poll`, :meth:`flush` or
        :meth:`close` raised ``OSError``; the writer is closed afterwards. Return the number
        of messages kept.

        Raises:
            OSError: the end of the file could not be written either (the bag is then as
                after a SIGKILL: ``hexapod recover`` repairs it once there is space).

        """
        self._closed = True
        self._reserve.unlink(missing_ok=True)
        try:
            self._stream.close()  # closes the file even when the buffered rest does not fit
        except OSError:
            pass
        for topic in self._topics.values():
            topic.count = topic.closed_count
        self._start_ns, self._end_ns = self._closed_start_ns, self._closed_end_ns
        with open(self.path, 'r+b') as stream:
            stream.truncate(self._complete_bytes)
            chunks = _chunk_indexes(stream, self._complete_bytes)
            stream.seek(self._complete_bytes)
            stream.write(self._summary(chunks))
        self._write_metadata(final=True)
        return sum(topic.count for topic in self._topics.values())

    def _summary(self, chunks: List[ChunkIndex]) -> bytes:
        """Return data end, summary (schemas, channels, chunk indexes, statistics), footer.

        ``chunks`` and the ``closed_count`` of the topics describe the data section.
        """
        data_end = RecordBuilder()
        DataEnd(data_section_crc=0).write(data_end)
        head = data_end.end()
        summary = RecordBuilder()
        for record in (*self._schema_records, *self._channel_records, *chunks):
            record.write(summary)
        Statistics(
            message_count=sum(t.closed_count for t in self._topics.values()),
            schema_count=len(self._schema_records), channel_count=len(self._channel_records),
            attachment_count=0, metadata_count=0, chunk_count=len(chunks),
            message_start_time=self._closed_start_ns or 0,
            message_end_time=self._closed_end_ns or 0,
            channel_message_counts={t.channel_id: t.closed_count
                                    for t in self._topics.values()}).write(summary)
        body = summary.end()
        footer = RecordBuilder()
        Footer(summary_start=self._complete_bytes + len(head), summary_offset_start=0,
               summary_crc=0).write(footer)
        return bytes(head + body + footer.end() + MCAP0_MAGIC)

    def __enter__(self) -> 'BagWriter':
        """Return the writer."""
        return self

    def __exit__(self, *exc_info: Any) -> None:
        """Close the writer."""
        self.close()

    @property
    def closed(self) -> bool:
        """Return True once :meth:`close` ran."""
        return self._closed

    # -- internals ------------------------------------------------------------------------
    def _check_open(self) -> None:
        if self._closed:
            raise ValueError(f'bag {self.directory} is closed')

    def _hold_reserve(self, size: int) -> None:
        """Make the reserve file hold ``size`` bytes of disk (if it holds less)."""
        if not self._reserve_bytes or size <= self._reserved:
            return
        with open(self._reserve, 'ab') as reserve:
            try:
                os.posix_fallocate(reserve.fileno(), 0, size)
            except OSError as exc:
                if exc.errno not in (errno.EOPNOTSUPP, errno.EINVAL):
                    raise
                reserve.write(bytes(size - reserve.tell()))  # no fallocate here: zeros
                reserve.flush()
        self._reserved = size

    def _close_chunk(self) -> None:
        self._mcap.flush()  # finishes the chunk, writes it and flushes the stream
        self._complete_bytes = self._stream.tell()
        self._chunk_count += 1
        index_bytes = self._chunk_count * (80 + _INDEX_BYTES_PER_TOPIC * len(self._topics))
        if self._reserve_bytes + index_bytes > self._reserved:
            self._hold_reserve(self._reserve_bytes + 2 * index_bytes)
        self._chunk_start_ns = None
        self._chunk_bytes = 0
        for topic in self._topics.values():
            topic.closed_count = topic.count
        self._closed_start_ns = self._start_ns
        self._closed_end_ns = self._end_ns
        self._write_metadata(final=False)

    def _write_metadata(self, *, final: bool) -> None:
        topics = []
        for topic in self._topics.values():
            topic_info = TopicInfo(**vars(topic.info))
            topic_info.message_count = topic.count if final else topic.closed_count
            topics.append(topic_info)
        start = self._start_ns if final else self._closed_start_ns
        end = self._end_ns if final else self._closed_end_ns
        info = BagInfo(file_name=self.file_name, topics=topics,
                       starting_time_ns=start or 0,
                       duration_ns=(end - start) if start is not None and end is not None
                       else 0,
                       custom_data=dict(self._custom_data))
        write_metadata(self.directory, info)


def _chunk_indexes(stream: BinaryIO, end: int) -> List[ChunkIndex]:
    """Return the index records of the chunks in the first ``end`` bytes of an MCAP file.

    Walks the records after the magic bytes (opcode, uint64 length, content); each chunk is
    followed by the message index records of its channels.
    """
    indexes: List[ChunkIndex] = []
    offset = len(MCAP0_MAGIC)
    stream.seek(offset)
    while offset + 9 <= end:
        opcode, length = struct.unpack('<BQ', stream.read(9))
        if opcode == Opcode.CHUNK:
            chunk = Chunk.read(ReadDataStream(io.BytesIO(stream.read(length))))
            indexes.append(ChunkIndex(
                message_start_time=chunk.message_start_time,
                message_end_time=chunk.message_end_time, chunk_start_offset=offset,
                chunk_length=9 + length, message_index_offsets={}, message_index_length=0,
                compression=chunk.compression, compressed_size=len(chunk.data),
                uncompressed_size=chunk.uncompressed_size))
        elif opcode == Opcode.MESSAGE_INDEX and indexes:
            (channel_id,) = struct.unpack('<H', stream.read(2))
            stream.seek(length - 2, io.SEEK_CUR)
            indexes[-1].message_index_offsets[channel_id] = offset
            indexes[-1].message_index_length += 9 + length
        else:
            stream.seek(length, io.SEEK_CUR)
        offset += 9 + length
    return indexes
