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

"""Multi-process graph: ``hexapod run --sim`` walks the simulated body, in lockstep.

Six leg processes, the bridge, the simulator (stepping once per command) and the recorder,
in a namespace, for :data:`TICKS` ticks (3 s of walking). The bring-up waits for matched
endpoints (the simulator's status, the legs' start subscribers), never a fixed time.

Sources of the expected values: one command per tick 0..N (the lockstep bridge) and one
simulator step per command, so ``N + 1`` messages on each body topic; the final body pose
equals :func:`leg_controller.experiments.openloop.run_open_loop` of ``simulate()`` (the same joint
path and physics steps: the in-process test of the simulator node shows the equality); the
speed bound (80 % of ``stride_scale * vr``) and no fall are the task's.
"""

import json
import subprocess
import sys

import numpy as np
import pytest

from leg_controller.analysis.body import body_of_bag
from leg_controller.analysis.body_metrics import commanded_speed_mm_s
from leg_controller.bag.reader import read_bag
from leg_controller.kinematics.description import default_description
from leg_controller.model import Params, simulate
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM
from leg_controller.topics import FOOT_CONTACTS, JOINT_GROUP_COMMANDS, JOINT_STATES, ODOM, resolve

pytestmark = pytest.mark.graph

TICKS = 600
NAMESPACE = '/simwalk'


@pytest.fixture(scope='module')
def sim_run(tmp_path_factory):
    """Run ``hexapod run --sim`` once; return (bag directory, stdout)."""
    out = tmp_path_factory.mktemp('simrun') / 'bag'
    proc = subprocess.run(
        [sys.executable, '-m', 'leg_controller.cli', 'run', '--sim', '--ticks', str(TICKS),
         '--namespace', NAMESPACE, '--out', str(out)],
        capture_output=True, text=True, timeout=280)
    assert proc.returncode == 0, proc.stdout + proc.stderr[-3000:]
    return out, proc.stdout


@pytest.mark.timeout(300)
def test_the_bag_holds_one_body_sample_per_tick(sim_run) -> None:
    bag, _ = sim_run
    b = read_bag(bag)
    for topic in (JOINT_STATES, ODOM, FOOT_CONTACTS, JOINT_GROUP_COMMANDS):
        name = resolve(topic, NAMESPACE)
        assert b.counts.get(name) == TICKS + 1, (name, b.counts)
    assert b.custom_data['sim'] == 'hexapod_sim'
    # Stamps are simulated time: tick k's command is stepped to (k + 1) * dt.
    dt_ns = int(round(Params().dt_s * 1e9))
    stamps = [int(m.message.header.stamp.sec) * 1_000_000_000 + m.message.header.stamp.nanosec
              for m in b.messages([resolve(ODOM, NAMESPACE)])]
    assert stamps == [k * dt_ns for k in range(1, TICKS + 2)]


@pytest.mark.timeout(300)
def test_the_walk_equals_the_open_loop_reference(sim_run) -> None:
    from leg_controller.experiments.openloop import run_open_loop
    from leg_controller.sim.physics import HexapodPhysics

    bag, _ = sim_run
    last = list(read_bag(bag).messages([resolve(ODOM, NAMESPACE)]))[-1].message
    params = Params()
    reference = HexapodPhysics(default_description())
    run_open_loop(reference, simulate(params, steps=TICKS,
                                      initial_positions=DEFAULT_INITIAL_POSITIONS_MM),
                  params, settle_s=0.0)
    p = last.pose.pose.position
    assert (p.x, p.y, p.z) == tuple(reference.body_state().position_m)


@pytest.mark.timeout(300)
def test_walks_forward_without_a_fall_and_says_so(sim_run, tmp_path) -> None:
    bag, stdout = sim_run
    commanded = commanded_speed_mm_s(default_description(), Params())
    body = body_of_bag(bag, after_s=0.5)
    assert body is not None
    assert body['commanded_speed_mm_s'] == pytest.approx(commanded)
    assert body['speed_mm_s'] >= 0.8 * commanded, body
    assert not body['fell'] and body['falls'] == 0
    # The run's summary shows the body.
    assert 'forward speed' in stdout and 'falls                 0' in stdout, stdout
    # hexapod analyze --json: the same numbers under "body".
    out = tmp_path / 'walk.json'
    proc = subprocess.run([sys.executable, '-m', 'leg_controller.cli', 'analyze', str(bag),
                           '--after', '0.5', '--json', str(out)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out.read_text(encoding='utf-8'))['body']
    assert doc['speed_mm_s'] == pytest.approx(body['speed_mm_s'])
    assert doc['commanded_speed_mm_s'] == pytest.approx(commanded)
    assert doc['speed_mm_s'] >= 0.8 * doc['commanded_speed_mm_s']
    assert doc['falls'] == 0
    assert np.isfinite(doc['height_mean_mm']) and doc['samples'] > 0
