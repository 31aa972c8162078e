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

"""A leg reads its neighbours' states in place from the CDR bytes (``snapshot_from_cdr``).

For any ``LegState`` (valid, or with any field bad) it must give what the typed path gives:
the same snapshot (bit for bit: lockstep equals ``simulate()`` through it) and header
stamp, or a ``ValueError`` with the same message; bytes that are no ``LegState`` at all
(cut short, another encoding) give a ``ValueError`` too, never another exception.
"""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import pytest
from rclpy.serialization import serialize_message

from coordinator_msgs.msg import LegState
from leg_controller.model.topology import LEGS
from leg_controller.nodes.conversions import msg_to_snapshot, snapshot_from_cdr, stamp_to_s

pytestmark = pytest.mark.unit

FLOAT_FIELDS = ('position', 'velocity', 'retraction_velocity', 'protraction_velocity',
                'retracted_distance', 'pep_threshold', 'aep_threshold')
ANY_FLOAT = st.floats() | st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0])
TEXT = st.text(st.characters(codec='utf-8', exclude_characters='\x00'), max_size=12)


@st.composite
def leg_states(draw):
    msg = LegState()
    msg.header.stamp.sec = draw(st.integers(-2 ** 31, 2 ** 31 - 1))
    msg.header.stamp.nanosec = draw(st.integers(0, 2 ** 32 - 1))
    msg.header.frame_id = draw(TEXT)
    msg.leg = draw(st.sampled_from(LEGS) | TEXT)
    msg.tick = draw(st.integers(0, 2 ** 64 - 1))
    msg.phase = draw(st.sampled_from([LegState.STANCE, LegState.SWING]) | st.integers(0, 255))
    for name in FLOAT_FIELDS:
        setattr(msg, name, draw(ANY_FLOAT))
    return msg


def typed(msg):
    """Return ``(snapshot, stamp_s)`` or the ``ValueError`` message of the typed path."""
    try:
        return msg_to_snapshot(msg), stamp_to_s(msg.header.stamp)
    except ValueError as exc:
        return str(exc)


def in_place(data):
    try:
        return snapshot_from_cdr(data)
    except ValueError as exc:
        return str(exc)


def same(a, b):
    """Equal, with floats compared bit for bit (NaN never reaches a snapshot)."""
    if isinstance(a, str) or isinstance(b, str):
        return a == b
    return a[0] == b[0] and math.copysign(1, a[1]) == math.copysign(1, b[1]) and a[1] == b[1]


@settings(max_examples=400, deadline=None, database=None, derandomize=True)
@given(leg_states())
def test_in_place_equals_the_typed_path(msg):
    data = serialize_message(msg)
    assert same(in_place(data), typed(msg))


@settings(max_examples=200, deadline=None, database=None, derandomize=True)
@given(leg_states(), st.data())
def test_cut_short_or_foreign_bytes_give_a_value_error(msg, data):
    raw = serialize_message(msg)
    cut = data.draw(st.integers(0, len(raw) - 9))  # at least the last float is cut off
    with pytest.raises(ValueError):
        snapshot_from_cdr(raw[:cut])
    with pytest.raises(ValueError, match='not a plain CDR message'):
        snapshot_from_cdr(b'\x00\x07' + raw[2:])


def test_a_valid_state_and_its_stamp():
    msg = LegState(leg='R2', tick=2 ** 40, phase=LegState.SWING, position=-3.25,
                   velocity=100.0, retraction_velocity=20.0, protraction_velocity=100.0,
                   retracted_distance=0.0, pep_threshold=-9.5, aep_threshold=10.0)
    msg.header.frame_id = 'leg_R2'
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 500_000_000
    snap, stamp_s = snapshot_from_cdr(serialize_message(msg))
    assert (snap.leg, snap.tick, snap.swing, snap.position_mm, snap.pep_threshold_mm) == (
        'R2', 2 ** 40, True, -3.25, -9.5)
    assert stamp_s == 12.5
    msg.leg = 'L\u00e9g'  # a UTF-8 name that is no leg
    with pytest.raises(ValueError, match="LegState.leg = 'L\u00e9g' is not one of"):
        snapshot_from_cdr(serialize_message(msg))
