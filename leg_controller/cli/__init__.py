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

"""The ``hexapod`` command: one console script, one subcommand per task.

Each subcommand lives in its own module of this package and exposes
``register(subparsers) -> None``, which adds its parser and sets ``func`` to a callable
``func(args: argparse.Namespace) -> int`` (the exit code).
"""

import argparse
import importlib
import sys
from typing import List, Optional

from leg_controller.runtime.signals import interrupt_on_sigint

SUBCOMMAND_MODULES = ('run', 'analyze', 'plot', 'figure', 'sweep', 'recover', 'stats', 'fit',
                      'render', 'experiment')
"""Modules of ``leg_controller.cli`` that provide subcommands, in help order."""


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser with every available subcommand registered."""
    parser = argparse.ArgumentParser(
        prog='hexapod',
        description='Run, record and analyse the decentralised Dean & Cruse hexapod.')
    subparsers = parser.add_subparsers(dest='command', metavar='COMMAND')
    subparsers.required = True
    for name in SUBCOMMAND_MODULES:
        try:
            module = importlib.import_module(f'leg_controller.cli.{name}')
        except ModuleNotFoundError as exc:
            if exc.name == f'leg_controller.cli.{name}':
                continue  # subcommand not part of this installation
            raise
        module.register(subparsers)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    """Parse ``argv`` and run the chosen subcommand; return its exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    # SIGINT stops every subcommand (Ctrl-C, and what supervisors and tests send), also when
    # this process was started with SIGINT ignored; the policy: leg_controller.runtime.signals
    interrupt_on_sigint()
    try:
        return int(args.func(args))
    except KeyboardInterrupt:
        return 130


if __name__ == '__main__':
    sys.exit(main())
