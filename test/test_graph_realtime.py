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

"""Multi-process graph in realtime: walking, a killed leg, and its return.

Six ``leg_node`` processes at 200 Hz: after the first 3 s adjacent ipsilateral legs never
swing together (see ``MAX_OVERLAPS``); a leg killed with SIGKILL is reported absent by its
neighbours within ``neighbour_timeout_s`` (their Influence messages say so) while they
keep walking; the restarted leg rejoins and coordination returns within 3 of its steps.
The observer listens to the six state topics and to ``/diagnostics`` only (legs report a
neighbour's absence or return there at once), so that it adds as little load as possible
to a 2-core machine.
"""

import os
import signal
import time
from typing import Dict, List, Tuple

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import pytest

from coordinator_msgs.msg import LegState
from leg_controller.bringup import Graph
from leg_controller.model import LEGS
from leg_controller.model.params import Params
from leg_controller.qos import DIAGNOSTICS_QOS, LEG_STATE_QOS
from leg_controller.topics import DIAGNOSTICS, state_topic

RATE_HZ = 200.0
TIMEOUT_S = 0.25
IPSI = (('L1', 'L2'), ('L2', 'L3'), ('R1', 'R2'), ('R2', 'R3'))
MAX_OVERLAPS = 0
"""Overlapping ipsilateral swings allowed in the 7 s after the first 3 s, all four pairs.

None, as the issue asks and as the reference simulator makes at this speed. This 2-core VM
stalls all processes for 20-150 ms about once a second (a bare 5 ms sleep loop shows it),
and the model itself answers a 100-200 ms shift of one leg against the others with
overlapping swings (bench/bench_stall.py). Realtime legs therefore pace themselves
(model.scheduling.realtime_steps): nominal ticks, never more than 2 ahead of a present
neighbour, catching up after a stall; and each tick takes its neighbours' newest states
itself (nodes/polling.py). Run counts (and the machine load they were measured at) are in
README "Known limits"; bench/loop_realtime_test.py repeats this test.
"""


def start_leg(graph: Graph, leg: str) -> None:
    """Start ``leg`` with ``leg_node``'s defaults (the product's, transport included).

    Its output goes to its own log file (``Graph(log_dir=...)``), quoted by :func:`logs`.
    """
    graph.start_node('leg_node', f'leg_{leg}', {
        'leg': leg, 'mode': 'realtime', 'rate_hz': RATE_HZ, 'neighbour_timeout_s': TIMEOUT_S})


def logs(graph: Graph, *legs: str) -> str:
    """Return the last lines of the logs of ``legs`` (for an assertion message)."""
    return '\n'.join(f'--- leg_{leg}.log:\n{graph.tail(f"leg_{leg}", 8)}' for leg in legs)


def stamp_s(msg) -> float:  # noqa: ANN001
    """Return a message's header stamp in s: when the leg computed it (system clock).

    The observer may itself be starved on a loaded machine and receive messages in bursts,
    so the timeline is the legs' own, not the observer's receive times.
    """
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def now_s() -> float:
    """Return the system clock in s (what the legs stamp with)."""
    return time.time()


