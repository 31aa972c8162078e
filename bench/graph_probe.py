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

"""Helpers of the graph benchmark that need no ROS: process CPU, bag timing, statistics.

* :class:`CpuSampler`: a background thread reading ``utime + stime`` of some processes from
  ``/proc/<pid>/stat`` every ``period_s``; :meth:`CpuSampler.cpu_s` interpolates the CPU
  seconds a process used between two wall-clock instants (``time.time_ns``, the clock of
  the DDS source timestamps stored as MCAP publish times).
* :func:`read_leg_messages`: tick and publish time of every LegState in a bag, and which
  of them a tick made (``stepped``: they carry the shifts of that tick).
"""

from dataclasses import dataclass, field
import os
from pathlib import Path
import threading
import time
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

CLOCK_TICKS_PER_S = float(os.sysconf('SC_CLK_TCK'))
"""Unit of utime and stime in ``/proc/<pid>/stat``."""


def process_cpu_s(pid: int) -> Optional[float]:
    """Return user + system CPU seconds of ``pid`` (all its threads), None if it is gone."""
    try:
        with open(f'/proc/{pid}/stat', 'rb') as stream:
            text = stream.read().decode('ascii', 'replace')
    except OSError:
        return None
    fields = text[text.rindex(')') + 2:].split()
    # fields[0] is field 3 (state) of proc(5): utime is field 14, stime field 15.
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS_PER_S


def process_runqueue_wait_s(pid: int) -> Optional[float]:
    """Return the seconds the threads of ``pid`` waited runnable for a CPU (schedstat).

    The sum over ``/proc/<pid>/task/*/schedstat`` (second field: run-queue wait in ns):
    time a thread was ready to run but another process had the core, i.e. how much the
    machine's load delayed it. None when the process is gone.
    """
    try:
        tasks = os.listdir(f'/proc/{pid}/task')
    except OSError:
        return None
    total_ns = 0
    for tid in tasks:
        try:
            with open(f'/proc/{pid}/task/{tid}/schedstat', 'rb') as stream:
                total_ns += int(stream.read().split()[1])
        except (OSError, IndexError, ValueError):
            continue  # a thread that ended meanwhile
    return total_ns * 1e-9


