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

"""coordinator_msgs: the message contract, and an exchange between two OS processes."""

import json
import pathlib
import signal
import subprocess
import sys
from typing import Any, Dict

import pytest

pytestmark = pytest.mark.unit

PEER = pathlib.Path(__file__).resolve().parent / 'msgs_peer.py'

# The fields the message definitions promise (external tools read these names).
LEG_STATE_FIELDS = {
    'header': 'std_msgs/Header', 'leg': 'string', 'tick': 'uint64', 'phase': 'uint8',
    'position': 'double', 'velocity': 'double', 'retraction_velocity': 'double',
    'protraction_velocity': 'double', 'retracted_distance': 'double',
    'pep_threshold': 'double', 'aep_threshold': 'double',
    # the coordination of the tick that made the state (0.2: was coordinator_msgs/Influence)
    'stepped': 'boolean',
    'rostral_present': 'boolean', 'caudal_present': 'boolean', 'contra_present': 'boolean',
    'm1_caudal_mm': 'double', 'm2_caudal_mm': 'double', 'm3_rostral_mm': 'double',
    'm1_contra_mm': 'double', 'm2_contra_mm': 'double', 'm4_contra_mm': 'double',
    'pep_unclamped_mm': 'double',
}

# Every field non-default; floats include negatives, non-integers, values with no short
# decimal form, -0.0, a subnormal and a huge number; integers use the top of their range.
SENT_STATE: Dict[str, Any] = {
    'header.stamp.sec': 2_000_000_001, 'header.stamp.nanosec': 123_456_789,
    'header.frame_id': 'leg_L3', 'leg': 'L3', 'tick': 2 ** 64 - 1, 'phase': 1,
    'position': -7.123456789012345, 'velocity': 0.1 + 0.2,
    'retraction_velocity': 10.0 / 3.0, 'protraction_velocity': 1.7976931348623157e308,
    'retracted_distance': -0.0, 'pep_threshold': -4.9e-324, 'aep_threshold': 3.75,
    'stepped': True, 'rostral_present': True, 'caudal_present': False, 'contra_present': True,
    'm1_caudal_mm': -2.5e-7, 'm2_caudal_mm': 1.0 / 7.0, 'm3_rostral_mm': -0.3183098861837907,
    'm1_contra_mm': -11.25, 'm2_contra_mm': 2.0 ** -30, 'm4_contra_mm': 98765.4321,
    'pep_unclamped_mm': -21.000000000000004,
}


def _to_wire(fields: Dict[str, Any]) -> Dict[str, Any]:
    return {k: v.hex() if isinstance(v, float) else v for k, v in fields.items()}


def test_leg_state_fields_match_the_contract() -> None:
    from coordinator_msgs.msg import LegState

    assert LegState.get_fields_and_field_types() == LEG_STATE_FIELDS
    assert list(LegState.get_fields_and_field_types()) == list(LEG_STATE_FIELDS)
    assert (LegState.STANCE, LegState.SWING) == (0, 1)


def test_sent_values_cover_every_field_with_non_defaults() -> None:
    from coordinator_msgs.msg import LegState

    # L3 has no caudal neighbour, so its state carries False there (exercising False on
    # the wire); every other field differs from its default.
    defaults_allowed = {'caudal_present'}
    for msg_type, sent in ((LegState, SENT_STATE),):
        names = set(msg_type.get_fields_and_field_types()) - {'header'}
        names |= {'header.stamp.sec', 'header.stamp.nanosec', 'header.frame_id'}
        assert set(sent) == names
        default = msg_type()
        for name, value in _to_wire(sent).items():
            if '.' in name or name in defaults_allowed:
                continue
            default_value = getattr(default, name)
            if isinstance(default_value, float):
                default_value = default_value.hex()
            assert value != default_value, f'{msg_type.__name__}.{name} is its default'


@pytest.mark.graph
@pytest.mark.timeout(120)
def test_leg_state_round_trips_between_processes(venv_python: str) -> None:
    sub = subprocess.Popen([venv_python, str(PEER), 'sub', '--timeout', '60'],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    pub = subprocess.Popen(
        [venv_python, str(PEER), 'pub',
         json.dumps({'LegState': _to_wire(SENT_STATE)}),
         '--timeout', '60'],
        stderr=subprocess.PIPE, text=True)
    try:
        out, err = sub.communicate(timeout=90)
    finally:
        pub.send_signal(signal.SIGINT)
        try:
            _, pub_err = pub.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            pub.kill()
            _, pub_err = pub.communicate()
    assert sub.returncode == 0, f'subscriber failed:\n{err}\npublisher:\n{pub_err}'
    assert pub.returncode == 0, f'publisher did not stop cleanly on SIGINT:\n{pub_err}'
    assert out.splitlines()[0] == 'READY'
    received = json.loads(out.splitlines()[-1])

    for key, sent in (('LegState', SENT_STATE),):
        got = received[key]
        assert set(got) == set(sent)
        for name, value in sent.items():
            if isinstance(value, float):
                # bit-exact: compare the exact hexadecimal representation (keeps -0.0)
                assert got[name] == value.hex(), f'{key}.{name}'
                assert float.fromhex(got[name]) == value or value != value
            else:
                assert got[name] == value, f'{key}.{name}'
                assert type(got[name]) is type(value), f'{key}.{name}'
    assert sub.pid != pub.pid and sys.executable == venv_python
