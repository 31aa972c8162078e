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

"""How a walking body did: speed, height, attitude, foot slip, falls, static stability.

Pure numpy (no MuJoCo, no rclpy): the input is a :class:`BodySeries`, time series of what
a robot or the simulator reports: the body pose (odometry: position and orientation in
the world frame ``odom``, ``z`` up), each foot's ground contact with its normal force, and
the foot points in the world frame. The feet come from the physics
(:meth:`BodySeries.from_record`) or from joint states by the kinematics' forward
kinematics and the body pose (:func:`feet_from_joints`). :func:`body_metrics` returns a
:class:`BodyMetrics`.

Definitions (all horizontal quantities in the world ``x``-``y`` plane):

- *heading*: the yaw of the body (z-y'-x'' Tait-Bryan angles, as
  :meth:`leg_controller.sim.physics.BodyState.roll_pitch_yaw_rad`);
- *forward distance*: the sum over sample intervals of the body displacement projected on
  the heading at the middle of the interval (the mean of its two yaws), so a turning body
  is measured along its own axis; *speed* is forward distance over duration;
  *commanded speed* is ``stride_scale * vr`` (robot mm/s: :func:`commanded_speed_mm_s`);
- *distance*: the straight-line horizontal displacement from the first to the last
  sample; *path length*: the sum of the horizontal displacements; *lateral drift*: the
  displacement across the first sample's heading (left positive); *yaw drift*: last minus
  first yaw, unwrapped;
- *support*: a foot touches the ground with a normal force above ``min_contact_force_n``
  (default :data:`MIN_CONTACT_FORCE_N`); a brushing foot carries no weight;
- *slip*: the horizontal speed of a foot point over a sample interval in which the foot
  supports at both ends. The foot point is the centre of the foot sphere; it moves with
  the contact point unless the sphere rolls (a rolling foot of radius ``r`` adds ``r``
  times its rolling rate);
- *fallen*: the body origin below ``fall_height_fraction`` (default
  :data:`FALL_HEIGHT_FRACTION`) times its height at the first sample, or the body's ``z``
  axis tilted more than ``fall_tilt_deg`` (default :data:`FALL_TILT_DEG`) from the
  vertical. A walk that stays upright keeps well inside both; *falls* counts the entries
  into the fallen state;
- *static stability margin*: McGhee's margin of the supporting feet (the code of
  :mod:`leg_controller.model.stability`, :func:`~leg_controller.model.stability.feet_margin_mm`)
  with the centre of mass taken as the body origin (plus an optional fixed offset in body
  axes) projected on the ground; *statically unstable*: margin <= 0 (fewer than three
  supporting feet, or the centre of mass outside their polygon).

``after_s`` skips the start of a series (e.g. the first step from a standing pose) for
every number except falls, which count over the whole series.
"""

from dataclasses import asdict, dataclass
import math
from typing import Any, Dict, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from leg_controller.kinematics.description import RobotDescription
from leg_controller.kinematics.leg import forward_kinematics
from leg_controller.model.params import Params
from leg_controller.model.stability import feet_margin_mm
from leg_controller.model.topology import LEGS

MIN_CONTACT_FORCE_N = 0.5
"""Smallest normal force (N) of a supporting foot (about 3 % of the default robot's weight
per leg on six legs)."""
FALL_HEIGHT_FRACTION = 0.5
"""Fallen: the body origin below this fraction of its height at the first sample."""
FALL_TILT_DEG = 30.0
"""Fallen: the body's ``z`` axis more than this many degrees from the vertical."""


def _finite(name: str, value: Any) -> None:
    if not np.all(np.isfinite(value)):
        raise ValueError(f'{name} must be finite; it has {np.count_nonzero(~np.isfinite(value))} '
                         'non-finite values')


