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

"""Read a recorded bag without a ROS runtime: metadata, decoded messages, a ``Trajectory``.

Messages are decoded with ``mcap_ros2``'s pure-Python CDR decoder from the ``ros2msg``
schemas stored in the file, so neither rclpy nor ``coordinator_msgs`` must be installed.

Leg topics are found in any namespace: a graph started in namespace ``/robot1`` records
``/robot1/legs/L1/state`` (the names of :mod:`leg_controller.topics`, resolved). With leg
topics in exactly one namespace (the root included) that one is read; with several, the
caller must name one (``namespace=``), else :class:`BagError` lists them.
:meth:`Bag.leg_namespaces` and :meth:`Bag.leg_namespace` tell which were found and which is
read.

Turning the six ``legs/<ID>/state`` topics into a :class:`Trajectory`
(:func:`trajectory_from_bag`) has two alignments:

- ``'tick'`` (lockstep runs): row ``k`` holds each leg's state of model tick ``k``. Every
  leg must have each tick ``0..last`` exactly once (a gap or a duplicate is an error naming
  the leg and the tick). If the legs stop at different ticks (a run interrupted between
  ticks), rows stop at the last tick that every leg has. ``dt`` is ``custom_data['dt_s']``,
  else taken from the header stamps (a lockstep node stamps tick ``k`` with ``k * dt``).
- ``'time'`` (realtime runs): a grid ``t0 + k * dt`` from the latest first stamp of all legs
  to the earliest last stamp (header stamps, so all legs have a state at every grid time);
  row ``k`` holds, for each leg, its last state stamped at or before grid time ``k``.
  ``dt`` is ``custom_data['dt_s']``, else ``1 / custom_data['rate_hz']``, else the median
  interval between a leg's consecutive stamps.
- ``'auto'`` (default): ``'tick'`` if ``custom_data['mode']`` is ``lockstep``, ``'time'`` if
  it is ``realtime``; without a mode, ``'tick'`` when all legs have the same set of ticks
  starting at 0, else ``'time'``.

Every problem with the input raises :class:`BagError` (a ``ValueError``) whose message says
what is wrong: a missing path, a file that is not MCAP, a truncated file (with the hint to
run ``hexapod recover``), missing leg topics, leg topics in several namespaces, a topic
of the wrong type, bad ticks.
"""

from dataclasses import dataclass, field
import io
import os
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, Iterator, List, Optional, Sequence, Tuple
from typing import Union

import numpy as np

from leg_controller.model.coordination import SHIFT_FIELDS
from leg_controller.model.metrics import hold_indices, time_grid
from leg_controller.model.topology import LEGS, ROLES
from leg_controller.model.trajectory import Trajectory
from leg_controller.topics import (
    legacy_influence_topic, normalise_namespace, resolve, state_topic)

LEG_STATE_TYPE = 'coordinator_msgs/msg/LegState'
"""Message type of ``legs/<ID>/state``."""

INFLUENCE_FIELDS = ('tick', *(f'{role}_present' for role in ROLES), *SHIFT_FIELDS,
                    'pep_threshold', 'aep_threshold', 'stamp_ns', 'log_time_ns')
"""The keys per leg of :func:`influences_from_bag`."""

MCAP_MAGIC = b'\x89MCAP0\r\n'

PathLike = Union[str, 'os.PathLike[str]']


class BagError(ValueError):
    """A bag cannot be read, or does not hold what was asked for; the message says why."""


@dataclass(frozen=True)
class BagMessage:
    """One decoded message (times in ns)."""

    topic: str
    type_name: str
    log_time_ns: int
    publish_time_ns: int
    message: Any


