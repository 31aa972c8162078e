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

"""Offered QoS profiles in the form rosbag2 (Jazzy, metadata version 9) stores them.

rosbag2 keeps one entry per publisher that offered the topic when recording started, each a
map with the keys ``history depth reliability durability deadline lifespan liveliness
liveliness_lease_duration avoid_ros_namespace_conventions`` (in that order). From version 9
on, the policies are lower-case names (``keep_last``, ``reliable``, ``volatile``,
``automatic``, ``unknown``, ...) and durations are ``{sec, nsec}`` maps, with an infinite
duration written as ``sec: 9223372036, nsec: 854775807`` (``RMW_DURATION_INFINITE``).

The same list appears twice in a bag: as a YAML *sequence* under ``offered_qos_profiles`` in
``metadata.yaml`` (Jazzy's metadata writer emits the list as a node) and as a YAML *string*
in the MCAP channel metadata key ``offered_qos_profiles``. Both must describe the same
profiles or the ``rosbags`` reader silently yields no messages for the topic; this module
produces both from one list of dicts, so they cannot disagree.

No ROS import: profiles are read from any object with the attributes of
``rclpy.qos.QoSProfile`` (policies as enums or ints, durations as objects with
``nanoseconds``).
"""

from typing import Any, Dict, Iterable, List, Union

QosDict = Dict[str, Any]
"""One offered profile as rosbag2 writes it (keys in rosbag2's order)."""

INFINITE_DURATION = {'sec': 9223372036, 'nsec': 854775807}
"""``RMW_DURATION_INFINITE`` as rosbag2 writes it (2**63 - 1 ns split into sec and nsec)."""

_HISTORY = {0: 'system_default', 1: 'keep_last', 2: 'keep_all', 3: 'unknown'}
_RELIABILITY = {0: 'system_default', 1: 'reliable', 2: 'best_effort', 3: 'unknown',
                4: 'best_available'}
_DURABILITY = {0: 'system_default', 1: 'transient_local', 2: 'volatile', 3: 'unknown',
               4: 'best_available'}
_LIVELINESS = {0: 'system_default', 1: 'automatic', 3: 'manual_by_topic', 4: 'unknown',
               5: 'best_available'}

QOS_KEYS = ('history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan',
            'liveliness', 'liveliness_lease_duration', 'avoid_ros_namespace_conventions')
"""Keys of one profile, in the order rosbag2 writes them."""

_DURATION_KEYS = ('deadline', 'lifespan', 'liveliness_lease_duration')


def _policy_name(value: Any, table: Dict[int, str], what: str) -> str:
    """Return the rosbag2 name of a policy given as an rclpy enum, an int or a name."""
    if isinstance(value, str):
        name = value.lower()
        if name not in table.values():
            raise ValueError(f'unknown {what} policy {value!r}: allowed are '
                             f'{", ".join(sorted(table.values()))}')
        return name
    try:
        return table[int(value)]
    except (KeyError, TypeError, ValueError):
        raise ValueError(f'unknown {what} policy {value!r}: allowed are the integer codes '
                         f'{sorted(table)}') from None


def _duration(value: Any) -> Dict[str, int]:
    """Return a ``{sec, nsec}`` map from an rclpy Duration, an int of ns or a map."""
    if isinstance(value, dict):
        return {'sec': int(value['sec']), 'nsec': int(value['nsec'])}
    nanoseconds = int(getattr(value, 'nanoseconds', value))
    if nanoseconds < 0:
        raise ValueError(f'QoS durations must be >= 0 ns, got {nanoseconds}')
    return {'sec': nanoseconds // 1_000_000_000, 'nsec': nanoseconds % 1_000_000_000}


def profile_to_dict(profile: Any) -> QosDict:
    """Return one profile (an ``rclpy.qos.QoSProfile`` or alike) as a rosbag2 QoS map."""
    return {
        'history': _policy_name(profile.history, _HISTORY, 'history'),
        'depth': int(profile.depth),
        'reliability': _policy_name(profile.reliability, _RELIABILITY, 'reliability'),
        'durability': _policy_name(profile.durability, _DURABILITY, 'durability'),
        'deadline': _duration(profile.deadline),
        'lifespan': _duration(profile.lifespan),
        'liveliness': _policy_name(profile.liveliness, _LIVELINESS, 'liveliness'),
        'liveliness_lease_duration': _duration(profile.liveliness_lease_duration),
        'avoid_ros_namespace_conventions': bool(profile.avoid_ros_namespace_conventions),
    }


def default_offer(*, depth: int = 10, reliability: str = 'reliable',
                  durability: str = 'volatile') -> QosDict:
    """Return a profile like one a publisher with infinite deadline and lifespan offers."""
    return {
        'history': 'keep_last',
        'depth': int(depth),
        'reliability': _policy_name(reliability, _RELIABILITY, 'reliability'),
        'durability': _policy_name(durability, _DURABILITY, 'durability'),
        'deadline': dict(INFINITE_DURATION),
        'lifespan': dict(INFINITE_DURATION),
        'liveliness': 'automatic',
        'liveliness_lease_duration': dict(INFINITE_DURATION),
        'avoid_ros_namespace_conventions': False,
    }


def normalize(profiles: Iterable[Union[QosDict, Any]]) -> List[QosDict]:
    """Return ``profiles`` (maps or QoSProfile-like objects) as rosbag2 maps in key order."""
    result = []
    for profile in profiles:
        if isinstance(profile, dict):
            missing = [key for key in QOS_KEYS if key not in profile]
            if missing:
                raise ValueError(f'QoS profile map lacks the keys {", ".join(missing)}')
            item = {key: profile[key] for key in QOS_KEYS}
            for key in _DURATION_KEYS:
                item[key] = _duration(item[key])
            item['depth'] = int(item['depth'])
            item['avoid_ros_namespace_conventions'] = bool(
                item['avoid_ros_namespace_conventions'])
            result.append(item)
        else:
            result.append(profile_to_dict(profile))
    return result


def _scalar(value: Any) -> str:
    """Return a QoS scalar as yaml-cpp writes it."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    return str(value)


def qos_lines(profiles: List[QosDict]) -> List[str]:
    """Return the block-sequence lines of ``profiles`` (no indentation, no newlines)."""
    lines: List[str] = []
    for profile in normalize(profiles):
        first = True
        for key in QOS_KEYS:
            prefix = '- ' if first else '  '
            first = False
            value = profile[key]
            if isinstance(value, dict):
                lines.append(f'{prefix}{key}:')
                lines.append(f'    sec: {value["sec"]}')
                lines.append(f'    nsec: {value["nsec"]}')
            else:
                lines.append(f'{prefix}{key}: {_scalar(value)}')
    return lines


def dump_qos_string(profiles: List[QosDict]) -> str:
    """Return ``profiles`` as the YAML string rosbag2 puts in the MCAP channel metadata.

    An empty list gives ``''`` (rosbag2 writes nothing for a topic without offers); the text
    has no trailing newline, like ``YAML::Dump``.
    """
    return '\n'.join(qos_lines(profiles))


def parse_qos_string(text: str) -> List[QosDict]:
    """Return the profiles of a channel's ``offered_qos_profiles`` string (needs PyYAML)."""
    import yaml  # local import: only readers need PyYAML

    if not text.strip():
        return []
    loaded = yaml.safe_load(text)
    if not isinstance(loaded, list):
        raise ValueError(f'offered_qos_profiles must be a YAML sequence, got {type(loaded)}')
    return normalize(loaded)
