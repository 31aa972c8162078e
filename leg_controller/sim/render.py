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

"""Headless rendering of a hexapod's state sequence with the model's chase camera.

A state sequence is what a simulated run records: per sample its time, the body pose and
the joint angles (:class:`~leg_controller.experiments.openloop.SimRecord`, or the same arrays read
from a bag). :func:`render_frames` replays it into the MJCF model of the description and
renders RGB frames at a fixed frame rate, off screen; :func:`write_frames` stores them as
PNG files in a directory, an animated GIF, or an MP4 (only where ``ffmpeg`` is on the
``PATH``).

Off-screen OpenGL comes from EGL (Debian: ``libegl1`` and ``libegl-mesa0`` with
``libgl1-mesa-dri``; GPU-less machines render with Mesa's software driver) or, with
``MUJOCO_GL=osmesa``, from OSMesa (``libosmesa6``). The context is made here, not by
``mujoco.Renderer``, so that rendering works whatever ``MUJOCO_GL`` was when ``mujoco``
was first imported. :func:`rendering_backend` says whether it works and, if not, why.
"""

from dataclasses import dataclass
import os
from pathlib import Path
import shutil
import subprocess
from typing import Any, Iterator, List, Optional, Sequence, Tuple, Union

import mujoco
import numpy as np
import numpy.typing as npt

from leg_controller.kinematics.description import RobotDescription
from leg_controller.sim.mjcf import (
    build_mjcf, CHASE_CAMERA, FREE_JOINT_NAME, OFFSCREEN_SIZE_PX)

BACKENDS = ('egl', 'osmesa')
"""Off-screen OpenGL backends, chosen by ``MUJOCO_GL`` (default ``egl``)."""


@dataclass(frozen=True)
class StateSequence:
    """The states to replay (``T`` samples).

    Attributes:
        time_s: sample times (s), increasing, shape (T,).
        body_position_m: body origin in the world frame (m), shape (T, 3).
        body_quaternion_wxyz: body orientation (w, x, y, z), shape (T, 4).
        joint_positions_rad: joint angles (rad), shape (T, J), in the order of
            ``joint_names``.
        joint_names: names of the ``J`` joint columns (a subset of the description's).

    """

    time_s: npt.NDArray[np.float64]
    body_position_m: npt.NDArray[np.float64]
    body_quaternion_wxyz: npt.NDArray[np.float64]
    joint_positions_rad: npt.NDArray[np.float64]
    joint_names: Tuple[str, ...]

    def __post_init__(self) -> None:
        """Check that the arrays agree in length and shape."""
        t = np.shape(self.time_s)
        if len(t) != 1 or t[0] < 1:
            raise ValueError(f'time_s must have shape (T,) with T >= 1, got {t}')
        n = t[0]
        expected = {'body_position_m': (n, 3), 'body_quaternion_wxyz': (n, 4),
                    'joint_positions_rad': (n, len(self.joint_names))}
        for name, shape in expected.items():
            got = np.shape(getattr(self, name))
            if got != shape:
                raise ValueError(f'{name} has shape {got}; expected {shape}')
        if n > 1 and not np.all(np.diff(self.time_s) > 0.0):
            raise ValueError('time_s must increase strictly')


def rendering_backend() -> Tuple[Optional[str], str]:
    """Return ``(backend, '')`` if off-screen rendering works here, else ``(None, why)``."""
    name = os.environ.get('MUJOCO_GL', '').lower().strip()
    if name not in BACKENDS:
        name = 'egl'
    try:
        context = _gl_context(name, 16, 16)
    except Exception as exc:  # noqa: B902 (any failure of the GL stack means: not here)
        hint = ('install libegl1 libegl-mesa0 libgl1-mesa-dri (Debian), or set '
                'MUJOCO_GL=osmesa with libosmesa6' if name == 'egl'
                else 'install libosmesa6 (Debian)')
        return None, f'{name} off-screen OpenGL does not work: {exc}; {hint}'
    context.free()
    return name, ''


def _gl_context(name: str, width: int, height: int) -> Any:
    if name == 'osmesa':
        from mujoco.osmesa import GLContext
    else:
        from mujoco.egl import GLContext
    context = GLContext(width, height)
    context.make_current()
    return context


