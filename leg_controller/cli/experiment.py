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

"""``hexapod experiment``: the ablation on the simulated body and the paper's section 5.2.

``ablation``: what each mechanism buys the simulated body; ``section52``: overlapping
contralateral swings of the reference model with unequal left/right retraction speeds.
"""

import argparse
from pathlib import Path
from typing import Any, List

from leg_controller.cli import common

QUICK = {'starts': 1, 'duration': 4.0, 'after': 1.0}
"""What ``--quick`` sets (unless given explicitly): one start, 4 s walks, 1 s transient."""


def _floats(text: str) -> List[float]:
    try:
        values = [float(v) for v in text.split(',') if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f'{text!r} is not a comma-separated list of numbers (e.g. 0.3,0.5,1.0)') from None
    if not values:
        raise argparse.ArgumentTypeError('give at least one number')
    return values


def _names(text: str) -> List[str]:
    return [v.strip() for v in text.split(',') if v.strip()]


def register(subparsers: Any) -> None:
    """Add the ``experiment`` subcommand and its ``ablation`` and ``section52`` experiments."""
    from leg_controller.experiments.ablation import CONDITIONS, SPEED_RATIOS
    parser = subparsers.add_parser(
        'experiment', help='experiments (ablation on the simulated hexapod, section52)',
        description='Experiments: ablation walks the MuJoCo hexapod open loop; section52 '
                    'runs the reference model alone.')
    experiments = parser.add_subparsers(dest='experiment', metavar='EXPERIMENT')
    experiments.required = True
    abl = experiments.add_parser(
        'ablation', help='each mechanism switched off in turn, and a fixed tripod',
        description='Walks the simulated body at several speeds with all mechanisms, with '
                    'each mechanism switched off in turn and with a fixed tripod table; '
                    'writes DIR/ablation.csv (one row per condition and speed), '
                    'DIR/ablation.json (settings, summary and every run), DIR/ablation.md (the '
                    'main columns) and DIR/ablation.png, and prints the table. Conditions: '
                    + '; '.join(f'{c.name}: {c.description}' for c in CONDITIONS) + '.')
    abl.add_argument('--speeds', type=_floats,
                     default=list(SPEED_RATIOS), metavar='R,R,...',
                     help='vr/vp values (default 0.3,0.5,1.0)')
    abl.add_argument('--conditions', type=_names, default=None, metavar='NAME,...',
                     help='conditions to run (default all: '
                          + ','.join(c.name for c in CONDITIONS) + ')')
    abl.add_argument('--starts', type=int, default=None,
                     help='random starts per condition and speed (default 5)')
    abl.add_argument('--seed', type=int, default=0, help='seed of the random starts')
    abl.add_argument('--duration', type=float, default=None, metavar='S',
                     help='walking time per run (default 10 s)')
    abl.add_argument('--after', type=float, default=None, metavar='S',
                     help='measure from this time of each walk on (default 2 s)')
    abl.add_argument('--settle', type=float, default=0.5, metavar='S',
                     help='standing time before each walk (default 0.5 s)')
    abl.add_argument('--params', default='default', metavar='PARAMS',
                     help='model params YAML ("default" for the built-in defaults)')
    abl.add_argument('--description', default=None, metavar='YAML',
                     help='robot description (default: the built-in config/hexapod.yaml)')
    abl.add_argument('--quick', action='store_true',
                     help='small run: 1 start, 4 s walks, measured after 1 s (explicit '
                          '--starts/--duration/--after win)')
    abl.add_argument('-o', '--output-dir', default='ablation', metavar='DIR',
                     help='output directory (default ./ablation)')
    abl.add_argument('--csv', default=None, metavar='PATH', help='CSV path (default DIR/...)')
    abl.add_argument('--json', default=None, metavar='PATH',
                     help='JSON path (default DIR/ablation.json)')
    abl.add_argument('--markdown', default=None, metavar='PATH',
                     help='Markdown table path (default DIR/ablation.md)')
    abl.add_argument('--plot', default=None, metavar='PATH',
                     help='plot path, .png or .svg (default DIR/ablation.png)')
    abl.add_argument('--quiet', action='store_true', help='no progress bar')
    abl.set_defaults(func=run)
    _register_section52(experiments)


