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

"""``hexapod stats FILE [--json]``: gait statistics of a footfall CSV, statistics YAML or bag."""

import argparse
import json
import math
from pathlib import Path
from typing import Any, List, Optional, Tuple, Union

from leg_controller.cli import common


def register(subparsers: Any) -> None:
    """Add the ``stats`` subcommand."""
    parser = subparsers.add_parser(
        'stats', help='gait statistics of a footfall table, a statistics YAML or a bag',
        description='Per-leg period, swing, stance and duty; ipsilateral and contralateral '
                    'lift-off phases (circular mean and SD); ipsilateral lag against period; '
                    'fraction of time with 0..6 legs in swing. FILE is a footfall .csv '
                    '(columns leg, lift_off_s, touch_down_s; optional trial, '
                    'next_lift_off_s, stair_height_mm), a statistics .yaml, or a bag.')
    parser.add_argument('file', metavar='FILE', help='footfall .csv, statistics .yaml or bag')
    parser.add_argument('--trials', default=None, metavar='SEL',
                        help='CSV only: "flat" (stair_height_mm == 0), "stairs", or trial '
                             'name globs separated by commas (default: all trials)')
    parser.add_argument('--after', type=float, default=0.0, metavar='S',
                        help='ignore events before S seconds (default 0)')
    parser.add_argument('--resolution', type=float, default=0.005, metavar='S',
                        help='CSV time resolution in s (default 0.005)')
    parser.add_argument('--namespace', metavar='NS', default=None,
                        help='bag only: the graph to read when the bag holds several '
                             'namespaces (default: the only one)')
    parser.add_argument('--model', default=None, metavar='PARAMS',
                        help='also run the model with this params YAML ("default" for the '
                             'built-in defaults; settings of hexapod fit) and print its '
                             'distance to FILE')
    parser.add_argument('--starts', type=int, default=3, help='--model: random starts')
    parser.add_argument('--seed', type=int, default=0, help='--model: seed of the starts')
    parser.add_argument('--duration', type=float, default=20.0, metavar='S',
                        help='--model: simulated time per start (default 20 s)')
    parser.add_argument('--settle', type=float, default=4.0, metavar='S',
                        help='--model: transient ignored per start (default 4 s)')
    parser.add_argument('--speed-spread', type=float, default=0.0, metavar='F',
                        help='--model: the starts walk at speeds spread by this fraction '
                             '(SD over mean, as hexapod fit --vary-speed; default 0)')
    parser.add_argument('--ignore', default='', metavar='NAME,...',
                        help='--model: statistics left out of the distance')
    parser.add_argument('--json', action='store_true',
                        help='print the statistics as JSON instead of a table')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``hexapod stats``."""
    return common.run_reporting_errors('stats', lambda: _stats(args))


def _fmt(x: Any) -> str:
    if isinstance(x, float) and not math.isfinite(x):
        return '-'
    return f'{x:.3f}' if isinstance(x, float) else str(x)


def format_target(values: Any) -> List[str]:
    """Return one line per statistic of a target ``{key: (mean, sd)}``."""
    lines = []
    for key, (mean, sd) in values.items():
        if isinstance(mean, list):
            lines.append(f'  {key:16s} ' + ' '.join(f'{m:.3f}' for m in mean))
        else:
            lines.append(f'  {key:16s} {mean:8.3f}  sd {sd:.3f}')
    return lines


def _stats(args: argparse.Namespace) -> int:
    stats, target, recs = load_statistics_source(
        args.file, trials=args.trials, after_s=float(args.after),
        resolution_s=float(args.resolution), namespace=args.namespace)
    model = _model_comparison(args, target) if args.model else None
    if args.json:
        doc = stats.to_dict() if stats is not None else {}
        if model is not None:
            doc['model'] = model
        doc['target'] = {k: {'mean': m, 'sd': s} for k, (m, s) in target.values.items()}
        doc['source'] = str(args.file)
        print(json.dumps(doc, indent=1, allow_nan=False))
        return 0
    print(f'{args.file}' + (f': {len(recs)} recording(s)' if recs else ' (statistics YAML)'))
    if stats is not None:
        print('  leg   steps  period_s  swing_s  stance_s  duty')
        for leg, e in stats.per_leg.items():
            print(f'  {leg:4s} {int(e["steps"]):6d}  {_fmt(e["period_s"]):>8s} '
                  f'{_fmt(e["swing_s"]):>8s} {_fmt(e["stance_s"]):>9s} {_fmt(e["duty"]):>5s}')
        print('  pair    phase   sd     n')
        for key, e in stats.per_pair.items():
            print(f'  {key:6s} {_fmt(e["mean"]):>6s} {_fmt(e["sd"]):>6s} {int(e["n"]):4d}')
        print(f'  legs in swing 0..6 over {stats.legs_in_swing_ticks} ticks: '
              + ' '.join(_fmt(v) for v in stats.legs_in_swing))
    print(' statistics (mean, sd):')
    for line in format_target(target.values):
        print(line)
    if model is not None:
        print(f' model {args.model}: distance {model["distance"]:.4g}')
        for key, term in model['terms'].items():
            value = model['statistics'][key]
            shown = (' '.join(f'{v:.3f}' for v in value) if isinstance(value, list)
                     else f'{value:.3f}')
            sd = model['sd'].get(key)
            extra = f' sd {sd:.3f}' if sd is not None else ''
            print(f'  {key:16s} {shown}{extra}  (z^2 {term:.3g})')
    return 0


def _model_comparison(args: argparse.Namespace, target: Any) -> Any:
    """Return the statistics, distance terms and distance of a model run against target."""
    from leg_controller.analysis.summary import InputError
    from leg_controller.cli.common import load_params
    from leg_controller.analysis import fit, objective
    from leg_controller.model.metrics import jsonable
    params_path = str(args.model)
    if args.starts < 1 or not args.duration > args.settle >= 0.0:
        raise InputError('--starts must be >= 1 and --duration > --settle >= 0')
    factors = (fit.speed_factors(int(args.starts), float(args.speed_spread))
               if args.speed_spread > 0.0 else None)
    settings = fit.FitSettings(float(args.duration), float(args.settle), int(args.starts),
                               int(args.seed), factors)
    st = fit.evaluate([load_params(params_path)], settings)[0]
    drop = {k.strip() for k in args.ignore.split(',') if k.strip()}
    keys = [k for k in target.keys() if k != 'speed_mm_s' and k not in drop]
    values = fit.statistic_values(st, keys)
    sub = objective.Target({k: target.values[k] for k in keys}, target.source)
    terms = objective.distance_terms(sub, values)
    sds = {k: (st.summary[k][1] if st is not None else float('nan'))
           for k in ('period_s', 'swing_s', 'stance_s', 'ipsi_phase', 'contra_phase')}
    return jsonable({'params': params_path, 'statistics': values, 'sd': sds,
                     'terms': {k: float(v) for k, v in terms.items()},
                     'distance': float(objective.distance(sub, values))})


def load_statistics_source(path: Union[str, Path], *, trials: Optional[str] = None,
                           after_s: float = 0.0, resolution_s: float = 0.005,
                           namespace: Optional[str] = None) -> Tuple[Any, Any, List[Any]]:
    """Return (statistics or None, target, footfalls) of a CSV, statistics YAML or bag."""
    from leg_controller.analysis import objective
    from leg_controller.analysis.footfalls import read_footfall_csv
    from leg_controller.model import gaitstats
    from leg_controller.model.events import FootfallError
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in ('.yaml', '.yml'):
        if not p.is_file():
            raise FootfallError(f'statistics file {str(p)!r} does not exist')
        return None, objective.read_target_yaml(p), []
    if suffix == '.csv':
        recs = read_footfall_csv(p, trials, resolution_s)
    else:
        from leg_controller.analysis.summary import load_bag
        traj, _ = load_bag(p, namespace=namespace)
        recs = gaitstats.footfalls_from_trajectory(traj, str(p))
    stats = gaitstats.gait_statistics(recs, after_s)
    return stats, objective.target_from_statistics(stats, str(p)), recs