def sequence_from_record(record: Any) -> StateSequence:
    """Return the :class:`StateSequence` of an open-loop record.

    ``record``: a :class:`~leg_controller.experiments.openloop.SimRecord` (or anything with
    its fields).
    """
    return StateSequence(time_s=record.time_s, body_position_m=record.body_position_m,
                         body_quaternion_wxyz=record.body_quaternion_wxyz,
                         joint_positions_rad=record.joint_positions_rad,
                         joint_names=tuple(record.joint_names))


def cut(states: StateSequence, after_s: float) -> StateSequence:
    """Return the samples of ``states`` from ``after_s`` seconds after its first one on.

    Raises:
        ValueError: ``after_s`` is negative or leaves no sample.

    """
    if not after_s >= 0.0:
        raise ValueError(f'after = {after_s!r} s is invalid; allowed: a number >= 0')
    keep = states.time_s >= states.time_s[0] + after_s - 1e-12
    if not keep.any():
        raise ValueError(f'after = {after_s:g} s leaves no sample: the states last '
                         f'{states.time_s[-1] - states.time_s[0]:.3f} s')
    return StateSequence(time_s=states.time_s[keep], body_position_m=states.body_position_m[keep],
                         body_quaternion_wxyz=states.body_quaternion_wxyz[keep],
                         joint_positions_rad=states.joint_positions_rad[keep],
                         joint_names=states.joint_names)


def frame_indices(time_s: npt.NDArray[np.float64], fps: float) -> npt.NDArray[np.intp]:
    """Return, for frames every ``1 / fps`` s from the first sample, the latest sample index."""
    if not (np.isfinite(fps) and fps > 0.0):
        raise ValueError(f'fps = {fps!r} is invalid; allowed: a positive number of frames/s')
    t = np.asarray(time_s, dtype=np.float64)
    count = int(np.floor((t[-1] - t[0]) * fps + 1e-9)) + 1
    frames_t = t[0] + np.arange(count, dtype=np.float64) / fps
    return np.asarray(np.searchsorted(t, frames_t + 1e-12, side='right') - 1, dtype=np.intp)


def render_frames(description: RobotDescription, states: StateSequence, *, fps: float = 30.0,
                  width: int = 640, height: int = 480,
                  camera: str = CHASE_CAMERA) -> Iterator[npt.NDArray[np.uint8]]:
    """Yield RGB frames (shape (height, width, 3), uint8) of ``states`` replayed at ``fps``.

    Raises:
        ValueError: a joint name unknown to the description, a size beyond
            :data:`~leg_controller.sim.mjcf.OFFSCREEN_SIZE_PX`, a bad ``fps`` or camera.
        RuntimeError: off-screen rendering does not work here (says why).

    """
    if not (0 < width <= OFFSCREEN_SIZE_PX[0] and 0 < height <= OFFSCREEN_SIZE_PX[1]):
        raise ValueError(f'frame size {width} x {height} is invalid; allowed: 1 .. '
                         f'{OFFSCREEN_SIZE_PX[0]} x 1 .. {OFFSCREEN_SIZE_PX[1]} pixels')
    model = mujoco.MjModel.from_xml_string(build_mjcf(description))
    data = mujoco.MjData(model)
    cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    if cam_id < 0:
        raise ValueError(f'camera {camera!r} is not in the model; it has {CHASE_CAMERA!r}')
    adr = []
    for name in states.joint_names:
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if jid < 0:
            raise ValueError(f'joint {name!r} is not in the robot description; known: '
                             f'{", ".join(description.joint_names)}')
        adr.append(int(model.jnt_qposadr[jid]))
    free = int(model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT,
                                                   FREE_JOINT_NAME)])
    indices = frame_indices(states.time_s, fps)
    backend, why = rendering_backend()
    if backend is None:
        raise RuntimeError(why)
    context = _gl_context(backend, width, height)
    try:
        scene = mujoco.MjvScene(model, maxgeom=1000)
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        cam.fixedcamid = cam_id
        option = mujoco.MjvOption()
        con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, con)
        viewport = mujoco.MjrRect(0, 0, width, height)
        pixels = np.empty((height, width, 3), dtype=np.uint8)
        try:
            for i in indices:
                data.qpos[free:free + 3] = states.body_position_m[i]
                data.qpos[free + 3:free + 7] = states.body_quaternion_wxyz[i]
                data.qpos[adr] = states.joint_positions_rad[i]
                mujoco.mj_forward(model, data)
                mujoco.mjv_updateScene(model, data, option, None, cam,
                                       mujoco.mjtCatBit.mjCAT_ALL, scene)
                mujoco.mjr_render(viewport, scene, con)
                mujoco.mjr_readPixels(pixels, None, viewport, con)
                yield np.flipud(pixels).copy()
        finally:
            con.free()
    finally:
        context.free()


