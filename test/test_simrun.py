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

"""What ``hexapod run --sim`` gives each node (no process is started here)."""

from pathlib import Path

import pytest

from leg_controller.app import simrun
from leg_controller.app.bringup import leg_parameters, run_graph
from leg_controller.app.options import RunError, RunOptions
from leg_controller.kinematics.description import default_description, load_description
from leg_controller.model import LEGS, Params
from leg_controller.tables import BRIDGE_SPECS, check, LEG_NODE_SPECS, ROS_KEYS
from leg_controller.tables import HEXAPOD_SIM_SPECS

pytestmark = pytest.mark.unit


def _valid(specs, params) -> None:
    """Every name is a parameter of the node's table (or rclpy's) with an allowed value."""
    for name, value in params.items():
        if name not in ROS_KEYS:
            check(specs, name, value)


def test_lockstep_sim_steps_once_per_command_and_the_legs_wait_for_bridge_and_gate():
    params = Params()
    opts = RunOptions(mode='lockstep', ticks=100, sim=True)
    sim = simrun.sim_parameters(opts, params)
    assert sim['step_on_command'] is True and sim['publish_clock'] is False
    assert sim['control_period_s'] == params.dt_s
    bridge = simrun.bridge_parameters(opts, params)
    assert bridge['mode'] == 'lockstep' and bridge['dt_s'] == params.dt_s
    assert 'use_sim_time' not in bridge
    plain = leg_parameters('L1', RunOptions(mode='lockstep', ticks=100))
    for leg in LEGS:
        with_sim = leg_parameters(leg, opts)
        # monitor + recorder, then the bridge and the start gate
        assert with_sim['start_subscribers'] == plain['start_subscribers'] + 2
        assert 'use_sim_time' not in with_sim
        _valid(LEG_NODE_SPECS, with_sim)
    _valid(HEXAPOD_SIM_SPECS, sim)
    _valid(BRIDGE_SPECS, bridge)


def test_the_default_description_file_is_the_built_in_robot():
    opts = RunOptions(mode='lockstep', ticks=100, sim=True)
    path = simrun.description_file(opts)
    # the leg's parameter of that name is cmd_vel_description_file (its '' is model units)
    assert leg_parameters('R2', opts)['cmd_vel_description_file'] == path
    for params in (simrun.bridge_parameters(opts, Params()),
                   simrun.sim_parameters(opts, Params())):
        assert params['description_file'] == path
    assert Path(path).name == 'hexapod.yaml'
    assert load_description(path) == default_description()
    given = RunOptions(mode='lockstep', ticks=100, sim=True, description_file=Path('x.yaml'))
    assert simrun.description_file(given) == 'x.yaml'


def test_realtime_sim_time_puts_legs_and_bridge_on_the_simulators_clock():
    params = Params()
    opts = RunOptions(mode='realtime', duration_s=2.0, rate_hz=250.0, sim=True, sim_time=True)
    sim = simrun.sim_parameters(opts, params)
    assert sim['publish_clock'] is True and sim['step_on_command'] is False
    assert sim['control_period_s'] == pytest.approx(1.0 / 250.0)
    bridge = simrun.bridge_parameters(opts, params)
    assert bridge['use_sim_time'] is True and bridge['rate_hz'] == 250.0
    assert all(leg_parameters(leg, opts)['use_sim_time'] is True for leg in LEGS)
    without = RunOptions(mode='realtime', duration_s=2.0, sim=True)
    assert simrun.sim_parameters(without, params)['publish_clock'] is False
    assert 'use_sim_time' not in leg_parameters('L1', without)


@pytest.mark.parametrize('opts, words', [
    (RunOptions(ticks=10, sim_time=True), '--sim-time needs --sim'),
    (RunOptions(ticks=10, cmd_vel=(0.1, 0.0)), '--cmd-vel needs --sim'),
    (RunOptions(ticks=10, sim=True, sim_time=True), '--sim-time needs --mode realtime'),
    (RunOptions(ticks=10, sim=True, cmd_vel=(float('nan'), 0.0)), 'finite'),
    (RunOptions(ticks=10, sim=True, description_file=Path('/no/such/robot.yaml')),
     "--description '/no/such/robot.yaml'"),
])
def test_bad_sim_options_fail_before_anything_starts(opts, words, tmp_path):
    out = tmp_path / 'bag'
    with pytest.raises(RunError, match=words.replace('(', r'\(').replace('.', r'\.')):
        run_graph(RunOptions(**{**opts.__dict__, 'out_dir': out}))
    assert not out.exists()   # checked before the bag directory is made


def test_custom_data_names_the_body_of_the_run():
    opts = RunOptions(mode='realtime', duration_s=1.0, sim=True, sim_time=True,
                      cmd_vel=(0.12, -0.5))
    custom = simrun.custom_data(opts)
    assert custom['sim'] == 'hexapod_sim' and custom['sim_time'] == 'true'
    assert custom['cmd_vel'] == '0.12,-0.5'
    assert simrun.custom_data(RunOptions(ticks=1)) == {}
