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

"""Footfall tables: reading and writing the CSV of lift-offs and touch-downs.

A table has one row per step cycle: ``leg`` (L1..R3), ``lift_off_s``, ``touch_down_s``
(required), ``trial`` and ``next_lift_off_s`` (optional), ``stair_height_mm`` (to select
``flat`` or ``stairs`` trials). :func:`read_footfall_csv` gives one
:class:`~leg_controller.model.events.Footfalls` per trial, which
:func:`leg_controller.model.gaitstats.gait_statistics` summarises with the event engine
of every other source; :func:`write_footfall_csv` writes footfalls back exactly.
"""

import csv
import fnmatch
import math
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from leg_controller.model import events
from leg_controller.model.events import FootfallError, Footfalls
from leg_controller.model.topology import LEGS

CSV_REQUIRED = ('leg', 'lift_off_s', 'touch_down_s')
"""Columns every footfall table must have."""

DEFAULT_RESOLUTION_S = 0.005
"""Time resolution of footfall tables (the insect data's 200 Hz; the model's dt)."""


def _parse_trials(spec: Optional[str], rows: List[Dict[str, str]]) -> List[Dict[str, str]]:
    """Keep the rows of the trials named by ``spec`` ('flat', 'stairs' or globs)."""
    if not spec:
        return rows
    keep = [False] * len(rows)
    for pattern in (p.strip() for p in spec.split(',')):
        if pattern in ('flat', 'stairs'):
            if rows and 'stair_height_mm' not in rows[0]:
                raise FootfallError(f'--trials {pattern} needs a stair_height_mm column')
            for i, r in enumerate(rows):
                try:
                    h = float(r['stair_height_mm'])
                except ValueError:
                    raise FootfallError(f'stair_height_mm {r["stair_height_mm"]!r} is not a '
                                        f'number') from None
                keep[i] = keep[i] or (h == 0.0) == (pattern == 'flat')
        else:
            for i, r in enumerate(rows):
                keep[i] = keep[i] or fnmatch.fnmatchcase(r.get('trial', ''), pattern)
    kept = [r for r, k in zip(rows, keep) if k]
    if not kept:
        raise FootfallError(f'no trial matches {spec!r} (give flat, stairs, or trial-name '
                            f'globs separated by commas)')
    return kept


def _tick(value: str, column: str, line: int, resolution_s: float) -> int:
    try:
        t = float(value)
    except ValueError:
        raise FootfallError(f'line {line}: {column} = {value!r} is not a number (s)') from None
    if not math.isfinite(t):
        raise FootfallError(f'line {line}: {column} = {value!r} is not finite')
    k = round(t / resolution_s)
    if abs(k * resolution_s - t) > 1e-6:
        raise FootfallError(f'line {line}: {column} = {value} s is not a multiple of the '
                            f'resolution {resolution_s} s (set --resolution)')
    return int(k)


def read_footfall_csv(path: Union[str, Path], trials: Optional[str] = None,
                      resolution_s: float = DEFAULT_RESOLUTION_S) -> List[Footfalls]:
    """Read a footfall table (one row per step cycle) into one :class:`Footfalls` per trial.

    Columns: ``leg`` (L1..R3), ``lift_off_s``, ``touch_down_s`` (required), ``trial`` and
    ``next_lift_off_s`` (optional), ``stair_height_mm`` (for ``trials='flat'``/``'stairs'``);
    other columns are ignored. ``trials``: ``'flat'``, ``'stairs'`` or comma-separated
    globs of trial names. Times are rounded to ``resolution_s`` and must be multiples of it.
    """
    p = Path(path)
    if not p.is_file():
        raise FootfallError(f'footfall file {str(p)!r} does not exist')
    with open(p, newline='', encoding='utf-8') as handle:
        reader = csv.DictReader(handle)
        columns = list(reader.fieldnames or [])
        missing = [c for c in CSV_REQUIRED if c not in columns]
        if missing:
            raise FootfallError(f'{p}: missing column(s) {", ".join(missing)}; a footfall '
                                f'table needs {", ".join(CSV_REQUIRED)} (optional: trial, '
                                f'next_lift_off_s, stair_height_mm), got {", ".join(columns)}')
        rows = [dict(r, _line=str(i + 2)) for i, r in enumerate(reader)]
    rows = _parse_trials(trials, rows)
    events: Dict[str, Dict[str, Tuple[set, List[int]]]] = {}
    for r in rows:
        line = int(r['_line'])
        leg = r['leg'].strip()
        if leg not in LEGS:
            raise FootfallError(f'line {line}: leg {leg!r} is not one of {" ".join(LEGS)}')
        lo = _tick(r['lift_off_s'], 'lift_off_s', line, resolution_s)
        td = _tick(r['touch_down_s'], 'touch_down_s', line, resolution_s)
        if td <= lo:
            raise FootfallError(f'line {line}: overlapping events, touch-down {r["touch_down_s"]}'
                                f' s is not after lift-off {r["lift_off_s"]} s')
        trial = events.setdefault(r.get('trial') or '', {})
        lifts, downs = trial.setdefault(leg, (set(), []))
        lifts.add(lo)
        downs.append(td)
        nxt = (r.get('next_lift_off_s') or '').strip()
        if nxt:
            nlo = _tick(nxt, 'next_lift_off_s', line, resolution_s)
            if nlo <= td:
                raise FootfallError(f'line {line}: overlapping events, next lift-off {nxt} s '
                                    f'is not after touch-down {r["touch_down_s"]} s')
            lifts.add(nlo)
    if not events:
        raise FootfallError(f'{p}: no footfalls (empty table)')
    out = []
    for name, legs in events.items():
        where = f' in trial {name}' if name else ''
        for leg in LEGS:
            if leg not in legs:
                raise FootfallError(f'leg {leg} never steps{where} (no row for it): every '
                                    f'trial needs footfalls of all six legs')
        lift = tuple(np.array(sorted(legs[leg][0]), dtype=np.int64) for leg in LEGS)
        down = tuple(np.array(sorted(legs[leg][1]), dtype=np.int64) for leg in LEGS)
        out.append(Footfalls(lift, down, float(resolution_s), name or str(p.name)))
    return out


def write_footfall_csv(path: Union[str, Path], recordings: Sequence[Footfalls]) -> None:
    """Write footfalls as a table that :func:`read_footfall_csv` reads back exactly.

    One row per completed swing (lift-off with its touch-down); ``next_lift_off_s`` when the
    leg lifts off again. Times in s with enough digits for the tick to round back.
    """
    with open(path, 'w', newline='', encoding='utf-8') as handle:
        writer = csv.writer(handle)
        writer.writerow(['trial', 'leg', 'lift_off_s', 'touch_down_s', 'next_lift_off_s'])
        for ff in recordings:
            for j, leg in enumerate(LEGS):
                lo, td = ff.lift_off[j], ff.touch_down[j]
                nxt = events.next_after(td, lo)
                for k, (a, b) in enumerate(zip(lo, nxt)):
                    if b < 0:
                        continue
                    c = lo[k + 1] if k + 1 < lo.size else None
                    writer.writerow([ff.label, leg, repr(float(a * ff.dt_s)),
                                     repr(float(b * ff.dt_s)),
                                     '' if c is None else repr(float(c * ff.dt_s))])