class Collector:
    """Stamps and phases of every leg, and the presence each leg reports (observer)."""

    def __init__(self, node) -> None:  # noqa: ANN001
        self.states: Dict[str, List[Tuple[float, int, int]]] = {leg: [] for leg in LEGS}
        self.presence: Dict[str, List[Tuple[float, Dict[str, bool]]]] = {
            leg: [] for leg in LEGS}
        self._subs = [node.create_subscription(
            LegState, state_topic(leg), self._on_state, LEG_STATE_QOS) for leg in LEGS]
        self._subs.append(node.create_subscription(
            DiagnosticArray, DIAGNOSTICS, self._on_diagnostics, DIAGNOSTICS_QOS))

    def _on_state(self, msg: LegState) -> None:
        self.states[msg.leg].append((stamp_s(msg), int(msg.tick), int(msg.phase)))

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name.startswith('leg_controller: leg_'):
                leg = status.name.rsplit('_', 1)[-1]
                values = {kv.key: kv.value for kv in status.values}
                flags = {role: values[f'{role}_present'] == 'true'
                         for role in ('rostral', 'caudal', 'contra')
                         if f'{role}_present' in values}
                self.presence[leg].append((stamp_s(msg), flags))

    def phases_on_grid(self, t0: float, t1: float, step: float) -> np.ndarray:
        """Latest phase of each leg at each grid time, shape (K, 6)."""
        grid = np.arange(t0, t1, step)
        out = np.zeros((grid.size, 6), dtype=np.uint8)
        for i, leg in enumerate(LEGS):
            data = np.array(self.states[leg])
            if data.size == 0:
                continue
            idx = np.searchsorted(data[:, 0], grid, side='right') - 1
            ok = idx >= 0
            out[ok, i] = data[idx[ok], 2].astype(np.uint8)
        return out

    def ticks_per_s(self, t0: float, t1: float) -> Dict[str, float]:
        """Return the ticks each leg advanced per second of its stamps in ``[t0, t1]``."""
        out = {}
        for leg, data in self.states.items():
            inside = [k for t, k, _ph in data if t0 <= t <= t1]
            out[leg] = round((max(inside) - min(inside)) / (t1 - t0), 1) if inside else 0.0
        return out

    def swing_onsets(self, leg: str, after: float) -> List[float]:
        data = self.states[leg]
        return [t for (t, _k, ph), (_t0, _k0, ph0) in zip(data[1:], data[:-1])
                if ph == 1 and ph0 == 0 and t >= after]


def overlaps(phases: np.ndarray, a: str, b: str, min_samples: int = 3) -> int:
    both = (phases[:, LEGS.index(a)] == 1) & (phases[:, LEGS.index(b)] == 1)
    padded = np.concatenate([[0], both.astype(np.int8), [0]])
    d = np.diff(padded)
    return int(np.sum((np.flatnonzero(d == -1) - np.flatnonzero(d == 1)) >= min_samples))


@pytest.fixture
def graph(tmp_path):
    with Graph(log_dir=tmp_path) as g:
        yield g


def start_walking(graph: Graph) -> Collector:
    """Start the observer and the six legs; return the observer once it hears them all."""
    col = Collector(graph.create_node('realtime_test_observer'))
    for leg in LEGS:
        start_leg(graph, leg)
    assert graph.spin_until(lambda: all(col.states[leg] for leg in LEGS), 60.0), \
        f'legs heard: {[leg for leg in LEGS if col.states[leg]]}'
    return col


