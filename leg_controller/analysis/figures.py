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

"""The paper's figures from the reference simulator (Figs. 3, 4, 5 and phase histograms).

Each ``figN(params, path, ...)`` runs :func:`leg_controller.model.simulate` with the recipe
of MODEL.md and writes one PNG (or SVG); each returns the numbers it drew (a dict), so a
test or a script can check them without reading pixels.

- :func:`fig3`: step patterns for several ``vr/vp`` from one random start.
- :func:`fig4`: phase plane of the front contralateral pair alone (every other coupling
  off: ``m1_shift_mm = m2_shift_mm = m3_ipsi_gain = 0``, ``targeting = False``), L1 at its
  AEP and R1 at 9 positions from AEP to PEP, followed until L1 is back at its AEP (its
  first touch-down), for front strengths 1.0, 0.5 and 0.25, without and with
  contralateral inhibition (``m1_contra_shift_mm`` = the default ``m1_shift_mm``); the
  shaded triangles are the regions where one leg's stance excites the other's swing.
- :func:`fig5`: bilaterally symmetric starts (right legs 0.2 mm behind the left) for the
  strength sets (1.0, 0.5, 0.25), (0.25, 0.5, 1.0) and (1.0, 0.25, 0.5) + contralateral
  inhibition, with the in-phase (overlapping contralateral) swings marked.
- :func:`phases`: histograms of the ipsilateral and contralateral phases over many random
  starts (batch simulator), after a transient.
- :func:`lag`: the ipsilateral lag against the period over several speeds (section 5.1).
"""

import math
from pathlib import Path
from typing import Any, Callable, Dict, List, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from leg_controller.analysis import steps, style
from leg_controller.model import metrics
from leg_controller.model.params import Params
from leg_controller.model.simulator import simulate

FIG3_RATIOS: Tuple[float, ...] = (0.1, 0.2, 0.5, 1.0)
"""Speed ratios vr/vp of the Fig. 3 panels."""
FIG4_STRENGTHS: Tuple[float, ...] = (1.0, 0.5, 0.25)
"""Front contralateral strengths of the Fig. 4 columns."""
FIG4_STARTS = 9
"""Number of starting positions of the second leg (AEP to PEP)."""
FIG5_LEFT_MM: Tuple[float, float, float] = (0.0, 6.0, -2.0)
"""Left-leg start (L1, L2, L3) of Fig. 5, mm; the right legs start 0.2 mm behind."""
FIG5_OFFSET_MM = 0.2
"""How far behind the left legs the right legs start in Fig. 5 (mm)."""
FIG5_SETS: Tuple[Tuple[str, Tuple[float, float, float], bool], ...] = (
    ('a', (1.0, 0.5, 0.25), False),
    ('b', (0.25, 0.5, 1.0), False),
    ('c', (1.0, 0.25, 0.5), True),
)
"""Fig. 5 panels: (letter, m3_contra_strength front middle rear, contralateral inhibition)."""

PathLike = Union[str, Path]


