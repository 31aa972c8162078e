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

"""Ideal, hand-made gaits (sawtooth step patterns) whose metrics are known by construction.

Used by the tests and handy for checking a plot: a leg with period ``P`` ticks, swing
``S`` ticks and offset ``o`` swings on the ticks with ``(k - o) mod P < S``, moving from
PEP to AEP in swing and back at constant speed in stance. So its step period is ``P dt``,
swing ``S dt``, stance ``(P - S) dt``, duty factor ``(P - S) / P``, and the phase of leg B
relative to leg A is ``((o_B - o_A) mod P) / P``.
"""

from typing import Dict, List, Mapping, Sequence, Tuple

import numpy as np

from leg_controller.model.topology import LEGS
from leg_controller.model.trajectory import Trajectory

TRIPOD_OFFSETS = {'L1': 0, 'R2': 0, 'L3': 0, 'R1': 1, 'L2': 1, 'R3': 1}
"""Tripod in units of half a period: group L1 R2 L3 against R1 L2 R3."""
TETRAPOD_OFFSETS = {'L3': 0, 'R1': 0, 'L2': 1, 'R3': 1, 'L1': 2, 'R2': 2}
"""Tetrapod in units of a third of a period: rear-to-front waves, two legs per slot."""
WAVE_OFFSETS = {'L3': 0, 'L2': 1, 'L1': 2, 'R3': 3, 'R2': 4, 'R1': 5}
"""Wave gait in units of a sixth of a period: one leg at a time, left then right."""


def ideal_gait(period_ticks: int, swing_ticks: int, offsets_ticks: Mapping[str, int],
               ticks: int, dt: float = 0.005, aep_mm: float = 10.0,
               pep_mm: float = -10.0) -> Trajectory:
    """Return a sawtooth step pattern of ``ticks`` ticks (see the module docstring).

    Args:
        period_ticks: step period P in ticks (> swing_ticks).
        swing_ticks: swing duration S in ticks (>= 1).
        offsets_ticks: swing-onset offset o per leg name, in ticks.
        ticks: number of ticks T.
        dt: tick length in s.
        aep_mm: anterior extreme position (end of swing).
        pep_mm: posterior extreme position (start of swing).

    """
    if not 1 <= swing_ticks < period_ticks:
        raise ValueError(f'need 1 <= swing_ticks < period_ticks, got {swing_ticks}, '
                         f'{period_ticks}')
    k = np.arange(ticks)[:, np.newaxis]
    off = np.array([offsets_ticks[leg] for leg in LEGS])[np.newaxis, :]
    c = (k - off) % period_ticks
    swing = c < swing_ticks
    amp = aep_mm - pep_mm
    pos = np.where(swing, pep_mm + amp * c / swing_ticks,
                   aep_mm - amp * (c - swing_ticks) / (period_ticks - swing_ticks))
    return _make(pos, swing.astype(np.uint8), dt, aep_mm, pep_mm)


def scaled_offsets(units: Mapping[str, int], unit_ticks: int) -> Dict[str, int]:
    """Return ``{leg: units[leg] * unit_ticks}``."""
    return {leg: int(units[leg]) * unit_ticks for leg in LEGS}


def from_swings(swings: Mapping[str, Sequence[Tuple[int, int]]], ticks: int,
                dt: float = 0.005) -> Trajectory:
    """Return a trajectory whose legs swing on the half-open tick ranges given per leg.

    Legs not named stand still; positions are a plausible ramp (only phases matter here).
    """
    phase = np.zeros((ticks, len(LEGS)), dtype=np.uint8)
    for leg, ranges in swings.items():
        j = LEGS.index(leg)
        for start, stop in ranges:
            phase[start:stop, j] = 1
    pos = np.zeros((ticks, len(LEGS)))
    step = np.where(phase == 1, 1.0, -0.5)
    pos = np.cumsum(step, axis=0) * 0.1
    return _make(pos, phase, dt, 10.0, -10.0)


def onsets_from_periods(first: int, periods: Sequence[int]) -> List[int]:
    """Return swing-onset ticks starting at ``first`` and separated by ``periods``."""
    out = [int(first)]
    for p in periods:
        out.append(out[-1] + int(p))
    return out


def _make(pos: np.ndarray, phase: np.ndarray, dt: float, aep_mm: float,
          pep_mm: float) -> Trajectory:
    return Trajectory(position=np.ascontiguousarray(pos, dtype=np.float64),
                      phase=np.ascontiguousarray(phase, dtype=np.uint8),
                      pep_threshold=np.full(pos.shape, pep_mm),
                      aep_threshold=np.full(pos.shape, aep_mm), dt=float(dt))