def _register_section52(experiments: Any) -> None:
    from leg_controller.experiments import section52
    sizes = section52.SIZES
    sec = experiments.add_parser(
        'section52', help="the paper's section 5.2: left legs retracting faster",
        description="The paper's section 5.2 (MODEL.md: report, not required): overlapping "
                    'contralateral swings per segment from many random starts of the '
                    'reference model, with the left legs 0, 5 and 10 % faster than the right, '
                    'for front-strongest (1.0, 0.5, 0.25) and rear-strongest (0.25, 0.5, 1.0) '
                    'contralateral coupling. Writes DIR/section52.json (settings and every '
                    'condition) and DIR/section52.md (the table) and prints the table.')
    sec.add_argument('--runs', type=int, default=None,
                     help=f'random starts per condition (default {sizes["default"]["runs"]})')
    sec.add_argument('--steps', type=int, default=None,
                     help=f'ticks per run (default {sizes["default"]["steps"]})')
    sec.add_argument('--seed', type=int, default=section52.DEFAULT_SEED,
                     help=f'seed of the random starts (default {section52.DEFAULT_SEED})')
    sec.add_argument('--params', default='default', metavar='PARAMS',
                     help='model params YAML ("default" for the built-in defaults)')
    size = sec.add_mutually_exclusive_group()
    size.add_argument('--quick', action='store_true',
                      help=f'{sizes["quick"]["runs"]} runs of {sizes["quick"]["steps"]} ticks '
                           '(explicit --runs/--steps win)')
    size.add_argument('--smoke', action='store_true',
                      help=f'{sizes["smoke"]["runs"]} runs of {sizes["smoke"]["steps"]} ticks '
                           '(an output check, not a result)')
    sec.add_argument('-o', '--output-dir', default='section52', metavar='DIR',
                     help='output directory (default ./section52)')
    sec.add_argument('--json', default=None, metavar='PATH',
                     help='JSON path (default DIR/section52.json)')
    sec.add_argument('--markdown', default=None, metavar='PATH',
                     help='Markdown table path (default DIR/section52.md)')
    sec.add_argument('--quiet', action='store_true', help='no progress bar')
    sec.set_defaults(func=run_section52)


def run(args: argparse.Namespace) -> int:
    """Run ``hexapod experiment ablation``."""
    return common.run_reporting_errors('experiment ablation', lambda: _ablation(args))


def run_section52(args: argparse.Namespace) -> int:
    """Run ``hexapod experiment section52``."""
    return common.run_reporting_errors('experiment section52', lambda: _section52(args))


def _pick(value: Any, quick: bool, key: str, default: Any) -> Any:
    if value is not None:
        return value
    return QUICK[key] if quick else default


def _ablation(args: argparse.Namespace) -> int:
    from leg_controller.cli.common import load_params
    from leg_controller.kinematics.description import default_description, load_description
    from leg_controller.experiments import ablation
    starts = int(_pick(args.starts, args.quick, 'starts', 5))
    duration = float(_pick(args.duration, args.quick, 'duration', 10.0))
    after = float(_pick(args.after, args.quick, 'after', 2.0))
    names = args.conditions or [c.name for c in ablation.CONDITIONS]
    for name in names:
        ablation.condition(name)          # unknown names fail before anything runs
    params = load_params(args.params)
    desc = (default_description() if args.description is None
            else load_description(args.description))
    result = ablation.run_ablation(
        desc, params, speeds=args.speeds, conditions=names, starts=starts, seed=int(args.seed),
        duration_s=duration, after_s=after, settle_s=float(args.settle),
        progress=None if args.quiet else common.progress_bar)
    out_dir = Path(args.output_dir)
    csv_path = ablation.write_csv(result.summary, args.csv or out_dir / 'ablation.csv')
    json_path = ablation.write_json(result, args.json or out_dir / 'ablation.json')
    md_path = ablation.write_markdown(result.summary, args.markdown or out_dir / 'ablation.md')
    png = ablation.plot_ablation(result, args.plot or out_dir / 'ablation.png')
    print(ablation.format_table(result.summary))
    print(f'{len(result.runs)} runs in {result.wall_s:.0f} s; wrote {csv_path}, {json_path}, '
          f'{md_path} and {png}')
    return 0


def _section52(args: argparse.Namespace) -> int:
    from leg_controller.experiments import section52
    size = section52.SIZES['smoke' if args.smoke else 'quick' if args.quick else 'default']
    runs = int(args.runs if args.runs is not None else size['runs'])
    steps = int(args.steps if args.steps is not None else size['steps'])
    result = section52.run_section52(
        common.load_params(args.params), runs=runs, steps=steps, seed=int(args.seed),
        progress=None if args.quiet else common.progress_bar)
    out_dir = Path(args.output_dir)
    json_path = section52.write_json(result, args.json or out_dir / 'section52.json')
    md_path = section52.write_markdown(result, args.markdown or out_dir / 'section52.md')
    print(section52.format_table(result))
    print(f'wrote {json_path} and {md_path}')
    return 0
