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

"""``hexapod figure fig3|fig4|fig5|phases|lag|all [-o DIR]``: the paper's figures."""

import argparse
import json
from pathlib import Path
from typing import Any

from leg_controller.cli import common

NAMES = ('fig3', 'fig4', 'fig5', 'phases', 'lag')


def register(subparsers: Any) -> None:
    """Add the ``figure`` subcommand."""
    parser = subparsers.add_parser(
        'figure', help='reproduce a figure of the paper with the reference simulator',
        description='fig3: step patterns for vr/vp 0.1, 0.2, 0.5, 1; fig4: phase plane of '
                    'the front contralateral pair alone (strength 1, 0.5, 0.25, without and '
                    'with contralateral inhibition); fig5: recoveries from bilaterally '
                    'symmetric starts; phases: phase histograms over many random starts; lag: '
                    'ipsilateral lag against step period over several speeds.')
    parser.add_argument('name', choices=NAMES + ('all',), help='which figure')
    parser.add_argument('-o', '--output-dir', default='.', metavar='DIR',
                        help='directory for NAME.png (default: current directory)')
    parser.add_argument('--params', metavar='PARAMS', default=None,
                        help='params YAML (default: built-in defaults)')
    parser.add_argument('--ratio', type=float, default=None,
                        help='retraction_ratio vr/vp for fig4, fig5 and phases')
    parser.add_argument('--starts', type=int, default=200,
                        help='random starts of the phase histograms (default 200)')
    parser.add_argument('--format', choices=('png', 'svg'), default='png',
                        help='image format (default png)')
    parser.add_argument('--json', action='store_true',
                        help='also write the numbers drawn as NAME.json')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``hexapod figure``."""
    return common.run_reporting_errors('figure', lambda: _figure(args))


def _figure(args: argparse.Namespace) -> int:
    from leg_controller.analysis import figures
    from leg_controller.analysis.summary import InputError
    from leg_controller.cli.common import load_params
    params = load_params(args.params)
    if args.ratio is not None:
        params = params.replace(retraction_ratio=float(args.ratio))
    if args.starts < 1:
        raise InputError(f'--starts must be >= 1, got {args.starts}')
    out_dir = Path(args.output_dir)
    names = NAMES if args.name == 'all' else (args.name,)
    for name in names:
        path = out_dir / f'{name}.{args.format}'
        if name == 'phases':
            numbers = figures.phases(params, path, starts=int(args.starts))
        elif name == 'lag':
            numbers = figures.lag(params, path, starts=max(1, int(args.starts) // 20))
        else:
            numbers = figures.FIGURES[name](params, path)
        if args.json:
            with open(out_dir / f'{name}.json', 'w', encoding='utf-8') as handle:
                json.dump(numbers, handle, indent=1)
                handle.write('\n')
        print(f'wrote {path}: {json.dumps(numbers)[:300]}')
    return 0
