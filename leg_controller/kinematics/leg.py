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

"""Kinematics of one coxa-yaw, femur-pitch, tibia-pitch leg (frames: see ``description``).

:func:`forward_kinematics` gives the foot (and :func:`joint_origins` every joint) in the
body frame for joint angles ``q = (coxa, femur, tibia)`` in rad. :func:`solve_ik` is the
one place where a foot target becomes joint angles: closed form when the target is
reachable within the joint limits, else the nearest reachable pose, reported as clamped.
Its joint angles never lie outside the limits.
"""

from dataclasses import dataclass
import math
from typing import List, Sequence, Tuple

import numpy as np
import numpy.typing as npt

from leg_controller.kinematics.geometry import JointSpec, LegGeometry

Vec3 = Tuple[float, float, float]

ANGLE_TOLERANCE_RAD = 1e-9
"""A computed angle this close beyond a limit is rounding, not a clamp (moves the foot
by at most 1e-9 rad times the leg length, well under a micrometre)."""


@dataclass(frozen=True)
class IkResult:
    """What :func:`solve_ik` found for one foot target.

    Attributes:
        q_rad: coxa, femur and tibia angles (rad), each within its joint limits.
        foot_m: the foot position these angles give, body frame (m).
        clamped: the target was not reachable within the limits; ``foot_m`` is the nearest
            reachable point found instead.
        error_m: distance from the target to ``foot_m`` (m; 0 up to rounding when not
            clamped).

    """

    q_rad: Vec3
    foot_m: Vec3
    clamped: bool
    error_m: float


def _planar(g: LegGeometry, q2: float, q3: float) -> Tuple[float, float]:
    """Return the foot (u, w) in the leg plane relative to the femur joint (m)."""
    return (g.femur_m * math.cos(q2) + g.tibia_m * math.cos(q2 + q3),
            g.femur_m * math.sin(q2) + g.tibia_m * math.sin(q2 + q3))


def joint_origins(g: LegGeometry, q_rad: Sequence[float]) -> npt.NDArray[np.float64]:
    """Return the coxa, femur and tibia joints and the foot in the body frame, shape (4, 3), m."""
    q1, q2, q3 = (float(v) for v in q_rad)
    heading = g.mount_yaw_rad + q1
    c, s = math.cos(heading), math.sin(heading)
    mx, my, mz = g.mount_m
    radial = [0.0, g.coxa_m, g.coxa_m + g.femur_m * math.cos(q2)]
    height = [0.0, 0.0, g.femur_m * math.sin(q2)]
    u, w = _planar(g, q2, q3)
    radial.append(g.coxa_m + u)
    height.append(w)
    return np.array([[mx + c * r, my + s * r, mz + h] for r, h in zip(radial, height)],
                    dtype=np.float64)


def forward_kinematics(g: LegGeometry, q_rad: Sequence[float]) -> Vec3:
    """Return the foot position (x, y, z) in the body frame (m) for joint angles ``q_rad``."""
    q1, q2, q3 = (float(v) for v in q_rad)
    heading = g.mount_yaw_rad + q1
    u, w = _planar(g, q2, q3)
    r = g.coxa_m + u
    return (g.mount_m[0] + math.cos(heading) * r, g.mount_m[1] + math.sin(heading) * r,
            g.mount_m[2] + w)


