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

"""The body of a bag: what the simulated (or a real) hexapod did, from its recorded topics.

A bag recorded with a body (``hexapod run --sim``) holds ``joint_states``
(``sensor_msgs/JointState``), ``odom`` (``nav_msgs/Odometry``) and ``hexapod/foot_contacts``
(``coordinator_msgs/FootContacts``). :func:`body_series_from_bag` joins the three by header
stamp (the simulator stamps all three of a tick alike) into a
:class:`~leg_controller.analysis.body_metrics.BodySeries`, the feet by forward kinematics of the
joint states (:func:`~leg_controller.analysis.body_metrics.feet_from_joints`);
:func:`body_of_bag` returns :func:`~leg_controller.analysis.body_metrics.body_metrics` of it as a
dict, or None for a bag without those topics (a run without a body: not an error).

The commanded speed is ``1000 * linear.x`` mm/s of the last ``cmd_vel`` in the bag (the
robot's body velocity), else ``stride_scale * vr`` of the run's parameters
(:func:`~leg_controller.analysis.body_metrics.commanded_speed_mm_s`). The robot description is
the file the run names in the bag's ``custom_data`` (``description_file``), else the
built-in default robot.
"""

import math
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from leg_controller.analysis.body_metrics import (
    body_metrics, BodySeries, commanded_speed_mm_s, feet_from_joints)
from leg_controller.kinematics.description import (
    default_description, load_description, RobotDescription)
from leg_controller.model.params import Params
from leg_controller.model.topology import LEGS
from leg_controller.topics import CMD_VEL, FOOT_CONTACTS, JOINT_STATES, ODOM, resolve, state_topic

JOINT_STATE_TYPE = 'sensor_msgs/msg/JointState'
ODOMETRY_TYPE = 'nav_msgs/msg/Odometry'
FOOT_CONTACTS_TYPE = 'coordinator_msgs/msg/FootContacts'
NO_BODY = ('no body: the bag has no simulator topics (joint_states, odom, '
           'hexapod/foot_contacts)')
"""What the tools say of a bag without a body."""


def _stamp_ns(msg: Any) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def bag_namespace(bag: Any, namespace: Optional[str] = None) -> str:
    """Return the namespace of the body topics: ``namespace``, else the bag's legs' one."""
    if namespace is not None:
        return str(bag.leg_namespace(namespace))
    if bag.leg_namespaces():
        return str(bag.leg_namespace())
    return str(bag.leg_namespace(bag.custom_data.get('namespace', '')))


def bag_description(bag: Any) -> Tuple[RobotDescription, str]:
    """Return the robot description a bag was recorded with, and where it came from."""
    path = bag.custom_data.get('description_file', '')
    if path and Path(path).is_file():
        return load_description(path), path
    return default_description(), 'built-in default robot'


def walking_window_ns(bag: Any, namespace: str) -> Optional[Tuple[int, int]]:
    """Return the stamps (ns) from which to which all six legs walked (None: no legs).

    From the latest first state of a leg to the earliest last one: the simulator runs
    before the legs start and after they stop (realtime), standing; that is not walking.
    """
    topics = [resolve(state_topic(leg), namespace) for leg in LEGS]
    if not all(t in bag.topics and bag.counts.get(t, 0) for t in topics):
        return None
    first: Dict[str, int] = {}
    last: Dict[str, int] = {}
    for m in bag.messages(topics, log_time_order=False):
        t = _stamp_ns(m.message)
        first[m.topic] = min(t, first.get(m.topic, t))
        last[m.topic] = max(t, last.get(m.topic, t))
    return max(first.values()), min(last.values())


def body_series_from_bag(bag: Any, namespace: Optional[str] = None,
                         description: Optional[RobotDescription] = None
                         ) -> Optional[BodySeries]:
    """Return the body of ``bag`` (path or Bag) as a BodySeries, or None without one.

    Samples: the stamps that all three topics have, within the legs' walking window
    (:func:`walking_window_ns`) when the bag has leg states; times relative to the first.

    Raises:
        ValueError: a topic of another type, joint names the description does not know,
            fewer than two joined samples.

    """
    from leg_controller.bag.reader import read_bag

    b = bag if hasattr(bag, 'topics') else read_bag(bag)
    ns = bag_namespace(b, namespace)
    names = {kind: resolve(topic, ns) for kind, topic in
             (('joints', JOINT_STATES), ('odom', ODOM), ('contacts', FOOT_CONTACTS))}
    if not all(name in b.topics for name in names.values()):
        return None
    b.require_topics({names['joints']: JOINT_STATE_TYPE, names['odom']: ODOMETRY_TYPE,
                      names['contacts']: FOOT_CONTACTS_TYPE})
    desc = description if description is not None else bag_description(b)[0]
    order = list(desc.joint_names)
    poses: Dict[int, List[float]] = {}
    for m in b.messages([names['odom']]):
        p, q = m.message.pose.pose.position, m.message.pose.pose.orientation
        poses[_stamp_ns(m.message)] = [p.x, p.y, p.z, q.w, q.x, q.y, q.z]
    contacts: Dict[int, Tuple[List[bool], List[float]]] = {}
    for m in b.messages([names['contacts']]):
        by_leg = {leg: i for i, leg in enumerate(m.message.legs)}
        if any(leg not in by_leg for leg in LEGS):
            continue
        contacts[_stamp_ns(m.message)] = (
            [bool(m.message.contact[by_leg[leg]]) for leg in LEGS],
            [float(m.message.normal_force_n[by_leg[leg]]) for leg in LEGS])
    joints: Dict[int, List[float]] = {}
    columns: Optional[List[int]] = None
    for m in b.messages([names['joints']]):
        if columns is None:
            known = list(m.message.name)
            missing = [n for n in order if n not in known]
            if missing:
                raise ValueError(f'{b.path}: {names["joints"]} lacks the joint(s) '
                                 f'{", ".join(missing)} of the robot description')
            columns = [known.index(n) for n in order]
        position = list(m.message.position)
        joints[_stamp_ns(m.message)] = [float(position[c]) for c in columns]
    stamps = sorted(set(poses) & set(contacts) & set(joints))
    window = walking_window_ns(b, ns)
    if window is not None:
        stamps = [t for t in stamps if window[0] <= t <= window[1]]
    if len(stamps) < 2:
        raise ValueError(f'{b.path}: fewer than 2 samples with joint states, odometry and '
                         f'foot contacts of the same stamp ({len(stamps)})')
    t_ns = np.asarray(stamps, dtype=np.int64)
    pose = np.asarray([poses[t] for t in stamps], dtype=np.float64)
    q = np.asarray([joints[t] for t in stamps], dtype=np.float64)
    return BodySeries(time_s=(t_ns - t_ns[0]) * 1e-9, body_position_m=pose[:, :3],
                      body_quaternion_wxyz=pose[:, 3:],
                      contact=np.asarray([contacts[t][0] for t in stamps], dtype=np.bool_),
                      normal_force_n=np.asarray([contacts[t][1] for t in stamps]),
                      foot_position_m=feet_from_joints(desc, q, pose[:, :3], pose[:, 3:]))


