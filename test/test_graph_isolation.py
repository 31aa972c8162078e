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

"""Multi-process: a second ``hexapod run`` on a walking graph's domain and namespace refuses.

One lockstep graph walks (six legs in one process, no recorder: light on 2 cores); once its
legs publish (seen by an observer node: no sleep), ``hexapod run`` on the same domain and
namespace must exit 4 naming the domain, the nodes it found and the options to choose
another graph, having started nothing (its ``--out`` is not left behind); the same command
with another ``--namespace`` (and no recorder, to be quick) runs to its end (exit 0) next
to the first graph, which walks
on undisturbed and ends with 130 on SIGINT.
"""

import os
import signal
import subprocess
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor

from leg_controller.topics import state_topic


def hexapod_run(*args):
    return [sys.executable, '-m', 'leg_controller.cli', 'run', '--mode', 'lockstep',
            '--no-summary', *args]


def test_a_second_run_on_the_same_domain_and_namespace_refuses_another_namespace_runs(
        tmp_path, context):
    first = subprocess.Popen(hexapod_run('--single-process', '--no-record', '--ticks',
                                         '100000000'),
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    observer = rclpy.create_node('isolation_observer', context=context)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(observer)
    try:
        topic = '/' + state_topic('R3')
        deadline = time.monotonic() + 60.0
        while observer.count_publishers(topic) < 1 and first.poll() is None \
                and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        assert observer.count_publishers(topic) == 1, 'the first graph did not come up'

        started = time.monotonic()
        second = subprocess.run(hexapod_run('--ticks', '50', '--out', str(tmp_path / 'second')),
                                capture_output=True, text=True, timeout=120)
        refused_after_s = time.monotonic() - started
        assert second.returncode == 4, second.stdout + second.stderr
        domain = os.environ['ROS_DOMAIN_ID']
        assert f'another graph runs on ROS domain {domain}, namespace /: found' in second.stderr
        for leg in ('L1', 'L2', 'L3', 'R1', 'R2', 'R3'):
            assert f'/leg_{leg}' in second.stderr
        assert '(another hexapod run, pid' in second.stderr   # the first one's claim
        assert '--domain-id N' in second.stderr and '--namespace NAME' in second.stderr
        assert not (tmp_path / 'second').exists(), 'the refused run left its bag directory'
        assert 'Traceback' not in second.stderr

        third = subprocess.run(hexapod_run('--ticks', '50', '--namespace', 'robot2',
                                           '--no-record'),
                               capture_output=True, text=True, timeout=180)
        assert third.returncode == 0, third.stdout + third.stderr
        assert 'ticks reached: L1 50, L2 50, L3 50, R1 50, R2 50, R3 50' in third.stdout
        assert first.poll() is None, 'the first graph stopped'
        print(f'refused after {refused_after_s:.2f} s (process start included)')
    finally:
        ex.shutdown()
        observer.destroy_node()
        if first.poll() is None:
            first.send_signal(signal.SIGINT)
        out, err = first.communicate(timeout=60)
    assert first.returncode == 130, out + err