@dataclass(frozen=True)
class BodySeries:
    """Body and feet at ``T >= 2`` sample times (world frame ``z`` up).

    Attributes:
        time_s: sample times (s), strictly increasing, shape (T,).
        body_position_m: body origin (m), shape (T, 3).
        body_quaternion_wxyz: body orientation (w, x, y, z), non-zero, shape (T, 4).
        contact: foot on the ground, leg order ``L1 .. R3``, shape (T, 6).
        normal_force_n: normal force of each foot (N), shape (T, 6).
        foot_position_m: foot points (m), shape (T, 6, 3).

    Raises:
        ValueError: a shape, a non-finite value or non-increasing times (named).

    """

    time_s: npt.NDArray[np.float64]
    body_position_m: npt.NDArray[np.float64]
    body_quaternion_wxyz: npt.NDArray[np.float64]
    contact: npt.NDArray[np.bool_]
    normal_force_n: npt.NDArray[np.float64]
    foot_position_m: npt.NDArray[np.float64]

    def __post_init__(self) -> None:
        """Convert to arrays and check shapes and values."""
        conv = {
            'time_s': np.asarray(self.time_s, dtype=np.float64),
            'body_position_m': np.asarray(self.body_position_m, dtype=np.float64),
            'body_quaternion_wxyz': np.asarray(self.body_quaternion_wxyz, dtype=np.float64),
            'contact': np.asarray(self.contact, dtype=np.bool_),
            'normal_force_n': np.asarray(self.normal_force_n, dtype=np.float64),
            'foot_position_m': np.asarray(self.foot_position_m, dtype=np.float64),
        }
        t = conv['time_s'].shape[0] if conv['time_s'].ndim == 1 else -1
        if t < 2:
            raise ValueError(f'time_s must have shape (T,) with T >= 2 samples, got '
                             f'{conv["time_s"].shape}')
        want = {'body_position_m': (t, 3), 'body_quaternion_wxyz': (t, 4),
                'contact': (t, len(LEGS)), 'normal_force_n': (t, len(LEGS)),
                'foot_position_m': (t, len(LEGS), 3)}
        for name, shape in want.items():
            if conv[name].shape != shape:
                raise ValueError(f'{name} must have shape {shape} (T = {t} samples), got '
                                 f'{conv[name].shape}')
        for name in ('time_s', 'body_position_m', 'body_quaternion_wxyz', 'normal_force_n',
                     'foot_position_m'):
            _finite(name, conv[name])
        if not np.all(np.diff(conv['time_s']) > 0.0):
            raise ValueError('time_s must be strictly increasing')
        if not np.all(np.linalg.norm(conv['body_quaternion_wxyz'], axis=1) > 0.0):
            raise ValueError('body_quaternion_wxyz must be non-zero in every sample')
        for name, value in conv.items():
            object.__setattr__(self, name, value)

    @property
    def samples(self) -> int:
        """Return the number of samples T."""
        return int(self.time_s.shape[0])

    @classmethod
    def from_record(cls, record: Any) -> 'BodySeries':
        """Return the series of a :class:`leg_controller.experiments.openloop.SimRecord`."""
        return cls(record.time_s, record.body_position_m, record.body_quaternion_wxyz,
                   record.contact, record.normal_force_n, record.foot_position_m)


def _unit(quaternion_wxyz: npt.ArrayLike) -> npt.NDArray[np.float64]:
    q = np.asarray(quaternion_wxyz, dtype=np.float64)
    if q.shape[-1:] != (4,):
        raise ValueError(f'quaternions must have a last axis of 4 (w, x, y, z), got {q.shape}')
    unit: npt.NDArray[np.float64] = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return unit


