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

"""One side of a two-process exchange of coordinator_msgs (a test helper and smoke demo).

``pub FIELDS_JSON``: publish one LegState built from ``FIELDS_JSON``
(``{"LegState": {...}}``; floats given as ``float.hex`` strings so they
are bit-exact) once a subscriber has matched each topic, then republish them every 0.2 s
until SIGINT.

``sub``: print ``READY`` once both subscriptions exist, then print one JSON line
``{"LegState": {...}}`` with the first message of the topic (floats
as ``float.hex`` strings) and exit 0; exit 1 if nothing arrives within ``--timeout`` s.

``demo``: run a ``sub`` and a ``pub`` as two OS processes and show what crossed over.

Fields are flattened: ``header`` becomes ``header.stamp.sec``, ``header.stamp.nanosec`` and
``header.frame_id``.
"""

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from typing import Any, Dict, List, Optional

TOPIC_STATE = 'peer_test/leg_state'
SCRIPT = os.path.abspath(__file__)


def flatten(msg: Any) -> Dict[str, Any]:
    """Return the fields of a LegState as a flat dict (floats as hex)."""
    out: Dict[str, Any] = {
        'header.stamp.sec': msg.header.stamp.sec,
        'header.stamp.nanosec': msg.header.stamp.nanosec,
        'header.frame_id': msg.header.frame_id,
    }
    for name in msg.get_fields_and_field_types():
        if name == 'header':
            continue
        value = getattr(msg, name)
        out[name] = value.hex() if isinstance(value, float) else value
    return out


def build(msg_type: Any, fields: Dict[str, Any]) -> Any:
    """Return a ``msg_type`` filled from a flat dict made by :func:`flatten`."""
    msg = msg_type()
    msg.header.stamp.sec = int(fields['header.stamp.sec'])
    msg.header.stamp.nanosec = int(fields['header.stamp.nanosec'])
    msg.header.frame_id = str(fields['header.frame_id'])
    for name, type_name in msg.get_fields_and_field_types().items():
        if name == 'header':
            continue
        value = fields[name]
        if type_name in ('double', 'float'):
            value = float.fromhex(value)
        setattr(msg, name, value)
    return msg


def _qos() -> Any:
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    return QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def run_pub(fields: Dict[str, Any], timeout_s: float) -> int:
    """Publish the messages once matched, then keep republishing until SIGINT."""
    import rclpy
    from rclpy.executors import ExternalShutdownException

    from coordinator_msgs.msg import LegState

    rclpy.init()
    node = rclpy.create_node('msgs_peer_pub')
    state = build(LegState, fields['LegState'])
    pub_state = node.create_publisher(LegState, TOPIC_STATE, _qos())
    deadline = node.get_clock().now().nanoseconds + int(timeout_s * 1e9)
    try:
        while pub_state.get_subscription_count() == 0:
            if node.get_clock().now().nanoseconds > deadline:
                print('pub: no subscriber matched', file=sys.stderr)
                return 1
            rclpy.spin_once(node, timeout_sec=0.05)

        def _publish() -> None:
            pub_state.publish(state)

        _publish()
        node.create_timer(0.2, _publish)
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def run_sub(timeout_s: float) -> int:
    """Print the first LegState received as one JSON line."""
    import rclpy
    from rclpy.executors import ExternalShutdownException

    from coordinator_msgs.msg import LegState

    rclpy.init()
    node = rclpy.create_node('msgs_peer_sub')
    received: Dict[str, Dict[str, Any]] = {}

    def _store(key: str) -> Any:
        def _callback(msg: Any) -> None:
            received.setdefault(key, flatten(msg))
        return _callback

    node.create_subscription(LegState, TOPIC_STATE, _store('LegState'), _qos())
    print('READY', flush=True)
    deadline = node.get_clock().now().nanoseconds + int(timeout_s * 1e9)
    try:
        while not received and node.get_clock().now().nanoseconds < deadline:
            rclpy.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    if not received:
        print(f'sub: received only {sorted(received)} before the deadline', file=sys.stderr)
        return 1
    print(json.dumps(received, sort_keys=True), flush=True)
    return 0


def demo_fields() -> Dict[str, Dict[str, Any]]:
    """Return distinctive, non-default values for every field of the message."""
    return {
        'LegState': {
            'header.stamp.sec': 1234567, 'header.stamp.nanosec': 890123456,
            'header.frame_id': 'leg_R2', 'leg': 'R2', 'tick': 2 ** 64 - 2, 'phase': 1,
            'position': (-12.345678901234567).hex(), 'velocity': (0.1 + 0.2).hex(),
            'retraction_velocity': (1.0 / 3.0).hex(), 'protraction_velocity': 1e300.hex(),
            'retracted_distance': (-0.0).hex(), 'pep_threshold': (-5e-324).hex(),
            'aep_threshold': 7.25.hex(), 'stepped': True,
            'rostral_present': True, 'caudal_present': False, 'contra_present': True,
            'm1_caudal_mm': (-3.25).hex(), 'm2_caudal_mm': 1.5e-3.hex(),
            'm3_rostral_mm': (-0.7071067811865476).hex(), 'm1_contra_mm': (-1e-9).hex(),
            'm2_contra_mm': (2.0 ** -20).hex(), 'm4_contra_mm': 123456.789.hex(),
            'pep_unclamped_mm': (-17.0000000001).hex(),
        },
    }


def run_demo(timeout_s: float) -> int:
    """Run ``sub`` and ``pub`` as two processes; print what the subscriber received."""
    fields = demo_fields()
    sub = subprocess.Popen([sys.executable, SCRIPT, 'sub', '--timeout', str(timeout_s)],
                           stdout=subprocess.PIPE, text=True)
    pub = subprocess.Popen([sys.executable, SCRIPT, 'pub', json.dumps(fields),
                            '--timeout', str(timeout_s)])
    try:
        out, _ = sub.communicate(timeout=timeout_s + 30)
    finally:
        pub.send_signal(signal.SIGINT)
        try:
            pub.wait(timeout=15)
        except subprocess.TimeoutExpired:
            pub.kill()
            pub.wait()
    lines = [line for line in out.splitlines() if line.startswith('{')]
    if sub.returncode != 0 or not lines:
        print('demo: the subscriber process received nothing', file=sys.stderr)
        return 1
    got = json.loads(lines[-1])
    ok = got == json.loads(json.dumps(fields))
    for key in ('LegState',):
        print(f'{key} received by process {sub.pid} from process {pub.pid}:')
        for name, value in got[key].items():
            if isinstance(value, str) and value.startswith(('0x', '-0x')):
                value = f'{float.fromhex(value)!r}'
            print(f'  {name:22s} {value}')
    print('demo: every field round-tripped' if ok else 'demo: FIELD MISMATCH')
    return 0 if ok and pub.returncode == 0 else 1


def main(argv: Optional[List[str]] = None) -> int:
    """Parse the command line and run one side (or the demo)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('mode', choices=('pub', 'sub', 'demo'))
    parser.add_argument('fields', nargs='?', help='JSON of the fields to publish (pub only)')
    parser.add_argument('--timeout', type=float, default=30.0,
                        help='seconds to wait for discovery / messages (default 30)')
    args = parser.parse_args(argv)
    started = time.monotonic()
    if args.mode == 'pub':
        if not args.fields:
            parser.error('pub needs FIELDS_JSON')
        return run_pub(json.loads(args.fields), args.timeout)
    if args.mode == 'sub':
        return run_sub(args.timeout)
    code = run_demo(args.timeout)
    print(f'demo: {time.monotonic() - started:.1f} s')
    return code


if __name__ == '__main__':
    sys.exit(main())
