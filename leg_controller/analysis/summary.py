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

"""Loading runs (bag or reference simulator) and a one-screen text summary of the metrics."""

import itertools
import math
import os
from pathlib import Path
from typing import AbstractSet, Any, Dict, List, Optional, Tuple, Union

import numpy as np

from leg_controller.model import metrics
from leg_controller.model.params import Params
from leg_controller.model.topology import LEGS
from leg_controller.model.trajectory import Trajectory


class InputError(ValueError):
    """A missing or unreadable input file, or a bad option value (reported, exit code 2)."""


def load_params(path: Optional[Union[str, Path]], *,
                ignore: AbstractSet[str] = frozenset()) -> Params:
    """Return ``Params()`` for None or ``'default'``, else ``Params.from_yaml(path)``.

    ``ignore``: keys of the file that are not the model's (the CLI passes the nodes' keys,
    :data:`leg_controller.tables.NODE_KEYS`).
    """
    if path is None or str(path) == 'default':
        return Params()
    p = Path(path)
    if not p.is_file():
        raise InputError(f'parameter file {str(p)!r} does not exist (give a YAML params '
                         f'file such as config/stick_insect.yaml, or "default")')
    return Params.from_yaml(p, ignore=ignore)


def load_bag(path: Union[str, Path], namespace: Optional[str] = None
             ) -> Tuple[Trajectory, Dict[str, str]]:
    """Return the trajectory recorded in a bag and its ``custom_data`` (maybe empty).

    ``namespace``: which graph to read when the bag holds leg topics of several namespaces
    (``None``: the only one there is).

    Raises:
        InputError: the path does not exist.
        leg_controller.bag.reader.BagError: the bag cannot be read (message says why).

    """
    if not os.path.exists(path):
        raise InputError(f'bag {str(path)!r} does not exist')
    from leg_controller.bag import reader
    bag = reader.read_bag(path)
    custom = dict(getattr(bag, 'custom_data', {}) or {})
    return reader.trajectory_from_bag(bag, namespace=namespace), custom


def simulate_run(params: Params, *, steps: int, seed: int) -> Trajectory:
    """Return one run of the reference simulator from a random start drawn with ``seed``."""
    from leg_controller.model.simulator import simulate
    if steps < 1:
        raise InputError(f'--steps must be a positive number of ticks, got {steps}')
    start = np.random.default_rng(seed).uniform(params.pep_mm, params.aep_mm, size=len(LEGS))
    return simulate(params, steps=int(steps), initial_positions=start)


def _f(value: float, fmt: str = '.3f') -> str:
    return format(value, fmt) if value is not None and math.isfinite(value) else '-'


def format_summary(gm: metrics.GaitMetrics, source: str = '') -> str:
    """Return the metrics as a compact text table (about 30 lines)."""
    lines: List[str] = []
    head = f'{source}: ' if source else ''
    lines.append(f'{head}{gm.duration_s:.2f} s at dt = {gm.dt_s * 1000:g} ms, '
                 f'steps after {gm.after_s:g} s; gait: {gm.gait_label}')
    lines.append('')
    lines.append('leg  steps  period (s)       swing (s)  stance (s)  duty')
    for leg in LEGS:
        lines.append(f'{leg:<4} {gm.steps[leg]:>5}  {_f(gm.period_mean_s[leg])} +- '
                     f'{_f(gm.period_std_s[leg])}    {_f(gm.swing_mean_s[leg])}      '
                     f'{_f(gm.stance_mean_s[leg])}       {_f(gm.duty_factor[leg], ".2f")}')
    lines.append('')
    lines.append('pair   phase mean  spread  n     overlapping swings')
    for a, b in metrics.ADJACENT_PAIRS:
        key = metrics.pair_key(a, b)
        ov = gm.overlaps[metrics.overlap_key(a, b)]
        lines.append(f'{key:<6} {_f(gm.phase_mean[key], ".2f"):>10}  '
                     f'{_f(gm.phase_spread[key], ".2f"):>6}  {gm.phase_n[key]:<5} {ov}')
    lines.append(f'overlaps (>= {gm.min_ticks} ticks): ipsilateral {gm.ipsi_overlaps}, '
                 f'contralateral {gm.contra_overlaps}')
    frac = ' '.join(f'{i}:{_f(v, ".2f")}' for i, v in enumerate(gm.legs_in_swing_fraction))
    lines.append(f'legs in swing (fraction of ticks) {frac}')
    runs = [f'{label} x{len(list(group))}'
            for label, group in itertools.groupby(w[2] for w in gm.gait_windows)]
    width = gm.gait_windows[0][1] - gm.gait_windows[0][0] if gm.gait_windows else 0.0
    lines.append(f'gait over time ({width:g} s windows): {", ".join(runs) or "-"}')
    lines.append(f'ipsilateral lag vs period: slope {_f(gm.lag_slope)}, intercept '
                 f'{_f(gm.lag_intercept_s)} s over {gm.lag_n} steps '
                 f'(0 = constant lag, phase = constant phase)')
    if gm.stability is not None:
        s = gm.stability
        lines.append(f'static stability: min margin {_f(s["min_margin_mm"], ".2f")} mm, mean '
                     f'{_f(s["mean_margin_mm"], ".2f")} mm, statically stable '
                     f'{100 * s["stable_fraction"]:.1f} % of ticks')
    return '\n'.join(lines)


def metrics_json(gm: metrics.GaitMetrics, source: str) -> Dict[str, Any]:
    """Return the JSON document of ``hexapod analyze --json``."""
    doc = gm.to_dict()
    doc['source'] = source
    return doc
