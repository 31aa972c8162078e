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

"""Static stability: support polygon of the stance feet and McGhee's stability margin.

Body frame (as ROS REP 103 ``base_link``, seen from above): ``x`` forward along the body
axis, ``y`` to the **left**, both in mm. A foot of leg ``i`` in segment ``s`` sits at
``x = position_i + segment_origin_mm[s]`` and ``y = +foot_lateral_mm[s]`` for the left legs
(L1 L2 L3) or ``y = -foot_lateral_mm[s]`` for the right legs (R1 R2 R3). The centre of mass
projects to ``(com_x_mm, 0)``.

The support polygon is the convex hull of the feet in stance (phase 0). The static
stability margin (McGhee 1976, cited in section 2 of the paper: the minimum distance
between the projection of the centre of gravity and the boundary of the area of support)
is signed: positive inside the polygon (distance to the nearest edge), negative outside
(minus the distance to the polygon). With fewer than three stance feet, or all of them on
one line, the polygon has no interior and the margin is minus the distance to the point or
segment they span (so at best 0); with no foot in stance it is ``-inf``. A tick is
*statically stable* when its margin is > 0.
"""

from dataclasses import dataclass
import itertools
import math
from typing import Any, Dict, Sequence, Tuple

import numpy as np
import numpy.typing as npt

from leg_controller.model.topology import LEGS, SEGMENT_OF_LEG
from leg_controller.model.trajectory import Trajectory

_PAIRS = np.array(list(itertools.combinations(range(len(LEGS)), 2)), dtype=np.intp)
_EPS_MM2 = 1e-9
_CHUNK_ROWS = 65536


@dataclass(frozen=True)
class StabilityGeometry:
    """Where the feet and the centre of mass are (mm, body frame; see the module docstring).

    Attributes:
        segment_origin_mm: x of the leg-frame origin per segment (front, middle, rear).
        foot_lateral_mm: lateral distance of the feet from the body axis per segment (> 0).
        com_x_mm: x of the centre of mass on the body axis.

    """

    segment_origin_mm: Tuple[float, float, float] = (0.0, -20.0, -40.0)
    foot_lateral_mm: Tuple[float, float, float] = (20.0, 20.0, 20.0)
    com_x_mm: float = -20.0

    def __post_init__(self) -> None:
        """Validate the shapes and signs."""
        for name in ('segment_origin_mm', 'foot_lateral_mm'):
            value = tuple(float(v) for v in getattr(self, name))
            if len(value) != 3 or not all(math.isfinite(v) for v in value):
                raise ValueError(f'{name} must be 3 finite numbers (front, middle, rear) in '
                                 f'mm, got {getattr(self, name)!r}')
            object.__setattr__(self, name, value)
        if any(v <= 0.0 for v in self.foot_lateral_mm):
            raise ValueError(f'foot_lateral_mm must be > 0 mm, got {self.foot_lateral_mm}')
        if not math.isfinite(float(self.com_x_mm)):
            raise ValueError(f'com_x_mm must be a finite number in mm, got {self.com_x_mm}')
        object.__setattr__(self, 'com_x_mm', float(self.com_x_mm))

    @classmethod
    def from_params(cls, params: Any) -> 'StabilityGeometry':
        """Return the geometry of ``params`` (a Params or another StabilityGeometry)."""
        if isinstance(params, StabilityGeometry):
            return params
        return cls(tuple(params.segment_origin_mm), tuple(params.foot_lateral_mm),
                   float(params.com_x_mm))


def foot_positions_mm(position_mm: npt.ArrayLike,
                      geometry: StabilityGeometry) -> npt.NDArray[np.float64]:
    """Return the feet in the body frame, shape (..., 6, 2) (x, y) in mm.

    Args:
        position_mm: leg positions in the legs' own frames, shape (..., 6), mm.
        geometry: segment origins and lateral offsets.

    """
    pos = np.asarray(position_mm, dtype=np.float64)
    if pos.shape[-1:] != (len(LEGS),):
        raise ValueError(f'position_mm must have a last axis of 6 legs, got {pos.shape}')
    origin = np.asarray(geometry.segment_origin_mm)[SEGMENT_OF_LEG]
    lateral = np.asarray(geometry.foot_lateral_mm)[SEGMENT_OF_LEG]
    sign = np.array([1.0 if leg.startswith('L') else -1.0 for leg in LEGS])
    out = np.empty(pos.shape + (2,), dtype=np.float64)
    out[..., 0] = pos + origin
    out[..., 1] = np.broadcast_to(sign * lateral, pos.shape)
    return out


