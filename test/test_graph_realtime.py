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

"""Multi-process graph in realtime: walking, a killed leg, and its return; freezes.

Six ``leg_node`` processes at 200 Hz with the product's defaults (transport included) and
the recorder, as ``hexapod run --mode realtime`` runs them: after the first 3 s adjacent
ipsilateral legs never swing together and every leg reaches at least 99 % of
``rate_hz * duration`` ticks; a middle leg killed with SIGKILL is reported absent by its
neighbours within ``neighbour_timeout_s`` + 50 ms while the other legs keep walking, and
the restarted leg is coordinated from its third step after it hears all its neighbours.

The observer costs the graph as little as possible on a 2-core machine: it reads the six
state topics every 50 ms (``bench/graph_observer.py``: one wake-up, not one per message)
and listens to ``/diagnostics`` (legs report a neighbour's absence or return there at
once). Next to the legs runs a bare rclpy node that only wakes on a 200 Hz timer
(``bench/timer_peer.py``): when the legs fall behind the clock, the failure says how many
wake-ups per second the machine gave that bare node and how long the legs waited for a CPU
in the same window, so that a machine that could not give the CPU is told apart from a
graph that lost it.
"""

import os
import signal
import sys
import time
from typing import Any, Dict, List

import numpy as np
import pytest

from leg_controller.app.graph import Graph
from leg_controller.model import LEGS
from leg_controller.model.params import Params
from leg_controller.model.topology import neighbours

BENCH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'bench')
sys.path.insert(0, BENCH)
from graph_observer import Collector, now_s  # noqa: E402,I100,I202
from graph_probe import process_cpu_s, process_runqueue_wait_s  # noqa: E402

pytestmark = [pytest.mark.graph, pytest.mark.alone]

RATE_HZ = 200.0
TIMEOUT_S = 0.25
"""``neighbour_timeout_s`` of the legs (the product's default)."""
REPORT_SLACK_S = 0.05
"""An absence is reported within ``TIMEOUT_S`` + this of the dead leg's last state."""
IPSI = (('L1', 'L2'), ('L2', 'L3'), ('R1', 'R2'), ('R2', 'R3'))
MAX_OVERLAPS = 0
"""Overlapping ipsilateral swings allowed in the 7 s after the first 3 s, all four pairs.

None, as the reference simulator makes at this speed. This 2-core VM stalls all processes
for 20-150 ms about once a second, and the model itself answers a 100-200 ms shift of one
leg against the others with overlapping swings (bench/bench_stall.py). Realtime legs
therefore pace themselves (model.scheduling.realtime_steps): nominal ticks, never more than
a few ahead of a present neighbour, catching up after a stall. Run counts (and the machine
load they were measured at) are in README "Known limits"; tools/loop_realtime_test.py
repeats this test.
"""


def start_leg(graph: Graph, leg: str) -> None:
    """Start ``leg`` with ``leg_node``'s defaults (the product's, transport included).

    Its output goes to its own log file (``Graph(log_dir=...)``), quoted by :func:`logs`.
    """
    graph.start_node('leg_node', f'leg_{leg}', {'leg': leg, 'mode': 'realtime',
                                                'rate_hz': RATE_HZ})


def logs(graph: Graph, *legs: str) -> str:
    """Return the last lines of the logs of ``legs`` (for an assertion message)."""
    return '\n'.join(f'--- leg_{leg}.log:\n{graph.tail(f"leg_{leg}", 8)}' for leg in legs)


