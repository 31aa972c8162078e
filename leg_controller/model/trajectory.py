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

"""The ``Trajectory``: what the reference simulator returns and a recorded bag is read into."""

from dataclasses import dataclass, field
from typing import Tuple

import numpy as np
import numpy.typing as npt

from leg_controller.model.topology import LEGS

STANCE = 0
"""Phase code of stance (matches ``coordinator_msgs/msg/LegState.STANCE``)."""
SWING = 1
"""Phase code of swing (matches ``coordinator_msgs/msg/LegState.SWING``)."""


@dataclass(frozen=True)
class Trajectory:
    """Per-tick leg states of one run (shape (T, 6)) or of a batch of runs (shape (N, T, 6)).

    Tick 0 is the initial state; tick k is the state after k model updates (Box 2), so a
    run of ``steps`` updates has ``T = steps + 1`` ticks. The last axis is the leg axis in
    the order of :attr:`legs` (always ``L1 L2 L3 R1 R2 R3``).

    Attributes:
        position: leg position in mm, leg's own frame, forward positive; float64.
        phase: 0 (stance) or 1 (swing); uint8.
        pep_threshold: effective PEP in mm used in the update that produced the tick
            (tick 0: the intrinsic PEP); float64.
        aep_threshold: effective AEP in mm, likewise (tick 0: the intrinsic AEP); float64.
        dt: tick length in s.
        legs: leg names of the last axis.

    """

    position: npt.NDArray[np.float64]
    phase: npt.NDArray[np.uint8]
    pep_threshold: npt.NDArray[np.float64]
    aep_threshold: npt.NDArray[np.float64]
    dt: float
    legs: Tuple[str, ...] = field(default=LEGS)

    def __post_init__(self) -> None:
        """Check that the arrays agree in shape and have a six-leg last axis."""
        shape = self.position.shape
        if len(shape) not in (2, 3) or shape[-1] != len(LEGS):
            raise ValueError(
                f'Trajectory.position must have shape (T, 6) or (N, T, 6), got {shape}')
        for name in ('phase', 'pep_threshold', 'aep_threshold'):
            other = getattr(self, name).shape
            if other != shape:
                raise ValueError(
                    f'Trajectory.{name} has shape {other}, expected {shape} like position')
        if tuple(self.legs) != LEGS:
            raise ValueError(f'Trajectory.legs must be {LEGS}, got {tuple(self.legs)}')
        if not (self.dt > 0.0 and np.isfinite(self.dt)):
            raise ValueError(f'Trajectory.dt must be a positive finite number of s, got {self.dt}')

    @property
    def batched(self) -> bool:
        """Return True for a batch of runs (arrays of shape (N, T, 6))."""
        return self.position.ndim == 3

    @property
    def ticks(self) -> int:
        """Return the number of ticks T (updates + 1)."""
        return int(self.position.shape[-2])

    @property
    def time_s(self) -> npt.NDArray[np.float64]:
        """Return the time of each tick in s, shape (T,)."""
        return np.arange(self.ticks, dtype=np.float64) * self.dt

    def run(self, i: int) -> 'Trajectory':
        """Return run ``i`` of a batch as an unbatched trajectory."""
        if not self.batched:
            raise ValueError('Trajectory.run() needs a batched trajectory (N, T, 6)')
        return Trajectory(self.position[i], self.phase[i], self.pep_threshold[i],
                          self.aep_threshold[i], self.dt, self.legs)
