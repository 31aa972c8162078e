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

"""``hexapod recover BAG``: make a bag whose recorder was killed readable again."""

import argparse
import sys


def register(subparsers: 'argparse._SubParsersAction[argparse.ArgumentParser]') -> None:
    """Add the ``recover`` subcommand."""
    parser = subparsers.add_parser(
        'recover', help='rewrite a killed recording from its complete chunks',
        description='Rewrite the MCAP file of a bag whose recorder was killed (SIGKILL, power '
                    'off) from its complete chunks, and write a correct metadata.yaml. The '
                    'damaged file is kept as <name>.mcap.damaged. A complete bag is left as '
                    'it is.')
    parser.add_argument('bag', help='bag directory')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Recover ``args.bag``; print what was kept; return the exit code."""
    from leg_controller.bag.reader import BagError
    from leg_controller.bag.repair import recover

    try:
        report = recover(args.bag)
    except BagError as exc:
        print(f'hexapod recover: {exc}', file=sys.stderr)
        return 1
    if report.was_complete:
        print(f'{report.bag_dir}: complete already ({report.message_count} messages); '
              'nothing to do')
        return 0
    print(f'{report.bag_dir}: recovered {report.message_count} messages into '
          f'{report.mcap_path.name} (damaged original kept as {report.damaged_copy.name})')
    for topic, count in sorted(report.topic_counts.items()):
        print(f'  {topic}: {count}')
    return 0
