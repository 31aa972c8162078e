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

"""The parameter tables: one source for the model loader, the nodes and the reference docs.

docs/reference/parameters.md holds the generated tables. A params file with every parameter
it lists must load through ``tables.params_from_file``
(as ``hexapod run --params`` reads it) and through a leg node, with the values arriving;
the descriptors a node serves (``describe_parameters``) carry the tables' read-only flags
and ranges, and rclpy refuses a change of a read-only parameter.
"""

from pathlib import Path
import re

import pytest
from rcl_interfaces.msg import ParameterType
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
import yaml

from leg_controller.model import Params, SPECS
from leg_controller.model.params import EXTENSION_KEYS
from leg_controller.tables import (
    BRIDGE_SPECS, HEXAPOD_SIM_SPECS, LEG_NODE_OWN_SPECS, LEG_NODE_SPECS, markdown_table, NODE_KEYS,
    params_from_file, read_only_names, RECORDER_SPECS)

pytestmark = pytest.mark.node

REPO = Path(__file__).resolve().parent.parent
PARAMETERS_DOC = REPO / 'docs' / 'reference' / 'parameters.md'


def documented_parameters() -> list:
    """Return the parameter names of the tables in docs/reference/parameters.md."""
    tables = re.findall(r'^\| parameter \| default \|.*\n((?:\|.*\n)+)',
                        PARAMETERS_DOC.read_text(encoding='utf-8'), re.M)
    return [name for rows in tables
            for name in re.findall(r'^\| `([a-z_0-9]+)` \|', rows, re.M)]


def non_default(name: str):
    """Return a valid value of node parameter ``name`` that differs from its default."""
    spec = {**HEXAPOD_SIM_SPECS, **BRIDGE_SPECS, **RECORDER_SPECS, **LEG_NODE_OWN_SPECS}[name]
    if spec.kind == 'bool':
        return not spec.default
    if name in ('description_file', 'cmd_vel_description_file'):
        return str(REPO / 'config' / 'hexapod.yaml')
    if spec.kind == 'strs':
        return ['a=1'] if name == 'custom_data' else ['legs/*/state']
    if spec.kind == 'str':
        return {'mode': 'lockstep', 'leg': 'L2'}.get(name, 'bags/x')
    if spec.kind == 'int':
        return int(spec.high)
    if spec.default is None:  # per-leg default
        return 0.5
    return (spec.low + spec.high) / 2.0


def write_params_file(path: Path, bag: Path) -> dict:
    """Write every documented parameter (node ones changed, model ones as in MODEL.md)."""
    values = {name: non_default(name) for name in documented_parameters()
              if name not in SPECS}
    values['output'] = str(bag)
    values.update({name: list(s.default) if s.kind == 'floats' else s.default
                   for name, s in SPECS.items()})
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': values}}), encoding='utf-8')
    return values


def assert_declared_with(node, specs, values: dict) -> None:
    for name in specs:
        assert node.has_parameter(name), name
        got, want = node.get_parameter(name).value, values[name]
        assert (list(got) if isinstance(want, list) else got) == want, name


def test_the_documented_tables_are_the_spec_tables():
    text = PARAMETERS_DOC.read_text(encoding='utf-8')
    where = 'docs/reference/parameters.md: replace the '
    tables = (LEG_NODE_OWN_SPECS, RECORDER_SPECS, BRIDGE_SPECS, HEXAPOD_SIM_SPECS)
    for specs in tables:
        table = markdown_table(specs)
        assert table in text, where + 'parameter table with:\n' + table
    # the model parameters of MODEL.md, and those beyond it in a table of their own
    model = markdown_table(SPECS, skip=frozenset(EXTENSION_KEYS))
    assert model in text, where + 'model parameter table with:\n' + model
    extension = markdown_table(SPECS, names=EXTENSION_KEYS)
    assert extension in text, where + 'touch-down table with:\n' + extension
    assert set(documented_parameters()) == set().union(*tables) | set(SPECS)


def test_node_keys_and_read_only_come_from_the_table():
    own = set(LEG_NODE_OWN_SPECS) | set(RECORDER_SPECS) | set(BRIDGE_SPECS) \
        | set(HEXAPOD_SIM_SPECS)
    assert own - set(SPECS) | {'use_sim_time'} == NODE_KEYS
    assert 'max_lead_ticks' in NODE_KEYS  # once missing here, while the node accepted it
    fixed = read_only_names(LEG_NODE_SPECS)
    assert {'leg', 'mode', 'rate_hz', 'max_lead_ticks', 'dt_s', 'update_order'} <= fixed
    assert 'm1_shift_mm' not in fixed and 'min_speed_ratio' not in fixed


