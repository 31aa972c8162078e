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

"""``hexapod fit --target FILE --out fitted.yaml``: fit the model to gait statistics."""

import argparse
import json
import math
from pathlib import Path
from typing import Any, Dict

from leg_controller.cli import common


def register(subparsers: Any) -> None:
    """Add the ``fit`` subcommand."""
    parser = subparsers.add_parser(
        'fit', help='fit model parameters to footfall data or a statistics YAML',
        description='Differential evolution over the free parameters (within their search '
                    'ranges); a candidate scores the weighted distance between its gait '
                    'statistics (pooled over random starts after a settling time) and the '
                    "target's. Writes a params YAML, a JSON report and a figure.")
    parser.add_argument('--target', required=True, metavar='FILE',
                        help='footfall .csv, statistics .yaml or bag')
    parser.add_argument('--trials', default=None, metavar='SEL',
                        help='CSV only: flat, stairs or trial-name globs (default: all)')
    parser.add_argument('--params', default=None, metavar='PARAMS',
                        help='starting parameters (params YAML; default: built-in defaults)')
    parser.add_argument('--free', default=None, metavar='NAME,...',
                        help='free parameters, e.g. m1_shift_mm,m3_contra_strength[0] '
                             '(default: speeds and every mechanism strength)')
    parser.add_argument('--fix', default=None, metavar='NAME=VALUE,...',
                        help='hold parameters at these values (e.g. m1_shift_mm=0 to test a '
                             'fit without mechanism 1); they leave the free set')
    parser.add_argument('--ignore', default=None, metavar='NAME,...',
                        help='target statistics left out of the score (e.g. '
                             'lag_slope,lag_intercept_s)')
    parser.add_argument('--speed-from-target', action='store_true',
                        help='set retraction_ratio = target speed_mm_s / protraction velocity')
    parser.add_argument('--speed', default=None, metavar='MM_S[:SD]',
                        help='walking speed of the target in mm/s (and its SD) when the file '
                             'has none')
    parser.add_argument('--vary-speed', action='store_true',
                        help='with --speed-from-target: the starts of a candidate walk at '
                             'speeds spread by the target speed SD (so the period varies '
                             'and the lag-against-period line means something)')
    group = parser.add_mutually_exclusive_group()
    group.add_argument('--budget', type=float, default=None, metavar='SECONDS',
                       help='stop after the generation that exceeds this wall time')
    group.add_argument('--generations', type=int, default=30, metavar='N',
                       help='most generations (default 30)')
    parser.add_argument('--popsize', type=int, default=8, metavar='K',
                        help='population = K x free parameters (default 8)')
    parser.add_argument('--starts', type=int, default=3, help='random starts per candidate')
    parser.add_argument('--duration', type=float, default=20.0, metavar='S',
                        help='simulated time per start (default 20 s)')
    parser.add_argument('--settle', type=float, default=4.0, metavar='S',
                        help='transient ignored per start (default 4 s)')
    parser.add_argument('--seed', type=int, default=0, help='seed of starts and optimiser')
    parser.add_argument('--out', required=True, metavar='YAML', help='fitted params file')
    parser.add_argument('--report', default=None, metavar='JSON',
                        help='JSON report (default: OUT with .json)')
    parser.add_argument('--figure', default=None, metavar='PNG',
                        help='figure (default: OUT with .png; "none" to skip)')
    parser.add_argument('--quiet', action='store_true', help='no progress bar')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``hexapod fit``."""
    return common.run_reporting_errors('fit', lambda: _fit(args))


def _fit(args: argparse.Namespace) -> int:
    import yaml

    from leg_controller.analysis.summary import InputError
    from leg_controller.cli.common import load_params
    from leg_controller.cli.stats import load_statistics_source
    from leg_controller.analysis import fit, objective
    target_stats, target, recs = load_statistics_source(args.target, trials=args.trials)
    if args.speed is not None:
        mean_s, _, sd_s = str(args.speed).partition(':')
        try:
            speed = (float(mean_s), float(sd_s) if sd_s else objective.DEFAULT_SD['speed_mm_s'])
        except ValueError:
            raise InputError(f'--speed {args.speed!r} must be MM_S or MM_S:SD') from None
        values = dict(target.values)
        values['speed_mm_s'] = speed
        target = objective.Target(values, target.source)
    if args.ignore:
        drop = [k.strip() for k in args.ignore.split(',') if k.strip()]
        unknown = [k for k in drop if k not in target.values]
        if unknown:
            raise InputError(f'--ignore {",".join(unknown)}: not in the target (it has '
                             f'{", ".join(target.keys())})')
        target = objective.Target({k: v for k, v in target.values.items() if k not in drop},
                                  target.source)
    base = load_params(args.params)
    free = fit.parse_free(args.free.split(',') if args.free else list(fit.DEFAULT_FREE))
    if args.speed_from_target:
        free = [f for f in free if f.name != 'retraction_ratio'] if not args.free else free
    if args.fix:
        fixed = fit.parse_fixed(args.fix)
        base = fit.apply(base, [f for f, _ in fixed], [v for _, v in fixed])
        labels = {f.label for f, _ in fixed}
        free = [f for f in free if f.label not in labels]
        if not free:
            raise InputError('--fix leaves no free parameter')
    for name, value in (('--starts', args.starts), ('--popsize', args.popsize)):
        if value < 1:
            raise InputError(f'{name} must be a positive integer, got {value}')
    if not args.duration > args.settle >= 0.0:
        raise InputError(f'--duration ({args.duration} s) must exceed --settle '
                         f'({args.settle} s) >= 0')
    factors = None
    if args.vary_speed:
        if not args.speed_from_target or 'speed_mm_s' not in target.values:
            raise InputError('--vary-speed needs --speed-from-target and a target speed')
        mean, sd = target.values['speed_mm_s']
        factors = fit.speed_factors(int(args.starts), float(sd) / float(mean))
    settings = fit.FitSettings(float(args.duration), float(args.settle), int(args.starts),
                               int(args.seed), factors)
    generations = 10_000 if args.budget is not None else int(args.generations)
    total = generations if args.budget is None else 0

    def progress(gen: int, best: float, elapsed: float) -> None:
        if args.quiet:
            return
        note = f'best distance {best:.4g}, {elapsed:.0f} s'
        if total:
            common.progress_bar(gen, total, note)
        else:
            common.progress_bar(int(min(elapsed, args.budget)), int(math.ceil(args.budget)),
                                f's, generation {gen}, {note}')

    result = fit.fit(target, base, free, settings=settings, generations=generations,
                     budget_s=args.budget, popsize=int(args.popsize),
                     speed_from_target=bool(args.speed_from_target), progress=progress)
    if not args.quiet:
        import sys
        sys.stderr.write('\n')
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, 'w', encoding='utf-8') as handle:
        handle.write(f'# hexapod fit --target {args.target}: distance '
                     f'{result.default_distance:.4g} -> {result.fitted_distance:.4g}\n')
        yaml.safe_dump({'/**': {'ros__parameters': result.fitted.to_dict()}}, handle,
                       sort_keys=False)
    stats = {'target': target_stats, 'default': result.default_stats,
             'fitted': result.fitted_stats}
    report: Dict[str, Any] = {
        'target_file': str(args.target), 'trials': args.trials, 'fixed': args.fix,
        'ignored': args.ignore,
        'free': [f.label for f in result.free],
        'ranges': {f.label: [f.low, f.high] for f in result.free},
        'default_values': fit.current_values(result.default, result.free).tolist(),
        'fitted_values': fit.current_values(result.fitted, result.free).tolist(),
        'retraction_ratio': {'default': result.default.retraction_ratio,
                             'fitted': result.fitted.retraction_ratio},
        'distance': {'default': result.default_distance, 'fitted': result.fitted_distance},
        'terms': {name: {k: float(v) for k, v in objective.distance_terms(
            target, fit.statistic_values(st, target.keys())).items()}
            for name, st in (('default', result.default_stats),
                             ('fitted', result.fitted_stats))},
        'statistics': fit.comparison(target, {'default': result.default_stats,
                                              'fitted': result.fitted_stats}),
        'uncertainty': {f.label: {'population_sd': result.population_sd[f.label],
                                  'distance_rise_10pct': result.sensitivity[f.label],
                                  'identifiable': result.identifiable[f.label],
                                  'at_bound': fit.at_bound(f, v)}
                        for f, v in zip(result.free,
                                        fit.current_values(result.fitted, result.free))},
        'generations': result.generations, 'evaluations': result.evaluations,
        'wall_s': result.wall_s, 'history': result.history,
        'settings': vars(settings),
    }
    from leg_controller.model.metrics import jsonable
    report_path = Path(args.report) if args.report else out.with_suffix('.json')
    with open(report_path, 'w', encoding='utf-8') as handle:
        json.dump(jsonable(report), handle, indent=1, allow_nan=False)
        handle.write('\n')
    print(f'distance {result.default_distance:.4g} (default) -> '
          f'{result.fitted_distance:.4g} (fitted) after {result.generations} generations, '
          f'{result.evaluations} candidates, {result.wall_s:.0f} s')
    for f, v0, v1 in zip(result.free, report['default_values'], report['fitted_values']):
        flag = ('' if result.identifiable[f.label] else '  (not identifiable)') + (
            '  (at the range bound)' if fit.at_bound(f, v1) else '')
        print(f'  {f.label:28s} {v0:9.4g} -> {v1:9.4g}  '
              f'sd {result.population_sd[f.label]:.3g}{flag}')
    print(f'wrote {out} and {report_path}')
    if args.figure != 'none':
        from leg_controller.analysis import fitfig
        from leg_controller.model.simulator import simulate
        runs = {}
        for name, p in (('default', result.default), ('fitted', result.fitted)):
            steps = int(round(settings.duration_s / p.dt_s))
            runs[name] = simulate([p], steps=steps, batch=1, seed=settings.seed,
                                  summary=True).footfalls()
        fig_path = Path(args.figure) if args.figure else out.with_suffix('.png')
        fitfig.plot_fit(fig_path, stats, {'target': recs, **runs},
                        title=f'fit to {args.target}'
                              + (f' ({args.trials})' if args.trials else ''),
                        model_start_s=settings.settle_s)
        print(f'wrote {fig_path}')
    return 0
