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

"""What each mechanism buys a body: the ablation experiment on the simulated hexapod.

For each speed ``vr / vp`` and each :data:`CONDITIONS` entry, several random starts walk
the MuJoCo hexapod open loop: the gait (:func:`~leg_controller.model.simulate` with the
condition's parameters, or the fixed :func:`~leg_controller.experiments.tripod.tripod_trajectory`)
goes through :func:`~leg_controller.experiments.openloop.run_open_loop` (the bridge's joint path)
into a fresh :class:`~leg_controller.sim.physics.HexapodPhysics`. Each run gives the body
numbers of :func:`~leg_controller.analysis.body_metrics.body_metrics` plus the overlapping
ipsilateral and contralateral swings of the gait
(:func:`~leg_controller.model.metrics.overlap_counts`, episodes of at least ``min_ticks``
ticks). :func:`summarise` averages the runs of a condition and speed.

Starts: ``np.random.default_rng(seed)`` draws, for start ``i``, six leg positions uniform
in ``[pep_mm, aep_mm]`` (all legs in stance) and one tripod phase offset uniform in
[0, 1); start ``i`` is the same for every condition and speed (paired comparison).
Everything is deterministic for equal arguments.
"""

from dataclasses import dataclass
import json
import math
from pathlib import Path
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from leg_controller.analysis.body_metrics import body_metrics, BodySeries, commanded_speed_mm_s
from leg_controller.experiments.tripod import tripod_trajectory
from leg_controller.kinematics.description import RobotDescription
from leg_controller.model import metrics
from leg_controller.model.params import Params
from leg_controller.model.simulator import simulate
from leg_controller.model.stability import feet_margin_mm
from leg_controller.model.trajectory import Trajectory


@dataclass(frozen=True)
class Condition:
    """One arm of the experiment.

    Attributes:
        name: key in tables and on the command line.
        label: short text for the plot legend.
        changes: parameter values set on top of the base parameters (``Params.replace``).
        tripod: walk the fixed tripod table instead of the model.
        description: what is switched off, exactly.

    """

    name: str
    label: str
    changes: Mapping[str, Any]
    tripod: bool
    description: str


CONDITIONS: Tuple[Condition, ...] = (
    Condition('all', 'all mechanisms', {}, False, 'the model with every mechanism on'),
    Condition('no_m1', 'without 1', {'m1_shift_mm': 0.0, 'm1_contra_shift_mm': 0.0}, False,
              'mechanism 1 off: m1_shift_mm = 0 and m1_contra_shift_mm = 0'),
    Condition('no_m2', 'without 2', {'m2_shift_mm': 0.0}, False,
              'mechanism 2 off: m2_shift_mm = 0 (its contralateral form is m2_shift_mm times '
              'm2_contra_strength, so both)'),
    Condition('no_m3', 'without 3', {'m3_ipsi_gain': 0.0}, False,
              'mechanism 3 (ipsilateral) off: m3_ipsi_gain = 0; the contralateral mechanism '
              '4 (m3_contra_strength) stays on'),
    Condition('no_m4', 'without 4', {'m3_contra_strength': (0.0, 0.0, 0.0)}, False,
              'mechanism 4 (contralateral) off: m3_contra_strength = (0, 0, 0)'),
    Condition('no_targeting', 'without targeting', {'targeting': False}, False,
              'targeting off: targeting = false (touch-down at the intrinsic AEP)'),
    Condition('tripod', 'fixed tripod', {}, True,
              'baseline: the fixed tripod table (same stroke and speeds, no coordination)'),
)
"""The conditions in table order."""

CONDITION_NAMES: Tuple[str, ...] = tuple(cond.name for cond in CONDITIONS)
"""Their names."""

SPEED_RATIOS: Tuple[float, ...] = (0.3, 0.5, 1.0)
"""The speeds ``vr / vp`` of the full experiment."""

