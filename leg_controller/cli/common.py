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

"""Shared pieces of the analysis subcommands: run sources, errors, progress bar.

Nothing here imports matplotlib; the subcommands import the plotting modules only when
they run.
"""

import argparse
from pathlib import Path
import sys
from typing import Callable, Optional, Tuple, TypeVar, Union

from leg_controller.analysis import summary
from leg_controller.analysis.summary import load_bag, simulate_run
from leg_controller.model.params import Params
from leg_controller.model.trajectory import Trajectory
from leg_controller.tables import NODE_KEYS

EXIT_USAGE = 2
"""Exit code of a bad input or option (as argparse uses)."""

R = TypeVar('R')


def load_params(path: Optional[Union[str, Path]]) -> Params:
    """Return the model parameters of a params file (``None``/``'default'``: the defaults).

    The nodes' own keys in the file are ignored (:data:`leg_controller.tables.NODE_KEYS`),
    so the file a graph runs with is read here too; any other unknown key raises.
    """
    return summary.load_params(path, ignore=NODE_KEYS)


def add_source_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``BAG`` | ``--simulate PARAMS`` with ``--steps``, ``--ratio``, ``--seed``."""
    parser.add_argument('bag', nargs='?', metavar='BAG',
                        help='bag directory or .mcap file written by the recorder')
    parser.add_argument('--simulate', metavar='PARAMS',
                        help='instead of a bag, run the reference simulator with this params '
                             'YAML file ("default" for the built-in defaults)')
    parser.add_argument('--steps', type=int, default=2000,
                        help='ticks to simulate with --simulate (default 2000 = 10 s)')
    parser.add_argument('--ratio', type=float, default=None,
                        help='override retraction_ratio vr/vp with --simulate')
    parser.add_argument('--seed', type=int, default=0,
                        help='seed of the random start with --simulate (default 0)')
    parser.add_argument('--namespace', metavar='NS', default=None,
                        help='the graph to read when the bag holds several namespaces '
                             '(hexapod run --namespace NS; default: the only one)')


def load_source(args: argparse.Namespace) -> Tuple[Trajectory, Optional[float], str, Params]:
    """Return (trajectory, vr/vp or None, description, params) for the source options."""
    from leg_controller.analysis.summary import InputError
    if (args.bag is None) == (args.simulate is None):
        raise InputError('give either a BAG or --simulate PARAMS (not both)')
    if args.simulate is not None:
        params = load_params(args.simulate)
        if args.ratio is not None:
            params = params.replace(retraction_ratio=float(args.ratio))
        traj = simulate_run(params, steps=int(args.steps), seed=int(args.seed))
        return traj, float(params.retraction_ratio), f'simulation ({args.simulate})', params
    params = load_params(getattr(args, 'params', None))
    traj, custom = load_bag(args.bag, namespace=getattr(args, 'namespace', None))
    ratio: Optional[float] = args.ratio
    if ratio is None and 'retraction_ratio' in custom:
        try:
            ratio = float(custom['retraction_ratio'])
        except ValueError:
            ratio = None
    return traj, ratio, str(args.bag), params


def run_reporting_errors(command: str, fn: Callable[[], int]) -> int:
    """Run ``fn``; print a bad input (any ValueError or OSError) as one line, return 2."""
    try:
        return fn()
    except (ValueError, OSError) as exc:
        print(f'hexapod {command}: error: {exc}', file=sys.stderr)
        return EXIT_USAGE


def progress_bar(done: int, total: int, note: str, width: int = 30) -> None:
    """Draw a one-line progress bar on stderr (carriage-return updates, newline at the end)."""
    filled = int(round(width * done / total)) if total else width
    bar = '#' * filled + '.' * (width - filled)
    end = '\n' if done >= total else ''
    sys.stderr.write(f'\r[{bar}] {done}/{total} {note[:60]:<60}{end}')
    sys.stderr.flush()