def _wrap(a: float) -> float:
    """Return ``a`` wrapped into [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _nearest_in_range(angle: float, j: JointSpec) -> Tuple[float, bool]:
    """Return the angle of ``j``'s range nearest to ``angle`` on the circle, and whether it moved.

    An angle within the range (or less than :data:`ANGLE_TOLERANCE_RAD` outside, which
    is rounding) is returned as it is (clipped into the range); else the representative
    ``angle + 2 pi k`` nearest to the middle of the range is taken and, if that lies
    outside, the nearer end (in angle) is returned.
    """
    if j.min_rad - ANGLE_TOLERANCE_RAD <= angle <= j.max_rad + ANGLE_TOLERANCE_RAD:
        return min(j.max_rad, max(j.min_rad, angle)), False
    mid = 0.5 * (j.min_rad + j.max_rad)
    a = mid + _wrap(angle - mid)
    if a < j.min_rad:
        return j.min_rad, True
    if a > j.max_rad:
        return j.max_rad, True
    return a, False


def _plane_candidates(g: LegGeometry, u: float, w: float) -> List[Tuple[float, float, float]]:
    """Return (distance, q2, q3) of the best reachable points for the planar target (u, w).

    Exact solutions within the limits come with distance 0 (knee up, ``q3 <= 0``, first).
    Otherwise the nearest point of the reachable set lies on its boundary, which is the
    image of the limit edges (one joint at a limit: circular arcs) and of the stretched or
    folded leg (``q3 = 0`` or ``pi`` where inside the range); each arc's nearest point is
    computed in closed form.
    """
    l2, l3 = g.femur_m, g.tibia_m
    femur, tibia = g.joints[1], g.joints[2]
    out: List[Tuple[float, float, float]] = []
    d2 = u * u + w * w
    c3 = (d2 - l2 * l2 - l3 * l3) / (2.0 * l2 * l3)
    if abs(c3) <= 1.0 + 1e-12:
        a3 = math.acos(min(1.0, max(-1.0, c3)))
        for q3 in (-a3, a3):
            q2 = math.atan2(w, u) - math.atan2(l3 * math.sin(q3), l2 + l3 * math.cos(q3))
            q2r, moved2 = _nearest_in_range(q2, femur)
            q3r, moved3 = _nearest_in_range(q3, tibia)
            if not (moved2 or moved3):
                return [(0.0, q2r, q3r)]
    alpha = math.atan2(w, u)
    fixed3 = [tibia.min_rad, tibia.max_rad]
    fixed3 += [v for v in (0.0, math.pi, -math.pi) if tibia.min_rad < v < tibia.max_rad]
    for q3 in fixed3:
        # foot = e(q2) * (l2 + l3 e(q3)): a circle about the femur joint.
        phase = math.atan2(l3 * math.sin(q3), l2 + l3 * math.cos(q3))
        q2, _ = _nearest_in_range(alpha - phase, femur)
        fu, fw = _planar(g, q2, q3)
        out.append((math.hypot(u - fu, w - fw), q2, q3))
    for q2 in (femur.min_rad, femur.max_rad):
        # foot = knee + l3 e(q2 + q3): a circle about the knee.
        ku, kw = l2 * math.cos(q2), l2 * math.sin(q2)
        q3, _ = _nearest_in_range(math.atan2(w - kw, u - ku) - q2, tibia)
        fu, fw = _planar(g, q2, q3)
        out.append((math.hypot(u - fu, w - fw), q2, q3))
    out.sort(key=lambda c: c[0])
    return out[:1]


def solve_ik(g: LegGeometry, foot_m: Sequence[float]) -> IkResult:
    """Return joint angles that put the foot of ``g`` at ``foot_m`` (body frame, m), or nearest.

    The coxa angle turns the leg plane through the target (clamped to the coxa limits; of
    the two planes, foot outward or inward of the coxa axis, the one reaching nearer is
    taken; a target on the coxa axis keeps the coxa at the angle of its range nearest 0).
    In that plane the femur and tibia angles reach the target exactly if they can within
    their limits (preferring the knee-up solution, tibia angle <= 0), else the nearest
    reachable point of the plane is taken. A clamped result is nearest within the leg
    plane at the clamped coxa angle (not searched over other coxa angles). The returned
    angles always satisfy ``min_rad <= q <= max_rad``.

    Raises:
        ValueError: ``foot_m`` is not three finite numbers.

    """
    if len(foot_m) != 3:
        raise ValueError(f'foot target {list(foot_m)!r} must have 3 coordinates (x, y, z in m)')
    px, py, pz = (float(v) for v in foot_m)
    if not (math.isfinite(px) and math.isfinite(py) and math.isfinite(pz)):
        raise ValueError(f'foot target {[px, py, pz]!r} must be finite (m)')
    dx, dy, dz = px - g.mount_m[0], py - g.mount_m[1], pz - g.mount_m[2]
    c, s = math.cos(g.mount_yaw_rad), math.sin(g.mount_yaw_rad)
    xm, ym = c * dx + s * dy, -s * dx + c * dy
    horizontal = math.hypot(xm, ym)
    coxa = g.joints[0]
    if horizontal < 1e-12:
        headings = [0.0]  # any coxa angle reaches the axis: the one nearest 0
    else:
        # The leg plane through the target: the foot outward (radial > 0) or, for a
        # target between the coxa axis and the femur joint's circle, possibly inward.
        ahead = math.atan2(ym, xm)
        headings = [ahead, _wrap(ahead + math.pi)]
    best: Tuple[float, float, float, float, bool] = (math.inf, 0.0, 0.0, 0.0, True)
    for heading in headings:
        q1, moved1 = _nearest_in_range(heading, coxa)
        moved1 = moved1 and horizontal >= 1e-12
        radial = xm * math.cos(q1) + ym * math.sin(q1)
        off_plane = -xm * math.sin(q1) + ym * math.cos(q1)
        (dist, q2, q3), = _plane_candidates(g, radial - g.coxa_m, dz)
        total = math.hypot(dist, off_plane) if moved1 else dist
        if total < best[0]:
            best = (total, q1, q2, q3, moved1 or dist > 0.0)
        if not best[4]:
            break  # reached exactly in the outward plane: nothing can be nearer
    _, q1, q2, q3, clamped = best
    q = (q1, q2, q3)
    foot = forward_kinematics(g, q)
    error = math.dist(foot, (px, py, pz))
    return IkResult(q_rad=q, foot_m=foot, clamped=clamped, error_m=error)


def limit_joint_step(previous_rad: npt.NDArray[np.float64], target_rad: npt.NDArray[np.float64],
                     max_velocity_rad_s: npt.NDArray[np.float64],
                     period_s: float) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """Return targets moved at most ``max_velocity * period`` from ``previous``, and which were.

    Args:
        previous_rad: the joint targets sent last period (rad), any shape.
        target_rad: the wanted joint targets (rad), same shape.
        max_velocity_rad_s: largest joint speed (rad/s, > 0), broadcastable.
        period_s: control period (s, > 0).

    Returns:
        ``(limited_rad, was_limited)``: each element of ``limited_rad`` lies between
        ``previous`` and ``target`` (so within any joint range that holds both), and
        ``was_limited`` is True where the step was shortened.

    Raises:
        ValueError: ``period_s`` is not a positive finite number.

    """
    if not (math.isfinite(period_s) and period_s > 0.0):
        raise ValueError(f'period_s = {period_s!r} must be a positive finite number of s')
    step = np.asarray(max_velocity_rad_s, dtype=np.float64) * period_s
    prev = np.asarray(previous_rad, dtype=np.float64)
    want = np.asarray(target_rad, dtype=np.float64)
    limited = np.clip(want, prev - step, prev + step)
    return limited, limited != want