def test_every_documented_parameter_loads_through_params_from_file_and_nodes(tmp_path, context):
    f = tmp_path / 'all.yaml'
    values = write_params_file(f, tmp_path / 'bag')
    assert params_from_file(f) == Params()
    assert params_from_file(f, node='leg_L2') == Params()
    from leg_controller.nodes.leg_node import LegControllerNode
    from leg_controller.nodes.recorder import Recorder
    args = ['--ros-args', '--params-file', str(f)]
    node = LegControllerNode('L2', cli_args=args, context=context)
    try:
        assert_declared_with(node, LEG_NODE_SPECS, values)
        assert node.controller.state.position_mm == 0.5  # initial_position arrived
        assert node.controller.state.swing  # initial_phase 1
    finally:
        node.destroy_node()
    recorder = Recorder(cli_args=args, context=context)
    try:
        assert_declared_with(recorder, RECORDER_SPECS, values)
        assert recorder.bag_path == str(tmp_path / 'bag')
    finally:
        recorder.destroy_node()
    from leg_controller.nodes.hexapod_bridge import HexapodBridgeNode
    bridge = HexapodBridgeNode(cli_args=args, context=context)
    try:
        # One params file for the whole graph: the names the bridge shares with the leg
        # node (mode, rate_hz, max_tick_s) carry one value for both, dt_s the model's.
        assert_declared_with(bridge, BRIDGE_SPECS, values)
        assert bridge.publish_trajectory is True and bridge.publish_group_commands is False
    finally:
        bridge.destroy_node()


def test_from_yaml_still_rejects_an_unknown_key(tmp_path):
    f = tmp_path / 'typo.yaml'
    f.write_text('/**:\n  ros__parameters:\n    max_tick: 0.004\n')
    with pytest.raises(Exception, match="unknown parameter.*'max_tick'"):
        Params.from_yaml(f)


def test_describe_parameters_serves_the_tables_descriptors(context):
    from rcl_interfaces.srv import DescribeParameters

    from leg_controller.nodes.leg_node import LegControllerNode
    node = LegControllerNode('R1', context=context)
    peer = rclpy.create_node('describe_peer', context=context)
    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(peer)
    try:
        client = peer.create_client(DescribeParameters, '/leg_R1/describe_parameters')
        assert client.wait_for_service(timeout_sec=10.0)
        names = list(LEG_NODE_SPECS)
        future = client.call_async(DescribeParameters.Request(names=names))
        ex.spin_until_future_complete(future, timeout_sec=10.0)
        descriptors = {d.name: d for d in future.result().descriptors}
        assert set(descriptors) == set(names)
        for name, spec in LEG_NODE_SPECS.items():
            d = descriptors[name]
            assert d.read_only == spec.read_only, name
            assert d.description == spec.description, name
            if spec.kind == 'float' and spec.low is not None:
                assert d.floating_point_range[0].from_value == spec.low, name
                assert d.floating_point_range[0].to_value == spec.high, name
            if spec.kind == 'int':
                assert d.integer_range[0].to_value == spec.high, name
        assert descriptors['mode'].read_only and not descriptors['m1_shift_mm'].read_only
    finally:
        ex.shutdown()
        peer.destroy_node()
        node.destroy_node()


@pytest.mark.parametrize('name, value', [
    ('mode', 'realtime'), ('rate_hz', 100.0), ('max_lead_ticks', 3), ('dt_s', 0.01),
    ('update_order', 'sequential'), ('initial_phase', 1), ('neighbour_timeout_s', 1.0)])
def test_a_read_only_change_is_refused(context, name, value):
    from leg_controller.nodes.leg_node import LegControllerNode
    node = LegControllerNode('L3', context=context)
    try:
        before = node.get_parameter(name).value
        res = node.set_parameters([Parameter(name, value=value)])[0]
        assert not res.successful
        assert 'read-only' in res.reason and name in res.reason
        assert node.get_parameter(name).value == before
        assert node.controller.params == Params()
    finally:
        node.destroy_node()


def test_the_recorder_parameters_are_fixed_at_start(tmp_path, context):
    from leg_controller.nodes.recorder import Recorder
    recorder = Recorder(parameter_overrides=[Parameter('output', value=str(tmp_path / 'b'))],
                        context=context)
    try:
        assert recorder.describe_parameter('custom_data').type == \
            ParameterType.PARAMETER_STRING_ARRAY  # declared by its type: not given, none
        for name in RECORDER_SPECS:
            assert recorder.describe_parameter(name).read_only, name
        res = recorder.set_parameters([Parameter('topics', value=['other/**'])])[0]
        assert not res.successful and 'read-only' in res.reason
    finally:
        recorder.destroy_node()