RUN_KEYS: Tuple[str, ...] = (
    'speed_mm_s', 'commanded_speed_mm_s', 'speed_ratio', 'lateral_drift_mm', 'yaw_drift_deg',
    'height_mean_mm', 'height_std_mm', 'roll_rms_deg', 'pitch_rms_deg', 'slip_mean_mm_s',
    'slip_p95_mm_s', 'fell', 'min_margin_mm', 'unstable_fraction',
    'planned_unstable_fraction', 'ipsi_overlaps', 'contra_overlaps')
"""Per-run numbers that :func:`summarise` aggregates."""

SUMMARY_COLUMNS: Tuple[Tuple[str, str, str], ...] = (
    ('condition', 'condition', 's'),
    ('vr_vp', 'vr/vp', '.1f'),
    ('starts', 'starts', 'd'),
    ('commanded_speed_mm_s', 'cmd mm/s', '.0f'),
    ('speed_mm_s', 'speed mm/s', '.1f'),
    ('speed_ratio', 'ratio', '.3f'),
    ('abs_yaw_drift_deg', '|yaw| deg', '.2f'),
    ('abs_lateral_drift_mm', '|lat| mm', '.1f'),
    ('slip_mean_mm_s', 'slip mm/s', '.1f'),
    ('slip_p95_mm_s', 'slip95', '.0f'),
    ('falls', 'falls', 'd'),
    ('min_margin_mm', 'min marg mm', '.1f'),
    ('unstable_fraction', 'unstable', '.3f'),
    ('planned_unstable_fraction', 'planned', '.3f'),
    ('ipsi_overlaps', 'ipsi ovl', '.2f'),
    ('contra_overlaps', 'contra ovl', '.2f'),
    ('height_std_mm', 'h std mm', '.2f'),
    ('roll_rms_deg', 'roll deg', '.2f'),
    ('pitch_rms_deg', 'pitch deg', '.2f'),
)
"""Columns of the summary table: key, header of the text table, format."""


def condition(name: str) -> Condition:
    """Return the condition called ``name``.

    Raises:
        ValueError: no such condition (the allowed names are listed).

    """
    for c in CONDITIONS:
        if c.name == name:
            return c
    raise ValueError(f'unknown condition {name!r}; allowed: '
                     f'{", ".join(c.name for c in CONDITIONS)}')


def condition_params(base: Params, cond: Condition, speed_ratio: float) -> Params:
    """Return ``base`` with the condition's changes and ``retraction_ratio = speed_ratio``."""
    return base.replace(retraction_ratio=float(speed_ratio), **dict(cond.changes))


