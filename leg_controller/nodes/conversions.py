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

"""Conversions between ROS messages and the model core's values (no logic beyond that)."""

import functools
import math
import struct
from typing import Any, Iterable, Optional, Tuple

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from coordinator_msgs.msg import LegState
from leg_controller.model.controller import LegSnapshot, StepResult
from leg_controller.model.coordination import SHIFT_FIELDS
from leg_controller.model.topology import LEGS, ROLES


def stamp_from_ns(ns: int) -> Time:
    """Return a ``builtin_interfaces/Time`` for ``ns`` nanoseconds."""
    sec, nanosec = _time_args(ns)
    return Time(sec=sec, nanosec=nanosec)


def _time_args(stamp_ns: int) -> Tuple[int, int]:
    """Return ``(sec, nanosec)`` of a ``builtin_interfaces/Time`` of ``stamp_ns``."""
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    return sec, nanosec


def stamp_to_s(stamp: Time) -> float:
    """Return a ``builtin_interfaces/Time`` in s."""
    return stamp.sec + stamp.nanosec * 1e-9


def _coordination(result: Optional[StepResult]) -> Tuple[Any, ...]:
    """Return the coordination fields of ``LegState`` (from ``stepped`` on) of a tick.

    ``result`` None (a state no tick made): not stepped, no neighbour present, no shift,
    ``pep_unclamped_mm`` NaN.
    """
    if result is None:
        return _NOT_STEPPED
    inf, present = result.influences, result.present
    return (True, *(bool(present[role]) for role in ROLES),
            *(getattr(inf, name) for name in SHIFT_FIELDS))


COORDINATION_FIELDS = ('stepped', *(f'{role}_present' for role in ROLES), *SHIFT_FIELDS)
"""The fields of ``LegState`` that say what the tick that made it applied, in their order."""
_NOT_STEPPED = (False, *(False for _ in ROLES),
                *(math.nan if name == 'pep_unclamped_mm' else 0.0 for name in SHIFT_FIELDS))
"""The coordination fields of a state no tick made (tick 0, a waiting leg's repeat)."""


def snapshot_to_msg(s: LegSnapshot, stamp: Time, out: Optional[LegState] = None,
                    result: Optional[StepResult] = None) -> LegState:
    """Return the ``LegState`` message of a leg's state.

    ``result``: the step that made ``s`` (its threshold shifts fill the coordination
    fields); None for a state no tick made (tick 0, a repeat while waiting). With ``out``,
    that message is filled in and returned.
    """
    msg = LegState() if out is None else out
    msg.header.stamp = stamp
    msg.header.frame_id = f'leg_{s.leg}'
    msg.leg = s.leg
    msg.tick = int(s.tick)
    msg.phase = LegState.SWING if s.swing else LegState.STANCE
    msg.position = s.position_mm
    msg.velocity = s.velocity_mm_s
    msg.retraction_velocity = s.retraction_velocity_mm_s
    msg.protraction_velocity = s.protraction_velocity_mm_s
    msg.retracted_distance = s.retracted_mm
    msg.pep_threshold = s.pep_threshold_mm
    msg.aep_threshold = s.aep_threshold_mm
    for name, value in zip(COORDINATION_FIELDS, _coordination(result)):
        setattr(msg, name, value)
    return msg


_CDR_ENDIAN = {b'\x00\x00': '>', b'\x00\x01': '<'}
"""Byte order of a serialized message by its CDR encapsulation id (plain CDR, BE / LE)."""


def leg_state_progress(data: bytes) -> Tuple[int, int, int]:
    """Return ``(tick, stamp_ns, phase)`` of a serialized ``LegState`` without decoding it.

    What the recorder needs of every state for the live progress, read in place from the
    CDR bytes (the layout of ``LegState.msg``: header stamp, frame_id, leg, tick, phase)
    at a fraction of the cost of :func:`rclpy.serialization.deserialize_message`.

    Raises:
        ValueError: ``data`` is not a plain-CDR ``LegState`` (too short, another encoding).

    """
    endian = _CDR_ENDIAN.get(bytes(data[:2]))
    if endian is None:
        raise ValueError(f'not a plain CDR message (encapsulation {bytes(data[:2])!r})')
    try:
        sec, nanosec, frame_len = struct.unpack_from(endian + 'iII', data, 4)
        at = 16 + frame_len  # the body starts at 4; alignment counts from there
        at += -(at - 4) % 4
        (leg_len,) = struct.unpack_from(endian + 'I', data, at)
        at += 4 + leg_len
        at += -(at - 4) % 8
        tick, phase = struct.unpack_from(endian + 'QB', data, at)
    except struct.error:
        raise ValueError(f'{len(data)} bytes are too short for a LegState') from None
    return tick, sec * 1_000_000_000 + nanosec, phase


