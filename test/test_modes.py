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

"""One list of modes and one default rate: tables, bridge core, run options and CLI agree."""

import pytest

from leg_controller import cli
from leg_controller.app.options import RunOptions
from leg_controller.kinematics.description import default_description
from leg_controller.runtime import modes
from leg_controller.runtime.bridge import BridgeCore
from leg_controller.tables import BRIDGE_SPECS, LEG_NODE_SPECS

pytestmark = pytest.mark.unit


def test_tables_take_modes_and_rate_from_runtime_modes():
    for specs in (LEG_NODE_SPECS, BRIDGE_SPECS):
        assert specs['mode'].choices == modes.MODES
        assert specs['mode'].default == modes.DEFAULT_MODE
        assert specs['rate_hz'].default == modes.DEFAULT_RATE_HZ
        assert (specs['rate_hz'].low, specs['rate_hz'].high) == (modes.MIN_RATE_HZ,
                                                                 modes.MAX_RATE_HZ)


def test_run_options_and_cli_defaults():
    opts = RunOptions()
    assert (opts.mode, opts.rate_hz) == (modes.DEFAULT_MODE, modes.DEFAULT_RATE_HZ)
    args = cli.build_parser().parse_args(['run', '--ticks', '10'])
    assert (args.mode, args.rate_hz) == (modes.DEFAULT_MODE, modes.DEFAULT_RATE_HZ)
    for mode in modes.MODES:
        assert cli.build_parser().parse_args(['run', '--mode', mode]).mode == mode
    with pytest.raises(SystemExit):
        cli.build_parser().parse_args(['run', '--mode', 'fast'])


def test_bridge_core_accepts_exactly_the_modes():
    for mode in modes.MODES:
        BridgeCore(default_description(), mode, 0.005, 0.25)
    with pytest.raises(ValueError, match='lockstep, realtime'):
        BridgeCore(default_description(), 'fast', 0.005, 0.25)
