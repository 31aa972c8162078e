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

"""Run a (realtime) graph test N times in a row and count passes and failures.

A realtime test that passes once says little on a shared 2-core machine; this runs it
``--runs`` times, one pytest process after the other (each with its own ``--basetemp``,
kept next to its output: the process logs and bags of every run), and reports for each
run the UTC start time, the 1-minute load average before it, the result, the duration and
the first failing assertion line. A tool, not a benchmark (it was
``bench/loop_realtime_test.py``): it takes minutes. The JSON summary goes to stdout (and to
``--out``), one line per run to stderr.

    .venv/bin/python tools/loop_realtime_test.py --runs 20 --test test/test_graph_realtime.py
"""

import argparse
import datetime
import json
import os
from pathlib import Path
import subprocess
import sys
import time
from typing import Any, Dict, List, Optional

REPO = Path(__file__).resolve().parent.parent


def first_failure(output: str) -> str:
    """Return the first ``E   `` line of a pytest output (the failed assertion), or ''."""
    for line in output.splitlines():
        if line.startswith('E   '):
            return line[4:].strip()[:300]
    return ''


def run_once(test: str, keyword: Optional[str], log: Path) -> Dict[str, Any]:
    """Run pytest on ``test`` once; return the record of the run (output kept in ``log``)."""
    started = datetime.datetime.now(datetime.timezone.utc)
    load = os.getloadavg()[0]
    # each run's tmp_path (process logs, bags) under its own directory next to its output,
    # so that a failing run's bags can be read afterwards (pytest's default basetemp is
    # shared by every pytest of the user and keeps only the last three)
    cmd = [sys.executable, '-m', 'pytest', test, '-q', '-x', '-p', 'no:cacheprovider',
           '--basetemp', str(log.with_suffix(''))]
    if keyword:
        cmd += ['-k', keyword]
    t0 = time.monotonic()
    proc = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    output = proc.stdout + proc.stderr
    log.write_text(output)
    return {'start_utc': started.strftime('%Y-%m-%dT%H:%M:%SZ'), 'load_1min': round(load, 2),
            'passed': proc.returncode == 0, 'seconds': round(time.monotonic() - t0, 1),
            'failure': first_failure(output) if proc.returncode else '', 'log': str(log)}


def main(argv: Optional[List[str]] = None) -> int:
    """Loop the test and print the JSON summary."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--runs', type=int, default=20, help='how many runs (default 20)')
    parser.add_argument('--test', default='test/test_graph_realtime.py',
                        help='pytest path (default test/test_graph_realtime.py)')
    parser.add_argument('-k', dest='keyword', default=None, help='pytest -k expression')
    parser.add_argument('--logs', type=Path, default=REPO / 'build' / 'loop_test',
                        help='directory for the output of each run')
    parser.add_argument('--out', type=Path, default=None, help='also write the JSON here')
    args = parser.parse_args(argv)
    if args.runs < 1:
        parser.error(f'--runs {args.runs}: must be at least 1')
    args.logs.mkdir(parents=True, exist_ok=True)
    runs = []
    for i in range(args.runs):
        record = run_once(args.test, args.keyword, args.logs / f'run_{i:03d}.log')
        runs.append(record)
        print(f"{record['start_utc']} load {record['load_1min']:5.2f} "
              f"{'pass' if record['passed'] else 'FAIL'} {record['seconds']:6.1f} s "
              f"{record['failure']}", file=sys.stderr, flush=True)
    passed = sum(r['passed'] for r in runs)
    result = {'test': args.test, 'keyword': args.keyword, 'runs': len(runs), 'passed': passed,
              'failed': len(runs) - passed, 'all': runs}
    print(f'{passed} of {len(runs)} runs passed ({args.test})', file=sys.stderr)
    text = json.dumps(result, indent=2)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + '\n', encoding='utf-8')
    print(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
