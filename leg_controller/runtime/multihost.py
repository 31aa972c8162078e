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

"""One hexapod on several computers: which legs run here, who records, how hosts discover.

Pure functions (no rclpy) behind ``hexapod run --legs``, ``--only-recorder``,
``--remote-recorder`` and ``--discovery``:

- :func:`parse_legs`: the legs that run on this host, checked, in :data:`LEGS` order.
- :func:`parse_discovery` and :func:`discovery_environment`: ``localhost``, ``subnet`` or
  ``peers=HOST;HOST`` as the ROS 2 environment variables ``ROS_AUTOMATIC_DISCOVERY_RANGE``
  and ``ROS_STATIC_PEERS``.
- :func:`start_subscribers`: how many subscribers a lockstep leg waits for beyond its
  neighbours before tick 0, so that the recorder (wherever it runs) holds every tick.

How many subscribers: where a host records, its monitor takes the legs' progress from the
recorder's status and subscribes to no state topic; a host that does not record has a
monitor that subscribes to the state topics of its own legs (it follows them there). So a
leg's state topic has, beyond its neighbours, the recorder (on its host or another), and
without a recorder on its host its own host's monitor.
"""

import re
from typing import Dict, Mapping, Optional, Sequence, Tuple

from leg_controller.model.topology import LEGS

DISCOVERY_KINDS = ('localhost', 'subnet', 'peers')
"""What ``--discovery`` takes: ``localhost``, ``subnet`` or ``peers=HOST;HOST``."""

MAX_STATIC_PEERS = 32
"""Most peers ``ROS_STATIC_PEERS`` may name (rmw's limit)."""

_HOST = re.compile(r'^[A-Za-z0-9]([A-Za-z0-9.-]{0,253}[A-Za-z0-9])?$')
"""A host name or an IPv4 address (what Fast DDS's static peers accept)."""


def parse_legs(text: str) -> Tuple[str, ...]:
    """Return the legs named in ``text`` (comma separated) in :data:`LEGS` order.

    Raises:
        ValueError: an empty list, an unknown or a repeated name (naming it and the allowed
            names).

    """
    names = [n.strip().upper() for n in text.split(',') if n.strip()]
    if not names:
        raise ValueError(f'{text!r}: expected leg names separated by commas, from '
                         f'{" ".join(LEGS)} (or --only-recorder for none)')
    unknown = [n for n in names if n not in LEGS]
    if unknown:
        raise ValueError(f'{text!r}: unknown leg(s) {", ".join(unknown)}; allowed: '
                         f'{" ".join(LEGS)}')
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise ValueError(f'{text!r}: leg(s) named twice: {", ".join(repeated)}')
    return tuple(leg for leg in LEGS if leg in names)


def parse_discovery(text: str) -> Tuple[str, Tuple[str, ...]]:
    """Return ``(kind, peers)`` of a ``--discovery`` value (see :data:`DISCOVERY_KINDS`).

    ``peers=`` takes host names or IPv4 addresses separated by ``;`` (or ``,``).

    Raises:
        ValueError: anything else (naming what is allowed).

    """
    value = text.strip()
    kind, _, rest = value.partition('=')
    kind = kind.strip().lower()
    allowed = 'allowed: localhost, subnet, peers=HOST;HOST'
    if kind in ('localhost', 'subnet') and not rest:
        return kind, ()
    if kind != 'peers' or not _:
        raise ValueError(f'{text!r} is not a discovery setting; {allowed}')
    peers = tuple(p.strip() for p in re.split('[;,]', rest) if p.strip())
    if not peers:
        raise ValueError(f'{text!r}: peers= names no host; {allowed}')
    bad = [p for p in peers if not _HOST.match(p)]
    if bad:
        raise ValueError(f'{text!r}: {", ".join(map(repr, bad))} is not a host name or '
                         'IPv4 address')
    if len(peers) > MAX_STATIC_PEERS:
        raise ValueError(f'{text!r}: {len(peers)} peers; at most {MAX_STATIC_PEERS}')
    return 'peers', peers


def discovery_environment(kind: str, peers: Sequence[str] = ()) -> Dict[str, Optional[str]]:
    """Return the environment variables that select discovery ``kind`` (None: unset it).

    ``localhost``: this computer only; ``subnet``: every host that multicast reaches;
    ``peers``: this computer and the named ``peers`` by unicast, no multicast
    (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` with ``ROS_STATIC_PEERS``, as ROS 2
    documents it).

    Raises:
        ValueError: ``kind`` is not one of :data:`DISCOVERY_KINDS`, or ``peers`` does not
            fit it.

    """
    if kind not in DISCOVERY_KINDS:
        raise ValueError(f'discovery {kind!r} is not one of {", ".join(DISCOVERY_KINDS)}')
    if (kind == 'peers') != bool(peers):
        raise ValueError(f'discovery {kind!r} takes {"peers" if kind == "peers" else "none"}')
    return {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET' if kind == 'subnet' else 'LOCALHOST',
            'ROS_STATIC_PEERS': ';'.join(peers) if peers else None}