def random_starts(params: Params, starts: int, seed: int
                  ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Return (leg positions (starts, 6) mm, tripod phase offsets (starts,)) of the seed."""
    if isinstance(starts, bool) or not isinstance(starts, (int, np.integer)) or starts < 1:
        raise ValueError(f'starts = {starts!r} is invalid; allowed: an integer >= 1')
    rng = np.random.default_rng(seed)
    positions = rng.uniform(params.pep_mm, params.aep_mm, size=(int(starts), 6))
    offsets = rng.uniform(0.0, 1.0, size=int(starts))
    return positions, offsets


def gait(cond: Condition, params: Params, steps: int, start_position_mm: npt.ArrayLike,
         tripod_offset: float) -> Trajectory:
    """Return the leg trajectory of one run: the model from the start, or the tripod table."""
    if cond.tripod:
        return tripod_trajectory(params, steps=steps, phase_offset=float(tripod_offset))
    return simulate(params, steps=steps, initial_positions=start_position_mm)


def walk(description: RobotDescription, trajectory: Trajectory, params: Params,
         settle_s: float) -> Any:
    """Drive a fresh physics model with ``trajectory``; return its SimRecord."""
    # MuJoCo is imported only when a body walks, so the tables and plots work without it.
    from leg_controller.experiments.openloop import run_open_loop
    from leg_controller.sim.physics import HexapodPhysics
    return run_open_loop(HexapodPhysics(description), trajectory, params, settle_s=settle_s)


def run_numbers(trajectory: Trajectory, record: Any, description: RobotDescription,
                params: Params, *, after_s: float, min_ticks: int = 3) -> Dict[str, Any]:
    """Return the body metrics (:meth:`BodyMetrics.to_dict`) and the overlaps of one run.

    ``after_s`` counts from the start of the walk (the record's first sample, one control
    period before the trajectory's tick 0 takes effect; the overlaps count from tick time
    ``after_s``).
    """
    out: Dict[str, Any] = body_metrics(BodySeries.from_record(record),
                                       commanded_speed_mm_s(description, params),
                                       after_s=after_s).to_dict()
    ipsi = metrics.overlap_counts(trajectory, min_ticks, after_s, metrics.IPSI_PAIRS)
    contra = metrics.overlap_counts(trajectory, min_ticks, after_s, metrics.CONTRA_PAIRS)
    out['ipsi_overlaps'] = int(sum(ipsi.values()))
    out['contra_overlaps'] = int(sum(contra.values()))
    out['planned_unstable_fraction'] = planned_unstable_fraction(trajectory, description,
                                                                 after_s)
    out['clamped_targets'] = int(record.clamped_targets)
    out['velocity_limited_joints'] = int(record.velocity_limited_joints)
    return out


def planned_unstable_fraction(trajectory: Trajectory, description: RobotDescription,
                              after_s: float) -> float:
    """Return the fraction of ticks at ``>= after_s`` statically unstable as planned.

    The feet are where the gait puts them (body frame, m: ``x = neutral_x + stride_scale
    * position_mm / 1000``, ``y = neutral_y``, the foot trajectory's horizontal target),
    the supporting feet are the legs in stance by the gait's phase and the centre of mass
    is the body origin: the margin of a robot that tracks its targets perfectly, to set
    against the measured one.
    """
    neutral = np.array([description.leg(leg).neutral_foot_m for leg in trajectory.legs])
    feet = np.broadcast_to(neutral, trajectory.position.shape + (2,)).copy()
    feet[..., 0] += description.stride_scale * 1e-3 * trajectory.position
    k0 = int(math.ceil(after_s / trajectory.dt - 1e-9))
    margin = feet_margin_mm(feet[k0:] * 1e3, trajectory.phase[k0:] == 0, (0.0, 0.0))
    return float(np.count_nonzero(~(margin > 0.0))) / float(max(1, margin.size))


@dataclass(frozen=True)
class AblationResult:
    """All runs of an experiment and their summary.

    Attributes:
        runs: one dict per run: condition, vr_vp, start, then :func:`run_numbers`.
        summary: one dict per condition and speed (:func:`summarise`).
        settings: what was run (speeds, conditions, starts, seed, durations, robot).
        wall_s: wall time the runs took (s).

    """

    runs: List[Dict[str, Any]]
    summary: List[Dict[str, Any]]
    settings: Dict[str, Any]
    wall_s: float

    def to_json(self) -> Dict[str, Any]:
        """Return a JSON-ready dict (non-finite numbers as null)."""
        out: Dict[str, Any] = metrics.jsonable({
            'settings': self.settings, 'summary': self.summary, 'runs': self.runs,
            'wall_s': self.wall_s})
        return out


def run_ablation(description: RobotDescription, base: Params, *,
                 speeds: Sequence[float] = SPEED_RATIOS,
                 conditions: Sequence[str] = CONDITION_NAMES,
                 starts: int = 5, seed: int = 0, duration_s: float = 10.0,
                 after_s: float = 2.0, settle_s: float = 0.5, min_ticks: int = 3,
                 progress: Optional[Callable[[int, int, str], None]] = None) -> AblationResult:
    """Run every condition at every speed from ``starts`` random starts.

    Args:
        description: the robot.
        base: the model parameters the conditions change (``retraction_ratio`` is set per
            speed).
        speeds: the ``vr / vp`` values.
        conditions: names from :data:`CONDITIONS`.
        starts: random starts per condition and speed.
        seed: seed of the starts (see the module docstring).
        duration_s: walking time of each run (s; ``round(duration_s / dt_s)`` ticks).
        after_s: start of the measured part of each walk (s, > 0 skips the first steps).
        settle_s: standing time before the walk (s).
        min_ticks: shortest counted overlapping-swing episode (ticks).
        progress: called as ``progress(done, total, what)`` before each run and at the end.

    Raises:
        ValueError: a bad argument (named, with what is allowed), all checked before any run.

    """
    conds = [condition(n) for n in conditions]
    if not conds:
        raise ValueError('conditions is empty; allowed: names from '
                         f'{", ".join(c.name for c in CONDITIONS)}')
    ratios = [float(v) for v in speeds]
    if not ratios:
        raise ValueError('speeds is empty; give at least one vr/vp value')
    if not (math.isfinite(duration_s) and duration_s > 0.0):
        raise ValueError(f'duration_s = {duration_s!r} is invalid; allowed: a number > 0 (s)')
    if not (math.isfinite(after_s) and 0.0 <= after_s < duration_s):
        raise ValueError(f'after_s = {after_s!r} is invalid; allowed: a number in [0, '
                         f'duration_s = {duration_s!r}) (s)')
    if not (math.isfinite(settle_s) and settle_s >= 0.0):
        raise ValueError(f'settle_s = {settle_s!r} is invalid; allowed: a number >= 0 (s)')
    grid = [(c, r, condition_params(base, c, r)) for r in ratios for c in conds]  # validates
    steps = int(round(duration_s / base.dt_s))
    positions, offsets = random_starts(base, starts, seed)
    runs: List[Dict[str, Any]] = []
    total = len(grid) * int(starts)
    t0 = time.perf_counter()
    for c, r, params in grid:
        for i in range(int(starts)):
            if progress is not None:
                progress(len(runs), total, f'{c.name} vr/vp {r:g} start {i}')
            traj = gait(c, params, steps, positions[i], float(offsets[i]))
            record = walk(description, traj, params, settle_s)
            row: Dict[str, Any] = {'condition': c.name, 'vr_vp': r, 'start': i}
            row.update(run_numbers(traj, record, description, params, after_s=after_s,
                                   min_ticks=min_ticks))
            runs.append(row)
    wall = time.perf_counter() - t0
    if progress is not None:
        progress(total, total, 'done')
    settings = {'speeds': ratios, 'conditions': [c.name for c in conds],
                'condition_descriptions': {c.name: c.description for c in conds},
                'starts': int(starts), 'seed': int(seed), 'duration_s': float(duration_s),
                'after_s': float(after_s), 'settle_s': float(settle_s),
                'min_ticks': int(min_ticks), 'stride_scale': description.stride_scale}
    return AblationResult(runs, summarise(runs), settings, wall)


def _mean(values: Sequence[float]) -> float:
    finite = [float(v) for v in values if math.isfinite(float(v))]
    return float(np.mean(finite)) if finite else math.nan


def summarise(runs: Sequence[Mapping[str, Any]]) -> List[Dict[str, Any]]:
    """Return one row per (condition, vr_vp) in first-seen order, over its runs.

    Means over the starts, except: ``falls`` counts the runs that fell; ``min_margin_mm``
    is the smallest over the runs; ``abs_yaw_drift_deg`` and ``abs_lateral_drift_mm`` are
    means of absolute values; ``speed_ratio_std`` is the standard deviation over starts.
    NaN values of a run (e.g. no supporting interval) are left out of a mean.
    """
    groups: Dict[Tuple[str, float], List[Mapping[str, Any]]] = {}
    for run in runs:
        groups.setdefault((str(run['condition']), float(run['vr_vp'])), []).append(run)
    rows = []
    for (name, ratio), group in groups.items():
        row: Dict[str, Any] = {'condition': name, 'vr_vp': ratio, 'starts': len(group)}
        for key in RUN_KEYS:
            values = [float(g[key]) for g in group]
            if key == 'fell':
                row['falls'] = int(sum(bool(g['fell']) for g in group))
            elif key == 'min_margin_mm':
                row[key] = float(np.min(values))
            else:
                row[key] = _mean(values)
        row['abs_yaw_drift_deg'] = _mean([abs(float(g['yaw_drift_deg'])) for g in group])
        row['abs_lateral_drift_mm'] = _mean([abs(float(g['lateral_drift_mm'])) for g in group])
        row['speed_ratio_std'] = float(np.std([float(g['speed_ratio']) for g in group]))
        rows.append(row)
    return rows


def _cells(row: Mapping[str, Any], columns: Sequence[Tuple[str, str, str]]) -> List[str]:
    """Return the row's values of ``columns`` formatted (a non-finite float as text)."""
    out = []
    for key, _, fmt in columns:
        value = row[key]
        finite = fmt == 's' or not isinstance(value, float) or math.isfinite(value)
        out.append(format(value, fmt) if finite else str(value))
    return out


def format_table(summary: Sequence[Mapping[str, Any]]) -> str:
    """Return the summary as an aligned text table (columns :data:`SUMMARY_COLUMNS`)."""
    cells = [[head for _, head, _ in SUMMARY_COLUMNS]]
    cells += [_cells(row, SUMMARY_COLUMNS) for row in summary]
    widths = [max(len(r[j]) for r in cells) for j in range(len(SUMMARY_COLUMNS))]
    text = [' '.join(c.rjust(w) if j else c.ljust(w) for j, (c, w) in
                     enumerate(zip(r, widths))) for r in cells]
    return '\n'.join(text)


MARKDOWN_COLUMNS: Tuple[Tuple[str, str, str], ...] = (
    ('vr_vp', 'vr/vp', '.1f'),
    ('condition', 'condition', 's'),
    ('speed_ratio', 'speed / cmd', '.3f'),
    ('abs_yaw_drift_deg', '\\|yaw\\| deg', '.1f'),
    ('abs_lateral_drift_mm', '\\|drift\\| mm', '.0f'),
    ('slip_mean_mm_s', 'slip mm/s', '.1f'),
    ('falls', 'falls', 'd'),
    ('min_margin_mm', 'min margin mm', '.0f'),
    ('unstable_fraction', 'unstable', '.3f'),
    ('planned_unstable_fraction', 'planned unstable', '.3f'),
    ('ipsi_overlaps', 'ipsi overlaps', '.1f'),
    ('height_std_mm', 'height std mm', '.2f'),
)
"""Columns of the Markdown table: key, header, format."""


def format_markdown(summary: Sequence[Mapping[str, Any]]) -> str:
    """Return the main columns of the summary as a Markdown table (``-inf`` as text)."""
    lines = ['| ' + ' | '.join(head for _, head, _ in MARKDOWN_COLUMNS) + ' |',
             '|' + '|'.join('---' if fmt == 's' else '---:' for _, _, fmt in MARKDOWN_COLUMNS)
             + '|']
    lines += ['| ' + ' | '.join(_cells(row, MARKDOWN_COLUMNS)) + ' |' for row in summary]
    return '\n'.join(lines)


def write_markdown(summary: Sequence[Mapping[str, Any]], path: Union[str, Path]) -> Path:
    """Write :func:`format_markdown` of the summary to ``path``."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, 'w', encoding='utf-8') as handle:
        handle.write(format_markdown(summary) + '\n')
    return out


def summary_columns() -> List[str]:
    """Return the CSV columns: those of the text table, then ``speed_ratio_std``."""
    return [key for key, _, _ in SUMMARY_COLUMNS] + ['speed_ratio_std']


def write_csv(summary: Sequence[Mapping[str, Any]], path: Union[str, Path]) -> Path:
    """Write the summary rows as CSV (:func:`summary_columns`; NaN as empty) to ``path``."""
    import csv
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    columns = summary_columns()
    with open(out, 'w', newline='', encoding='utf-8') as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        for row in summary:
            writer.writerow(['' if isinstance(row[k], float) and math.isnan(row[k])
                             else (repr(row[k]) if isinstance(row[k], float) else row[k])
                             for k in columns])
    return out


def write_json(result: AblationResult, path: Union[str, Path]) -> Path:
    """Write :meth:`AblationResult.to_json` to ``path``."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, 'w', encoding='utf-8') as handle:
        json.dump(result.to_json(), handle, indent=1)
        handle.write('\n')
    return out


PLOT_PANELS: Tuple[Tuple[str, str], ...] = (
    ('speed_ratio', 'forward speed / commanded'),
    ('slip_mean_mm_s', 'foot slip in stance (mm/s, mean)'),
    ('unstable_fraction', 'time statically unstable (fraction)'),
    ('min_margin_mm', 'minimum stability margin (mm)'),
    ('ipsi_overlaps', 'overlapping ipsilateral swings (per run)'),
    ('abs_yaw_drift_deg', '|yaw drift| (deg per run)'),
)
"""Panels of the plot: summary key and title."""

CONDITION_COLOURS: Dict[str, str] = {
    'all': '#222222', 'no_m1': '#1f77b4', 'no_m2': '#2ca02c', 'no_m3': '#9467bd',
    'no_m4': '#17becf', 'no_targeting': '#ff7f0e', 'tripod': '#d62728',
}
"""Bar colour per condition."""


def plot_ablation(result: AblationResult, path: Union[str, Path],
                  title: Optional[str] = None) -> Path:
    """Draw grouped bars (speeds on x, one bar per condition) per :data:`PLOT_PANELS`."""
    from leg_controller.analysis import style
    rows = result.summary
    names = list(dict.fromkeys(r['condition'] for r in rows))
    ratios = list(dict.fromkeys(float(r['vr_vp']) for r in rows))
    by_key = {(r['condition'], float(r['vr_vp'])): r for r in rows}
    fig = style.new_figure(13.0, 6.5)
    axes = fig.subplots(2, 3)
    width = 0.8 / max(1, len(names))
    x = np.arange(len(ratios), dtype=np.float64)
    for ax, (key, panel_title) in zip(axes.ravel(), PLOT_PANELS):
        table = np.array([[float(by_key[(name, r)][key]) if (name, r) in by_key else math.nan
                           for r in ratios] for name in names], dtype=np.float64)
        finite = table[np.isfinite(table)]
        # -inf (a sample without any supporting foot) is drawn hatched below the lowest bar.
        floor = 1.2 * min(0.0, float(finite.min()) if finite.size else 0.0) - 10.0
        for j, name in enumerate(names):
            values = np.where(np.isneginf(table[j]), floor, table[j])
            label = condition(name).label if any(c.name == name for c in CONDITIONS) else name
            bars = ax.bar(x + (j - (len(names) - 1) / 2.0) * width, values, width,
                          color=CONDITION_COLOURS.get(name, '#777777'), label=label)
            for bar, value in zip(bars, table[j]):
                if np.isneginf(value):
                    bar.set_hatch('//')
                    bar.set_alpha(0.5)
        if np.any(np.isneginf(table)):
            panel_title += '\n(hatched: -inf, no supporting foot)'
        ax.set_xticks(x)
        ax.set_xticklabels([f'{r:g}' for r in ratios])
        ax.set_xlabel('vr / vp')
        ax.set_title(panel_title, fontsize=10)
        ax.axhline(0.0, color='#000000', linewidth=0.6)
        ax.grid(axis='y', alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc='center right', fontsize=9, frameon=False)
    s = result.settings
    fig.suptitle(title or (f'Open-loop MuJoCo hexapod: {s["starts"]} random starts per bar, '
                           f'{s["duration_s"]:g} s walks (measured after {s["after_s"]:g} s), '
                           f'seed {s["seed"]}'), fontsize=11)
    fig.tight_layout(rect=(0.0, 0.0, 0.87, 0.96))
    return style.save_figure(fig, path)
