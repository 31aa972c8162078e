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

"""How a node process runs (leg_controller.nodes.main) and what a realtime leg refuses.

Every rclpy ``main`` goes through ``run_node``: a node process started with SIGINT ignored
(a background job) still stops on SIGINT or SIGTERM, flushes and exits 0 without a
traceback. A realtime leg whose ``dt_s`` differs from ``1 / rate_hz`` refuses to start,
in-process, as a process and behind ``hexapod run``, naming both values.
"""

import os
from pathlib import Path
import signal
import subprocess
import sys

import pytest
from rclpy.parameter import Parameter

from leg_controller.app.options import RunError, RunOptions
from leg_controller.model.params import ParameterError
from leg_controller.nodes.main import parameter_argument, params_files, resolve_executor

pytestmark = pytest.mark.node


def test_arguments_are_found_in_the_ros_arguments():
    argv = ['x', '--executor', 'auto', '--ros-args', '-p', 'leg:=R3', '-pmode:=realtime',
            '--params-file', 'a.yaml', '--params-file', 'b.yaml']
    assert parameter_argument(argv, 'leg') == 'R3'
    assert parameter_argument(argv, 'mode') == 'realtime'
    assert parameter_argument(argv, 'rate_hz') is None
    assert params_files(argv) == ['a.yaml', 'b.yaml']
    assert resolve_executor('auto') == 'events' and resolve_executor('single') == 'single'


def test_a_realtime_leg_refuses_a_dt_s_that_is_not_its_tick(context):
    from leg_controller.nodes.leg_node import LegControllerNode

    def leg(**values):
        return LegControllerNode('L1', context=context, parameter_overrides=[
            Parameter(k, value=v) for k, v in values.items()])

    with pytest.raises(ParameterError) as err:
        leg(mode='realtime', rate_hz=100.0, dt_s=0.005)
    text = str(err.value)
    assert "'dt_s' = 0.005" in text and '1 / rate_hz = 0.01' in text
    assert 'remove dt_s from the params file' in text and 'rate_hz to 200.0' in text
    for values, dt in (({'mode': 'realtime', 'rate_hz': 100.0}, 0.01),  # no dt_s: the tick
                       ({'mode': 'realtime', 'rate_hz': 200.0, 'dt_s': 0.005}, 0.005),
                       ({'mode': 'lockstep', 'rate_hz': 100.0, 'dt_s': 0.005}, 0.005)):
        node = leg(**values)
        try:
            assert node.controller.params.dt_s == dt
            assert node.get_parameter('dt_s').value == dt  # what it uses, as it says
        finally:
            node.destroy_node()


def _params_file(tmp_path: Path, dt_s: float) -> Path:
    path = tmp_path / 'params.yaml'
    path.write_text(f'/**:\n  ros__parameters:\n    dt_s: {dt_s}\n', encoding='utf-8')
    return path


def test_a_realtime_leg_process_with_a_wrong_dt_s_exits_1_naming_both(tmp_path):
    path = _params_file(tmp_path, 0.005)
    done = subprocess.run(
        [sys.executable, '-m', 'leg_controller.nodes.leg_node', '--ros-args', '-p',
         'leg:=L1', '-p', 'mode:=realtime', '-p', 'rate_hz:=50.0', '--params-file',
         str(path)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 1, done.stderr[-2000:]
    assert "leg_node: parameter 'dt_s' = 0.005 differs from 1 / rate_hz = 0.02" in done.stderr
    assert 'Traceback' not in done.stderr


def test_hexapod_run_refuses_it_before_anything_starts(tmp_path):
    from leg_controller.app.bringup import run_graph

    opts = RunOptions(params_file=_params_file(tmp_path, 0.005), mode='realtime',
                      rate_hz=100.0, duration_s=1.0, out_dir=tmp_path / 'bag')
    with pytest.raises(RunError, match=r"leg_L1: parameter 'dt_s' = 0.005 differs from "
                                       r'1 / rate_hz = 0.01 .*or --rate-hz'):
        run_graph(opts)
    assert not (tmp_path / 'bag').exists()
    # the same file at the matching rate passes that check (and lockstep uses dt_s)
    from leg_controller.runtime.realtime import realtime_dt_s
    assert realtime_dt_s(200.0, 0.005) == 0.005


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_a_node_process_started_with_sigint_ignored_stops_on_it_and_exits_0(tmp_path, sig):
    """The recorder (run_node) exits 0 with a closed bag; no traceback on stderr."""
    code = ('import signal, sys\n'
            'signal.signal(signal.SIGINT, signal.SIG_IGN)\n'  # inherited ignored
            'from leg_controller.nodes.recorder import main\n'
            'sys.exit(main(sys.argv))\n')
    bag = tmp_path / 'bag'
    env = dict(os.environ, PYTHONUNBUFFERED='1')
    proc = subprocess.Popen([sys.executable, '-c', code, '--ros-args', '-p',
                             f'output:={bag}'], env=env, stderr=subprocess.PIPE, text=True)
    try:
        deadline_lines = []
        for line in proc.stderr:  # the recorder says where its bag is once it runs
            deadline_lines.append(line)
            if 'recording' in line or 'bag' in line:
                break
        proc.send_signal(sig)
        _out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    err = ''.join(deadline_lines) + err
    assert proc.returncode == 0, err[-2000:]
    assert 'Traceback' not in err
    assert (bag / 'metadata.yaml').exists()
