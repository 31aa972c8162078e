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

"""Step patterns in the style of the paper's Fig. 3, with a podogram of the swings.

One trace per leg, L1 L2 L3 R1 R2 R3 from top to bottom, position (mm) against time (s),
upward = forward; below them, a podogram: one row per leg with a bar for every swing.
Overlapping swings of chosen leg pairs can be marked (the arrows of the paper's Fig. 5).
"""

from pathlib import Path
from typing import Any, List, Optional, Sequence, Tuple, Union

import numpy as np

from leg_controller.analysis import style
from leg_controller.model import metrics
from leg_controller.model.topology import LEGS
from leg_controller.model.trajectory import Trajectory

WIDTH_IN = 10.0
HEIGHT_IN = 7.0


def swing_intervals_s(traj: Trajectory, leg: str) -> Sequence[Tuple[float, float]]:
    """Return (start_s, duration_s) of every swing of ``leg`` (runs of phase 1), for bars."""
    j = LEGS.index(leg)
    swing = traj.phase[:, j] != 0
    padded = np.concatenate(([False], swing, [False])).astype(np.int8)
    d = np.diff(padded)
    starts = np.flatnonzero(d == 1)
    stops = np.flatnonzero(d == -1)
    return [(float(a * traj.dt), float((b - a) * traj.dt)) for a, b in zip(starts, stops)]


def draw_step_pattern(fig: Any, traj: Trajectory, *, title: str = '',
                      mark_pairs: Sequence[Tuple[str, str]] = (), min_ticks: int = 3,
                      grid: Optional[Any] = None, show_xlabel: bool = True,
                      time_offset_s: float = 0.0) -> Any:
    """Draw the traces and the podogram of an unbatched trajectory into ``fig``.

    Args:
        fig: a matplotlib Figure.
        traj: one run (T, 6).
        title: put above the traces.
        mark_pairs: leg pairs whose overlapping swings (at least ``min_ticks``) get a marker.
        min_ticks: minimum overlap length of a marked episode.
        grid: a SubplotSpec to draw into (default: the whole figure).
        show_xlabel: label the time axis.
        time_offset_s: time of tick 0 in s (for a trajectory cut out of a longer run).

    Returns:
        The list of axes (six traces, then the podogram).

    """
    if traj.batched:
        raise ValueError('draw_step_pattern() needs one run; pick one with traj.run(i)')
    t = traj.time_s + time_offset_s
    if grid is None:
        gs = fig.add_gridspec(7, 1, height_ratios=[1] * 6 + [2.2], hspace=0.08)
    else:
        gs = grid.subgridspec(7, 1, height_ratios=[1] * 6 + [2.2], hspace=0.08)
    axes: List[Any] = []
    lo = float(min(np.min(traj.position), np.min(traj.pep_threshold[1:], initial=0.0)))
    hi = float(max(np.max(traj.position), 0.0))
    pad = 0.08 * max(hi - lo, 1.0)
    for j, leg in enumerate(LEGS):
        ax = fig.add_subplot(gs[j, 0], sharex=axes[0] if axes else None)
        ax.plot(t, traj.position[:, j], color=style.LEG_COLOURS[leg], lw=1.2, label=leg)
        ax.set_ylim(lo - pad, hi + pad)
        ax.set_ylabel(f'{leg}\nmm', rotation=0, ha='right', va='center', fontsize=8,
                      color=style.LEG_COLOURS[leg], fontweight='bold')
        ax.tick_params(labelbottom=False, labelsize=7)
        ax.grid(True, axis='x', lw=0.3, alpha=0.5)
        axes.append(ax)
    axes[0].set_title(title, fontsize=11)
    axes[0].annotate('leg position, up = forward', xy=(1.0, 1.02), xycoords='axes fraction',
                     fontsize=7, ha='right', va='bottom', color='0.3')
    pod = fig.add_subplot(gs[6, 0], sharex=axes[0])
    for j, leg in enumerate(LEGS):
        y = len(LEGS) - 1 - j
        bars = [(a + time_offset_s, w) for a, w in swing_intervals_s(traj, leg)]
        pod.broken_barh(bars, (y - 0.38, 0.76),
                        facecolors=style.LEG_COLOURS[leg])
    marked = 0
    for a, b in mark_pairs:
        for start, _ in metrics.overlap_episodes(traj, a, b, min_ticks):
            ya = len(LEGS) - 1 - LEGS.index(a)
            yb = len(LEGS) - 1 - LEGS.index(b)
            pod.plot([start * traj.dt + time_offset_s] * 2, [ya, yb],
                     color=style.OVERLAP_COLOUR, lw=1.5,
                     marker='v', ms=4, label='in-phase swing' if marked == 0 else None)
            marked += 1
    pod.set_yticks(range(len(LEGS)))
    pod.set_yticklabels(list(reversed(LEGS)), fontsize=7)
    pod.set_ylim(-0.7, len(LEGS) - 0.3)
    pod.set_ylabel('swing', fontsize=8)
    pod.tick_params(labelsize=7)
    pod.set_xlim(float(t[0]), float(t[-1]))
    if marked:
        pod.legend(loc='upper right', fontsize=7, framealpha=0.9)
    if show_xlabel:
        pod.set_xlabel('time (s)')
    else:
        pod.tick_params(labelbottom=False)
    axes.append(pod)
    return axes


def cut(traj: Trajectory, start_s: float) -> Tuple[Trajectory, float]:
    """Return the ticks from ``start_s`` on as a new trajectory, and the time of its tick 0."""
    k0 = min(max(0, int(round(start_s / traj.dt))), traj.ticks - 1)
    return (Trajectory(traj.position[k0:], traj.phase[k0:], traj.pep_threshold[k0:],
                       traj.aep_threshold[k0:], traj.dt), k0 * traj.dt)


def step_pattern_title(traj: Trajectory, ratio: Optional[float], after_s: float = 0.0,
                       prefix: str = '') -> str:
    """Return a title with the speed ratio and the gait label of the run."""
    label = metrics.gait_label(traj, min(after_s, max(0.0, (traj.ticks - 1) * traj.dt / 2)))
    speed = f'vr/vp = {ratio:g}' if ratio is not None else 'vr/vp from the recording'
    return f'{prefix}{speed}, gait: {label}'


def plot_step_pattern(traj: Trajectory, path: Union[str, Path], *, title: str = '',
                      mark_pairs: Sequence[Tuple[str, str]] = (),
                      time_offset_s: float = 0.0) -> Path:
    """Draw the step pattern of one run to a PNG or SVG file of 1000 x 700 pixels."""
    fig = style.new_figure(WIDTH_IN, HEIGHT_IN)
    fig.subplots_adjust(left=0.09, right=0.98, top=0.94, bottom=0.08)
    draw_step_pattern(fig, traj, title=title, mark_pairs=mark_pairs,
                      time_offset_s=time_offset_s)
    return style.save_figure(fig, path)