def _margin_flat(feet: npt.NDArray[np.float64], stance: npt.NDArray[np.bool_],
                 com: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Margins for rows of feet (M, 6, 2) and stance masks (M, 6)."""
    pi = feet[:, _PAIRS[:, 0], :]                       # (M, P, 2)
    pj = feet[:, _PAIRS[:, 1], :]
    e = pj - pi                                         # (M, P, 2)
    rel = feet[:, np.newaxis, :, :] - pi[:, :, np.newaxis, :]   # (M, P, 6, 2)
    cross = e[..., np.newaxis, 0] * rel[..., 1] - e[..., np.newaxis, 1] * rel[..., 0]
    k_in = stance[:, np.newaxis, :]                     # (M, 1, 6)
    pair_in = stance[:, _PAIRS[:, 0]] & stance[:, _PAIRS[:, 1]]   # (M, P)
    left = np.all(~k_in | (cross >= -_EPS_MM2), axis=2)
    right = np.all(~k_in | (cross <= _EPS_MM2), axis=2)
    length = np.hypot(e[..., 0], e[..., 1])
    edge = pair_in & (left | right) & (length > 0.0)
    flat_pair = np.all(~k_in | (np.abs(cross) <= _EPS_MM2), axis=2)
    # The hull has an interior iff some stance pair sees a stance foot off its line.
    solid = np.any(pair_in & ~flat_pair & (length > 0.0), axis=1)
    orient = np.where(left, 1.0, -1.0)
    rc = com[np.newaxis, np.newaxis, :] - pi            # (M, P, 2)
    cp = e[..., 0] * rc[..., 1] - e[..., 1] * rc[..., 0]
    with np.errstate(divide='ignore', invalid='ignore'):
        d_line = np.where(edge, orient * cp / np.where(length > 0.0, length, 1.0), np.inf)
        t = np.clip((rc[..., 0] * e[..., 0] + rc[..., 1] * e[..., 1])
                    / np.where(length > 0.0, length ** 2, 1.0), 0.0, 1.0)
    near = pi + t[..., np.newaxis] * e
    d_seg = np.where(edge, np.hypot(com[0] - near[..., 0], com[1] - near[..., 1]), np.inf)
    # Single stance foot (or coincident feet): distance to the nearest stance foot.
    d_foot = np.where(stance, np.hypot(com[0] - feet[..., 0], com[1] - feet[..., 1]), np.inf)
    d_out = np.minimum(np.min(d_seg, axis=1), np.min(d_foot, axis=1))
    inside = solid & np.all(~edge | (d_line >= 0.0), axis=1)
    out: npt.NDArray[np.float64] = np.where(inside, np.min(d_line, axis=1), -d_out)
    out[~np.any(stance, axis=1)] = -np.inf
    return out


def stability_margin_mm(position_mm: npt.ArrayLike, phase: npt.ArrayLike,
                        geometry: StabilityGeometry) -> npt.NDArray[np.float64]:
    """Return the signed static stability margin in mm per tick, shape (...,).

    Args:
        position_mm: leg positions, shape (..., 6) (e.g. (T, 6) or (N, T, 6)), mm.
        phase: 0 stance / 1 swing, same shape.
        geometry: feet and centre-of-mass geometry.

    Returns:
        Positive inside the support polygon, negative outside, ``-inf`` without stance feet.

    """
    pos = np.asarray(position_mm, dtype=np.float64)
    ph = np.asarray(phase)
    if ph.shape != pos.shape:
        raise ValueError(f'phase shape {ph.shape} differs from position shape {pos.shape}')
    feet = foot_positions_mm(pos, geometry)
    return feet_margin_mm(feet, ph == 0, (geometry.com_x_mm, 0.0))


def feet_margin_mm(feet_mm: npt.ArrayLike, stance: npt.ArrayLike,
                   com_mm: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Return the signed static margin of given foot points, shape (...,), mm.

    The same margin as :func:`stability_margin_mm` (see the module docstring) for feet
    anywhere in a horizontal plane, e.g. measured feet of a walking body in the world frame.

    Args:
        feet_mm: foot points (x, y) in mm, leg order ``L1 .. R3``, shape (..., 6, 2).
        stance: True where a foot supports the body, shape (..., 6).
        com_mm: the centre of mass projected into the plane (x, y) in mm, shape (2,) for all
            rows or (..., 2) per row.

    Raises:
        ValueError: the shapes do not agree.

    """
    feet = np.asarray(feet_mm, dtype=np.float64)
    support = np.asarray(stance, dtype=bool)
    com = np.asarray(com_mm, dtype=np.float64)
    if feet.shape[-2:] != (len(LEGS), 2) or support.shape != feet.shape[:-1]:
        raise ValueError(f'feet_mm must have shape (..., 6, 2) and stance (..., 6) alike, got '
                         f'{feet.shape} and {support.shape}')
    if com.shape != (2,) and com.shape != feet.shape[:-2] + (2,):
        raise ValueError(f'com_mm must have shape (2,) or {feet.shape[:-2] + (2,)}, got '
                         f'{com.shape}')
    rows = feet.reshape(-1, len(LEGS), 2)
    mask = support.reshape(-1, len(LEGS))
    origin = np.zeros(2, dtype=np.float64)
    if com.shape != (2,):
        # One centre of mass per row: measure from it (the margin is translation-invariant).
        rows = rows - com.reshape(-1, 1, 2)
    else:
        origin = com
    out = np.empty(rows.shape[0], dtype=np.float64)
    for start in range(0, rows.shape[0], _CHUNK_ROWS):
        stop = start + _CHUNK_ROWS
        out[start:stop] = _margin_flat(rows[start:stop], mask[start:stop], origin)
    return out.reshape(feet.shape[:-2])


def support_polygon_mm(feet_mm: npt.ArrayLike,
                       stance: Sequence[bool]) -> npt.NDArray[np.float64]:
    """Return the convex hull of the stance feet of one tick, counter-clockwise, shape (K, 2).

    For drawing; collinear boundary points are dropped (monotone chain).
    """
    pts: npt.NDArray[np.float64] = np.asarray(feet_mm, dtype=np.float64)[
        np.asarray(stance, dtype=bool)]
    if pts.shape[0] <= 2:
        return pts
    order = np.lexsort((pts[:, 1], pts[:, 0]))
    pts = pts[order]

    def half(points: npt.NDArray[np.float64]) -> list:
        chain: list = []
        for p in points:
            while len(chain) >= 2:
                o, a = chain[-2], chain[-1]
                if (a[0] - o[0]) * (p[1] - o[1]) - (a[1] - o[1]) * (p[0] - o[0]) > _EPS_MM2:
                    break
                chain.pop()
            chain.append(p)
        return chain

    lower = half(pts)
    upper = half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


@dataclass(frozen=True)
class StabilitySummary:
    """Static stability of a run (margins in mm).

    Attributes:
        min_margin_mm: minimum margin over the ticks.
        mean_margin_mm: mean margin over the ticks (``-inf`` if some tick has no stance foot).
        stable_fraction: fraction of ticks with margin > 0.
        ticks: number of ticks summarised.

    """

    min_margin_mm: float
    mean_margin_mm: float
    stable_fraction: float
    ticks: int

    def to_dict(self) -> Dict[str, float]:
        """Return the fields as a dict of floats."""
        return {'min_margin_mm': self.min_margin_mm, 'mean_margin_mm': self.mean_margin_mm,
                'stable_fraction': self.stable_fraction, 'ticks': float(self.ticks)}


def summarise_margins(margin_mm: npt.ArrayLike) -> StabilitySummary:
    """Return min, mean and stable fraction of a 1-D array of margins."""
    m = np.asarray(margin_mm, dtype=np.float64).ravel()
    if m.size == 0:
        nan = float('nan')
        return StabilitySummary(nan, nan, nan, 0)
    return StabilitySummary(float(np.min(m)), float(np.mean(m)),
                            float(np.count_nonzero(m > 0.0)) / m.size, int(m.size))


def stability_summary(traj: Trajectory, geometry: StabilityGeometry,
                      after_s: float = 0.0) -> StabilitySummary:
    """Return the stability summary of the ticks at ``>= after_s`` of an unbatched run."""
    if traj.batched:
        raise ValueError('stability_summary() needs an unbatched trajectory; use '
                         'stability_margin_mm() on the batch arrays')
    if after_s < 0.0 or not math.isfinite(after_s):
        raise ValueError(f'after_s must be a finite time >= 0 s, got {after_s}')
    k0 = int(math.ceil(after_s / traj.dt - 1e-9))
    margin = stability_margin_mm(traj.position[k0:], traj.phase[k0:], geometry)
    return summarise_margins(margin)