class CpuWindow:
    """CPU used and run-queue wait of the graph's processes between two instants.

    Run-queue wait (``/proc/<pid>/task/*/schedstat``, summed over a process's threads):
    time it was ready to run while the cores were busy with other work.
    """

    def __init__(self, graph: Graph) -> None:
        self._pids = dict(graph.pids())
        self._pids['test'] = os.getpid()
        self._t0 = time.monotonic()
        self._cpu0 = {n: process_cpu_s(p) for n, p in self._pids.items()}
        self._wait0 = {n: process_runqueue_wait_s(p) for n, p in self._pids.items()}
        self._load0 = os.getloadavg()[0]

    def report(self) -> str:
        """Return CPU and run-queue wait (% of the window) per process and the load."""
        wall = time.monotonic() - self._t0
        cpu, waits = {}, {}
        for name, pid in self._pids.items():
            for out, before, read in ((cpu, self._cpu0, process_cpu_s),
                                      (waits, self._wait0, process_runqueue_wait_s)):
                now = read(pid)
                if now is not None and before[name] is not None:
                    out[name] = round(100.0 * (now - before[name]) / wall, 1)
        return (f'CPU (% of a core over the {wall:.1f} s window): {cpu}; waited for a CPU '
                f'(%): {waits}; load average {self._load0:.2f} before, '
                f'{os.getloadavg()[0]:.2f} after')


@pytest.fixture
def graph(tmp_path):
    with Graph(log_dir=tmp_path) as g:
        yield g


def start_walking(graph: Graph, bag_dir: Any) -> Collector:
    """Start the observer, the recorder, the bare timer and the six legs.

    Returns the observer once it hears every leg and the bare timer.
    """
    col = Collector(graph.create_node('realtime_test_observer'))
    graph.start_recorder(bag_dir, {'mode': 'realtime', 'dt_s': repr(1.0 / RATE_HZ),
                                   'legs': ' '.join(LEGS), 'tool': 'test_graph_realtime'})
    assert graph.spin_until(lambda: col.recorder is not None, 60.0), 'no recorder status'
    graph.start('bare_timer', [sys.executable, os.path.join(BENCH, 'timer_peer.py'),
                               repr(RATE_HZ)])
    for leg in LEGS:
        start_leg(graph, leg)
    assert graph.spin_until(lambda: all(col.states[leg] for leg in LEGS) and col.bare, 60.0), \
        f'legs heard: {[leg for leg in LEGS if col.states[leg]]}, bare timer: {bool(col.bare)}'
    return col


def assert_keeps_the_clock(col: Collector, cpu: CpuWindow, t0: float, t1: float) -> None:
    """Every leg reached >= 99 % of the clock's ticks in ``[t0, t1]`` (says why if not)."""
    rates = col.ticks_per_s(t0, t1)
    if min(rates.values()) < 0.99 * RATE_HZ:
        bare = col.bare_per_s(t0, t1)
        verdict = (f'the machine delayed even a bare {RATE_HZ:g} Hz timer node in the same '
                   f'window: it woke only {bare} times/s'
                   if bare < 0.99 * RATE_HZ else
                   f'a bare {RATE_HZ:g} Hz timer node kept the clock ({bare} wake-ups/s) in '
                   'the same window')
        pytest.fail(f'ticks/s reached {rates}, fewer than 99 % of {RATE_HZ:g}; {verdict}; '
                    f'{cpu.report()}')


def overlaps(phases: np.ndarray, a: str, b: str, min_samples: int = 3) -> int:
    both = (phases[:, LEGS.index(a)] == 1) & (phases[:, LEGS.index(b)] == 1)
    padded = np.concatenate([[0], both.astype(np.int8), [0]])
    d = np.diff(padded)
    return int(np.sum((np.flatnonzero(d == -1) - np.flatnonzero(d == 1)) >= min_samples))


