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
to the first graph, which walks on undisturbed; the first graph, started with SIGINT
ignored (as a non-interactive shell starts a background job), still ends with exit 130 on
SIGINT. A lockstep leg process that gets a neighbour's
tick twice exits with ``EXIT_TICK_CONFLICT`` and says why.
"""

import os
import signal
import subprocess
import sys
import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor

from coordinator_msgs.msg import LegState
from leg_controller.nodes.leg_node import EXIT_TICK_CONFLICT
from leg_controller.nodes.qos import LEG_STATE_QOS
from leg_controller.topics import state_topic

pytestmark = pytest.mark.graph


def hexapod_run(*args):
    return [sys.executable, '-m', 'leg_controller.cli', 'run', '--mode', 'lockstep',
            '--no-summary', *args]


def test_a_second_run_on_the_same_domain_and_namespace_refuses_another_namespace_runs(
        tmp_path, context):
    # Started with SIGINT ignored, as a non-interactive shell starts a background job (and
    # as CI may start this suite): Ctrl-C must still stop it cleanly (exit 130).
    first = subprocess.Popen(hexapod_run('--single-process', '--no-record', '--ticks',
                                         '100000000'),
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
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
        # a long look (it ends at the first find): discovery is slow on a loaded machine
        second = subprocess.run(hexapod_run('--ticks', '50', '--out', str(tmp_path / 'second'),
                                            '--check-wait', '20'),
                                capture_output=True, text=True, timeout=120)
        refused_after_s = time.monotonic() - started
        assert second.returncode == 4, second.stdout + second.stderr
        domain = os.environ['ROS_DOMAIN_ID']
        assert f'another graph runs on ROS domain {domain}, namespace /: found' in second.stderr
        # what it found of the first graph (how much depends on discovery: at least a leg or
        # the first run's claim), then how to choose another graph
        named = [f'/leg_{leg}' for leg in ('L1', 'L2', 'L3', 'R1', 'R2', 'R3')
                 if f'/leg_{leg}' in second.stderr]
        assert named or f'(another hexapod run, pid {first.pid}' in second.stderr, second.stderr
        assert '--domain-id N' in second.stderr and '--namespace NAME' in second.stderr
        assert not (tmp_path / 'second').exists(), 'the refused run left its bag directory'
        assert 'Traceback' not in second.stderr

        third = subprocess.run(hexapod_run('--ticks', '50', '--namespace', 'robot2',
                                           '--no-record'),
                               capture_output=True, text=True, timeout=180)
        assert third.returncode == 0, third.stdout + third.stderr
        assert 'ticks reached: L1 50, L2 50, L3 50, R1 50, R2 50, R3 50' in third.stdout
        assert first.poll() is None, 'the first graph stopped'
        print(f'refused after {refused_after_s:.2f} s (process start included), named {named}')
        first.send_signal(signal.SIGINT)
        out, err = first.communicate(timeout=60)
        assert first.returncode == 130, f'exit {first.returncode}:\n{out[-2000:]}{err[-2000:]}'
    finally:
        ex.shutdown()
        observer.destroy_node()
        if first.poll() is None:  # a failure above: stop it
            first.send_signal(signal.SIGINT)
            try:
                first.communicate(timeout=60)
            except subprocess.TimeoutExpired:
                first.kill()
                first.communicate()


def test_a_lockstep_leg_process_exits_3_naming_the_neighbour_that_sent_a_tick_twice(context):
    leg = subprocess.Popen([sys.executable, '-m', 'leg_controller.nodes.leg_node', '--ros-args',
                            '-p', 'leg:=L1', '-r', '__node:=leg_L1'],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    peer = rclpy.create_node('isolation_peer', context=context)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(peer)
    states = []
    try:
        pubs = {n: peer.create_publisher(LegState, state_topic(n), LEG_STATE_QOS)
                for n in ('L2', 'R1')}
        # L1 starts once its state topic has two subscribers (its two neighbours)
        peer.create_subscription(LegState, state_topic('L1'), states.append, LEG_STATE_QOS)
        peer.create_subscription(LegState, state_topic('L1'), lambda _m: None, LEG_STATE_QOS)
        deadline = time.monotonic() + 60.0
        while not (states and all(p.get_subscription_count() for p in pubs.values())) \
                and leg.poll() is None and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        assert states and states[0].tick == 0, 'the leg did not publish tick 0'
        for _copy in range(2):  # the second one: another graph's L2 of the same tick
            pubs['L2'].publish(LegState(leg='L2', tick=0, position=1.0,
                                        retraction_velocity=50.0, protraction_velocity=100.0))
        code = leg.wait(timeout=60)
        out, err = leg.communicate(timeout=10)
    finally:
        if leg.poll() is None:
            leg.kill()
            leg.wait()
        ex.shutdown()
        peer.destroy_node()
    assert code == EXIT_TICK_CONFLICT, out + err
    assert ('caudal neighbour L2 sent tick 0 twice (an identical duplicate): a second publisher '
            'on its state topic') in err
