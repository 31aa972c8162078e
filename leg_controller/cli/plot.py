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

"""``hexapod plot BAG|--simulate PARAMS [-o FILE]``: a Fig. 3 style step pattern."""

import argparse
from typing import Any

from leg_controller.cli import common


def register(subparsers: Any) -> None:
    """Add the ``plot`` subcommand."""
    parser = subparsers.add_parser(
        'plot', help='draw the step pattern of a bag (or a simulation)',
        description="Step pattern in the style of the paper's Fig. 3: one trace per leg "
                    '(L1..L3, R1..R3 top to bottom, up = forward) and a podogram of the '
                    'swings, in-phase contralateral swings marked.')
    common.add_source_arguments(parser)
    parser.add_argument('-o', '--output', default='step_pattern.png', metavar='FILE',
                        help='output .png or .svg (default step_pattern.png)')
    parser.add_argument('--after', type=float, default=0.0, metavar='S',
                        help='start the plot at S seconds (default 0)')
    parser.add_argument('--no-marks', action='store_true',
                        help='do not mark in-phase contralateral swings')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``hexapod plot``."""
    return common.run_reporting_errors('plot', lambda: _plot(args))


def _plot(args: argparse.Namespace) -> int:
    from leg_controller.analysis import steps
    from leg_controller.model import metrics
    if not str(args.output).lower().endswith(('.png', '.svg')):
        raise ValueError(f'output file {args.output!r} must end in .png or .svg')
    traj, ratio, source, _ = common.load_source(args)
    part, t0 = steps.cut(traj, float(args.after))
    title = steps.step_pattern_title(part, ratio)
    out = steps.plot_step_pattern(part, args.output, title=title, time_offset_s=t0,
                                  mark_pairs=() if args.no_marks else metrics.CONTRA_PAIRS)
    print(f'wrote {out} ({source}; {title})')
    return 0
