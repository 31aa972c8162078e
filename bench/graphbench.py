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

"""What the graph benchmarks share: progress, stdout, machine info, ROS domains, the report.

The graph benchmarks are ``bench_pingpong.py``, ``bench_lockstep.py``, ``bench_realtime.py``
and ``bench_micro.py`` (until 0.2.0 one script, ``bench_graph.py``, now a deprecated
wrapper that runs them in one process).

Each of them prints one JSON document on stdout (``make bench`` captures it) and a table
and progress on stderr; a measurement that fails is reported in its entry (``error``) and
in ``failed``, and makes the exit code 1, the JSON being printed in any case. Each
measurement runs in its own ROS domain, counted up from ``--domain-base``.
"""

import argparse
import contextlib
import json
import os
from pathlib import Path
import platform
import sys
import tempfile
import time
import traceback
from typing import Any, Callable, Dict, Iterator, List, Optional, TextIO

BENCH_DIR = Path(__file__).resolve().parent
CONNECT_TIMEOUT_S = 60.0
"""How long a measurement waits for its processes to hear each other."""
SHARED_MACHINE_NOTE = (
    'The machine may be shared with other work: compare loadavg_before/after and '
    'runqueue_wait_percent (time runnable threads waited for a core, summed over a '
    "process's threads) of each entry before comparing numbers across runs.")


def log(text: str) -> None:
    """Write a progress line to stderr, prefixed with the running script's name."""
    sys.stderr.write(f'[{Path(sys.argv[0]).stem}] {text}\n')
    sys.stderr.flush()


@contextlib.contextmanager
def stdout_to_stderr() -> Iterator[TextIO]:
    """Send file descriptor 1 (ours and our children's) to stderr; yield the real stdout."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    real = os.fdopen(saved, 'w')
    try:
        yield real
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        real.close()


class ProgressTap:
    """The ``stream`` of :func:`run_graph`: forwards to stderr, notes when ``done:`` came."""

    def __init__(self, target: TextIO) -> None:
        self._target = target
        self.done_ns: Optional[int] = None

    def isatty(self) -> bool:
        return False

    def write(self, text: str) -> int:
        if self.done_ns is None and text.startswith('done:'):
            self.done_ns = time.time_ns()
        self._target.write('  ' + text)
        return len(text)

    def flush(self) -> None:
        self._target.flush()


def load_average() -> List[float]:
    """Return the 1, 5 and 15 minute load averages."""
    return [round(v, 2) for v in os.getloadavg()]


def machine_info() -> Dict[str, Any]:
    """Return what the numbers depend on."""
    import rclpy

    return {'nproc': os.cpu_count(), 'cpus_usable': len(os.sched_getaffinity(0)),
            'python': platform.python_version(), 'platform': platform.platform(),
            'rmw_implementation': rclpy.get_rmw_implementation_identifier(),
            'ros_automatic_discovery_range': os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE'),
            'loadavg_before': load_average()}


class Session:
    """One run of a benchmark: its work directory, its next ROS domain, what failed."""

    def __init__(self, work: Path, domain_base: int) -> None:
        self.work = work
        self.failed: List[str] = []
        self._next_domain = domain_base

    def domain(self) -> int:
        """Return a ROS domain id no earlier measurement of this run used."""
        domain = self._next_domain
        self._next_domain += 1
        return domain

    def fresh(self, name: str) -> Path:
        """Return a new directory ``name`` in the work directory."""
        path = self.work / name
        path.mkdir()
        return path

    def guarded(self, name: str, fn: Callable[[], Dict[str, Any]]) -> Dict[str, Any]:
        """Return ``fn()``, or ``{'error': ...}`` (noted in ``failed``) if it raised."""
        log(f'{name} ... (load {load_average()})')
        t0 = time.monotonic()
        try:
            value = fn()
        except Exception as exc:  # noqa: B902 - one failed measurement must not hide others
            traceback.print_exc(file=sys.stderr)
            self.failed.append(name)
            return {'error': f'{type(exc).__name__}: {exc}'}
        log(f'{name} done in {time.monotonic() - t0:.1f} s')
        return value


@contextlib.contextmanager
def open_session(args: argparse.Namespace) -> Iterator[Session]:
    """Yield the :class:`Session` of ``args`` (``--keep``, ``--domain-base``)."""
    base = args.domain_base if args.domain_base is not None else 101 + (os.getpid() % 12) * 10
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    with contextlib.ExitStack() as stack:
        if args.keep is not None:
            work = Path(args.keep)
            work.mkdir(parents=True, exist_ok=False)
        else:
            prefix = f'{Path(sys.argv[0]).stem}_'
            work = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix=prefix)))
        yield Session(work, base)


def add_common_arguments(parser: argparse.ArgumentParser, quick_help: str) -> None:
    """Add ``--quick``, ``--domain-base`` and ``--keep``."""
    parser.add_argument('--quick', action='store_true', help=quick_help)
    parser.add_argument('--domain-base', type=int, default=None,
                        help='first ROS_DOMAIN_ID (each measurement uses the next one)')
    parser.add_argument('--keep', type=Path, default=None,
                        help='keep bags and logs in this new directory (default: a temporary '
                             'directory, removed)')


def add_leg_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--executor`` and ``--transport`` (the legs' ``RunOptions``)."""
    parser.add_argument('--executor', default=None,
                        help="the legs' executor (RunOptions.executor; default: run_graph's)")
    parser.add_argument('--transport', default=None, choices=('udp', 'rmw'),
                        help="the legs' transport (RunOptions.transport; default: run_graph's)")


