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

"""Headless rendering of a state sequence (where EGL or OSMesa works; skipped elsewhere)."""

import shutil

import numpy as np
import pytest

from leg_controller.kinematics.description import default_description
from leg_controller.sim.mjcf import start_height_m
from leg_controller.sim.physics import HexapodPhysics
from leg_controller.sim.render import (
    cut, frame_indices, output_kind, render_frames, rendering_backend, StateSequence,
    write_frames)

pytestmark = pytest.mark.unit


def _standing_then_lifted() -> StateSequence:
    """Return two samples 1 s apart: the neutral stance, then with leg R2 raised high."""
    desc = default_description()
    q = HexapodPhysics(desc).joint_positions_rad()
    lifted = q.copy()
    lifted[desc.joint_names.index('R2_femur_joint')] = 1.2
    z = start_height_m(desc)
    return StateSequence(time_s=np.array([0.0, 1.0]),
                         body_position_m=np.array([[0.0, 0.0, z], [0.0, 0.0, z]]),
                         body_quaternion_wxyz=np.array([[1.0, 0, 0, 0], [1.0, 0, 0, 0]]),
                         joint_positions_rad=np.stack([q, lifted]),
                         joint_names=desc.joint_names)


def test_output_kinds() -> None:
    assert output_kind('walk.gif') == 'gif'
    assert output_kind('out/walk.MP4') == 'mp4'
    assert output_kind('frames') == 'png'
    assert output_kind('frames/') == 'png'
    assert output_kind('strip.png') == 'strip'
    with pytest.raises(ValueError, match=r'\.gif or \.mp4 file, a \.png file'):
        output_kind('walk.avi')


def test_frame_indices_pick_the_latest_sample() -> None:
    t = np.arange(11) * 0.1                       # 0 .. 1 s every 0.1 s
    np.testing.assert_array_equal(frame_indices(t, 4.0), [0, 2, 5, 7, 10])
    np.testing.assert_array_equal(frame_indices(t[:1], 30.0), [0])
    with pytest.raises(ValueError, match='fps'):
        frame_indices(t, 0.0)


def test_cut_keeps_the_later_samples() -> None:
    s = _standing_then_lifted()
    later = cut(s, 0.5)
    np.testing.assert_array_equal(later.time_s, [1.0])
    np.testing.assert_array_equal(later.joint_positions_rad, s.joint_positions_rad[1:])
    assert len(cut(s, 0.0).time_s) == 2
    with pytest.raises(ValueError, match='leaves no sample'):
        cut(s, 2.0)


def test_state_sequence_checks_shapes() -> None:
    s = _standing_then_lifted()
    with pytest.raises(ValueError, match=r'joint_positions_rad has shape \(2, 18\); expected'):
        StateSequence(s.time_s, s.body_position_m, s.body_quaternion_wxyz,
                      s.joint_positions_rad, s.joint_names[:17])
    with pytest.raises(ValueError, match='increase'):
        StateSequence(s.time_s[::-1].copy(), s.body_position_m, s.body_quaternion_wxyz,
                      s.joint_positions_rad, s.joint_names)


def test_mp4_needs_ffmpeg(tmp_path) -> None:
    frames = iter([np.zeros((8, 8, 3), dtype=np.uint8)] * 3)
    if shutil.which('ffmpeg') is None:
        with pytest.raises(RuntimeError, match='MP4 needs ffmpeg'):
            write_frames(frames, tmp_path / 'walk.mp4')
    else:
        (path,) = write_frames(frames, tmp_path / 'walk.mp4', fps=10.0)
        assert path.stat().st_size > 0


def test_renders_frames_of_the_robot(tmp_path) -> None:
    backend, why = rendering_backend()
    if backend is None:
        pytest.skip(why)
    desc = default_description()
    with pytest.raises(ValueError, match='not in the robot description'):
        bad = _standing_then_lifted()
        next(render_frames(desc, StateSequence(bad.time_s, bad.body_position_m,
                                               bad.body_quaternion_wxyz,
                                               bad.joint_positions_rad,
                                               ('nope',) + bad.joint_names[1:])))
    frames = list(render_frames(desc, _standing_then_lifted(), fps=1.0, width=160,
                                height=120))
    assert len(frames) == 2
    for f in frames:
        assert f.shape == (120, 160, 3) and f.dtype == np.uint8
        assert f.std() > 10.0                         # a scene, not a blank buffer
        # The body's colour (rgba 0.80 0.78 0.70, lit) is on screen near the centre.
        centre = f[30:90, 40:120].astype(int)
        bodyish = (np.abs(centre[..., 0] - centre[..., 2]) > 15) & (centre[..., 0] > 150)
        assert bodyish.sum() > 30
    moved = np.any(frames[0] != frames[1], axis=2)
    assert moved.sum() > 50                           # the raised leg changes the picture
    (gif,) = write_frames(iter(frames), tmp_path / 'walk.gif', fps=1.0)
    pngs = write_frames(iter(frames), tmp_path / 'frames')
    from PIL import Image
    with Image.open(gif) as im:
        assert im.n_frames == 2 and im.size == (160, 120)
    assert [p.name for p in pngs] == ['frame_000000.png', 'frame_000001.png']
    (strip,) = write_frames(iter(frames), tmp_path / 'strip.png')
    with Image.open(strip) as im:
        np.testing.assert_array_equal(np.asarray(im.convert('RGB')),
                                      np.concatenate(frames, axis=1))
    with Image.open(pngs[1]) as im:
        np.testing.assert_array_equal(np.asarray(im.convert('RGB')), frames[1])