@dataclass
class Bag:
    """What a bag holds: topics, types, counts, ``custom_data``; messages on demand.

    Attributes:
        path: the bag directory (or the directory of a bare ``.mcap`` file).
        mcap_path: the MCAP file.
        topics: topic name -> message type (``pkg/msg/Type``).
        counts: topic name -> number of messages in the file.
        custom_data: ``custom_data`` of ``metadata.yaml`` ({} without one).
        metadata: the parsed ``rosbag2_bagfile_information`` ({} without metadata.yaml).
        starting_time_ns: log time of the first message (ns).
        end_time_ns: log time of the last message (ns).

    """

    path: Path
    mcap_path: Path
    topics: Dict[str, str]
    counts: Dict[str, int]
    custom_data: Dict[str, str] = field(default_factory=dict)
    metadata: Dict[str, Any] = field(default_factory=dict)
    starting_time_ns: int = 0
    end_time_ns: int = 0

    @property
    def message_count(self) -> int:
        """Return the number of messages of all topics."""
        return int(sum(self.counts.values()))

    @property
    def duration_ns(self) -> int:
        """Return the log-time span of the bag in ns."""
        return int(self.end_time_ns - self.starting_time_ns) if self.message_count else 0

    def messages(self, topics: Optional[Iterable[str]] = None, *,
                 log_time_order: bool = True) -> Iterator[BagMessage]:
        """Yield the decoded messages of ``topics`` (default all), by log time or file order."""
        from mcap.exceptions import McapError
        from mcap.reader import make_reader
        from mcap_ros2.decoder import DecoderFactory

        wanted = None if topics is None else list(topics)
        with open(self.mcap_path, 'rb') as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            try:
                for schema, channel, message, decoded in reader.iter_decoded_messages(
                        topics=wanted, log_time_order=log_time_order):
                    yield BagMessage(channel.topic, schema.name if schema else '',
                                     message.log_time, message.publish_time, decoded)
            except McapError as exc:
                raise BagError(f'{self.mcap_path}: cannot read messages ({exc}); the file may '
                               f'be damaged, try `hexapod recover {self.path}`') from None
            except Exception as exc:  # noqa: B902 - zstd, index and CDR errors of bad bytes
                raise BagError(f'{self.mcap_path}: the file is damaged: cannot read messages '
                               f'({type(exc).__name__}: {exc})') from None

    def leg_namespaces(self) -> List[str]:
        """Return, sorted, every namespace with a leg topic (``''`` is the root namespace)."""
        suffixes = ['/' + topic(leg) for leg in LEGS
                    for topic in (state_topic, legacy_influence_topic)]
        return sorted({name[:-len(suffix)] for name in self.topics for suffix in suffixes
                       if name.endswith(suffix)})

    def leg_namespace(self, namespace: Optional[str] = None) -> str:
        """Return the namespace whose leg topics are read: ``namespace``, else the one found.

        Without leg topics at all the root namespace ``''`` is returned (reading them then
        names the missing topics).

        Raises:
            BagError: ``namespace`` is not a valid namespace, or it is None and the bag has
                leg topics in more than one namespace.

        """
        if namespace is not None:
            try:
                return normalise_namespace(namespace)
            except ValueError as exc:
                raise BagError(str(exc)) from None
        found = self.leg_namespaces()
        if len(found) > 1:
            raise BagError(f'{self.path}: leg topics in {len(found)} namespaces '
                           f'({_namespace_list(found)}); name the one to read '
                           '(namespace=..., or --namespace NS in the hexapod tools)')
        return found[0] if found else ''

    def require_topics(self, wanted: Dict[str, str]) -> None:
        """Raise :class:`BagError` unless every topic of ``wanted`` exists with that type."""
        missing = [name for name in wanted if name not in self.topics]
        if missing:
            raise BagError(f'{self.path}: missing topics {", ".join(missing)} '
                           f'(the bag has {", ".join(sorted(self.topics)) or "no topics"})')
        for name, expected in wanted.items():
            found = self.topics[name]
            if found != expected:
                raise BagError(f'{self.path}: topic {name} has type {found}, '
                               f'expected {expected}')


def _namespace_list(namespaces: Iterable[str]) -> str:
    return ', '.join(namespace or '/' for namespace in namespaces)


def _load_metadata(directory: Path) -> Dict[str, Any]:
    path = directory / 'metadata.yaml'
    if not path.is_file():
        return {}
    import yaml  # local import: loaded when a bag is read

    try:
        loaded = yaml.safe_load(path.read_text(encoding='utf-8'))
    except (OSError, yaml.YAMLError) as exc:
        raise BagError(f'{path}: not readable as YAML ({exc})') from None
    if not isinstance(loaded, dict) or not isinstance(
            loaded.get('rosbag2_bagfile_information'), dict):
        raise BagError(f'{path}: no rosbag2_bagfile_information mapping')
    return dict(loaded['rosbag2_bagfile_information'])


