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

"""A leg's recent phases kept as their changes: the live progress of a run, compactly.

The recorder has every state of every leg; for the live progress of ``hexapod run`` (the
newest tick, the gait label of :func:`leg_controller.model.metrics.live_gait_window`) it
keeps, per leg, only the samples at which the phase changed (and the first and the newest
sample), and reports them as text a few times per second. Put on a grid as a bag is read
(each grid time takes the last sample at or before it), these samples give the same
phase at every grid time from their first sample on as all the states would.
"""

from collections import deque
from typing import Deque, List, NamedTuple, Optional

STATUS_KEY_PREFIX = 'phases '
"""Key of a leg's record in the recorder's status: this prefix, then the state topic."""

MAX_CHANGES = 64
"""Phase changes kept per leg (32 steps: the last seconds of a walk at any speed)."""


class PhaseSample(NamedTuple):
    """One state of a leg: its tick, its header stamp (ns) and its phase (1 = swing)."""

    tick: int
    stamp_ns: int
    phase: int


class PhaseRecord:
    """The first state of a leg, the states at which its phase changed, and its newest.

    Feed the states in the order they were published (:meth:`add`); :meth:`samples`
    returns at most ``max_changes + 1`` samples (the oldest changes are dropped first).

    Args:
        max_changes: phase changes to keep (>= 1).

    Raises:
        ValueError: ``max_changes`` < 1.

    """

    def __init__(self, max_changes: int = MAX_CHANGES) -> None:
        if max_changes < 1:
            raise ValueError(f'max_changes = {max_changes} must be at least 1')
        self._kept: Deque[PhaseSample] = deque(maxlen=max_changes)
        self._newest: Optional[PhaseSample] = None

    def add(self, tick: int, stamp_ns: int, phase: int) -> None:
        """Take the next state of the leg (tick, header stamp in ns, phase 0 or 1)."""
        sample = PhaseSample(int(tick), int(stamp_ns), int(phase))
        if self._newest is None or sample.phase != self._newest.phase:
            self._kept.append(sample)
        self._newest = sample

    @property
    def newest(self) -> Optional[PhaseSample]:
        """Return the newest state taken (None before the first)."""
        return self._newest

    def samples(self) -> List[PhaseSample]:
        """Return the kept samples, oldest first, the newest state last."""
        out = list(self._kept)
        if self._newest is not None and (not out or out[-1] != self._newest):
            out.append(self._newest)
        return out

    def encode(self) -> str:
        """Return :meth:`samples` as text: ``tick:stamp_ns:phase`` separated by spaces."""
        return ' '.join(f'{s.tick}:{s.stamp_ns}:{s.phase}' for s in self.samples())


def decode_samples(text: str) -> List[PhaseSample]:
    """Return the samples of :meth:`PhaseRecord.encode`'s ``text``.

    Raises:
        ValueError: ``text`` is not a space-separated list of ``tick:stamp_ns:phase`` with
            integer ticks and stamps >= 0 and phases 0 or 1 (naming the bad entry).

    """
    out = []
    for entry in text.split():
        parts = entry.split(':')
        try:
            tick, stamp_ns, phase = (int(p) for p in parts)
        except ValueError:
            raise ValueError(f'phase sample {entry!r} is not tick:stamp_ns:phase (integers)'
                             ) from None
        if tick < 0 or stamp_ns < 0 or phase not in (0, 1):
            raise ValueError(f'phase sample {entry!r}: tick and stamp must be >= 0 and the '
                             'phase 0 (stance) or 1 (swing)')
        out.append(PhaseSample(tick, stamp_ns, phase))
    return out
