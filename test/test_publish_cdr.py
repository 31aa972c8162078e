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

"""A leg publishes CDR bytes it packs itself (``snapshot_to_cdr``, ``influence_to_cdr``).

They must be the message the typed path builds (``snapshot_to_msg``, ``influence_to_msg``),
serialized: the same length as rclpy's serialization, and decoded by two independent
readers (rclpy's and rosbags') into exactly that message, every float bit for bit.
"""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import get_types_from_msg, get_typestore, Stores

from coordinator_msgs.msg import Influence, LegState
from leg_controller.bag import msgdefs
from leg_controller.model.controller import LegSnapshot, StepResult
from leg_controller.model.coordination import Influences
from leg_controller.model.topology import LEGS, neighbours, ROLES
from leg_controller.nodes.conversions import (
    influence_to_cdr, influence_to_msg, snapshot_from_cdr, snapshot_to_cdr, snapshot_to_msg,
    stamp_from_ns)

FINITE = st.floats(allow_nan=False, allow_infinity=False) | st.sampled_from([0.0, -0.0])
STAMP_NS = st.integers(0, (2 ** 31 - 1) * 1_000_000_000)


def rosbags_store():  # noqa: ANN201
    store = get_typestore(Stores.ROS2_JAZZY)
    for base in ('LegState', 'Influence'):
        name = f'coordinator_msgs/msg/{base}'
        store.register(get_types_from_msg(
            msgdefs.find_msg_file('coordinator_msgs', base).read_text(), name))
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
    return (value, math.copysign(1.0, value))


def assert_same_fields(a, b, fields) -> None:
    for name in fields:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, float):
            assert bits(x) == bits(y), name
        else:
            assert x == y, name


STATE_FIELDS = ('leg', 'tick', 'phase', 'position', 'velocity', 'retraction_velocity',
                'protraction_velocity', 'retracted_distance', 'pep_threshold', 'aep_threshold')
INFLUENCE_FIELDS = ('leg', 'tick', 'rostral_leg', 'caudal_leg', 'contra_leg',
                    'rostral_present', 'caudal_present', 'contra_present', 'm1_caudal_mm',
                    'm2_caudal_mm', 'm3_rostral_mm', 'm1_contra_mm', 'm2_contra_mm',
                    'm4_contra_mm', 'pep_unclamped_mm', 'pep_threshold', 'aep_threshold')


def assert_header(decoded, want) -> None:
    assert decoded.header.stamp.sec == want.header.stamp.sec
    assert decoded.header.stamp.nanosec == want.header.stamp.nanosec
    assert decoded.header.frame_id == want.header.frame_id


@settings(max_examples=300, deadline=None, database=None, derandomize=True)
@given(snapshots(), STAMP_NS)
def test_a_packed_state_is_the_typed_message_serialized(snap, stamp_ns):
    want = snapshot_to_msg(snap, stamp_from_ns(stamp_ns))
    data = snapshot_to_cdr(snap, stamp_ns)
    assert len(data) == len(serialize_message(want))
    for decoded in (deserialize_message(data, LegState),
                    STORE.deserialize_cdr(data, 'coordinator_msgs/msg/LegState')):
        assert_header(decoded, want)
        assert_same_fields(decoded, want, STATE_FIELDS)


@settings(max_examples=300, deadline=None, database=None, derandomize=True)
@given(snapshots(), STAMP_NS, st.lists(FINITE, min_size=9, max_size=9),
       st.lists(st.booleans(), min_size=3, max_size=3))
def test_packed_influences_are_the_typed_message_serialized(snap, stamp_ns, values, present):
    result = StepResult(snap, Influences(*values), dict(zip(ROLES, present)))
    senders = {r: n for r, n in neighbours(snap.leg).items() if n is not None}
    want = influence_to_msg(result, senders, stamp_from_ns(stamp_ns))
    data = influence_to_cdr(result, senders, stamp_ns)
    assert len(data) == len(serialize_message(want))
    for decoded in (deserialize_message(data, Influence),
                    STORE.deserialize_cdr(data, 'coordinator_msgs/msg/Influence')):
        assert_header(decoded, want)
        assert_same_fields(decoded, want, INFLUENCE_FIELDS)


def test_a_published_state_reads_back_in_place():
    snap = LegSnapshot('R3', 7, True, -0.0, 0.0, 20.0, 100.0, -9.5, 10.0)
    back, stamp_s = snapshot_from_cdr(snapshot_to_cdr(snap, 3_250_000_000))
    assert back == snap and stamp_s == 3.25
    assert math.copysign(1.0, back.position_mm) == -1.0