def _locate(path: Path) -> Tuple[Path, Path, Dict[str, Any]]:
    """Return ``(bag directory, mcap file, metadata)`` of a bag directory or ``.mcap`` path."""
    if not path.exists():
        raise BagError(f'{path}: no such bag directory or file')
    if path.is_file():
        return path.parent, path, _load_metadata(path.parent)
    metadata = _load_metadata(path)
    files = [path / Path(p).name for p in metadata.get('relative_file_paths') or []]
    if not files:
        files = sorted(path.glob('*.mcap'))
    if not files:
        raise BagError(f'{path}: no metadata.yaml and no .mcap file: not a bag directory')
    if len(files) > 1:
        raise BagError(f'{path}: {len(files)} storage files; bags split into several files '
                       'are not supported')
    if not files[0].is_file():
        raise BagError(f'{path}: metadata.yaml lists {files[0].name}, which does not exist')
    return path, files[0], metadata


def check_mcap_complete(mcap_path: Path, bag_dir: Optional[Path] = None) -> None:
    """Raise :class:`BagError` if ``mcap_path`` is not MCAP or is truncated (no footer)."""
    size = mcap_path.stat().st_size
    with open(mcap_path, 'rb') as stream:
        head = stream.read(len(MCAP_MAGIC))
        if head != MCAP_MAGIC:
            raise BagError(f'{mcap_path}: not an MCAP file (it does not start with the MCAP '
                           'magic bytes)')
        stream.seek(max(0, size - len(MCAP_MAGIC)), io.SEEK_SET)
        tail = stream.read(len(MCAP_MAGIC))
    if size < 2 * len(MCAP_MAGIC) or tail != MCAP_MAGIC:
        raise BagError(f'{mcap_path}: the MCAP file is truncated (no footer: the recorder '
                       'was killed or the copy is incomplete); run '
                       f'`hexapod recover {bag_dir or mcap_path.parent}` to rewrite it from '
                       'its complete chunks')


def read_bag(path: PathLike) -> Bag:
    """Open a bag directory (or a bare ``.mcap`` file) and return its :class:`Bag`.

    Raises:
        BagError: the path is missing, not MCAP, truncated, or its summary is unreadable.

    """
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    bag_dir, mcap_path, metadata = _locate(Path(path))
    check_mcap_complete(mcap_path, bag_dir)
    with open(mcap_path, 'rb') as stream:
        reader = make_reader(stream)
        try:
            summary = reader.get_summary()
        except (McapError, ValueError, EOFError) as exc:
            raise BagError(f'{mcap_path}: the MCAP summary is unreadable ({exc}); try '
                           f'`hexapod recover {bag_dir}`') from None
    if summary is None:
        raise BagError(f'{mcap_path}: the MCAP file has no summary section (not written by a '
                       f'rosbag2-compatible writer); try `hexapod recover {bag_dir}`')
    topics: Dict[str, str] = {}
    counts: Dict[str, int] = {}
    stats = summary.statistics
    for channel_id, channel in summary.channels.items():
        schema = summary.schemas.get(channel.schema_id)
        topics[channel.topic] = schema.name if schema is not None else ''
        count = stats.channel_message_counts.get(channel_id, 0) if stats else 0
        counts[channel.topic] = counts.get(channel.topic, 0) + int(count)
    custom = metadata.get('custom_data') or {}
    return Bag(
        path=bag_dir, mcap_path=mcap_path, topics=topics, counts=counts,
        custom_data={str(k): str(v) for k, v in custom.items()}, metadata=metadata,
        starting_time_ns=int(stats.message_start_time) if stats else 0,
        end_time_ns=int(stats.message_end_time) if stats else 0)


# -- per-leg arrays --------------------------------------------------------------------------
def _stamp_ns(header: Any) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _columns(messages: Sequence[BagMessage], topic: str, leg: str) -> Dict[str, np.ndarray]:
    """Return the scalar fields of ``messages`` as arrays (plus stamp and log times in ns)."""
    columns: Dict[str, List[Any]] = {'stamp_ns': [], 'log_time_ns': []}
    names: Optional[List[str]] = None
    for item in messages:
        msg = item.message
        if names is None:
            names = [name for name in msg.__slots__
                     if isinstance(getattr(msg, name), (bool, int, float))]
            for name in names:
                columns[name] = []
        header = getattr(msg, 'header', None)
        columns['stamp_ns'].append(_stamp_ns(header) if header is not None else item.log_time_ns)
        columns['log_time_ns'].append(item.log_time_ns)
        sender = getattr(msg, 'leg', leg)
        if sender != leg:
            raise BagError(f'topic {topic} carries a message of leg {sender!r}, '
                           f'expected {leg!r}')
        for name in names:
            columns[name].append(getattr(msg, name))
    result: Dict[str, np.ndarray] = {}
    for name, values in columns.items():
        if values and isinstance(values[0], bool):
            result[name] = np.asarray(values, dtype=bool)
        elif values and isinstance(values[0], float):
            result[name] = np.asarray(values, dtype=np.float64)
        else:
            result[name] = np.asarray(values, dtype=np.int64)
    return result