def fig3(params: Params, path: PathLike, *, ratios: Sequence[float] = FIG3_RATIOS,
         seed: int = 1, transient_s: float = 5.0, window_s: float = 5.0) -> Dict[str, Any]:
    """Draw step patterns for several speed ratios from one random start (paper Fig. 3).

    Each panel shows ``window_s`` seconds after a ``transient_s`` transient.
    Returns ``{'ratio': [...], 'gait': [...], 'ipsi_overlaps': [...]}`` of the windows.
    """
    start = np.random.default_rng(seed).uniform(params.pep_mm, params.aep_mm, size=6)
    n = len(ratios)
    cols = 2 if n > 1 else 1
    rows = (n + cols - 1) // cols
    fig = style.new_figure(7.0 * cols, 5.6 * rows)
    fig.subplots_adjust(left=0.06, right=0.99, top=0.95, bottom=0.05, wspace=0.14,
                        hspace=0.18)
    outer = fig.add_gridspec(rows, cols)
    steps_n = int(round((transient_s + window_s) / params.dt_s))
    out: Dict[str, List[Any]] = {'ratio': [], 'gait': [], 'ipsi_overlaps': []}
    for i, ratio in enumerate(ratios):
        p = params.replace(retraction_ratio=float(ratio))
        traj = simulate(p, steps=steps_n, initial_positions=start)
        part, t0 = steps.cut(traj, transient_s)
        label = metrics.gait_label(part)
        ov = metrics.overlap_counts(part, pairs=metrics.IPSI_PAIRS)
        steps.draw_step_pattern(fig, part, title=f'vr/vp = {ratio:g}: {label}',
                                grid=outer[i // cols, i % cols], time_offset_s=t0,
                                show_xlabel=i // cols == rows - 1)
        out['ratio'].append(float(ratio))
        out['gait'].append(label)
        out['ipsi_overlaps'].append(int(sum(ov.values())))
    style.save_figure(fig, path)
    return out


def fig4_params(params: Params, strength: float, inhibition: bool) -> Params:
    """Return the Fig. 4 parameters: only the contralateral coupling of the front pair."""
    contra = (float(strength),) + tuple(params.m3_contra_strength[1:])
    return params.replace(m1_shift_mm=0.0, m2_shift_mm=0.0, m3_ipsi_gain=0.0,
                          targeting=False, m3_contra_strength=contra,
                          m1_contra_shift_mm=float(params.m1_shift_mm) if inhibition else 0.0)


def excitation_triangle_mm(params: Params, strength: float,
                           samples: int = 101) -> npt.NDArray[np.float64]:
    """Return the outline (K, 2) of the region where a sender in stance excites the receiver.

    Points are (sender position, receiver position) in mm: the receiver swings when its
    position is below ``pep + shift`` with mechanism 4's
    ``shift = k min(A (uPO - u) / uPO, u A)`` for ``0 <= u <= uPO`` (MODEL.md).
    """
    amp = params.aep_mm - params.pep_mm
    q = float(params.retraction_ratio)
    u_po = min(max(max(q, params.contra_po_floor), 0.001), 1.0)
    u = np.linspace(0.0, u_po, samples)
    shift = strength * np.minimum(amp * (u_po - u) / u_po, u * amp)
    sender = params.pep_mm + u * amp
    top = np.stack([sender, params.pep_mm + shift], axis=1)
    base = np.array([[sender[-1], params.pep_mm], [sender[0], params.pep_mm]])
    return np.concatenate([top, base])


def _fig4_runs(params: Params, strength: float, inhibition: bool,
               ) -> List[Tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]]:
    p = fig4_params(params, strength, inhibition)
    others = (params.aep_mm + params.pep_mm) / 2.0
    starts = np.full((FIG4_STARTS, 6), others)
    starts[:, 0] = params.aep_mm                                   # L1 at its AEP
    starts[:, 3] = np.linspace(params.aep_mm, params.pep_mm, FIG4_STARTS)   # R1
    amp = params.aep_mm - params.pep_mm
    vr = float(np.min(p.retraction_velocities_mm_s()))
    cycle_s = amp / vr + amp / p.protraction_velocity_mm_s
    traj = simulate(p, steps=int(3 * cycle_s / p.dt_s) + 10, initial_positions=starts)
    out = []
    for i in range(FIG4_STARTS):
        run = traj.run(i)
        td = metrics.touch_downs(run)[0]
        end = int(td[0]) + 1 if td.size else run.ticks
        xy = run.position[:end][:, [0, 3]]
        both = (run.phase[:end, 0] != 0) & (run.phase[:end, 3] != 0)
        out.append((xy, both))
    return out


def fig4(params: Params, path: PathLike, *,
         strengths: Sequence[float] = FIG4_STRENGTHS) -> Dict[str, Any]:
    """Draw the phase plane of the front contralateral pair (paper Fig. 4).

    Returns ``{'strength': [...], 'inhibition': [...], 'overlapping_starts': [[i, ...]]}``
    with the 1-based start numbers whose cycle had an overlapping swing (>= 3 ticks).
    """
    cols = len(strengths)
    fig = style.new_figure(4.6 * cols, 9.0)
    fig.subplots_adjust(left=0.07, right=0.98, top=0.9, bottom=0.1, wspace=0.22,
                        hspace=0.3)
    out: Dict[str, List[Any]] = {'strength': [], 'inhibition': [], 'overlapping_starts': []}
    cmap_colours = [style.LEG_COLOURS['L1'], style.LEG_COLOURS['R1']]
    labelled = False
    lo = params.pep_limit_mm - 1.0
    hi = params.aep_mm + 3.0
    for row, inhibition in enumerate((False, True)):
        for col, k in enumerate(strengths):
            ax = fig.add_subplot(2, cols, row * cols + col + 1)
            tri = excitation_triangle_mm(params, float(k))
            ax.fill(tri[:, 0], tri[:, 1], color=style.SHADE_COLOUR, alpha=0.8, lw=0,
                    label='excitation region' if col == 0 and row == 0 else None)
            ax.fill(tri[:, 1], tri[:, 0], color=style.SHADE_COLOUR, alpha=0.8, lw=0)
            if k < 1.0:
                full = excitation_triangle_mm(params, 1.0)
                ax.plot(full[:, 0], full[:, 1], color='0.4', lw=0.7, ls='--',
                        label='full-strength form' if col == 1 and row == 0 else None)
                ax.plot(full[:, 1], full[:, 0], color='0.4', lw=0.7, ls='--')
            overlapping = []
            for i, (xy, both) in enumerate(_fig4_runs(params, float(k), inhibition)):
                ax.plot(xy[:, 0], xy[:, 1], color='0.15', lw=0.9)
                if np.any(both):
                    ax.plot(xy[both, 0], xy[both, 1], '.', color=style.OVERLAP_COLOUR, ms=3,
                            label=None if labelled else 'both legs swing')
                    labelled = True
                episode = metrics.run_lengths(both)[1]
                if np.any(episode >= 3):
                    overlapping.append(i + 1)
                ax.annotate(str(i + 1), xy=(xy[0, 0], xy[0, 1]), xytext=(4, 0),
                            textcoords='offset points', fontsize=7, va='center')
                ax.plot(xy[0, 0], xy[0, 1], 'o', color='0.15', ms=3)
            ax.set_xlim(lo, hi)
            ax.set_ylim(lo, hi)
            ax.set_aspect('equal')
            ax.grid(True, lw=0.3, alpha=0.5)
            ax.set_xlabel('L1 position (mm)', color=cmap_colours[0])
            ax.set_ylabel('R1 position (mm)', color=cmap_colours[1])
            inh = 'with' if inhibition else 'no'
            ax.set_title(f'strength {k:g}, {inh} contra inhibition\n'
                         f'overlapping starts: {len(overlapping)}/{FIG4_STARTS}', fontsize=9)
            out['strength'].append(float(k))
            out['inhibition'].append(bool(inhibition))
            out['overlapping_starts'].append(overlapping)
    fig.suptitle(f'Front contralateral pair alone, vr/vp = {params.retraction_ratio:g}: '
                 'L1 starts at its AEP, R1 at 9 positions AEP..PEP, one cycle of L1',
                 fontsize=11)
    handles, labels = [], []
    for ax in fig.axes:
        h, lab = ax.get_legend_handles_labels()
        handles += h
        labels += lab
    fig.legend(handles, labels, loc='lower center', fontsize=8, ncol=3,
               bbox_to_anchor=(0.5, 0.0))
    style.save_figure(fig, path)
    return out


def fig5_start(params: Params) -> npt.NDArray[np.float64]:
    """Return the symmetric start (6,): left legs at FIG5_LEFT_MM, right 0.2 mm behind."""
    left = np.array(FIG5_LEFT_MM, dtype=np.float64)
    return np.concatenate([left, left - FIG5_OFFSET_MM])


def fig5(params: Params, path: PathLike, *, duration_s: float = 6.0) -> Dict[str, Any]:
    """Draw recoveries from bilaterally symmetric starts (paper Fig. 5).

    Returns per panel the in-phase step count per segment and the time of the last one.
    """
    fig = style.new_figure(10.0, 15.0)
    fig.subplots_adjust(left=0.09, right=0.98, top=0.95, bottom=0.04, hspace=0.22)
    outer = fig.add_gridspec(len(FIG5_SETS), 1)
    start = fig5_start(params)
    out: Dict[str, List[Any]] = {'panel': [], 'strengths': [], 'inhibition': [],
                                 'in_phase_steps': [], 'last_in_phase_s': []}
    for i, (letter, strengths, inhibition) in enumerate(FIG5_SETS):
        p = params.replace(m3_contra_strength=strengths,
                           m1_contra_shift_mm=float(params.m1_shift_mm) if inhibition else 0.0)
        traj = simulate(p, steps=int(round(duration_s / p.dt_s)), initial_positions=start)
        episodes = {f'{a}-{b}': metrics.overlap_episodes(traj, a, b)
                    for a, b in metrics.CONTRA_PAIRS}
        counts = [len(v) for v in episodes.values()]
        last = [max((s * traj.dt for s, _ in v), default=None) for v in episodes.values()]
        inh = ' + contra inhibition' if inhibition else ''
        title = (f'({letter}) strengths front/middle/rear {strengths[0]:g}/{strengths[1]:g}/'
                 f'{strengths[2]:g}{inh}: in-phase steps {counts[0]}/{counts[1]}/{counts[2]}')
        steps.draw_step_pattern(fig, traj, title=title, mark_pairs=metrics.CONTRA_PAIRS,
                                grid=outer[i, 0], show_xlabel=i == len(FIG5_SETS) - 1)
        out['panel'].append(letter)
        out['strengths'].append(list(strengths))
        out['inhibition'].append(bool(inhibition))
        out['in_phase_steps'].append(counts)
        out['last_in_phase_s'].append(last)
    style.save_figure(fig, path)
    return out


def phases(params: Params, path: PathLike, *, starts: int = 200, duration_s: float = 12.0,
           transient_s: float = 5.0, seed: int = 0, bins: int = 20) -> Dict[str, Any]:
    """Draw phase histograms over ``starts`` random starts (batch simulator).

    Left panel: rostral leg relative to the caudal one for the four ipsilateral pairs;
    right panel: right leg relative to the left for the three segments. Returns the
    circular mean and spread of each pair, pooled over the runs.
    """
    traj = simulate(params, steps=int(round(duration_s / params.dt_s)), batch=int(starts),
                    seed=seed)
    pooled: Dict[str, List[npt.NDArray[np.float64]]] = {
        metrics.pair_key(a, b): [] for a, b in metrics.ADJACENT_PAIRS}
    for run_phases in metrics.map_runs(lambda r: metrics.pair_phases(r, transient_s), traj):
        for key, value in run_phases.items():
            pooled[key].append(value)
    data = {k: np.concatenate(v) if v else np.zeros(0) for k, v in pooled.items()}
    fig = style.new_figure(11.0, 4.6)
    fig.subplots_adjust(left=0.07, right=0.98, top=0.85, bottom=0.13, wspace=0.18)
    edges = np.linspace(0.0, 1.0, bins + 1)
    out: Dict[str, Any] = {'starts': int(starts), 'pairs': {}}
    for col, (pairs, name) in enumerate(((metrics.IPSI_PAIRS, 'ipsilateral: rostral leg '
                                          'relative to caudal leg'),
                                         (metrics.CONTRA_PAIRS, 'contralateral: right leg '
                                          'relative to left leg'))):
        ax = fig.add_subplot(1, 2, col + 1)
        values = []
        colours = []
        labels = []
        for a, b in pairs:
            key = metrics.pair_key(a, b)
            stats = metrics.circular_stats(data[key])
            values.append(data[key])
            colours.append(style.LEG_COLOURS[b])
            labels.append(f'{key} (mean {stats.mean:.2f}, spread {stats.spread:.2f})')
            out['pairs'][key] = {'mean': stats.mean, 'spread': stats.spread, 'n': stats.n}
        ax.hist(values, bins=edges, stacked=True, color=colours, label=labels)
        ax.set_xlim(0.0, 1.0)
        ax.set_xlabel("phase (fraction of the reference leg's period)")
        ax.set_ylabel('steps')
        ax.set_title(name, fontsize=10)
        ax.legend(fontsize=7, loc='upper right')
        ax.grid(True, lw=0.3, alpha=0.5)
    fig.suptitle(f'Phases over {starts} random starts, vr/vp = {params.retraction_ratio:g}, '
                 f'steps after {transient_s:g} s of {duration_s:g} s', fontsize=11)
    style.save_figure(fig, path)
    return out


LAG_RATIOS: Tuple[float, ...] = (0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0)
"""Speed ratios of the lag-against-period figure."""


def lag(params: Params, path: PathLike, *, ratios: Sequence[float] = LAG_RATIOS,
        starts: int = 10, duration_s: float = 15.0, transient_s: float = 5.0,
        seed: int = 0) -> Dict[str, Any]:
    """Draw the ipsilateral lag against the caudal leg's period over several speeds.

    Section 5.1 of the paper: in the animal the speed dependence of the lag lies between
    constant lag (slope 0) and constant phase (lag proportional to period); the model's lag
    "does not increase sufficiently for slow speeds". Each point is one step of one
    ipsilateral pair after the transient; the line is the least-squares fit over all.
    Returns the fitted slope and intercept and the mean period and lag per ratio.
    """
    fig = style.new_figure(7.5, 5.2)
    fig.subplots_adjust(left=0.11, right=0.97, top=0.9, bottom=0.12)
    ax = fig.add_subplot(1, 1, 1)
    import matplotlib
    cmap = matplotlib.colormaps['viridis']
    lags: List[npt.NDArray[np.float64]] = []
    pers: List[npt.NDArray[np.float64]] = []
    out: Dict[str, Any] = {'ratio': [], 'period_mean_s': [], 'lag_mean_s': []}
    for i, ratio in enumerate(ratios):
        p = params.replace(retraction_ratio=float(ratio))
        traj = simulate(p, steps=int(round(duration_s / p.dt_s)), batch=int(starts),
                        seed=seed)
        fits = metrics.map_runs(lambda r: metrics.ipsilateral_lag(r, transient_s)[0], traj)
        lag_s = np.concatenate([f.lag_s for f in fits])
        per_s = np.concatenate([f.period_s for f in fits])
        lags.append(lag_s)
        pers.append(per_s)
        colour = cmap(i / max(len(ratios) - 1, 1))
        ax.plot(per_s, lag_s, '.', ms=3, alpha=0.4, color=colour, label=f'vr/vp = {ratio:g}')
        out['ratio'].append(float(ratio))
        out['period_mean_s'].append(float(np.mean(per_s)) if per_s.size else math.nan)
        out['lag_mean_s'].append(float(np.mean(lag_s)) if lag_s.size else math.nan)
    fit = metrics.fit_lag(np.concatenate(lags), np.concatenate(pers))
    xs = np.linspace(0.0, max(float(np.max(np.concatenate(pers))), 0.1) * 1.05, 50)
    ax.plot(xs, fit.intercept_s + fit.slope * xs, color='k', lw=1.2,
            label=f'fit: lag = {fit.intercept_s:.3f} s + {fit.slope:.3f} period')
    ax.set_xlim(0.0, float(xs[-1]))
    ax.set_ylim(0.0, None)
    ax.set_xlabel('period of the caudal leg (s)')
    ax.set_ylabel('lag: caudal swing onset to rostral swing onset (s)')
    ax.set_title('Ipsilateral lag against step period (slope 0 = constant lag, slope = '
                 'phase for constant phase)', fontsize=9)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(fontsize=7, loc='upper left', markerscale=3)
    style.save_figure(fig, path)
    out['slope'] = fit.slope
    out['intercept_s'] = fit.intercept_s
    return out


FIGURES: Dict[str, Callable[..., Dict[str, Any]]] = {
    'fig3': fig3, 'fig4': fig4, 'fig5': fig5, 'phases': phases, 'lag': lag}
"""Figure name -> function(params, path) -> dict of the drawn numbers."""
