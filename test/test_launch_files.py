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

"""The launch files declare the package's legs and defaults (modes, rate, bridge outputs).

The ROS launch tools are not available as PyPI wheels, so each launch file runs here
against small stand-ins of ``launch``, ``launch_ros`` and ``ament_index_python`` that record
what the file declares; the declared defaults must equal the parameter tables'.
"""

import importlib.util
from pathlib import Path
import sys
import types

import pytest

from leg_controller.model.topology import LEGS
from leg_controller.runtime.modes import DEFAULT_MODE, DEFAULT_RATE_HZ, MODES, REALTIME
from leg_controller.tables import BRIDGE_SPECS, LEG_NODE_SPECS

pytestmark = pytest.mark.unit

LAUNCH = Path(__file__).resolve().parents[1] / 'launch'


class _Recorded:
    """Stand-in of a launch action or substitution: keeps its arguments."""

    def __init__(self, *args, **kwargs):
        self.args = args
        self.kwargs = kwargs


class LaunchDescription(_Recorded):
    pass


class DeclareLaunchArgument(_Recorded):
    pass


class LaunchConfiguration(_Recorded):
    pass


class Node(_Recorded):
    pass


class ParameterValue(_Recorded):
    pass


def _stub_modules(monkeypatch):
    modules = {
        'launch': {'LaunchDescription': LaunchDescription},
        'launch.actions': {'DeclareLaunchArgument': DeclareLaunchArgument},
        'launch.substitutions': {'LaunchConfiguration': LaunchConfiguration},
        'launch_ros': {},
        'launch_ros.actions': {'Node': Node},
        'launch_ros.parameter_descriptions': {'ParameterValue': ParameterValue},
        'ament_index_python': {},
        'ament_index_python.packages': {
            'get_package_share_directory': lambda name: f'/share/{name}'},
    }
    for name, attrs in modules.items():
        module = types.ModuleType(name)
        module.__dict__.update(attrs)
        monkeypatch.setitem(sys.modules, name, module)


def describe(monkeypatch, filename):
    """Return (declared argument defaults, nodes) of a launch file run on the stand-ins."""
    _stub_modules(monkeypatch)
    spec = importlib.util.spec_from_file_location(filename.replace('.', '_'), LAUNCH / filename)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    description = module.generate_launch_description()
    actions = description.args[0]
    defaults = {a.args[0]: a.kwargs['default_value'] for a in actions
                if isinstance(a, DeclareLaunchArgument)}
    nodes = [a.kwargs for a in actions if isinstance(a, Node)]
    return defaults, nodes


def _node_values(node):
    """Return the dict parameters of a node (the params file aside)."""
    out = {}
    for p in node['parameters']:
        if isinstance(p, dict):
            out.update(p)
    return out


def test_hexapod_launch_defaults_are_the_tables(monkeypatch):
    defaults, nodes = describe(monkeypatch, 'hexapod.launch.py')
    assert defaults['mode'] == LEG_NODE_SPECS['mode'].default == DEFAULT_MODE == 'lockstep'
    assert defaults['params_file'] == '/share/leg_controller/config/stick_insect.yaml'
    legs = [n for n in nodes if n['executable'] == 'leg_node']
    assert [_node_values(n)['leg'] for n in legs] == list(LEGS)
    assert [n['name'] for n in legs] == [f'leg_{leg}' for leg in LEGS]
    assert all(isinstance(_node_values(n)['mode'], LaunchConfiguration) for n in legs)
    assert [n['executable'] for n in nodes].count('recorder') == 1


def test_bridge_launch_defaults_are_the_tables(monkeypatch):
    defaults, nodes = describe(monkeypatch, 'hexapod_bridge.launch.py')
    assert float(defaults['rate_hz']) == LEG_NODE_SPECS['rate_hz'].default == \
        BRIDGE_SPECS['rate_hz'].default == DEFAULT_RATE_HZ
    assert defaults['group_commands'] == str(BRIDGE_SPECS['publish_group_commands'].default
                                             ).lower()
    assert defaults['trajectory'] == str(BRIDGE_SPECS['publish_trajectory'].default).lower()
    legs = [n for n in nodes if n['executable'] == 'leg_node']
    assert [_node_values(n)['leg'] for n in legs] == list(LEGS)
    # a robot is driven in realtime: legs and bridge, one of the modes every node knows
    (bridge,) = [n for n in nodes if n['executable'] == 'hexapod_bridge']
    assert all(_node_values(node)['mode'] == REALTIME for node in legs + [bridge])
    assert REALTIME in MODES
    assert LEG_NODE_SPECS['mode'].choices == BRIDGE_SPECS['mode'].choices == MODES
