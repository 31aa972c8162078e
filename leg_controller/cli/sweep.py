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

"""``hexapod sweep PARAMS --vary name=start:stop:count ...``: a parameter grid, batch-run."""

import argparse
from pathlib import Path
from typing import Any

from leg_controller.cli import common


def register(subparsers: Any) -> None:
    """Add the ``sweep`` subcommand."""
    parser = subparsers.add_parser(
        'sweep', help='run a parameter grid times N random starts; CSV and heatmap',
        description='Runs the batch simulator over a grid of parameter values times N random '
                    'starts, writes DIR/sweep.csv (metrics per grid point, averaged over the '
                    'starts) and DIR/sweep_METRIC.png (line plot for one --vary, heatmap for '
                    'two).')
    parser.add_argument('params', metavar='PARAMS',
                        help='params YAML file, or "default" for the built-in defaults')
    parser.add_argument('--vary', action='append', required=True, metavar='NAME=A:B:N',
                        help='sweep NAME over N values from A to B (repeatable); list fields '
                             'as NAME[i], e.g. m3_contra_strength[0]=0:1:5')
    parser.add_argument('--starts', type=int, default=20,
                        help='random starts per grid point (default 20)')
    parser.add_argument('--steps', type=int, default=2000,
                        help='ticks per run (default 2000 = 10 s)')
    parser.add_argument('--after', type=float, default=5.0, metavar='S',
                        help='transient ignored by the metrics (default 5 s)')
    parser.add_argument('--seed', type=int, default=0, help='seed of the random starts')
    parser.add_argument('--metric', default='stable_fraction',
                        help='metric of the plot (default stable_fraction)')
    parser.add_argument('-o', '--output-dir', default='sweep', metavar='DIR',
                        help='output directory (default ./sweep)')
    parser.add_argument('--quiet', action='store_true', help='no progress bar')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``hexapod sweep``."""
    return common.run_reporting_errors('sweep', lambda: _sweep(args))


def _sweep(args: argparse.Namespace) -> int:
    from leg_controller.analysis import sweep
    from leg_controller.cli.common import load_params
    metric = sweep.check_metric(args.metric)
    varies = [sweep.parse_vary(v) for v in args.vary]
    params = load_params(args.params)
    rows = sweep.run_sweep(params, varies, starts=int(args.starts), steps=int(args.steps),
                           seed=int(args.seed), after_s=float(args.after),
                           progress=None if args.quiet else common.progress_bar)
    out_dir = Path(args.output_dir)
    csv_path = sweep.write_csv(rows, out_dir / 'sweep.csv')
    title = (f'{sweep.METRIC_LABELS[metric]}, {args.starts} starts x {len(rows)} grid points')
    png = sweep.plot_sweep(rows, varies, metric, out_dir / f'sweep_{metric}.png', title=title)
    print(f'wrote {csv_path} and {png}')
    return 0
