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

"""A leg publishes CDR bytes it packs itself (``snapshot_to_cdr``).

They must be the message the typed path builds (``snapshot_to_msg``), serialized: the same
length as rclpy's serialization, and decoded by two independent readers (rclpy's and
rosbags') into exactly that message, every float bit for bit, with the threshold shifts of
the step that made the state (or none, for a state no tick made).
"""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import get_types_from_msg, get_typestore, Stores

from coordinator_msgs.msg import LegState
from leg_controller.bag import msgdefs
from leg_controller.model.controller import LegSnapshot, StepResult
from leg_controller.model.coordination import Influences
from leg_controller.model.topology import LEGS, ROLES
from leg_controller.nodes.conversions import (
    COORDINATION_FIELDS, snapshot_from_cdr, snapshot_to_cdr, snapshot_to_msg, stamp_from_ns)

pytestmark = pytest.mark.unit

FINITE = st.floats(allow_nan=False, allow_infinity=False) | st.sampled_from([0.0, -0.0])
STAMP_NS = st.integers(0, (2 ** 31 - 1) * 1_000_000_000)


def rosbags_store():  # noqa: ANN201
    store = get_typestore(Stores.ROS2_JAZZY)
    name = 'coordinator_msgs/msg/LegState'
    store.register(get_types_from_msg(
        msgdefs.find_msg_file('coordinator_msgs', 'LegState').read_text(), name))
    return store


STORE = rosbags_store()


@st.composite
def snapshots(draw):  # noqa: ANN201
    return LegSnapshot(
        leg=draw(st.sampled_from(LEGS)), tick=draw(st.integers(0, 2 ** 62)),
        swing=draw(st.booleans()), position_mm=draw(FINITE), retracted_mm=draw(FINITE),
        retraction_velocity_mm_s=draw(FINITE), protraction_velocity_mm_s=draw(FINITE),
        pep_threshold_mm=draw(FINITE), aep_threshold_mm=draw(FINITE))


def bits(value: float):  # noqa: ANN201
    return ('nan',) if math.isnan(value) else (value, math.copysign(1.0, value))


def assert_same_fields(a, b, fields) -> None:
    for name in fields:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, float):
            assert bits(x) == bits(y), name
        else:
            assert x == y, name


STATE_FIELDS = ('leg', 'tick', 'phase', 'position', 'velocity', 'retraction_velocity',
                'protraction_velocity', 'retracted_distance', 'pep_threshold',
                'aep_threshold') + COORDINATION_FIELDS
SHIFTS = ('m1_caudal_mm', 'm2_caudal_mm', 'm3_rostral_mm', 'm1_contra_mm', 'm2_contra_mm',
          'm4_contra_mm', 'pep_unclamped_mm')
"""The fields of ``Influences`` that ``LegState`` carries under the same names."""


def assert_header(decoded, want) -> None:
    assert decoded.header.stamp.sec == want.header.stamp.sec
    assert decoded.header.stamp.nanosec == want.header.stamp.nanosec
    assert decoded.header.frame_id == want.header.frame_id


def decoded_both_ways(data):  # noqa: ANN201
    return (deserialize_message(data, LegState),
            STORE.deserialize_cdr(data, 'coordinator_msgs/msg/LegState'))


@settings(max_examples=300, deadline=None, database=None, derandomize=True)
@given(snapshots(), STAMP_NS)
def test_a_packed_state_is_the_typed_message_serialized(snap, stamp_ns):
    want = snapshot_to_msg(snap, stamp_from_ns(stamp_ns))
    data = snapshot_to_cdr(snap, stamp_ns)
    assert len(data) == len(serialize_message(want))
    for decoded in decoded_both_ways(data):
        assert_header(decoded, want)
        assert_same_fields(decoded, want, STATE_FIELDS)
        # no tick made it: not stepped, nobody present, no shift, no unclamped PEP
        assert not decoded.stepped and not decoded.rostral_present
        assert not decoded.caudal_present and not decoded.contra_present
        assert [getattr(decoded, f) for f in SHIFTS[:-1]] == [0.0] * 6
        assert math.isnan(decoded.pep_unclamped_mm)


@settings(max_examples=300, deadline=None, database=None, derandomize=True)
@given(snapshots(), STAMP_NS, st.lists(FINITE, min_size=9, max_size=9),
       st.lists(st.booleans(), min_size=3, max_size=3))
def test_a_packed_step_carries_its_shifts(snap, stamp_ns, values, present):
    result = StepResult(snap, Influences(*values), dict(zip(ROLES, present)))
    want = snapshot_to_msg(snap, stamp_from_ns(stamp_ns), result=result)
    data = snapshot_to_cdr(snap, stamp_ns, result)
    assert len(data) == len(serialize_message(want))
    for decoded in decoded_both_ways(data):
        assert_header(decoded, want)
        assert_same_fields(decoded, want, STATE_FIELDS)
        # each shift under its own name (not only as the typed path put it)
        assert decoded.stepped
        for name in SHIFTS:
            assert bits(getattr(decoded, name)) == bits(getattr(result.influences, name)), name
        assert [decoded.rostral_present, decoded.caudal_present,
                decoded.contra_present] == [present[ROLES.index(r)] for r in
                                            ('rostral', 'caudal', 'contra')]


def test_the_coordination_fields_end_the_message_in_the_packed_order():
    # the pack writes them positionally: their order must be the .msg file's
    assert list(LegState.get_fields_and_field_types())[-len(COORDINATION_FIELDS):] == list(
        COORDINATION_FIELDS)
    assert SHIFTS == COORDINATION_FIELDS[4:]


def test_a_published_state_reads_back_in_place():
    snap = LegSnapshot('R3', 7, True, -0.0, 0.0, 20.0, 100.0, -9.5, 10.0)
    back, stamp_s = snapshot_from_cdr(snapshot_to_cdr(snap, 3_250_000_000))
    assert back == snap and stamp_s == 3.25
    # with the shifts of a step appended, a neighbour reads the same state
    result = StepResult(snap, Influences(*([-1.5] * 9)), dict.fromkeys(ROLES, True))
    assert snapshot_from_cdr(snapshot_to_cdr(snap, 3_250_000_000, result)) == (back, 3.25)
    assert math.copysign(1.0, back.position_mm) == -1.0