def output_kind(path: Union[str, Path]) -> str:
    """Return what :func:`write_frames` writes to ``path``: ``gif``, ``mp4``, ``strip`` or ``png``.

    A ``.gif`` or ``.mp4`` suffix names the file, a ``.png`` file is a still strip (all
    frames side by side); a path without a suffix (or ending in a separator) is a directory
    of PNG frames.

    Raises:
        ValueError: another suffix.

    """
    p = Path(path)
    suffix = p.suffix.lower()
    if str(path).endswith(os.sep) or suffix == '':
        return 'png'
    if suffix in ('.gif', '.mp4'):
        return suffix[1:]
    if suffix == '.png':
        return 'strip'
    raise ValueError(f'cannot write {str(path)!r}: allowed are a .gif or .mp4 file, a .png '
                     'file (a still strip) or a directory (no suffix) for PNG frames')


def write_frames(frames: Iterator[npt.NDArray[np.uint8]], path: Union[str, Path],
                 fps: float = 30.0) -> List[Path]:
    """Write ``frames`` to ``path`` (see :func:`output_kind`); return the files written.

    Raises:
        ValueError: an unknown output kind.
        RuntimeError: MP4 without ``ffmpeg`` on the ``PATH``, or ffmpeg failed.

    """
    from PIL import Image  # local: Pillow is needed only when writing pictures

    kind = output_kind(path)
    p = Path(path)
    if kind == 'png':
        p.mkdir(parents=True, exist_ok=True)
        written = []
        for k, frame in enumerate(frames):
            f = p / f'frame_{k:06d}.png'
            Image.fromarray(frame).save(f)
            written.append(f)
        return written
    p.parent.mkdir(parents=True, exist_ok=True)
    if kind == 'strip':
        strip = list(frames)
        if not strip:
            raise ValueError('no frames to write')
        Image.fromarray(np.concatenate(strip, axis=1)).save(p)
        return [p]
    if kind == 'gif':
        images = [Image.fromarray(frame) for frame in frames]
        if not images:
            raise ValueError('no frames to write')
        images[0].save(p, save_all=True, append_images=images[1:],
                       duration=int(round(1000.0 / fps)), loop=0)
        return [p]
    return [_write_mp4(frames, p, fps)]


def _write_mp4(frames: Iterator[npt.NDArray[np.uint8]], path: Path, fps: float) -> Path:
    ffmpeg = shutil.which('ffmpeg')
    if ffmpeg is None:
        raise RuntimeError(f'cannot write {str(path)!r}: MP4 needs ffmpeg on the PATH (Debian: '
                           'apt-get install ffmpeg); write a .gif or a directory of PNG '
                           'frames instead')
    first = next(frames, None)
    if first is None:
        raise ValueError('no frames to write')
    h, w = first.shape[:2]
    cmd: Sequence[str] = [
        ffmpeg, '-y', '-loglevel', 'error', '-f', 'rawvideo', '-pix_fmt', 'rgb24',
        '-s', f'{w}x{h}', '-r', f'{fps:g}', '-i', '-', '-pix_fmt', 'yuv420p',
        '-vf', 'pad=ceil(iw/2)*2:ceil(ih/2)*2', str(path)]
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    if proc.stdin is None or proc.stderr is None:  # never with PIPE; keeps types exact
        proc.kill()
        raise RuntimeError(f'{ffmpeg}: no pipe to write the frames to')
    try:
        proc.stdin.write(first.tobytes())
        for frame in frames:
            proc.stdin.write(frame.tobytes())
    finally:
        proc.stdin.close()
    err = proc.stderr.read().decode(errors='replace')
    proc.stderr.close()
    if proc.wait() != 0:
        raise RuntimeError(f'ffmpeg failed writing {str(path)!r}: {err.strip()}')
    return path