def test_realtime_walk_kill_and_rejoin(graph, tmp_path):
    col = start_walking(graph, tmp_path / 'bag')
    t0 = now_s()
    cpu = CpuWindow(graph)
    graph.spin_for(10.0)
    t_end = now_s() - 0.3
    walk = col.phases_on_grid(t0 + 3.0, t_end, 1.0 / RATE_HZ)
    counts = {f'{a}-{b}': overlaps(walk, a, b) for a, b in IPSI}
    assert sum(counts.values()) <= MAX_OVERLAPS, \
        f'ipsilateral overlaps: {counts}; bare timer node ' \
        f'{col.bare_per_s(t0 + 3.0, t_end)} wake-ups/s; {cpu.report()}'
    # the legs keep the clock: every tick is 1 / RATE_HZ of model time
    assert_keeps_the_clock(col, cpu, t0 + 3.0, t_end)
    for leg in LEGS:
        assert len(col.swing_onsets(leg, t0 + 3.0)) >= 8, \
            f'{leg} is not stepping (ticks/s: {col.ticks_per_s(t0 + 3.0, t_end)})'

    # --- kill L2: its neighbours L1 (caudal), L3 (rostral), R2 (contra) report it absent
    graph.kill('leg_L2', signal.SIGKILL)
    t_kill = now_s()
    cpu = CpuWindow(graph)
    graph.spin_for(2.0)
    last_l2 = col.states['L2'][-1][0]
    role_of_l2 = {'L1': 'caudal', 'L3': 'rostral', 'R2': 'contra'}
    for leg, role in role_of_l2.items():
        absent_at = [t for (t, f) in col.presence[leg] if t > last_l2 and not f[role]]
        assert absent_at, f'{leg} never reported L2 absent\n{logs(graph, leg)}'
        assert absent_at[0] - last_l2 <= TIMEOUT_S + REPORT_SLACK_S, \
            f'{leg}: L2 reported absent {absent_at[0] - last_l2:.3f} s after its last ' \
            f'state; {cpu.report()}\n{logs(graph, leg)}'
    for leg in LEGS:  # the remaining legs keep walking without it
        if leg != 'L2':
            assert len(col.swing_onsets(leg, t_kill + 0.5)) >= 2, \
                f'{leg} stopped walking\n{logs(graph, leg)}'

    # --- restart L2: it rejoins, neighbours see it, coordination from its 3rd step
    n_before = len(col.states['L2'])
    graph.restart('leg_L2')
    assert graph.spin_until(lambda: len(col.states['L2']) > n_before, 60.0)
    t_back = col.states['L2'][n_before][0]
    # Rejoined = every neighbour reports L2 present again and L2 reports them all present
    # (discovering the new process takes seconds on a loaded machine), and it stays so.
    rejoined: Dict[str, float] = {}

    def all_rejoined() -> bool:
        for leg, role in role_of_l2.items():
            seen = [(t, f[role]) for (t, f) in col.presence[leg] if t > t_back]
            first = next((t for t, ok in seen if ok), None)
            if first is None:
                return False
            rejoined[leg] = first
        # ... and L2 hears all of them (discovery is not symmetric: a neighbour may hear
        # the new process seconds before the new process hears it)
        hears = next((t for (t, f) in col.presence['L2'] if t > t_back and all(f.values())
                      and len(f) == 3), None)
        if hears is None:
            return False
        rejoined['L2 hears them'] = hears
        return True

    cpu = CpuWindow(graph)
    assert graph.spin_until(all_rejoined, 15.0), \
        f'L2 not seen again by all: {rejoined}\n{logs(graph, *role_of_l2, "L2")}'
    t_hears = rejoined['L2 hears them']
    graph.spin_for(4.0)
    for leg, role in role_of_l2.items():
        later = [(t, f[role]) for (t, f) in col.presence[leg] if t >= rejoined[leg]]
        # connected at the end, and all along but for true absences (the new L2 published
        # nothing, by its own stamps, in the timeout before the report: a stall of it)
        false = [round(t - t_back, 3) for t, ok in later
                 if not ok and col.published_within('L2', t - TIMEOUT_S, t)]
        assert later[-1][1] and not false, \
            f'{leg} reported the rejoined L2 absent at {false} s after its return ' \
            f'(at the end: {"present" if later[-1][1] else "absent"}); {cpu.report()}\n' \
            f'{logs(graph, leg, "L2")}'
    onsets = col.swing_onsets('L2', t_hears)
    assert len(onsets) >= 5, \
        f'L2 does not step after it heard its neighbours (ticks/s: ' \
        f'{col.ticks_per_s(t_hears, now_s())})'
    after = col.phases_on_grid(onsets[2], now_s() - 0.3, 1.0 / RATE_HZ)
    counts = {f'{a}-{b}': overlaps(after, a, b) for a, b in IPSI}
    assert sum(counts.values()) <= MAX_OVERLAPS, \
        f'from the 3rd step of L2 after it heard all its neighbours: {counts}; ' \
        f'{cpu.report()}'
    assert max(rejoined.values()) - t_back < 10.0