def msg_to_snapshot(msg: LegState) -> LegSnapshot:
    """Return the state carried by a ``LegState``; raise ``ValueError`` naming a bad field."""
    return _checked_snapshot(
        msg.leg, msg.tick, msg.phase, msg.position, msg.velocity, msg.retraction_velocity,
        msg.protraction_velocity, msg.retracted_distance, msg.pep_threshold, msg.aep_threshold)


def _checked_snapshot(leg: str, tick: int, phase: int, position: float, velocity: float,
                      retraction_velocity: float, protraction_velocity: float,
                      retracted_distance: float, pep_threshold: float,
                      aep_threshold: float) -> LegSnapshot:
    """Return the snapshot of ``LegState`` fields; raise ``ValueError`` naming a bad one."""
    if leg not in LEGS:
        raise ValueError(f'LegState.leg = {leg!r} is not one of {", ".join(LEGS)}')
    if phase not in (LegState.STANCE, LegState.SWING):
        raise ValueError(f'LegState.phase = {phase} of {leg} is not STANCE (0) or '
                         f'SWING (1)')
    for name, value in (('velocity', velocity), ('pep_threshold', pep_threshold),
                        ('aep_threshold', aep_threshold)):  # the rest: validate()
        if not math.isfinite(value):
            raise ValueError(f'LegState.{name} of {leg} is not finite')
    snap = LegSnapshot(
        leg=leg, tick=int(tick), swing=phase == LegState.SWING,
        position_mm=float(position), retracted_mm=float(retracted_distance),
        retraction_velocity_mm_s=float(retraction_velocity),
        protraction_velocity_mm_s=float(protraction_velocity),
        pep_threshold_mm=float(pep_threshold), aep_threshold_mm=float(aep_threshold))
    snap.validate()
    return snap


_STAMP = {e: struct.Struct(e + 'iII') for e in _CDR_ENDIAN.values()}
_UINT32 = {e: struct.Struct(e + 'I') for e in _CDR_ENDIAN.values()}
_TICK_PHASE = {e: struct.Struct(e + 'QB') for e in _CDR_ENDIAN.values()}
_FLOATS = {e: struct.Struct(e + '7d') for e in _CDR_ENDIAN.values()}


def snapshot_from_cdr(data: bytes) -> Tuple[LegSnapshot, float]:
    """Return the state and the header stamp (s) of a serialized ``LegState``.

    What a leg needs of each neighbour state, read in place from the CDR bytes (the layout
    of ``LegState.msg``) instead of building a message object first: the same snapshot and
    the same checks as :func:`msg_to_snapshot` of the deserialized message (the tests
    compare the two on generated messages), at a fraction of the cost.

    Raises:
        ValueError: ``data`` is not a plain-CDR ``LegState`` (too short, another encoding,
            a string that is not UTF-8), or a field is bad (as :func:`msg_to_snapshot`).

    """
    endian = _CDR_ENDIAN.get(bytes(data[:2]))
    if endian is None:
        raise ValueError(f'not a plain CDR message (encapsulation {bytes(data[:2])!r})')
    try:
        sec, nanosec, frame_len = _STAMP[endian].unpack_from(data, 4)
        at = 16 + frame_len  # the body starts at 4; alignment counts from there
        at += -(at - 4) % 4
        (leg_len,) = _UINT32[endian].unpack_from(data, at)
        if leg_len < 1 or at + 4 + leg_len > len(data):
            raise ValueError(f'LegState.leg has a length of {leg_len} in {len(data)} bytes')
        leg = bytes(data[at + 4:at + 3 + leg_len]).decode('utf-8')
        at += 4 + leg_len
        at += -(at - 4) % 8
        tick, phase = _TICK_PHASE[endian].unpack_from(data, at)
        at += 9
        at += -(at - 4) % 8
        floats = _FLOATS[endian].unpack_from(data, at)
    except struct.error:
        raise ValueError(f'{len(data)} bytes are too short for a LegState') from None
    except UnicodeDecodeError:
        raise ValueError('LegState.leg is not UTF-8') from None
    return _checked_snapshot(leg, tick, phase, *floats), sec + nanosec * 1e-9