LegArrays = Dict[str, Dict[str, np.ndarray]]
"""Per leg, field name -> array over the leg's messages."""


def _per_leg(bag: Bag, topics: Dict[str, str], type_name: str) -> LegArrays:
    bag.require_topics({topic: type_name for topic in topics.values()})
    by_topic: Dict[str, List[BagMessage]] = {topic: [] for topic in topics.values()}
    for item in bag.messages(topics=list(by_topic), log_time_order=False):
        by_topic[item.topic].append(item)
    return {leg: _columns(by_topic[topic], topic, leg) for leg, topic in topics.items()}


def _leg_topics(bag: Bag, topic: Callable[[str], str], namespace: Optional[str],
                what: str) -> Dict[str, str]:
    """Return ``{leg: absolute topic}`` in the bag's (or the given) namespace; all must exist."""
    chosen = bag.leg_namespace(namespace)
    topics = {leg: resolve(topic(leg), chosen) for leg in LEGS}
    missing = [leg for leg, name in topics.items() if name not in bag.topics]
    if missing:
        others = [ns for ns in bag.leg_namespaces() if ns != chosen]
        hint = f'; leg topics exist in {_namespace_list(others)}' if others else ''
        raise BagError(f'{bag.path}: no {what} topic for legs {", ".join(missing)} (missing '
                       f'{", ".join(topics[leg] for leg in missing)}{hint})')
    return topics


def leg_states_from_bag(path: Union[PathLike, Bag], *,
                        namespace: Optional[str] = None) -> LegArrays:
    """Return per leg the LegState fields as arrays, in the order recorded.

    Keys per leg: every numeric field of ``LegState`` (``tick``, ``phase``, ``position``,
    ...), ``stamp_ns`` (header stamp) and ``log_time_ns`` (receive time at the recorder).
    ``namespace``: see :meth:`Bag.leg_namespace` (default: the one the bag holds).

    Raises:
        BagError: a state topic is missing or has the wrong type, or the namespace is not
            given and the bag has leg topics in several.

    """
    bag = path if isinstance(path, Bag) else read_bag(path)
    return _per_leg(bag, _leg_topics(bag, state_topic, namespace, 'state'), LEG_STATE_TYPE)


def influences_from_bag(path: Union[PathLike, Bag], *,
                        namespace: Optional[str] = None) -> LegArrays:
    """Return per leg the threshold shifts of every model tick, as arrays.

    From the states a tick made (``LegState.stepped``; not tick 0, not the repeats of a
    waiting leg), in the order recorded, the keys :data:`INFLUENCE_FIELDS`: the tick, which
    neighbours were present, each mechanism's shift, the PEP before the min-stroke clamp,
    the effective thresholds, header stamp and log time. ``namespace``: as for
    :func:`leg_states_from_bag`.

    Raises:
        BagError: a state topic is missing or has the wrong type, the namespace is not
            given and the bag has leg topics in several, or the states carry no shifts (a
            bag of leg_controller 0.1, whose legs published them on
            ``legs/<ID>/influence``).

    """
    bag = path if isinstance(path, Bag) else read_bag(path)
    chosen = bag.leg_namespace(namespace)
    states = _per_leg(bag, _leg_topics(bag, state_topic, chosen, 'state'), LEG_STATE_TYPE)
    out: LegArrays = {}
    for leg, cols in states.items():
        if cols['stamp_ns'].size == 0:  # the topic holds no state: no tick either
            out[leg] = {k: np.zeros(0, dtype=bool if k.endswith('_present') else
                                    np.float64 if k.endswith('mm') or k.endswith('threshold')
                                    else np.int64) for k in INFLUENCE_FIELDS}
            continue
        if 'stepped' not in cols:
            old = resolve(legacy_influence_topic(leg), chosen)
            where = (f'; this bag has them on {old} (coordinator_msgs/msg/Influence): read it '
                     'with leg_controller 0.1') if old in bag.topics else ''
            raise BagError(f'{bag.path}: the states of {leg} carry no threshold shifts (a '
                           f'LegState without the field stepped){where}')
        rows = cols['stepped']
        out[leg] = {k: cols[k][rows] for k in INFLUENCE_FIELDS}
    return out