@dataclass
class CpuSampler:
    """Sample CPU and run-queue wait seconds of named processes in a background thread.

    Attributes:
        pids: ``{name: pid}`` to watch.
        period_s: sampling period (s, wall clock).

    """

    pids: Dict[str, int]
    period_s: float = 0.2
    _times_ns: List[int] = field(default_factory=list)
    _series: Dict[Tuple[str, str], List[float]] = field(default_factory=dict)
    _stop: threading.Event = field(default_factory=threading.Event)
    _thread: Optional[threading.Thread] = None

    def start(self) -> 'CpuSampler':
        """Take a first sample and start the thread; return self."""
        self._series = {(name, kind): [] for name in self.pids for kind in ('cpu', 'wait')}
        self.sample()
        self._thread = threading.Thread(target=self._run, name='cpu-sampler', daemon=True)
        self._thread.start()
        return self

    def _run(self) -> None:
        while not self._stop.wait(self.period_s):
            self.sample()

    def sample(self) -> None:
        """Read every process once (a gone process repeats its last value)."""
        now = time.time_ns()
        values = {}
        for name, pid in self.pids.items():
            for kind, read in (('cpu', process_cpu_s), ('wait', process_runqueue_wait_s)):
                v = read(pid)
                if v is None:
                    old = self._series[(name, kind)]
                    v = old[-1] if old else float('nan')
                values[(name, kind)] = v
        self._times_ns.append(now)
        for key, v in values.items():
            self._series[key].append(v)

    def stop(self) -> None:
        """Take a last sample and stop the thread."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        self.sample()

    def _between(self, name: str, kind: str, t0_ns: int, t1_ns: int) -> float:
        t = np.array(self._times_ns, dtype=np.float64)
        v = np.array(self._series[(name, kind)], dtype=np.float64)
        return float(np.interp(t1_ns, t, v) - np.interp(t0_ns, t, v))

    def cpu_s(self, name: str, t0_ns: int, t1_ns: int) -> float:
        """Return the CPU seconds ``name`` used between two ``time.time_ns`` instants."""
        return self._between(name, 'cpu', t0_ns, t1_ns)

    def wait_s(self, name: str, t0_ns: int, t1_ns: int) -> float:
        """Return the run-queue wait seconds of ``name`` between two instants."""
        return self._between(name, 'wait', t0_ns, t1_ns)

    def percent_of_core(self, t0_ns: int, t1_ns: int, kind: str = 'cpu') -> Dict[str, float]:
        """Return ``{name: CPU (or run-queue wait) % of one core}`` between two instants."""
        wall_s = (t1_ns - t0_ns) * 1e-9
        return {name: round(100.0 * self._between(name, kind, t0_ns, t1_ns) / wall_s, 1)
                for name in self.pids}


@dataclass
class LegMessages:
    """Ticks and publish times (ns, system clock) of one leg's states in a bag.

    ``step_ticks``: the ticks of the states a model tick made (``LegState.stepped``; tick 0
    and a waiting leg's repeats are not), sorted.
    """

    state_ticks: npt.NDArray[np.int64]
    state_publish_ns: npt.NDArray[np.int64]
    step_ticks: npt.NDArray[np.int64]


def read_leg_messages(mcap_path: Path, legs: Iterable[str],
                      namespace: str = '') -> Dict[str, LegMessages]:
    """Return :class:`LegMessages` of every leg of ``namespace``, read from the MCAP file."""
    from mcap.reader import make_reader
    from rclpy.serialization import deserialize_message

    from coordinator_msgs.msg import LegState
    from leg_controller.topics import resolve, state_topic

    legs = list(legs)
    topic_of = {resolve(state_topic(leg), namespace): leg for leg in legs}
    rows: Dict[str, List[Tuple[int, int]]] = {leg: [] for leg in legs}
    steps: Dict[str, List[int]] = {leg: [] for leg in legs}
    with open(mcap_path, 'rb') as stream:
        for _schema, channel, message in make_reader(stream).iter_messages(
                topics=list(topic_of), log_time_order=False):
            leg = topic_of[channel.topic]
            msg = deserialize_message(message.data, LegState)
            rows[leg].append((int(msg.tick), int(message.publish_time)))
            if msg.stepped:
                steps[leg].append(int(msg.tick))
    out = {}
    for leg in legs:
        s = np.array(sorted(rows[leg]), dtype=np.int64).reshape(-1, 2)
        out[leg] = LegMessages(s[:, 0], s[:, 1], np.array(sorted(steps[leg]), dtype=np.int64))
    return out


def gaps_by_phase(ticks: npt.NDArray[np.int64], publish_ns: npt.NDArray[np.int64],
                  t0_ns: int, t1_ns: int) -> Dict[str, int]:
    """Return how many ticks are missing inside ``ticks`` (sorted), by when the gap began.

    A gap is dated by the publish time of the message just before it: ``before_window``
    (start-up), ``in_window`` (``t0_ns..t1_ns``) or ``after_window`` (shutdown).
    """
    out = {'before_window': 0, 'in_window': 0, 'after_window': 0}
    if ticks.size < 2:
        return out
    missing = np.diff(ticks) - 1
    for i in np.flatnonzero(missing > 0):
        t = int(publish_ns[i])
        key = 'before_window' if t < t0_ns else ('in_window' if t <= t1_ns else 'after_window')
        out[key] += int(missing[i])
    return out


def percentile(values: Sequence[float], q: float) -> Optional[float]:
    """Return the ``q``-th centile (0..100) of ``values``, None when empty."""
    if len(values) == 0:
        return None
    return float(np.percentile(np.asarray(values, dtype=np.float64), q))


def median(values: Sequence[float]) -> Optional[float]:
    """Return the median of the finite ``values``, None when there is none."""
    finite = [float(v) for v in values if v is not None and np.isfinite(v)]
    return float(np.median(finite)) if finite else None


def rounded(value: Optional[float], digits: int = 1) -> Optional[float]:
    """Return ``value`` rounded, None (JSON null) for None or non-finite."""
    if value is None or not np.isfinite(value):
        return None
    return round(float(value), digits)