def _run_params(bag: Any, params: Optional[Params]) -> Params:
    if params is not None:
        return params
    params = Params()
    ratio = bag.custom_data.get('retraction_ratio')
    if ratio:
        params = params.replace(retraction_ratio=float(ratio))
    return params


def body_of_bag(bag: Any, params: Optional[Params] = None, *,
                after_s: float = 0.0, namespace: Optional[str] = None
                ) -> Optional[Dict[str, Any]]:
    """Return the body numbers of ``bag`` (BodyMetrics fields and sources), or None.

    ``params`` (the run's, e.g. read from its params file) gives ``vr`` when the bag has no
    ``cmd_vel`` (default: the model's defaults with the run's ``retraction_ratio`` from
    ``custom_data``); ``after_s`` skips the start (falls count over the whole walk).
    """
    from leg_controller.bag.reader import read_bag

    b = bag if hasattr(bag, 'topics') else read_bag(bag)
    desc, source = bag_description(b)
    series = body_series_from_bag(b, namespace, desc)
    if series is None:
        return None
    ns = bag_namespace(b, namespace)
    cmd_topic = resolve(CMD_VEL, ns)
    twists = [m.message for m in b.messages([cmd_topic])] if cmd_topic in b.topics else []
    if twists:
        commanded, origin = 1000.0 * abs(float(twists[-1].linear.x)), 'cmd_vel linear.x'
    else:
        commanded = commanded_speed_mm_s(desc, _run_params(b, params))
        origin = 'stride_scale * vr'
    duration = float(series.time_s[-1])
    skip = min(float(after_s), 0.5 * duration)
    out: Dict[str, Any] = body_metrics(series, commanded, after_s=skip).to_dict()
    out.update({'after_s': skip, 'commanded_from': origin, 'description': source})
    return out


def json_safe(body: Dict[str, Any]) -> Dict[str, Any]:
    """Return ``body`` with NaN and infinite numbers as None (strict JSON)."""
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in body.items()}


def format_body(body: Dict[str, Any]) -> str:
    """Return the body numbers as the lines of a summary."""
    def f(key: str, fmt: str = '.1f') -> str:
        v = body[key]
        return '-' if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, fmt)

    ratio = body['speed_ratio']
    percent = '' if ratio is None or math.isnan(ratio) else f' ({100.0 * ratio:.0f} %)'
    margin = body['min_margin_mm']
    margin_text = ('a moment on fewer than 3 feet' if margin == -math.inf
                   else f'{margin:.1f} mm')
    lines = [
        f'body ({body["description"]}; {body["duration_s"]:.2f} s from '
        f'{body["after_s"]:.2f} s, {body["samples"]} samples):',
        f'  distance walked       {f("distance_mm")} mm (forward {f("forward_distance_mm")} '
        f'mm, lateral drift {f("lateral_drift_mm")} mm, yaw drift {f("yaw_drift_deg")} deg)',
        f'  forward speed         {f("speed_mm_s")} mm/s, commanded '
        f'{f("commanded_speed_mm_s")} mm/s ({body["commanded_from"]}){percent}',
        f'  body height           {f("height_mean_mm")} mm, std {f("height_std_mm")} mm '
        f'(min {f("height_min_mm")}, max {f("height_max_mm")})',
        f'  roll / pitch RMS      {f("roll_rms_deg", ".2f")} / {f("pitch_rms_deg", ".2f")} deg '
        f'(largest tilt {f("tilt_max_deg")} deg)',
        f'  foot slip in stance   mean {f("slip_mean_mm_s")} mm/s, p95 '
        f'{f("slip_p95_mm_s")} mm/s',
        f'  falls                 {body["falls"]}'
        + (f' (first at {f("first_fall_s", ".2f")} s)' if body['falls'] else ''),
        f'  static stability      min margin {margin_text}, statically unstable '
        f'{100.0 * body["unstable_fraction"]:.1f} % of the time'
        f' ({f("mean_supporting_feet", ".2f")} supporting feet on average)',
    ]
    return '\n'.join(lines)