# -- Trajectory ------------------------------------------------------------------------------
def _custom_float(custom: Dict[str, str], key: str) -> Optional[float]:
    if key not in custom:
        return None
    try:
        value = float(custom[key])
    except ValueError:
        raise BagError(f'custom_data {key}={custom[key]!r} is not a number') from None
    if not (value > 0.0 and np.isfinite(value)):
        raise BagError(f'custom_data {key}={custom[key]!r} must be a positive number')
    return value


def _tick_rows(states: Dict[str, Dict[str, np.ndarray]]) -> Dict[str, np.ndarray]:
    """Return per leg the index of each tick's message, checking for gaps and duplicates."""
    order: Dict[str, np.ndarray] = {}
    for leg in LEGS:
        ticks = states[leg]['tick']
        if ticks.size == 0:
            raise BagError(f'leg {leg} has no states in the bag')
        sort = np.argsort(ticks, kind='stable')
        sorted_ticks = ticks[sort]
        dup = np.nonzero(np.diff(sorted_ticks) == 0)[0]
        if dup.size:
            raise BagError(f'leg {leg}: tick {int(sorted_ticks[dup[0]])} appears more than '
                           'once (duplicate state in a lockstep bag)')
        expected = np.arange(sorted_ticks.size, dtype=np.int64)
        wrong = np.nonzero(sorted_ticks != expected)[0]
        if wrong.size:
            raise BagError(f'leg {leg}: tick {int(expected[wrong[0]])} is missing '
                           f'(ticks must run 0, 1, 2, ... without gaps in a lockstep bag)')
        order[leg] = sort
    return order


def duplicate_ticks(path: Union[PathLike, Bag], *,
                    namespace: Optional[str] = None) -> Dict[str, Tuple[int, int]]:
    """Return ``{leg: (number of repeated states, first repeated tick)}`` of a lockstep bag.

    Only legs with a repeat are listed (``{}``: every tick once). In lockstep each leg
    publishes each tick exactly once, so a repeat means the bag also holds the states of
    another graph on the same domain and namespace. A realtime bag gives ``{}``: there a leg
    repeats its tick while it waits and a restarted leg counts from 0 again, so repeats are
    normal (its ``custom_data`` ``mode`` says which; a bag without it is taken as lockstep).

    Raises:
        BagError: as :func:`leg_states_from_bag`.

    """
    bag = path if isinstance(path, Bag) else read_bag(path)
    if bag.custom_data.get('mode', 'lockstep') != 'lockstep':
        return {}
    states = leg_states_from_bag(bag, namespace=namespace)
    out: Dict[str, Tuple[int, int]] = {}
    for leg in LEGS:
        if 'tick' not in states[leg]:  # no states of this leg at all
            continue
        ticks = np.sort(states[leg]['tick'], kind='stable')
        repeated = ticks[1:][np.diff(ticks) == 0]
        if repeated.size:
            out[leg] = (int(repeated.size), int(repeated[0]))
    return out


def describe_duplicates(duplicates: Dict[str, Tuple[int, int]]) -> str:
    """Return one line saying which legs' ticks a lockstep bag holds more than once."""
    legs = ', '.join(f'{leg} {n} (first tick {tick})' for leg, (n, tick) in duplicates.items())
    return (f'the bag holds states of a tick more than once: {legs}. In lockstep each tick is '
            'published once, so another graph on the same ROS domain and namespace published '
            'on these topics (the walk and the bag mix two robots)')


def _trajectory_by_tick(states: Dict[str, Dict[str, np.ndarray]],
                        custom: Dict[str, str]) -> Trajectory:
    order = _tick_rows(states)
    rows = min(order[leg].size for leg in LEGS)
    dt = _custom_float(custom, 'dt_s')
    if dt is None:
        stamps = states[LEGS[0]]['stamp_ns'][order[LEGS[0]]]
        if rows < 2 or stamps[rows - 1] <= stamps[0]:
            raise BagError('cannot tell the tick length: no custom_data dt_s and fewer than '
                           'two distinct header stamps')
        dt = float(stamps[rows - 1] - stamps[0]) / (rows - 1) / 1e9
    arrays = {}
    for name in ('position', 'phase', 'pep_threshold', 'aep_threshold'):
        arrays[name] = np.stack([states[leg][name][order[leg][:rows]] for leg in LEGS], axis=1)
    return Trajectory(arrays['position'].astype(np.float64), arrays['phase'].astype(np.uint8),
                      arrays['pep_threshold'].astype(np.float64),
                      arrays['aep_threshold'].astype(np.float64), float(dt))