class _CdrLayout:
    """The ``struct`` format of a little-endian plain-CDR message, built field by field.

    CDR aligns each primitive to its size (8 at most), counted from the start of the body,
    which follows the 4-byte encapsulation header (``00 01 00 00``: plain CDR, little
    endian); a string is its length (uint32, with the terminating NUL) and its bytes.
    Padding bytes are zero (Fast CDR leaves them as they were: no reader looks at them).
    """

    ENCAPSULATION = b'\x00\x01\x00\x00'

    def __init__(self) -> None:
        self._fmt = ['<4s']
        self._at = 0  # offset in the body

    def primitive(self, code: str) -> '_CdrLayout':
        size = struct.calcsize('<' + code)
        pad = -self._at % size
        self._fmt.append('x' * pad + code)
        self._at += pad + size
        return self

    def string(self, length: int) -> '_CdrLayout':
        """Add a string of ``length`` bytes (without the NUL): packed as (len + 1, bytes)."""
        self.primitive('I')
        self._fmt.append(f'{length + 1}s')
        self._at += length + 1
        return self

    def build(self) -> struct.Struct:
        return struct.Struct(''.join(self._fmt))


def _cstring(text: str) -> Tuple[int, bytes]:
    """Return the (length with NUL, bytes) arguments of a CDR string."""
    data = text.encode('utf-8')
    return len(data) + 1, data


@functools.lru_cache(maxsize=None)
def _leg_state_layout(leg: str) -> Tuple[struct.Struct, Tuple[Any, ...]]:
    """Return the layout of a ``LegState`` of ``leg`` and its constant string arguments."""
    frame, name = _cstring(f'leg_{leg}'), _cstring(leg)
    layout = (_CdrLayout().primitive('i').primitive('I').string(len(frame[1]))
              .string(len(name[1])).primitive('Q').primitive('B'))
    for _ in range(7):
        layout.primitive('d')
    for _ in range(4):  # stepped, rostral_present, caudal_present, contra_present
        layout.primitive('?')
    for _ in range(7):
        layout.primitive('d')
    return layout.build(), frame + name


def snapshot_to_cdr(s: LegSnapshot, stamp_ns: int, result: Optional[StepResult] = None) -> bytes:
    """Return the serialized ``LegState`` of a leg's state, stamped ``stamp_ns``.

    The message ``snapshot_to_msg(s, stamp_from_ns(stamp_ns), result=result)``, serialized
    as :func:`rclpy.serialization.serialize_message` does it (same length, same bytes but
    for the padding; the tests decode it with rclpy and with rosbags on generated states),
    packed in one step instead of filling in a message object for rclpy to convert: what
    a leg publishes at every tick (``Publisher.publish`` takes the bytes).
    """
    layout, strings = _leg_state_layout(s.leg)
    return layout.pack(_CdrLayout.ENCAPSULATION, *_time_args(stamp_ns), *strings, s.tick,
                       LegState.SWING if s.swing else LegState.STANCE, s.position_mm,
                       s.velocity_mm_s, s.retraction_velocity_mm_s,
                       s.protraction_velocity_mm_s, s.retracted_mm, s.pep_threshold_mm,
                       s.aep_threshold_mm, *_coordination(result))


def diagnostic_array(stamp: Time, name: str, hardware_id: str, warn: bool, message: str,
                     values: Iterable[Tuple[str, str]], error: bool = False) -> DiagnosticArray:
    """Return a ``/diagnostics`` message with one status: level ERROR, WARN or OK.

    ERROR if ``error``, else WARN if ``warn``, else OK.
    """
    status = DiagnosticStatus()
    status.name = name
    status.hardware_id = hardware_id
    status.level = (DiagnosticStatus.ERROR if error else
                    DiagnosticStatus.WARN if warn else DiagnosticStatus.OK)
    status.message = message
    status.values = [KeyValue(key=k, value=v) for k, v in values]
    arr = DiagnosticArray()
    arr.header.stamp = stamp
    arr.status = [status]
    return arr
