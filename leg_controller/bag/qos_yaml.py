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

"""Offered QoS profiles of a recorded topic, as rosbag2 (Jazzy, metadata version 9) stores them.

The profiles are ``rosbags`` :class:`~rosbags.interfaces.Qos` tuples; ``rosbags`` also turns
them into the version-9 maps (``dump_qos_v9``: lower-case policy names, ``{sec, nsec}``
durations) and parses them back (``parse_qos``). This module only adds what ``rosbags`` does
not have: taking an ``rclpy.qos.QoSProfile`` (or any object with its attributes, so no ROS
import here), a clear error for a malformed profile, and the YAML *string* of the MCAP
channel metadata.

The same list appears twice in a bag: as a YAML *sequence* under ``offered_qos_profiles`` in
``metadata.yaml`` and as a YAML *string* in the MCAP channel metadata key
``offered_qos_profiles``. Both must describe the same profiles or the ``rosbags`` reader
yields no messages for the topic; :func:`qos_dicts` and :func:`dump_qos_string` produce both
from one list, so they cannot disagree.
"""

import functools
from typing import Any, Callable, Dict, Iterable, List, Union

from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability
from rosbags.interfaces import QosTime
from rosbags.rosbag2.errors import ReaderError
from rosbags.rosbag2.metadata import dump_qos_v9, parse_qos
import yaml

QosDict = Dict[str, Any]
"""One offered profile as a rosbag2 version-9 map."""

QosLike = Union[Qos, QosDict, Any]
"""A ``rosbags`` ``Qos``, a rosbag2 map, or an object with ``rclpy.qos.QoSProfile``'s fields."""

INFINITE = QosTime(9223372036, 854775807)
"""``RMW_DURATION_INFINITE`` (2**63 - 1 ns) as rosbag2 writes it."""

_POLICIES = {'history': QosHistory, 'reliability': QosReliability,
             'durability': QosDurability, 'liveliness': QosLiveliness}
_DURATIONS = ('deadline', 'lifespan', 'liveliness_lease_duration')


def _policy(value: Any, enum: Any, key: str) -> Any:
    """Return the ``rosbags`` enum member of a policy given as a name, an int or an enum."""
    name = value.upper() if isinstance(value, str) else getattr(value, 'name', None)
    if name in enum.__members__:
        return enum.__members__[name]
    try:
        return enum(int(value))
    except (TypeError, ValueError):
        allowed = ', '.join(m.lower() for m in enum.__members__)
        raise ValueError(f'unknown {key} policy {value!r}: allowed are {allowed} or their '
                         'integer codes') from None


def _time(value: Any) -> QosTime:
    """Return a duration given as an rclpy ``Duration``, ns, or a ``{sec, nsec}`` map."""
    if isinstance(value, dict):
        return QosTime(int(value['sec']), int(value['nsec']))
    nanoseconds = int(getattr(value, 'nanoseconds', value))
    if nanoseconds < 0:
        raise ValueError(f'QoS durations must be >= 0 ns, got {nanoseconds}')
    return QosTime(*divmod(nanoseconds, 1_000_000_000))


def to_qos(profile: QosLike) -> Qos:
    """Return ``profile`` as a ``rosbags`` ``Qos``.

    Raises:
        ValueError: a map lacks a key, or a policy or duration is not valid.

    """
    if isinstance(profile, Qos):
        return profile
    if isinstance(profile, dict):
        missing = [key for key in Qos._fields if key not in profile]
        if missing:
            raise ValueError(f'QoS profile map lacks the keys {", ".join(missing)}')
        get: Callable[[str], Any] = profile.__getitem__
    else:
        get = functools.partial(getattr, profile)
    fields = {key: _policy(get(key), enum, key) for key, enum in _POLICIES.items()}
    fields.update({key: _time(get(key)) for key in _DURATIONS})
    return Qos(depth=int(get('depth')),
               avoid_ros_namespace_conventions=bool(get('avoid_ros_namespace_conventions')),
               **fields)


def default_offer(*, depth: int = 10, reliability: str = 'reliable',
                  durability: str = 'volatile') -> Qos:
    """Return a profile like one a keep-last publisher with infinite durations offers."""
    return Qos(QosHistory.KEEP_LAST, int(depth),
               _policy(reliability, QosReliability, 'reliability'),
               _policy(durability, QosDurability, 'durability'), INFINITE, INFINITE,
               QosLiveliness.AUTOMATIC, INFINITE, False)


def offered_profiles(value: Union[str, Iterable[QosLike]]) -> List[Qos]:
    """Return the profiles of a channel-metadata YAML string or of a list of profiles.

    Raises:
        ValueError: the YAML is unreadable or a profile is malformed.

    """
    if isinstance(value, str):
        try:
            value = parse_qos(value)
        except (ReaderError, KeyError, TypeError) as exc:
            raise ValueError(f'offered_qos_profiles is not a list of QoS maps ({exc})') from None
    return [to_qos(profile) for profile in value]


def profile_to_dict(profile: QosLike) -> QosDict:
    """Return one profile (an ``rclpy.qos.QoSProfile`` or alike) as a rosbag2 map."""
    return qos_dicts([profile])[0]


def qos_dicts(profiles: Union[str, Iterable[QosLike]]) -> List[QosDict]:
    """Return ``profiles`` as the rosbag2 version-9 maps of ``metadata.yaml``."""
    return [dict(profile) for profile in dump_qos_v9(offered_profiles(profiles))]


def dump_qos_string(profiles: Union[str, Iterable[QosLike]]) -> str:
    """Return ``profiles`` as the YAML string rosbag2 puts in the MCAP channel metadata.

    An empty list gives ``''`` (rosbag2 writes nothing for a topic without offers).
    """
    dicts = qos_dicts(profiles)
    return yaml.safe_dump(dicts, sort_keys=False).rstrip('\n') if dicts else ''


def parse_qos_string(text: str) -> List[QosDict]:
    """Return the profiles of a channel's ``offered_qos_profiles`` string as rosbag2 maps."""
    return qos_dicts(text)