def rotation_matrices(quaternion_wxyz: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Return the rotations (body axes -> world axes) of quaternions (..., 4), shape (..., 3, 3).

    The quaternions are normalised first.
    """
    q = _unit(quaternion_wxyz)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    rot = np.empty(q.shape[:-1] + (3, 3), dtype=np.float64)
    rot[..., 0, 0] = 1.0 - 2.0 * (y * y + z * z)
    rot[..., 0, 1] = 2.0 * (x * y - w * z)
    rot[..., 0, 2] = 2.0 * (x * z + w * y)
    rot[..., 1, 0] = 2.0 * (x * y + w * z)
    rot[..., 1, 1] = 1.0 - 2.0 * (x * x + z * z)
    rot[..., 1, 2] = 2.0 * (y * z - w * x)
    rot[..., 2, 0] = 2.0 * (x * z - w * y)
    rot[..., 2, 1] = 2.0 * (y * z + w * x)
    rot[..., 2, 2] = 1.0 - 2.0 * (x * x + y * y)
    return rot


def roll_pitch_yaw_rad(quaternion_wxyz: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Return roll, pitch, yaw (rad; z-y'-x'' Tait-Bryan) of quaternions (..., 4): (..., 3)."""
    rot = rotation_matrices(quaternion_wxyz)
    out = np.empty(rot.shape[:-2] + (3,), dtype=np.float64)
    out[..., 0] = np.arctan2(rot[..., 2, 1], rot[..., 2, 2])
    out[..., 1] = np.arcsin(np.clip(-rot[..., 2, 0], -1.0, 1.0))
    out[..., 2] = np.arctan2(rot[..., 1, 0], rot[..., 0, 0])
    return out


def tilt_rad(quaternion_wxyz: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Return the angle (rad) between the body's and the world's ``z`` axes, shape (...,)."""
    rot = rotation_matrices(quaternion_wxyz)
    tilt: npt.NDArray[np.float64] = np.arccos(np.clip(rot[..., 2, 2], -1.0, 1.0))
    return tilt


def feet_from_joints(description: RobotDescription, joint_positions_rad: npt.ArrayLike,
                     body_position_m: npt.ArrayLike,
                     body_quaternion_wxyz: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Return the foot points in the world frame (m), shape (T, 6, 3), leg order ``L1 .. R3``.

    Args:
        description: the robot (leg geometry, command order of the joints).
        joint_positions_rad: measured joint angles in the description's command order
            (:attr:`RobotDescription.joint_names`), shape (T, 18), rad.
        body_position_m: body origin in the world frame, shape (T, 3), m.
        body_quaternion_wxyz: body orientation, shape (T, 4).

    Raises:
        ValueError: the shapes do not agree.

    """
    q = np.asarray(joint_positions_rad, dtype=np.float64)
    pos = np.asarray(body_position_m, dtype=np.float64)
    quat = np.asarray(body_quaternion_wxyz, dtype=np.float64)
    names = description.joint_names
    if q.ndim != 2 or q.shape[1] != len(names):
        raise ValueError(f'joint_positions_rad must have shape (T, {len(names)}), got {q.shape}')
    if pos.shape != (q.shape[0], 3) or quat.shape != (q.shape[0], 4):
        raise ValueError(f'body_position_m and body_quaternion_wxyz must have shapes '
                         f'({q.shape[0]}, 3) and ({q.shape[0]}, 4), got {pos.shape} and '
                         f'{quat.shape}')
    body = np.empty((q.shape[0], len(LEGS), 3), dtype=np.float64)
    for j, leg in enumerate(LEGS):
        g = description.leg(leg)
        cols = [names.index(n) for n in g.joint_names]
        for k in range(q.shape[0]):
            body[k, j] = forward_kinematics(g, q[k, cols].tolist())
    rot = rotation_matrices(quat)
    world: npt.NDArray[np.float64] = (np.einsum('tij,tlj->tli', rot, body)
                                      + pos[:, np.newaxis, :])
    return world


def commanded_speed_mm_s(description: RobotDescription, params: Params) -> float:
    """Return ``stride_scale * vr`` (robot mm/s), ``vr`` the mean stance speed of the legs."""
    return float(description.stride_scale * np.mean(params.retraction_velocities_mm_s()))


def support_mask(series: BodySeries,
                 min_contact_force_n: float = MIN_CONTACT_FORCE_N) -> npt.NDArray[np.bool_]:
    """Return the supporting feet: contact and normal force > ``min_contact_force_n``, (T, 6)."""
    if not (math.isfinite(min_contact_force_n) and min_contact_force_n >= 0.0):
        raise ValueError(f'min_contact_force_n = {min_contact_force_n!r} is invalid; allowed: '
                         'a finite number >= 0 (N)')
    mask: npt.NDArray[np.bool_] = series.contact & (series.normal_force_n > min_contact_force_n)
    return mask


def _foot_travel_mm(foot_position_m: npt.NDArray[np.float64], time_s: npt.NDArray[np.float64],
                    support: npt.NDArray[np.bool_]
                    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Return (horizontal foot travel (mm), its speed (mm/s)) of the supporting intervals."""
    step = np.diff(foot_position_m[:, :, :2], axis=0)                   # (T-1, 6, 2)
    travel = np.hypot(step[..., 0], step[..., 1]) * 1e3
    speed = travel / np.diff(time_s)[:, np.newaxis]
    both = support[1:] & support[:-1]
    return travel[both], speed[both]


def fallen_mask(series: BodySeries, fall_height_fraction: float = FALL_HEIGHT_FRACTION,
                fall_tilt_deg: float = FALL_TILT_DEG) -> npt.NDArray[np.bool_]:
    """Return the fallen samples (see the module docstring), shape (T,)."""
    if not 0.0 < fall_height_fraction < 1.0:
        raise ValueError(f'fall_height_fraction = {fall_height_fraction!r} is invalid; '
                         'allowed: a number in (0, 1)')
    if not 0.0 < fall_tilt_deg < 180.0:
        raise ValueError(f'fall_tilt_deg = {fall_tilt_deg!r} is invalid; allowed: a number '
                         'in (0, 180) degrees')
    z = series.body_position_m[:, 2]
    low = z < fall_height_fraction * z[0]
    tipped = tilt_rad(series.body_quaternion_wxyz) > math.radians(fall_tilt_deg)
    mask: npt.NDArray[np.bool_] = low | tipped
    return mask


@dataclass(frozen=True)
class BodyMetrics:
    """The numbers of one walk (definitions: the module docstring; lengths in mm).

    Attributes:
        duration_s: time from the first to the last sample measured (s).
        samples: samples measured.
        distance_mm: straight-line horizontal displacement.
        path_length_mm: horizontal path length of the body origin.
        forward_distance_mm: displacement along the body's heading.
        lateral_drift_mm: displacement across the first heading (left positive).
        yaw_drift_deg: change of heading (degrees, counter-clockwise positive).
        speed_mm_s: mean forward speed.
        commanded_speed_mm_s: ``stride_scale * vr``.
        speed_ratio: ``speed_mm_s / commanded_speed_mm_s`` (NaN if that is 0).
        height_mean_mm: mean height of the body origin.
        height_std_mm: its standard deviation.
        height_min_mm: its minimum.
        height_max_mm: its maximum.
        roll_rms_deg: root mean square of the roll angle (degrees, about level).
        pitch_rms_deg: root mean square of the pitch angle (degrees, about level).
        tilt_max_deg: largest tilt of the body's ``z`` axis (degrees).
        mean_supporting_feet: supporting feet per sample, averaged.
        slip_mean_mm_s: mean horizontal speed of supporting feet (NaN: none).
        slip_p95_mm_s: its 95th percentile (NaN: none).
        slip_distance_mm: horizontal travel of supporting feet, summed over the feet.
        fell: the body was fallen at some sample of the whole series.
        falls: entries into the fallen state over the whole series (a start fallen counts).
        first_fall_s: time of the first fallen sample since the series' start (NaN: none).
        min_margin_mm: smallest static stability margin (-inf: a sample without support).
        mean_margin_mm: mean margin over the samples with a finite one (NaN: none).
        unstable_fraction: fraction of samples with margin <= 0.

    """

    duration_s: float
    samples: int
    distance_mm: float
    path_length_mm: float
    forward_distance_mm: float
    lateral_drift_mm: float
    yaw_drift_deg: float
    speed_mm_s: float
    commanded_speed_mm_s: float
    speed_ratio: float
    height_mean_mm: float
    height_std_mm: float
    height_min_mm: float
    height_max_mm: float
    roll_rms_deg: float
    pitch_rms_deg: float
    tilt_max_deg: float
    mean_supporting_feet: float
    slip_mean_mm_s: float
    slip_p95_mm_s: float
    slip_distance_mm: float
    fell: bool
    falls: int
    first_fall_s: float
    min_margin_mm: float
    mean_margin_mm: float
    unstable_fraction: float

    def to_dict(self) -> Dict[str, Union[float, int, bool]]:
        """Return the fields as a flat dict (keys as the attribute names)."""
        return asdict(self)


def body_metrics(series: BodySeries, commanded_speed_mm_s: float, *, after_s: float = 0.0,
                 min_contact_force_n: float = MIN_CONTACT_FORCE_N,
                 fall_height_fraction: float = FALL_HEIGHT_FRACTION,
                 fall_tilt_deg: float = FALL_TILT_DEG,
                 com_offset_m: Optional[Sequence[float]] = None) -> BodyMetrics:
    """Return the :class:`BodyMetrics` of ``series``.

    Args:
        series: the walk.
        commanded_speed_mm_s: the speed asked for (robot mm/s, >= 0).
        after_s: measure from ``time_s[0] + after_s`` on (falls: the whole series); at least
            two samples must remain.
        min_contact_force_n: smallest normal force of a supporting foot (N).
        fall_height_fraction: see :func:`fallen_mask`.
        fall_tilt_deg: see :func:`fallen_mask`.
        com_offset_m: centre of mass in body axes relative to the body origin (m), (3,);
            default the origin.

    Raises:
        ValueError: an argument out of its range (named), or fewer than two samples
            after ``after_s``.

    """
    if not (math.isfinite(commanded_speed_mm_s) and commanded_speed_mm_s >= 0.0):
        raise ValueError(f'commanded_speed_mm_s = {commanded_speed_mm_s!r} is invalid; '
                         'allowed: a finite number >= 0 (mm/s)')
    if not (math.isfinite(after_s) and after_s >= 0.0):
        raise ValueError(f'after_s = {after_s!r} is invalid; allowed: a finite number >= 0 (s)')
    offset = np.zeros(3) if com_offset_m is None else np.asarray(com_offset_m, dtype=np.float64)
    if offset.shape != (3,) or not np.all(np.isfinite(offset)):
        raise ValueError(f'com_offset_m = {com_offset_m!r} is invalid; allowed: 3 finite '
                         'numbers (m, body axes)')
    fallen = fallen_mask(series, fall_height_fraction, fall_tilt_deg)
    support_all = support_mask(series, min_contact_force_n)
    keep = series.time_s >= series.time_s[0] + after_s - 1e-9
    if np.count_nonzero(keep) < 2:
        raise ValueError(f'after_s = {after_s!r} s leaves fewer than 2 samples of the '
                         f'{series.time_s[-1] - series.time_s[0]:.3f} s series')
    t = series.time_s[keep]
    pos = series.body_position_m[keep]
    quat = series.body_quaternion_wxyz[keep]
    support = support_all[keep]
    feet = series.foot_position_m[keep]
    duration = float(t[-1] - t[0])

    rpy = roll_pitch_yaw_rad(quat)
    yaw = np.unwrap(rpy[:, 2])
    step = np.diff(pos[:, :2], axis=0)
    mid_yaw = 0.5 * (yaw[1:] + yaw[:-1])
    forward = float(np.sum(step[:, 0] * np.cos(mid_yaw) + step[:, 1] * np.sin(mid_yaw))) * 1e3
    total = pos[-1, :2] - pos[0, :2]
    lateral = float(-total[0] * math.sin(yaw[0]) + total[1] * math.cos(yaw[0])) * 1e3
    speed = forward / duration
    ratio = speed / commanded_speed_mm_s if commanded_speed_mm_s > 0.0 else math.nan

    z_mm = pos[:, 2] * 1e3
    travel, slip = _foot_travel_mm(feet, t, support)
    com_xy_mm = (pos + np.einsum('tij,j->ti', rotation_matrices(quat), offset))[:, :2] * 1e3
    margin = feet_margin_mm(feet[:, :, :2] * 1e3, support, com_xy_mm)
    finite = margin[np.isfinite(margin)]
    entries = int(np.count_nonzero(np.diff(fallen.astype(np.int8)) == 1)) + int(fallen[0])
    nan = math.nan
    return BodyMetrics(
        duration_s=duration, samples=int(t.shape[0]),
        distance_mm=float(np.hypot(total[0], total[1])) * 1e3,
        path_length_mm=float(np.sum(np.hypot(step[:, 0], step[:, 1]))) * 1e3,
        forward_distance_mm=forward, lateral_drift_mm=lateral,
        yaw_drift_deg=math.degrees(float(yaw[-1] - yaw[0])),
        speed_mm_s=speed, commanded_speed_mm_s=float(commanded_speed_mm_s), speed_ratio=ratio,
        height_mean_mm=float(np.mean(z_mm)), height_std_mm=float(np.std(z_mm)),
        height_min_mm=float(np.min(z_mm)), height_max_mm=float(np.max(z_mm)),
        roll_rms_deg=math.degrees(float(np.sqrt(np.mean(rpy[:, 0] ** 2)))),
        pitch_rms_deg=math.degrees(float(np.sqrt(np.mean(rpy[:, 1] ** 2)))),
        tilt_max_deg=math.degrees(float(np.max(tilt_rad(quat)))),
        mean_supporting_feet=float(np.mean(np.count_nonzero(support, axis=1))),
        slip_mean_mm_s=float(np.mean(slip)) if slip.size else nan,
        slip_p95_mm_s=float(np.percentile(slip, 95.0)) if slip.size else nan,
        slip_distance_mm=float(np.sum(travel)),
        fell=bool(np.any(fallen)), falls=entries,
        first_fall_s=(float(series.time_s[int(np.argmax(fallen))] - series.time_s[0])
                      if np.any(fallen) else nan),
        min_margin_mm=float(np.min(margin)),
        mean_margin_mm=float(np.mean(finite)) if finite.size else nan,
        unstable_fraction=float(np.count_nonzero(~(margin > 0.0))) / float(margin.size))