def stance_ticks(col: Collector, leg: str, after: float) -> List[int]:
    """Return the length in ticks (model time) of every complete stance after ``after``."""
    data = [(t, k, ph) for t, k, ph in col.states[leg] if t >= after]
    lengths, down = [], None
    for (_t0, _k0, ph0), (_t, k, ph) in zip(data[:-1], data[1:]):
        if ph0 == 1 and ph == 0:
            down = k
        elif ph0 == 0 and ph == 1 and down is not None:
            lengths.append(k - down)
            down = None
    return lengths


def test_realtime_freeze_and_resume(graph, tmp_path):
    """SIGSTOP a leg for 0.5 s and for 2 s: afterwards nobody live is taken for absent.

    After SIGCONT, every absence a leg reports must be true: the neighbour published
    nothing (by its own stamps, as the observer received them all) in the timeout before
    the report. So the neighbours may report L2 absent until they hear it again, and a leg
    that the machine itself starved for longer than the timeout is absent by definition;
    any other absence report fails the test.

    A frozen leg hears nothing while it is stopped; when it resumes, its neighbours' states
    of the freeze are not queued for it (best-effort depth-1 subscriptions, qos.py) and its
    own stall does not count as their silence (model.scheduling.NeighbourWatch). Its
    neighbours find it absent while it is stopped (it is) and present again after it.
    No leg makes a stance shorter than ``min_stroke_mm / vr`` (the model's lift-off cap).
    """
    col = start_walking(graph, tmp_path / 'bag')
    t0 = now_s()
    graph.spin_for(5.0)
    l2_pid = graph.pids()['leg_L2']
    role_of_l2 = {'L1': 'caudal', 'L3': 'rostral', 'R2': 'contra'}
    for freeze_s in (0.5, 2.0):
        cpu = CpuWindow(graph)
        os.kill(l2_pid, signal.SIGSTOP)
        graph.spin_for(freeze_s)
        os.kill(l2_pid, signal.SIGCONT)
        t_cont = now_s()
        graph.spin_for(3.0)
        for leg in LEGS:
            for t, flags in col.presence[leg]:
                if t <= t_cont:
                    continue
                # Absent is the truth for a neighbour that published nothing for the whole
                # timeout before the report (L2 just after SIGCONT, or any leg the machine
                # starved that long); of a neighbour that published meanwhile, it is false.
                false = [r for r, ok in flags.items() if not ok
                         and col.published_within(neighbours(leg)[r], t - TIMEOUT_S, t)]
                assert not false, \
                    f'after a {freeze_s} s freeze of L2, {leg} reported {flags} at ' \
                    f'{t - t_cont:.3f} s, but {[neighbours(leg)[r] for r in false]} ' \
                    f'published within the {TIMEOUT_S} s before; {cpu.report()}\n' \
                    f'{logs(graph, *sorted({leg, "L2"}))}'
        for leg, role in role_of_l2.items():
            back = [t - t_cont for t, f in col.presence[leg] if t > t_cont and f[role]]
            assert back and back[0] < 1.0, f'{leg} did not hear L2 again: {back[:1]}'
    vr_mm_s = {leg: Params().retraction_velocity_mm_s(leg) for leg in LEGS}
    for leg in LEGS:
        shortest = min(stance_ticks(col, leg, t0 + 3.0), default=None)
        assert shortest is not None, f'{leg} made no complete stance'
        minimum = Params().min_stroke_mm / vr_mm_s[leg] * RATE_HZ
        assert shortest >= minimum - 1, f'{leg}: a stance of {shortest} ticks < {minimum:.1f}'
