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

"""``hexapod analyze BAG [--json FILE]``: the gait metrics of a recorded (or simulated) run."""

import argparse
import json
from pathlib import Path
import sys
from typing import Any, Dict, List, Optional, Tuple

from leg_controller.cli import common


def register(subparsers: Any) -> None:
    """Add the ``analyze`` subcommand."""
    parser = subparsers.add_parser(
        'analyze', help='print the gait metrics of a bag (or a simulation)',
        description='Gait metrics of a run: per-leg period, swing, stance and duty factor, '
                    'phases of adjacent pairs (circular mean and spread), overlapping swings, '
                    'gait label over time, static stability margin, ipsilateral lag against '
                    'period.')
    common.add_source_arguments(parser)
    parser.add_argument('--params', metavar='PARAMS', default=None,
                        help='params YAML giving the body geometry for the stability margin '
                             'of a bag (default: built-in defaults)')
    parser.add_argument('--after', type=float, default=0.0, metavar='S',
                        help='ignore the first S seconds (transient; default 0)')
    parser.add_argument('--min-ticks', type=int, default=3, metavar='N',
                        help='shortest overlapping-swing episode counted (default 3 ticks)')
    parser.add_argument('--window', type=float, default=2.0, metavar='S',
                        help='window of the gait labels over time (default 2 s)')
    parser.add_argument('--json', metavar='FILE', default=None,
                        help='also write the numbers as JSON to FILE (for a bag with '
                             '"duplicate_ticks": {leg: [repeated states, first tick]}; a '
                             'lockstep bag that holds a tick twice mixes two graphs: then only '
                             'that and "error" are written, and the exit status is 2)')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``hexapod analyze``."""
    return common.run_reporting_errors('analyze', lambda: _analyze(args))


def _analyze(args: argparse.Namespace) -> int:
    from leg_controller.analysis import summary
    from leg_controller.model import metrics
    duplicates = _duplicates(args)
    if duplicates:
        from leg_controller.bag.reader import describe_duplicates
        message = f'{args.bag}: {describe_duplicates(duplicates)}'
        _write_json(args.json, {'source': str(args.bag), 'error': message,
                                'duplicate_ticks': _json_duplicates(duplicates)})
        print(f'hexapod analyze: error: {message}', file=sys.stderr)
        return common.EXIT_USAGE
    traj, _, source, params = common.load_source(args)
    gm = metrics.compute_gait_metrics(traj, after_s=float(args.after),
                                      min_ticks=int(args.min_ticks),
                                      window_s=float(args.window), geometry=params)
    print(summary.format_summary(gm, source))
    doc = summary.metrics_json(gm, source)
    if duplicates is not None:
        doc['duplicate_ticks'] = {}
    if getattr(args, 'bag', None):
        from leg_controller.analysis.body import body_of_bag, format_body, json_safe, NO_BODY
        body = body_of_bag(args.bag, params if getattr(args, 'params', None) else None,
                           after_s=float(args.after),
                           namespace=getattr(args, 'namespace', None))
        print(format_body(body) if body is not None else NO_BODY)
        if body is not None:
            doc['body'] = json_safe(body)
    _write_json(args.json, doc)
    return 0


def _duplicates(args: argparse.Namespace) -> Optional[Dict[str, Tuple[int, int]]]:
    """Return the repeated ticks of the bag (``{}``: none), or None for a simulation.

    A bag the reader cannot open gives ``{}`` here: loading it says what is wrong.
    """
    if args.bag is None or args.simulate is not None or not Path(args.bag).exists():
        return None
    from leg_controller.bag.reader import BagError, duplicate_ticks
    try:
        return duplicate_ticks(args.bag, namespace=args.namespace)
    except BagError:
        return {}


def _json_duplicates(duplicates: Dict[str, Tuple[int, int]]) -> Dict[str, List[int]]:
    return {leg: [n, tick] for leg, (n, tick) in duplicates.items()}


def _write_json(path: Optional[str], doc: Dict[str, Any]) -> None:
    if not path:
        return
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, 'w', encoding='utf-8') as handle:
        json.dump(doc, handle, indent=1, allow_nan=False)
        handle.write('\n')
    print(f'wrote {out}')