def require_positive(parser: argparse.ArgumentParser, args: argparse.Namespace,
                     names: List[str]) -> None:
    """Fail the parse unless every ``args.<name>`` is at least 1."""
    for name in names:
        if getattr(args, name) < 1:
            parser.error(f'--{name.replace("_", "-")} must be >= 1')


def new_result(benchmark: str, args: argparse.Namespace,
               settings: Dict[str, Any]) -> Dict[str, Any]:
    """Return the head of a benchmark's JSON document."""
    return {'benchmark': benchmark, 'quick': bool(args.quick), 'machine': machine_info(),
            'settings': settings}


def finish(result: Dict[str, Any], run: Session, targets: List[Dict[str, Any]],
           notes: List[str]) -> Dict[str, Any]:
    """Add the load after the run, the targets, the notes and what failed; return it."""
    result['machine']['loadavg_after'] = load_average()
    result['targets'] = targets
    result['notes'] = notes
    result['failed'] = run.failed
    return result


def target_lines(targets: List[Dict[str, Any]]) -> List[str]:
    """Return one table line per target with its verdict."""
    lines = []
    for t in targets:
        verdict = 'not measured' if t['met'] is None else ('MET' if t['met'] else 'MISSED')
        lines.append(f'  target {t["name"]}: {t["target"]} -> {t["value"]} {verdict}')
    return lines


def human_table(title: str, result: Dict[str, Any], lines: List[str]) -> str:
    """Return the table: a title line with the machine's load, ``lines``, the targets."""
    head = ['', f'{title} (nproc {result["machine"]["nproc"]}, load '
                f'{result["machine"]["loadavg_before"]} -> '
                f'{result["machine"].get("loadavg_after")})']
    return '\n'.join(head + lines + target_lines(result.get('targets', []))) + '\n'


def report(run: Callable[[], Dict[str, Any]], table: Callable[[Dict[str, Any]], str]) -> int:
    """Run with fd 1 on stderr, write ``table`` to stderr and the JSON to the real stdout.

    Return 1 when a measurement failed, else 0.
    """
    with stdout_to_stderr() as real_stdout:
        result = run()
        sys.stderr.write(table(result))
        real_stdout.write(json.dumps(result, indent=2) + '\n')
        real_stdout.flush()
    return 1 if result['failed'] else 0
