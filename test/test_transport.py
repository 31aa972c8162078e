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

"""The leg's transport choice (leg_controller/nodes/transport.py).

The rules are tested as a pure function of the environment; one process test checks what
matters: a ``leg_node`` started with the defaults under ``LOCALHOST`` maps no Fast DDS
shared memory (so a killed peer cannot block it), while one with ``--transport rmw`` does
(so the check can tell), and a peer that keeps rmw's choice hears both.
"""

import os
import signal
import subprocess
import sys
import time

import pytest

from leg_controller.nodes.transport import (
    discovery_range, profile_path, transport_environment, UDP_LOCALHOST_PROFILE)

pytestmark = pytest.mark.unit

PROFILE = '/somewhere/profile.xml'


@pytest.mark.parametrize('environ, expected', [
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'},
     {'FASTRTPS_DEFAULT_PROFILES_FILE': PROFILE, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'}),
    ({'ROS_LOCALHOST_ONLY': '1'},
     {'FASTRTPS_DEFAULT_PROFILES_FILE': PROFILE, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET',
      'ROS_LOCALHOST_ONLY': None}),
    ({}, {'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}),
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET', 'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp'},
     {'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}),
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'OFF'}, {}),
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST', 'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'},
     {}),
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST', 'FASTRTPS_DEFAULT_PROFILES_FILE': '/my.xml'},
     {}),
    ({'FASTDDS_BUILTIN_TRANSPORTS': 'SHM'}, {}),
])
def test_udp_environment(environ, expected):
    assert transport_environment('udp', environ, PROFILE) == expected


def test_rmw_choice_changes_nothing_and_bad_kind_is_refused():
    assert transport_environment('rmw', {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'},
                                 PROFILE) == {}
    with pytest.raises(ValueError, match="'shm' is not one of udp, rmw"):
        transport_environment('shm', {}, PROFILE)


def test_run_starts_legs_on_udp_unless_told_otherwise():
    from leg_controller.app.options import RunOptions

    assert RunOptions().transport == 'udp'  # a killed leg must not stall the others


def test_run_refuses_an_unknown_transport():
    from leg_controller.app.bringup import complete_options
    from leg_controller.app.options import RunError, RunOptions
    from leg_controller.model.params import Params

    with pytest.raises(RunError, match='transport'):
        complete_options(RunOptions(mode='lockstep', ticks=10, transport='tcp'), Params())


def test_discovery_range_follows_rcl():
    assert discovery_range({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'localhost'}) == 'LOCALHOST'
    assert discovery_range({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET',
                            'ROS_LOCALHOST_ONLY': '1'}) == 'SUBNET'
    assert discovery_range({}) == 'SUBNET'


def test_profile_path_is_named_by_content(tmp_path):
    path = profile_path(str(tmp_path))
    assert path.startswith(str(tmp_path)) and path.endswith('.xml')
    assert profile_path(str(tmp_path)) == path
    assert '127.0.0.1' in UDP_LOCALHOST_PROFILE


def _shared_memory_maps(pid: int):
    with open(f'/proc/{pid}/maps') as f:
        return sorted({line.split()[-1] for line in f if '/dev/shm/fastrtps' in line})


@pytest.mark.graph
@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='reads /proc/<pid>/maps')
@pytest.mark.parametrize('transport, uses_shm', [('udp', False), ('rmw', True)])
def test_leg_process_transport(context, transport, uses_shm, monkeypatch):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from coordinator_msgs.msg import LegState
    from leg_controller.nodes.qos import LEG_STATE_QOS

    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    for name in ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE',
                 'FASTDDS_BUILTIN_TRANSPORTS', 'RMW_IMPLEMENTATION'):
        monkeypatch.delenv(name, raising=False)
    node = rclpy.create_node('transport_observer', context=context)
    heard = []
    node.create_subscription(LegState, '/legs/L1/state', heard.append, LEG_STATE_QOS)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    proc = subprocess.Popen(
        [sys.executable, '-m', 'leg_controller.nodes.leg_node', '--transport', transport,
         '--ros-args', '-p', 'leg:=L1', '-p', 'mode:=realtime'],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=dict(os.environ))
    try:
        end = time.monotonic() + 60.0
        while time.monotonic() < end and len(heard) < 20:
            ex.spin_once(timeout_sec=0.05)
        assert len(heard) >= 20, 'the observer (rmw default, LOCALHOST) never heard the leg'
        maps = _shared_memory_maps(proc.pid)
        assert bool(maps) == uses_shm, maps
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
        ex.shutdown()
        node.destroy_node()