def _write_sim_bag(directory, record, odom_every=2):
    """Write a record's joint states (every sample) and odometry (every odom_every-th)."""
    from nav_msgs.msg import Odometry
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    from leg_controller.bag.writer import BagWriter

    t0 = 1_000_000_000
    with BagWriter(directory) as writer:
        writer.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
        writer.add_topic('/odom', 'nav_msgs/msg/Odometry')
        for k, t in enumerate(record.time_s):
            ns = t0 + int(round(t * 1e9))
            stamp = {'sec': ns // 10**9, 'nanosec': ns % 10**9}
            if k % odom_every == 1:                 # the first joint state precedes any odom
                odom = Odometry()
                odom.header.stamp.sec, odom.header.stamp.nanosec = stamp['sec'], stamp['nanosec']
                p, q = odom.pose.pose.position, odom.pose.pose.orientation
                p.x, p.y, p.z = (float(v) for v in record.body_position_m[k])
                q.w, q.x, q.y, q.z = (float(v) for v in record.body_quaternion_wxyz[k])
                writer.write('/odom', serialize_message(odom), ns)
            js = JointState(name=list(record.joint_names),
                            position=[float(v) for v in record.joint_positions_rad[k]])
            js.header.stamp.sec, js.header.stamp.nanosec = stamp['sec'], stamp['nanosec']
            writer.write('/joint_states', serialize_message(js), ns + 1)


@pytest.fixture(scope='module')
def short_walk():
    """Return the SimRecord of a 0.3 s open-loop walk."""
    from leg_controller.model import Params, simulate
    from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM
    from leg_controller.experiments.openloop import run_open_loop

    params = Params(retraction_ratio=0.5)
    trajectory = simulate(params, steps=60, initial_positions=DEFAULT_INITIAL_POSITIONS_MM)
    return run_open_loop(HexapodPhysics(default_description()), trajectory, params,
                         settle_s=0.1)


def test_states_from_a_bag_pair_joints_with_the_latest_odometry(tmp_path, short_walk) -> None:
    from leg_controller.cli.render import sequence_from_bag

    record = short_walk
    _write_sim_bag(tmp_path / 'bag', record)
    s = sequence_from_bag(tmp_path / 'bag')
    # Sample 0 has no odometry before it; samples 1.. pair with odometry of 1, 1, 3, 3, ...
    n = len(record.time_s) - 1
    assert len(s.time_s) == n
    np.testing.assert_allclose(s.time_s, record.time_s[1:] - record.time_s[1], atol=2e-9)
    np.testing.assert_array_equal(s.joint_positions_rad, record.joint_positions_rad[1:])
    odom_rows = 1 + 2 * (np.arange(n) // 2)
    np.testing.assert_array_equal(s.body_position_m, record.body_position_m[odom_rows])
    np.testing.assert_array_equal(s.body_quaternion_wxyz, record.body_quaternion_wxyz[odom_rows])
    assert s.joint_names == record.joint_names


def test_a_bag_without_the_sim_topics_is_refused(tmp_path) -> None:
    from leg_controller.bag.writer import BagWriter
    from leg_controller.cli.render import sequence_from_bag

    with BagWriter(tmp_path / 'bag') as writer:
        writer.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
    with pytest.raises(ValueError, match='missing topics /odom'):
        sequence_from_bag(tmp_path / 'bag')


def test_hexapod_render_writes_a_gif_of_a_bag(tmp_path, short_walk, capsys) -> None:
    from leg_controller.cli import main

    backend, why = rendering_backend()
    if backend is None:
        pytest.skip(why)
    _write_sim_bag(tmp_path / 'bag', short_walk)
    out = tmp_path / 'walk.gif'
    assert main(['render', str(tmp_path / 'bag'), '-o', str(out), '--fps', '10',
                 '--width', '160', '--height', '120']) == 0
    assert 'wrote' in capsys.readouterr().out
    from PIL import Image
    duration = short_walk.time_s[-1] - short_walk.time_s[1]
    with Image.open(out) as im:
        assert im.n_frames == int(np.floor(duration * 10 + 1e-9)) + 1
    assert main(['render', str(tmp_path / 'bag'), '--open-loop', '1', '-o', 'x.gif']) == 2
