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

"""Which transport a leg process talks over: UDP only (default), or whatever rmw chooses.

Why not Fast DDS's shared memory, rmw_fastrtps' choice on one host: a process killed
(SIGKILL, a crash) while its shared-memory listener holds the lock of its own port leaves
that lock held for good. Every process that then sends to the dead process blocks in the
send for about 1 s per message (``SharedMemManager::Port::try_push`` waiting in
``boost::interprocess::interprocess_mutex::lock``; seen with gdb), and rmw_fastrtps sends
in the publishing thread, so the killed leg's neighbours stop ticking (README, "Known
limits", has the counts). UDP shares no state between processes.

With ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (what ``hexapod run`` and the tests use)
rmw_fastrtps replaces the participant's transports by shared memory plus UDP and ignores
``FASTDDS_BUILTIN_TRANSPORTS`` and XML transport settings. So for ``udp`` on the local host
the leg process gives Fast DDS an XML profile of its own (UDPv4 on 127.0.0.1 only,
discovery by unicast to 127.0.0.1, no multicast: what LOCALHOST means) and tells rmw
``SUBNET``, which leaves the transports to that profile. Peers that keep rmw's choice still
talk to such a leg (over UDP).

``LOCALHOST`` with ``ROS_STATIC_PEERS`` (``hexapod run --discovery peers=...``: this host and
the named hosts by unicast) gets :data:`UDP_PEERS_PROFILE` instead: UDPv4 on every
interface, discovery by unicast to 127.0.0.1, no multicast; rmw adds the static peers to
the initial peers itself, whatever the range.

Nothing is changed when the user configured Fast DDS themselves (a profiles file or
``FASTDDS_BUILTIN_TRANSPORTS``), for another rmw, or when discovery is off.
"""

import hashlib
import os
import tempfile
from typing import Dict, Mapping, Optional

TRANSPORTS = ('udp', 'rmw')
"""``udp``: UDPv4 only (default of ``leg_node``); ``rmw``: leave the choice to rmw."""

FASTDDS_RMWS = ('rmw_fastrtps_cpp', 'rmw_fastrtps_dynamic_cpp')

USER_SETTINGS = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE',
                 'FASTDDS_BUILTIN_TRANSPORTS')
"""Environment variables by which a user configures Fast DDS's transports themselves."""

UDP_LOCALHOST_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>leg_controller_udp_localhost</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="leg_controller_udp_localhost" is_default_profile="true">
      <rtps>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <userTransports><transport_id>leg_controller_udp_localhost</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
"""
"""Fast DDS participant profile: UDPv4 on the loopback interface only (32 participants
per host can find each other, as with rmw_fastrtps' own LOCALHOST setting)."""


UDP_PEERS_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>leg_controller_udp_peers</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="leg_controller_udp_peers" is_default_profile="true">
      <rtps>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>0.0.0.0</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <userTransports><transport_id>leg_controller_udp_peers</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
"""
"""Fast DDS participant profile for this host plus static peers: UDPv4 on every interface,
unicast discovery (no multicast), 127.0.0.1 as initial peer (rmw adds ROS_STATIC_PEERS)."""


def discovery_range(environ: Mapping[str, str]) -> str:
    """Return the discovery range rcl will use: LOCALHOST, SUBNET, OFF or SYSTEM_DEFAULT.

    ``ROS_AUTOMATIC_DISCOVERY_RANGE`` if set, else LOCALHOST when the deprecated
    ``ROS_LOCALHOST_ONLY`` is 1, else SUBNET (rcl's default).
    """
    value = environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '').strip().upper()
    if value:
        return value
    return 'LOCALHOST' if environ.get('ROS_LOCALHOST_ONLY', '') == '1' else 'SUBNET'


def transport_environment(kind: str, environ: Mapping[str, str], profile_path: str,
                          peers_profile_path: str = '') -> Dict[str, Optional[str]]:
    """Return the environment variables to set before ``rclpy.init`` for transport ``kind``.

    Args:
        kind: one of :data:`TRANSPORTS`.
        environ: the process environment as it is.
        profile_path: where :data:`UDP_LOCALHOST_PROFILE` is (or will be) stored.
        peers_profile_path: where :data:`UDP_PEERS_PROFILE` is (default: in the directory
            of ``profile_path``, named by :func:`profile_path`).

    Returns:
        ``{name: value}`` (value None: unset it), empty when nothing is to change (see the
        module docstring).

    Raises:
        ValueError: ``kind`` is not one of :data:`TRANSPORTS`.

    """
    if kind not in TRANSPORTS:
        raise ValueError(f'transport {kind!r} is not one of {", ".join(TRANSPORTS)}')
    rmw = environ.get('RMW_IMPLEMENTATION', '').strip()
    if kind == 'rmw' or (rmw and rmw not in FASTDDS_RMWS):
        return {}
    if any(environ.get(name) for name in USER_SETTINGS):
        return {}
    scope = discovery_range(environ)
    if scope == 'OFF':
        return {}
    if scope == 'LOCALHOST':
        if environ.get('ROS_STATIC_PEERS', '').strip():
            profile_path = peers_profile_path or _profile_path(
                os.path.dirname(profile_path), PEERS)
        changes: Dict[str, Optional[str]] = {
            'FASTRTPS_DEFAULT_PROFILES_FILE': profile_path,
            'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'}
        if 'ROS_LOCALHOST_ONLY' in environ:  # rcl would honour it (and warn)
            changes['ROS_LOCALHOST_ONLY'] = None
        return changes
    return {'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}


LOCALHOST = 'udp_localhost'
PEERS = 'udp_peers'
PROFILES = {LOCALHOST: UDP_LOCALHOST_PROFILE, PEERS: UDP_PEERS_PROFILE}
"""The leg's own Fast DDS profiles by kind."""


def profile_path(directory: str = '', kind: str = LOCALHOST) -> str:
    """Return the path of a profile (named by its content) in ``directory``.

    ``kind``: ``udp_localhost`` (:data:`UDP_LOCALHOST_PROFILE`) or ``udp_peers``
    (:data:`UDP_PEERS_PROFILE`). ``directory`` defaults to the system's temporary directory.
    """
    digest = hashlib.sha256(PROFILES[kind].encode()).hexdigest()[:12]
    return os.path.join(directory or tempfile.gettempdir(),
                        f'leg_controller_fastdds_{kind}_{digest}.xml')


_profile_path = profile_path  # transport_environment's argument of that name hides it


def use_transport(kind: str) -> Dict[str, Optional[str]]:
    """Configure this process (before ``rclpy.init``) for transport ``kind``; return changes.

    Writes the profile file when it is needed and missing (atomically: other processes may
    start at the same moment) and sets the variables of :func:`transport_environment`.
    """
    changes = transport_environment(kind, os.environ, profile_path())
    path = changes.get('FASTRTPS_DEFAULT_PROFILES_FILE')
    if path is not None and not os.path.exists(path):
        content = PROFILES[PEERS if path == profile_path(kind=PEERS) else LOCALHOST]
        fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path), suffix='.xml.tmp')
        with os.fdopen(fd, 'w') as f:
            f.write(content)
        os.replace(tmp, path)
    for name, value in changes.items():
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value
    return changes