def _trajectory_by_time(states: Dict[str, Dict[str, np.ndarray]],
                        custom: Dict[str, str], dt_s: Optional[float]) -> Trajectory:
    stamps: Dict[str, np.ndarray] = {}
    order: Dict[str, np.ndarray] = {}
    for leg in LEGS:
        if states[leg]['stamp_ns'].size == 0:
            raise BagError(f'leg {leg} has no states in the bag')
        order[leg] = np.argsort(states[leg]['stamp_ns'], kind='stable')
        stamps[leg] = states[leg]['stamp_ns'][order[leg]]
    dt = dt_s or _custom_float(custom, 'dt_s')
    if dt is None:
        rate = _custom_float(custom, 'rate_hz')
        if rate is not None:
            dt = 1.0 / rate
    if dt is None:
        intervals = np.concatenate([np.diff(stamps[leg]) for leg in LEGS])
        intervals = intervals[intervals > 0]
        if intervals.size == 0:
            raise BagError('cannot tell the tick length: no custom_data dt_s or rate_hz and '
                           'no two distinct header stamps')
        dt = float(np.median(intervals)) / 1e9
    start = max(int(stamps[leg][0]) for leg in LEGS)
    end = min(int(stamps[leg][-1]) for leg in LEGS)
    if end < start:
        raise BagError("the legs' state stamps do not overlap in time; cannot align them")
    grid = time_grid(start, end, dt * 1e9)
    arrays: Dict[str, List[np.ndarray]] = {
        name: [] for name in ('position', 'phase', 'pep_threshold', 'aep_threshold')}
    for leg in LEGS:
        index = hold_indices(stamps[leg], grid)
        for name in arrays:
            arrays[name].append(states[leg][name][order[leg]][index])
    return Trajectory(np.stack(arrays['position'], axis=1).astype(np.float64),
                      np.stack(arrays['phase'], axis=1).astype(np.uint8),
                      np.stack(arrays['pep_threshold'], axis=1).astype(np.float64),
                      np.stack(arrays['aep_threshold'], axis=1).astype(np.float64), float(dt))


def trajectory_from_bag(path: Union[PathLike, Bag], *, align: str = 'auto',
                        dt_s: Optional[float] = None,
                        namespace: Optional[str] = None) -> Trajectory:
    """Return the :class:`Trajectory` recorded in a bag (see the module docstring).

    Args:
        path: bag directory, ``.mcap`` file, or a :class:`Bag` from :func:`read_bag`.
        align: ``'auto'``, ``'tick'`` or ``'time'``.
        dt_s: grid step in s for ``'time'`` (default from the bag).
        namespace: the namespace of the leg topics (default: the one the bag holds, see
            :meth:`Bag.leg_namespace`).

    Raises:
        BagError: the bag cannot be read, a leg topic is missing or of the wrong type, the
            bag has leg topics in several namespaces and ``namespace`` is None, or
            (``'tick'``) a leg has a duplicate or missing tick.

    """
    if align not in ('auto', 'tick', 'time'):
        raise BagError(f'align must be auto, tick or time; got {align!r}')
    if dt_s is not None and not (dt_s > 0.0):
        raise BagError(f'dt_s must be > 0 s, got {dt_s}')
    bag = path if isinstance(path, Bag) else read_bag(path)
    states = leg_states_from_bag(bag, namespace=namespace)
    empty = [leg for leg in LEGS if states[leg]['stamp_ns'].size == 0]
    if empty:
        raise BagError(f'{bag.path}: no states of leg(s) {", ".join(empty)} in the bag')
    if align == 'auto':
        mode = bag.custom_data.get('mode', '')
        if mode == 'lockstep':
            align = 'tick'
        elif mode == 'realtime':
            align = 'time'
        else:
            sets = [np.unique(states[leg]['tick']) for leg in LEGS]
            same = all(s.size == sets[0].size and np.array_equal(s, sets[0]) for s in sets)
            align = 'tick' if same and sets[0].size and sets[0][0] == 0 else 'time'
    if align == 'tick':
        return _trajectory_by_tick(states, bag.custom_data)
    return _trajectory_by_time(states, bag.custom_data, dt_s)
