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

"""Who talks to whom: the six legs and their neighbour relations, as data.

Legs are indexed in the fixed order ``L1 L2 L3 R1 R2 R3`` (the digit is the segment,
1 = front, 3 = rear). Every receiver has at most three neighbours, named by their *role*
as seen from the receiver:

- ``rostral``: the adjacent ipsilateral leg in front (sends mechanisms 3 and 5),
- ``caudal``: the adjacent ipsilateral leg behind (sends mechanisms 1 and 2),
- ``contra``: the other leg of the same segment (sends mechanisms 1c, 2c and 4).
"""

from typing import Dict, Optional, Tuple

import numpy as np
import numpy.typing as npt

LEGS: Tuple[str, ...] = ('L1', 'L2', 'L3', 'R1', 'R2', 'R3')
"""Leg names in the canonical order used by every array with a leg axis."""

ROLES: Tuple[str, ...] = ('rostral', 'caudal', 'contra')
"""Neighbour roles, as seen from the receiving leg."""

NUM_LEGS = 6


def leg_index(leg: str) -> int:
    """Return the index of ``leg`` in :data:`LEGS`; raise ``ValueError`` for an unknown name."""
    try:
        return LEGS.index(leg)
    except ValueError:
        raise ValueError(
            f'unknown leg {leg!r}: allowed are {", ".join(LEGS)}') from None


def segment(leg: str) -> int:
    """Return the segment index of ``leg``: 0 front, 1 middle, 2 rear."""
    return int(leg_index(leg) % 3)


def side(leg: str) -> str:
    """Return ``'L'`` or ``'R'``."""
    leg_index(leg)
    return leg[0]


def neighbour(leg: str, role: str) -> Optional[str]:
    """Return the neighbour of ``leg`` in ``role``, or ``None`` when the leg has none."""
    i = leg_index(leg)
    seg = i % 3
    if role == 'rostral':
        return LEGS[i - 1] if seg > 0 else None
    if role == 'caudal':
        return LEGS[i + 1] if seg < 2 else None
    if role == 'contra':
        return LEGS[(i + 3) % 6]
    raise ValueError(f'unknown role {role!r}: allowed are {", ".join(ROLES)}')


def neighbours(leg: str) -> Dict[str, Optional[str]]:
    """Return ``{role: neighbour or None}`` for all three roles of ``leg``."""
    return {role: neighbour(leg, role) for role in ROLES}


def senders(leg: str) -> Tuple[str, ...]:
    """Return the legs whose state ``leg`` must receive (its existing neighbours)."""
    return tuple(n for n in neighbours(leg).values() if n is not None)


def _role_index(role: str) -> Tuple[npt.NDArray[np.intp], npt.NDArray[np.float64]]:
    idx = np.zeros(NUM_LEGS, dtype=np.intp)
    mask = np.zeros(NUM_LEGS, dtype=np.float64)
    for i, leg in enumerate(LEGS):
        n = neighbour(leg, role)
        if n is not None:
            idx[i] = LEGS.index(n)
            mask[i] = 1.0
        else:
            idx[i] = i  # gather something harmless; the mask zeroes its influence
    return idx, mask


ROSTRAL_INDEX, HAS_ROSTRAL = _role_index('rostral')
"""Per receiver: index of the rostral sender (self where none) and 1.0/0.0 presence mask."""
CAUDAL_INDEX, HAS_CAUDAL = _role_index('caudal')
"""Per receiver: index of the caudal sender (self where none) and 1.0/0.0 presence mask."""
CONTRA_INDEX, HAS_CONTRA = _role_index('contra')
"""Per receiver: index of the contralateral partner and presence mask (all 1.0)."""
SEGMENT_OF_LEG: npt.NDArray[np.intp] = np.array([i % 3 for i in range(NUM_LEGS)], dtype=np.intp)
"""Segment (0 front, 1 middle, 2 rear) of each leg in :data:`LEGS` order."""
