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

"""Multi-process graph: six leg processes in lockstep equal the reference simulator.

``hexapod run --mode lockstep`` starts six ``leg_node`` processes and the recorder; the bag
is read with the independent ``rosbags`` library (not the project's reader) and every
LegState of every tick 0..2000 must equal ``simulate(...)`` bit for bit. Two graphs in
different namespaces on one domain, run at the same time from different starts, must each
equal their own simulation (a leg hearing the other graph would break that at once), read
with ``rosbags`` and with the project's reader, which finds the namespace by itself.
"""

import io
import os
from pathlib import Path
import signal
import subprocess
import sys

import numpy as np
import pytest

from leg_controller.bag.reader import read_bag, trajectory_from_bag
from leg_controller.model import Params, random_initial_positions, simulate
from bag_rig import assert_bag_equals_simulation  # noqa: I100,I201 - a helper of the tests

pytestmark = pytest.mark.graph

TICKS = 2000
NAMESPACED_TICKS = 500
"""Ticks of each of the two concurrent namespaced graphs (short: two graphs share 2 cores)."""


def run_command(out: Path, x0: np.ndarray, ticks: int, extra: tuple = ()) -> list:
    return [sys.executable, '-m', 'leg_controller.cli', 'run', '--mode', 'lockstep',
            '--ticks', str(ticks), '--initial=' + ','.join(repr(float(v)) for v in x0),
            '--out', str(out), '--no-summary', *extra]


def run_lockstep(tmp_path: Path, x0: np.ndarray, extra: tuple = ()) -> Path:
    out = tmp_path / 'bag'
    proc = subprocess.run(run_command(out, x0, TICKS, extra), capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert f'bag: {out}' in proc.stdout
    return out


def test_six_processes_equal_simulator_from_random_start(tmp_path):
    x0 = random_initial_positions(Params(), 1, seed=2026)[0]
    assert_bag_equals_simulation(run_lockstep(tmp_path, x0), x0)


def test_single_process_equals_simulator_from_fig5_start(tmp_path):
    x0 = np.array([6.0, -1.0, -8.0, 5.8, -1.2, -8.2])  # right legs 0.2 mm behind the left
    assert_bag_equals_simulation(run_lockstep(tmp_path, x0, ('--single-process',)), x0)


@pytest.mark.alone
def test_a_stalled_recorder_loses_nothing_in_lockstep(tmp_path):
    """The recorder stopped (SIGSTOP) while the legs run far ahead: the bag is still whole.

    Lockstep legs do not wait for the recorder, so while it is stopped they run on; here
    until they are 1500 ticks past where it stopped, more than the 1000 messages a
    writer used to keep for an unacknowledging reader (ticks were lost then and the run
    waited out its drain timeout). The legs and the monitor run in this process
    (``single_process``); a timer of the monitor, spun with the graph, watches its tick and
    stops and continues the recorder process.
    """
    from leg_controller.app.bringup import run_graph
    from leg_controller.app.options import RunOptions
    from leg_controller.nodes.qos import LOCKSTEP_HISTORY_DEPTH

    ticks, stop_at, ahead = 3000, 200, LOCKSTEP_HISTORY_DEPTH + 500
    x0 = random_initial_positions(Params(), 1, seed=7)[0]
    seen = {}

    def on_ready(graph):
        pid, monitor = graph.pids()['recorder'], graph.node('hexapod_monitor')
        seen['pid'] = pid

        def step() -> None:
            # a timer of the in-process monitor, run by the graph's own spin: stop the
            # recorder at ``stop_at``, continue it once the legs are ``ahead`` further on
            tick = monitor.min_tick()
            if 'stopped_at' not in seen and tick >= stop_at:
                os.kill(pid, signal.SIGSTOP)
                seen['stopped_at'] = tick
            elif 'stopped_at' in seen and 'continued_at' not in seen \
                    and tick >= seen['stopped_at'] + ahead:
                os.kill(pid, signal.SIGCONT)
                seen['continued_at'] = tick

        seen['timer'] = monitor.create_timer(0.005, step)

    try:
        result = run_graph(RunOptions(mode='lockstep', ticks=ticks, out_dir=tmp_path / 'bag',
                                      initial_positions_mm=tuple(x0), single_process=True),
                           stream=io.StringIO(), on_ready=on_ready)
    finally:
        if 'stopped_at' in seen and 'continued_at' not in seen:
            os.kill(seen['pid'], signal.SIGCONT)  # never leave a stopped process behind
    assert seen['continued_at'] - seen['stopped_at'] >= ahead, seen
    assert seen['continued_at'] < ticks, seen  # the recorder ran again before the end
    assert min(result.ticks.values()) == ticks
    assert_bag_equals_simulation(tmp_path / 'bag', x0, ticks)


def test_two_namespaced_graphs_on_one_domain_do_not_hear_each_other(tmp_path):
    starts = dict(zip(('hexapod_a', 'hexapod_b'),
                      random_initial_positions(Params(), 2, seed=12)))
    procs = {ns: subprocess.Popen(
        run_command(tmp_path / ns, x0, NAMESPACED_TICKS, ('--namespace', ns)),
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        for ns, x0 in starts.items()}
    try:
        for proc in procs.values():
            out, _ = proc.communicate(timeout=300)
            assert proc.returncode == 0, out
    finally:
        for proc in procs.values():
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    for ns, x0 in starts.items():
        assert_bag_equals_simulation(tmp_path / ns, x0, NAMESPACED_TICKS, '/' + ns)
        # the project's reader finds the graph's namespace by itself, and reads the same
        bag = read_bag(tmp_path / ns)
        assert bag.leg_namespace() == '/' + ns
        ref = simulate(Params(), steps=NAMESPACED_TICKS, initial_positions=x0)
        assert np.array_equal(trajectory_from_bag(bag).position, ref.position)


@pytest.mark.parametrize('args, words', [
    (['--ticks', '0'], ['--ticks', 'positive whole number']),
    (['--initial', '1,2,3'], ['--initial', 'expected 6 values']),
    (['--params', 'no/such.yaml', '--ticks', '5'], ['cannot read params file']),
    (['--namespace', '9lives', '--ticks', '5'], ['--namespace', 'must start with a letter']),
])
def test_run_rejects_bad_options(tmp_path, args, words):
    proc = subprocess.run([sys.executable, '-m', 'leg_controller.cli', 'run', *args,
                           '--out', str(tmp_path / 'b')], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2
    assert 'Traceback' not in proc.stderr
    for w in words:
        assert w in proc.stderr
