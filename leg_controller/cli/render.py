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

"""``hexapod render BAG|--open-loop S -o walk.gif|walk.mp4|frames/``: look at the walk.

Replays the simulated body headless with the model's chase camera
(:mod:`leg_controller.sim.render`): the ``joint_states`` and ``odom`` of a recorded bag,
or an open-loop walk of the default model simulated here (``--open-loop``: ``simulate()``
driving the MuJoCo body without ROS). :func:`sequence_from_bag` turns a bag into the
renderer's input.
"""

import argparse
import os
import sys
from typing import Any, List, Optional, Tuple


def register(subparsers: Any) -> None:
    """Add the ``render`` subcommand."""
    parser = subparsers.add_parser(
        'render', help='render the simulated body of a bag (or an open-loop walk) to a GIF, '
                       'MP4 or PNG frames',
        description='Headless replay of the simulated hexapod with a chase camera. Needs '
                    'off-screen OpenGL (EGL, or MUJOCO_GL=osmesa); MP4 needs ffmpeg.')
    parser.add_argument('bag', nargs='?', metavar='BAG',
                        help='a bag recorded with the simulator (joint_states and odom)')
    parser.add_argument('--open-loop', type=float, default=None, metavar='S',
                        help='instead of a bag: simulate an open-loop walk of S seconds')
    parser.add_argument('--ratio', type=float, default=0.5, metavar='R',
                        help='--open-loop: walking speed vr / vp (default 0.5)')
    parser.add_argument('--description', default=None, metavar='YAML',
                        help='robot description (default: the built-in default robot)')
    parser.add_argument('--namespace', default='', help='namespace the bag was recorded in')
    parser.add_argument('-o', '--output', default='walk.gif', metavar='OUT',
                        help='a .gif or .mp4 file, a .png file (a still strip of --frames '
                             'frames side by side), or a directory for PNG frames '
                             '(default walk.gif)')
    parser.add_argument('--fps', type=float, default=25.0, help='frames per second (25)')
    parser.add_argument('--frames', type=int, default=5, metavar='N',
                        help='.png strip: N frames spread evenly over the run (default 5)')
    parser.add_argument('--after', type=float, default=0.0, metavar='S',
                        help='start at S seconds (default 0)')
    parser.add_argument('--width', type=int, default=640, help='frame width (640 pixels)')
    parser.add_argument('--height', type=int, default=480, help='frame height (480 pixels)')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``hexapod render``; a bad input exits 2, rendering impossible here exits 1."""
    from leg_controller.cli import common
    try:
        return common.run_reporting_errors('render', lambda: _render(args))
    except RuntimeError as exc:
        print(f'hexapod render: error: {exc}', file=sys.stderr)
        return 1


def _render(args: argparse.Namespace) -> int:
    from leg_controller.kinematics.description import default_description, load_description
    from leg_controller.sim import render

    if (args.bag is None) == (args.open_loop is None):
        raise ValueError('give either a BAG or --open-loop S (not both, not neither)')
    kind = render.output_kind(args.output)     # a bad suffix fails before any work
    if kind == 'strip' and not 1 <= args.frames <= 50:
        raise ValueError(f'--frames {args.frames} is invalid; allowed: 1 .. 50')
    desc = load_description(args.description) if args.description else default_description()
    if args.bag is not None:
        states = sequence_from_bag(args.bag, args.namespace)
        source = args.bag
    else:
        states = _open_loop(desc, float(args.open_loop), float(args.ratio))
        source = f'open-loop walk of {args.open_loop:g} s at vr/vp {args.ratio:g}'
    states = render.cut(states, float(args.after))
    duration = float(states.time_s[-1] - states.time_s[0])
    fps = float(args.fps)
    if kind == 'strip':
        fps = (args.frames - 1) / duration if args.frames > 1 and duration > 0 else 1.0
    backend, why = render.rendering_backend()
    if backend is None:
        raise RuntimeError(why)
    frames = render.render_frames(desc, states, fps=fps, width=args.width,
                                  height=args.height)
    written = render.write_frames(frames, args.output, fps=fps)
    print(f'wrote {args.output} ({len(written)} file(s), {source}, {duration:.2f} s at '
          f'{fps:g} frames/s)')
    return 0


def _open_loop(desc: Any, duration_s: float, ratio: float) -> Any:
    from leg_controller.model import Params, simulate
    from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM
    from leg_controller.experiments.openloop import run_open_loop
    from leg_controller.sim.physics import HexapodPhysics
    from leg_controller.sim.render import sequence_from_record

    if not 0.0 < duration_s <= 600.0:
        raise ValueError(f'--open-loop {duration_s:g} is invalid; allowed: 0 < S <= 600 s')
    params = Params(retraction_ratio=ratio)
    trajectory = simulate(params, steps=int(round(duration_s / params.dt_s)),
                          initial_positions=DEFAULT_INITIAL_POSITIONS_MM)
    return sequence_from_record(run_open_loop(HexapodPhysics(desc), trajectory, params))


JOINT_STATE_TYPE = 'sensor_msgs/msg/JointState'
"""Message type of ``joint_states`` in a bag."""
ODOMETRY_TYPE = 'nav_msgs/msg/Odometry'
"""Message type of ``odom`` in a bag."""


def _stamp_ns(msg: Any) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def sequence_from_bag(bag: Any, namespace: str = '') -> Any:
    """Return the states recorded in ``bag`` (a path or a :class:`~leg_controller.bag.reader.Bag`).

    Reads ``joint_states`` (``sensor_msgs/JointState``) and ``odom`` (``nav_msgs/Odometry``)
    in ``namespace``. One sample per joint state from the first odometry on, with the
    latest odometry stamped at or before it; times are header stamps relative to the first
    sample (simulated time when the simulator published ``/clock``). Joint states that
    repeat a stamp are skipped.

    Raises:
        ValueError: a topic is missing or of another type, there is no joint state after
            the first odometry, or the joint names change within the bag.

    """
    import numpy as np

    from leg_controller import topics
    from leg_controller.bag.reader import read_bag
    from leg_controller.sim.render import StateSequence

    b = read_bag(bag) if isinstance(bag, (str, os.PathLike)) else bag
    joint_topic = topics.resolve(topics.JOINT_STATES, namespace)
    odom_topic = topics.resolve(topics.ODOM, namespace)
    b.require_topics({joint_topic: JOINT_STATE_TYPE, odom_topic: ODOMETRY_TYPE})
    odom_t: List[int] = []
    poses: List[List[float]] = []
    for m in b.messages([odom_topic]):
        p, q = m.message.pose.pose.position, m.message.pose.pose.orientation
        odom_t.append(_stamp_ns(m.message))
        poses.append([p.x, p.y, p.z, q.w, q.x, q.y, q.z])
    order = np.argsort(np.asarray(odom_t, dtype=np.int64), kind='stable')
    odom_ns = np.asarray(odom_t, dtype=np.int64)[order]
    pose = np.asarray(poses, dtype=np.float64).reshape(-1, 7)[order]
    names: Optional[Tuple[str, ...]] = None
    times: List[int] = []
    joints: List[List[float]] = []
    rows: List[int] = []
    for m in b.messages([joint_topic]):
        t = _stamp_ns(m.message)
        these = tuple(m.message.name)
        if names is None:
            names = these
        elif these != names:
            raise ValueError(f'{b.path}: the joint names of {joint_topic} change within the '
                             f'bag ({list(names)} then {list(these)})')
        i = int(np.searchsorted(odom_ns, t, side='right')) - 1
        if i < 0 or (times and t <= times[-1]):
            continue
        times.append(t)
        joints.append(list(m.message.position))
        rows.append(i)
    if not times or names is None:
        raise ValueError(f'{b.path}: no {joint_topic} message at or after the first '
                         f'{odom_topic} message')
    p = pose[np.asarray(rows, dtype=np.intp)]
    t_ns = np.asarray(times, dtype=np.int64)
    return StateSequence(time_s=(t_ns - t_ns[0]) * 1e-9, body_position_m=p[:, :3],
                         body_quaternion_wxyz=p[:, 3:],
                         joint_positions_rad=np.asarray(joints, dtype=np.float64),
                         joint_names=names)
