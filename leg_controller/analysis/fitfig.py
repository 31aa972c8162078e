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

"""The figure of a fit: phase distributions and step patterns of target, default, fitted."""

from pathlib import Path
from typing import Dict, Optional, Sequence, Union

import numpy as np

from leg_controller.analysis import style
from leg_controller.model import gaitstats
from leg_controller.model.events import Footfalls
from leg_controller.model.topology import LEGS

WIDTH_IN = 12.0
HEIGHT_IN = 9.0
SERIES_COLOURS = {'target': '#333333', 'default': '#1f77b4', 'fitted': '#d62728'}
"""Colour of each compared source."""


def _podogram(ax: object, ff: Footfalls, window_s: float, title: str,
              start_s: Optional[float] = None) -> None:
    t0 = (min(int(lo[0]) for lo in ff.lift_off if lo.size) * ff.dt_s if start_s is None
          else start_s)
    for j, leg in enumerate(LEGS):
        y = len(LEGS) - 1 - j
        lo, td = ff.lift_off[j], ff.touch_down[j]
        bars = []
        for a in lo:
            after = td[td > a]
            if after.size:
                start = a * ff.dt_s - t0
                if 0.0 <= start <= window_s:
                    bars.append((start, (after[0] - a) * ff.dt_s))
        ax.broken_barh(bars, (y - 0.38, 0.76), facecolors=style.LEG_COLOURS[leg])  # type: ignore
    ax.set_yticks(range(len(LEGS)))  # type: ignore
    ax.set_yticklabels(list(reversed(LEGS)), fontsize=7)  # type: ignore
    ax.set_xlim(0.0, window_s)  # type: ignore
    ax.set_title(title, fontsize=9, loc='left')  # type: ignore
    ax.tick_params(labelsize=7)  # type: ignore


def plot_fit(path: Union[str, Path], stats: Dict[str, Optional[gaitstats.GaitStatistics]],
             footfalls: Dict[str, Sequence[Footfalls]], *,
             window_s: float = 5.0, title: str = '', model_start_s: float = 0.0) -> Path:
    """Save the fit figure: phase histograms, legs in swing, three step patterns.

    The target's step pattern starts at its first lift-off, the models' at
    ``model_start_s`` (after their transient).
    """
    fig = style.new_figure(WIDTH_IN, HEIGHT_IN)
    gs = fig.add_gridspec(4, 3, height_ratios=[1.4, 1, 1, 1], hspace=0.55, wspace=0.25)
    bins = np.linspace(0.0, 1.0, 21)
    for col, (key, label) in enumerate((('ipsi_phase', 'rostral after caudal (ipsilateral)'),
                                        ('contra_phase', 'right after left (contralateral)'))):
        ax = fig.add_subplot(gs[0, col])
        for name, st in stats.items():
            if st is None or key not in st.phase_samples or st.phase_samples[key].size == 0:
                continue
            ax.hist(st.phase_samples[key], bins=bins, density=True, histtype='step', lw=1.6,
                    color=SERIES_COLOURS.get(name, 'k'),
                    label=f'{name} {st.summary[key][0]:.2f}')
        ax.set_xlabel(f'lift-off phase, {label}', fontsize=8)
        ax.set_xlim(0.0, 1.0)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=7)
    ax = fig.add_subplot(gs[0, 2])
    width = 0.8 / max(len(stats), 1)
    for k, (name, st) in enumerate(stats.items()):
        if st is None:
            continue
        x = np.arange(len(LEGS) + 1) + (k - (len(stats) - 1) / 2) * width
        ax.bar(x, st.legs_in_swing, width=width, color=SERIES_COLOURS.get(name, 'k'),
               label=name)
    ax.set_xlabel('legs in swing', fontsize=8)
    ax.set_ylabel('fraction of time', fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=7)
    for row, name in enumerate(('target', 'default', 'fitted')):
        recs = footfalls.get(name)
        if not recs:
            continue
        ax = fig.add_subplot(gs[row + 1, :])
        _podogram(ax, recs[0], window_s, f'{name}: swing phases ({recs[0].label}; time from '
                  f'its first lift-off or the end of the transient)',
                  None if name == 'target' else model_start_s)
        if row == 2:
            ax.set_xlabel('time (s)', fontsize=8)
    if title:
        fig.suptitle(title, fontsize=11)
    return style.save_figure(fig, path)