def test_realtime_walk_kill_and_rejoin(graph):
    col = start_walking(graph)
    t0 = now_s()
    graph.spin_for(10.0)
    t_end = now_s() - 0.3
    walk = col.phases_on_grid(t0 + 3.0, t_end, 1.0 / RATE_HZ)
    counts = {f'{a}-{b}': overlaps(walk, a, b) for a, b in IPSI}
    rates = col.ticks_per_s(t0 + 3.0, t_end)
    assert sum(counts.values()) <= MAX_OVERLAPS, f'ipsilateral overlaps: {counts}'
    # the legs keep the clock: every tick is 1 / RATE_HZ of model time
    assert min(rates.values()) >= 0.99 * RATE_HZ, f'ticks/s reached: {rates}'
    for leg in LEGS:
        assert len(col.swing_onsets(leg, t0 + 3.0)) >= 8, \
            f'{leg} is not stepping (ticks/s: {rates})'

    # --- kill L2: its neighbours L1 (caudal), L3 (rostral), R2 (contra) report it absent
    graph.kill('leg_L2', signal.SIGKILL)
    t_kill = now_s()
    graph.spin_for(2.0)
    last_l2 = col.states['L2'][-1][0]
    role_of_l2 = {'L1': 'caudal', 'L3': 'rostral', 'R2': 'contra'}
    for leg, role in role_of_l2.items():
        absent_at = [t for (t, f) in col.presence[leg] if t > last_l2 and not f[role]]
        assert absent_at, f'{leg} never reported L2 absent\n{logs(graph, leg)}'
        # reported within the timeout (plus scheduling slack of a loaded 2-core machine)
        assert absent_at[0] - last_l2 <= TIMEOUT_S + 0.3, \
            f'{leg}: {absent_at[0] - last_l2:.3f} s\n{logs(graph, leg)}'
        assert len(col.swing_onsets(leg, t_kill + 0.5)) >= 2, \
            f'{leg} stopped walking\n{logs(graph, leg)}'

    # --- restart L2: it rejoins, neighbours see it, coordination returns within 3 steps
    n_before = len(col.states['L2'])
    graph.restart('leg_L2')
    assert graph.spin_until(lambda: len(col.states['L2']) > n_before, 60.0)
    t_back = col.states['L2'][n_before][0]
    # Rejoined = every neighbour reports L2 present again and L2 reports them all present
    # (discovering the new process takes 0 to ~2.5 s on localhost), and it stays so.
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

    assert graph.spin_until(all_rejoined, 15.0), \
        f'L2 not seen again by all: {rejoined}\n{logs(graph, *role_of_l2, "L2")}'
    t_rejoin = max(rejoined.values())
    graph.spin_for(4.0)
    for leg, role in role_of_l2.items():
        later = [f[role] for (t, f) in col.presence[leg] if t >= rejoined[leg]]
        # connected at the end, and (a momentary stall of the fresh process aside) all along
        assert later[-1] and sum(later) >= 0.8 * len(later), \
            f'{leg} about L2: {later}\n{logs(graph, leg, "L2")}'
    onsets = col.swing_onsets('L2', t_rejoin)
    assert len(onsets) >= 5, \
        f'L2 does not step after it rejoined (ticks/s: {col.ticks_per_s(t_rejoin, now_s())})'
    after = col.phases_on_grid(onsets[2], now_s() - 0.3, 1.0 / RATE_HZ)
    counts = {f'{a}-{b}': overlaps(after, a, b) for a, b in IPSI}
    assert sum(counts.values()) <= MAX_OVERLAPS, f'after the 3rd step of L2: {counts}'
    assert t_rejoin - t_back < 10.0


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


def test_realtime_freeze_and_resume(graph):
    """SIGSTOP a leg for 0.5 s and for 2 s: afterwards nobody live is taken for absent.

    A frozen leg hears nothing while it is stopped; when it resumes, its neighbours' states
    of the freeze are not queued for it (best-effort depth-1 subscriptions, qos.py) and its
    own stall does not count as their silence (model.scheduling.NeighbourWatch). Its
    neighbours find it absent while it is stopped (it is) and present again after it.
    No leg makes a stance shorter than ``min_stroke_mm / vr`` (the model's lift-off cap).
    """
    col = start_walking(graph)
    t0 = now_s()
    graph.spin_for(5.0)
    l2_pid = graph.pids()['leg_L2']
    role_of_l2 = {'L1': 'caudal', 'L3': 'rostral', 'R2': 'contra'}
    for freeze_s in (0.5, 2.0):
        os.kill(l2_pid, signal.SIGSTOP)
        graph.spin_for(freeze_s)
        os.kill(l2_pid, signal.SIGCONT)
        t_cont = now_s()
        graph.spin_for(3.0)
        for leg in LEGS:
            for t, flags in col.presence[leg]:
                if t <= t_cont:
                    continue
                live = {r: ok for r, ok in flags.items()
                        if not (leg in role_of_l2 and r == role_of_l2[leg])}
                assert all(live.values()), \
                    f'after a {freeze_s} s freeze of L2, {leg} reported {flags} at ' \
                    f'{t - t_cont:.3f} s\n{logs(graph, leg, "L2")}'
        for leg, role in role_of_l2.items():
            back = [t - t_cont for t, f in col.presence[leg] if t > t_cont and f[role]]
            assert back and back[0] < 1.0, f'{leg} did not hear L2 again: {back[:1]}'
    vr_mm_s = {leg: Params().retraction_velocity_mm_s(leg) for leg in LEGS}
    for leg in LEGS:
        shortest = min(stance_ticks(col, leg, t0 + 3.0), default=None)
        assert shortest is not None, f'{leg} made no complete stance'
        minimum = Params().min_stroke_mm / vr_mm_s[leg] * RATE_HZ
        assert shortest >= minimum - 1, f'{leg}: a stance of {shortest} ticks < {minimum:.1f}'