def start_subscribers(record_here: bool, recorded_elsewhere: bool) -> int:
    """Return how many state subscribers a lockstep leg waits for beyond its neighbours.

    Beyond its neighbours (see the module docstring): the recorder of its host (whose
    status the monitor reads), or the monitor of its host and the recorder of the host that
    records, or (nothing records) the monitor of its host.

    Raises:
        ValueError: both a recorder here and one elsewhere (one graph has one recorder).

    """
    if record_here and recorded_elsewhere:
        raise ValueError('a graph has one recorder: here or on another host, not both')
    return 1 + int(recorded_elsewhere)


def monitor_name(legs: Sequence[str], record_here: bool) -> str:
    """Return the node name of a host's monitor: one name per host of one graph.

    ``hexapod_monitor`` where all six legs and the recorder run (one host); on a host of a
    graph spread over several, the legs it starts and ``recorder`` if it records are
    appended (``hexapod_monitor_L1_L2_L3``, ``hexapod_monitor_R1_R2_R3_recorder``,
    ``hexapod_monitor_recorder``), so that no two hosts' monitors share a name (ROS 2 warns
    of such nodes, and their parameter services collide).
    """
    here = [leg for leg in LEGS if leg in legs]
    if len(here) == len(LEGS) and record_here:
        return 'hexapod_monitor'
    return '_'.join(['hexapod_monitor'] + here + (['recorder'] if record_here else []))


def watched_legs(legs: Sequence[str], record_here: bool) -> Tuple[str, ...]:
    """Return the legs whose states this host's monitor follows: all six where it records."""
    return tuple(LEGS) if record_here else tuple(legs)


def waiting_description(here: Sequence[str], heard: Sequence[str],
                        publishers: Mapping[str, int], recorder: Optional[int],
                        discovery: str, peers: str, domain: str) -> str:
    """Return one line saying what a host whose graph runs partly elsewhere still waits for.

    Args:
        here: the legs started on this host.
        heard: the legs (followed here) that have published their first state.
        publishers: per leg of :data:`LEGS`, the publishers of its state topic discovered
            (0: not seen on any host yet).
        recorder: the fewest recorder subscriptions on the state topics of ``here``
            (None: nothing records this graph, or no legs here).
        discovery: the discovery range in use (``LOCALHOST``, ``SUBNET``, ...).
        peers: ``ROS_STATIC_PEERS`` ('' when unset).
        domain: ``ROS_DOMAIN_ID``.

    """
    missing = [leg for leg in LEGS if publishers.get(leg, 0) < 1]
    parts = []
    waiting_here = [leg for leg in here if leg not in heard]
    if waiting_here:
        parts.append(f'legs here ({" ".join(waiting_here)}) wait to start')
    elif not here:
        parts.append(f'waiting for {" ".join(leg for leg in LEGS if leg not in heard)}')
    if missing:
        parts.append(f'not discovered on any host: {" ".join(missing)}')
    if recorder is not None and recorder < 1:
        parts.append('no recorder subscribed yet')
    if missing or (recorder is not None and recorder < 1):
        where = f'{discovery}' + (f' + peers {peers}' if peers else '')
        parts.append(f'(domain {domain}, discovery {where}; the other hosts need the same '
                     'domain and --discovery subnet or peers=...)')
    return '; '.join(parts) + ' ...'


def _publishers(n: int) -> str:
    return f'{n} publisher{"" if n == 1 else "s"} matched'


def lockstep_waiting_message(started: bool, tick: int,
                             neighbours: Sequence[Tuple[str, str, int, bool]],
                             subscribers: Sequence[Tuple[str, int, int, str]]) -> str:
    """Return what a lockstep leg is still waiting for, in one log line ('' if nothing).

    Args:
        started: whether the leg has published tick 0.
        tick: the leg's own tick, the last it published (before the start: 0).
        neighbours: per neighbour ``(leg, state topic, publishers matched, state in)``,
            where ``state in`` says its state of ``tick`` (needed for the next) is held.
        subscribers: per own topic the leg waits on before the start, ``(topic, matched,
            wanted, who)``; ``who`` says whom the wanted ones are (e.g. ``'neighbours,
            monitor, recorder'``).

    """
    if not started:
        parts = [f'{topic} ({_publishers(n)})' for _leg, topic, n, _in in neighbours if n < 1]
        subs = [f'{topic} has {matched} of {wanted} subscribers ({who})'
                for topic, matched, wanted, who in subscribers if matched < wanted]
        if not parts and not subs:
            return ''
        text = 'waiting to start (tick 0):'
        if parts:
            text += ' no publisher on ' + ', '.join(parts) + ';'
        if subs:
            text += ' ' + '; '.join(subs) + ';'
        return text + ' a neighbour or the recorder on another host needs the same ' \
            'ROS_DOMAIN_ID and discovery range (hexapod run --discovery)'
    waiting = [f'{leg} on {topic} ({_publishers(n)})'
               for leg, topic, n, held in neighbours if not held]
    if not waiting:
        return ''
    return (f'at tick {tick}, waiting for the tick-{tick} state of '
            + ', '.join(waiting) + ' (no progress for a while)')
