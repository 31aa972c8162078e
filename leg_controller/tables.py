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

"""The parameters of every node, as data: one table of :class:`Spec` per kind of node.

Each entry states a parameter's kind, default, description, allowed range and whether it
is fixed at start (``read_only``). Everything else derives from these tables: the ROS
parameter descriptors and the declaration of a node (``leg_controller.nodes.descriptors``),
the keys that ``Params.from_yaml`` accepts beside the model's (:data:`NODE_KEYS`), the
run-time checks, and the README's parameter table (:func:`markdown_table`, kept equal by a
test). A new kind of node (a bridge, a simulator) adds its table to :data:`NODE_TABLES`.

Pure Python, no rclpy.
"""

from pathlib import Path
from typing import AbstractSet, Any, Dict, FrozenSet, Iterable, Mapping, Optional, Union

from leg_controller.kinematics.heading import DEFAULT_GAIN_PER_S, DEFAULT_MAX_CORRECTION_RAD_S
from leg_controller.model.command import MAX_RATIO, MIN_RATIO
from leg_controller.model.controller import MAX_TICK, POSITION_LIMIT_MM
from leg_controller.model.params import (
    check_value, DEFAULT_INITIAL_POSITIONS_MM, ParameterError, Params, ParamValue, Spec, SPECS)
from leg_controller.model.topology import LEGS
from leg_controller.runtime.modes import (
    DEFAULT_MODE, DEFAULT_RATE_HZ, MAX_RATE_HZ, MIN_RATE_HZ, MODES)
from leg_controller.sim.defaults import CONTACT_FORCE_THRESHOLD_N
from leg_controller.topics import (
    CMD_VEL, DIAGNOSTICS, HEADING_HOLD_CMD_VEL, JOINT_GROUP_COMMANDS, JOINT_STATES,
    JOINT_TRAJECTORY, LEG_STATES, ODOM)

LEG_DEPRECATED_DESCRIPTION_FILE = 'description_file'
"""The leg's old name of ``cmd_vel_description_file`` ('' meant model units there, while a
bridge's or simulator's ``description_file`` '' is the built-in robot)."""

LEG_NODE_OWN_SPECS: Dict[str, Spec] = {
    'leg': Spec('str', '', 'which leg this node controls', choices=LEGS, read_only=True),
    'mode': Spec('str', DEFAULT_MODE, 'lockstep (deterministic, no clock) or realtime (timer '
                 'at rate_hz)', choices=MODES, read_only=True),
    'rate_hz': Spec('float', DEFAULT_RATE_HZ, 'realtime tick rate in Hz', MIN_RATE_HZ,
                    MAX_RATE_HZ, read_only=True),
    'max_lead_ticks': Spec('int', 4, 'realtime: never more than this many ticks ahead of a '
                           'present neighbour (waits for slower ones)', 1, 100000,
                           read_only=True),
    'max_steps_per_tick': Spec('int', 100, 'realtime: most ticks computed in one timer '
                               'callback when behind the clock (a leg that was stalled or '
                               'absent catches up with its neighbours)', 1, 100000,
                               read_only=True),
    'join_after_s': Spec('float', 2.0, 'realtime: a neighbour more than this much model time '
                         'behind is joining (not waited for); a leg this far behind all its '
                         'neighbours jumps to their tick (s)', 0.01, 3600.0, read_only=True),
    'neighbour_timeout_s': Spec('float', 0.25, 'realtime: a neighbour silent for longer is '
                                'absent (s)', 0.001, 60.0, read_only=True),
    'start_wait_s': Spec('float', 3.0, 'realtime: at start, the leg publishes its initial '
                         'state and steps only once it hears every neighbour and every '
                         'neighbour node (leg_<ID>) subscribes to it, or after this long (s); '
                         '0 = step at once', 0.0, 3600.0, read_only=True),
    'initial_position': Spec('float', None, 'position at tick 0 in mm (leg frame); default '
                             'per leg L1..R3: ' + ', '.join(
                                 f'{v:g}' for v in DEFAULT_INITIAL_POSITIONS_MM),
                             -POSITION_LIMIT_MM, POSITION_LIMIT_MM, read_only=True),
    'initial_phase': Spec('int', 0, 'phase at tick 0: 0 stance, 1 swing', 0, 1,
                          read_only=True),
    'max_ticks': Spec('int', 0, 'lockstep: stop computing after this tick (0 = never)',
                      0, MAX_TICK, read_only=True),
    'start_subscribers': Spec('int', 0, 'lockstep: also wait for this many subscribers of the '
                              'state topic beyond the neighbours before tick 0 (e.g. recorder '
                              'and monitor)', 0, 100, read_only=True),
    'contact_timeout_s': Spec('float', 0.25, 'touchdown_from_contact: a foot contact report '
                              '(hexapod/foot_contacts) older than this is stale, and the leg '
                              'touches down at the AEP threshold alone until a fresh one '
                              'arrives (s)', 0.001, 60.0, read_only=True),
    'min_speed_ratio': Spec('float', MIN_RATIO, 'cmd_vel: smallest commanded vr / vp',
                            0.001, 10.0),
    'max_speed_ratio': Spec('float', MAX_RATIO, 'cmd_vel: largest commanded vr / vp',
                            0.001, 10.0),
    'cmd_vel_description_file': Spec(
        'str', '', 'cmd_vel: robot description YAML (config/hexapod.yaml format); '
        "'' = cmd_vel in model units (vr = 1000 * linear.x mm/s); a file = the robot's body "
        'velocity (vr = 1000 * linear.x / stride_scale, turning from its neutral feet)',
        read_only=True),
    LEG_DEPRECATED_DESCRIPTION_FILE: Spec(
        'str', '', 'deprecated since 0.3.0 (removed in the release after): the old name of '
        'cmd_vel_description_file, still used (with a warning) when that is not given',
        read_only=True),
}
"""The leg node's own parameters (those that are not the model's)."""

LEG_NODE_SPECS: Dict[str, Spec] = {**LEG_NODE_OWN_SPECS, **SPECS}
"""Every parameter of a leg node: its own, then every model parameter (:data:`SPECS`)."""

RECORDER_SPECS: Dict[str, Spec] = {
    'output': Spec('str', '', "bag directory to create (must not exist or be empty); '' = "
                   'bags/<YYYYmmdd-HHMMSS> from the system clock', read_only=True),
    'topics': Spec('strs', (LEG_STATES, CMD_VEL, DIAGNOSTICS, 'hexapod/**',
                            JOINT_STATES, ODOM, JOINT_GROUP_COMMANDS, JOINT_TRAJECTORY),
                   "topic glob patterns to record ('*' within a name segment, '**' across "
                   'segments); relative ones are resolved in the namespace of the recorder, '
                   'as topic names are', read_only=True),
    'chunk_duration_s': Spec('float', 1.0, 'close an MCAP chunk when it spans this much log '
                             'time (s)', 0.001, 3600.0, read_only=True),
    'flush_period_s': Spec('float', 0.5, 'how often to hand an overdue chunk and '
                           'metadata.yaml to the file (s)', 0.01, 3600.0, read_only=True),
    'poll_period_s': Spec('float', 0.01, 'how often to take the messages that arrived (s); a '
                          'topic may carry at most the queue depth of the recorder QoS per '
                          'period', 0.0005, 60.0, read_only=True),
    'custom_data': Spec('strs', (), 'key=value strings written to custom_data of '
                        'metadata.yaml', read_only=True),
}
"""Every parameter of the recorder node (all fixed at start)."""

BRIDGE_SPECS: Dict[str, Spec] = {
    'description_file': Spec('str', '', 'robot description YAML (config/hexapod.yaml format); '
                             "'' = the built-in default hexapod", read_only=True),
    'mode': Spec('str', DEFAULT_MODE, 'lockstep (a command per complete tick of the six legs) '
                 'or realtime (a timer at rate_hz)', choices=MODES, read_only=True),
    'rate_hz': Spec('float', DEFAULT_RATE_HZ, 'realtime command rate in Hz', MIN_RATE_HZ,
                    MAX_RATE_HZ, read_only=True),
    'dt_s': Spec('float', 0.005, 'lockstep: control period (s) until two ticks give it from '
                 "their stamps (the legs' dt_s)", 0.0, 1.0, low_open=True, read_only=True),
    'leg_timeout_s': Spec('float', 0.25, 'a leg silent for longer is missing (s); realtime: '
                          'it keeps its last foot target', 0.001, 60.0, read_only=True),
    'max_tick_s': Spec('float', 0.05, 'realtime: the joint speed limit integrates the time '
                       'since the previous command, but at most this long (s)', 0.0001, 1.0,
                       read_only=True),
    'publish_group_commands': Spec('bool', True, 'publish std_msgs/Float64MultiArray on '
                                   + JOINT_GROUP_COMMANDS),
    'publish_trajectory': Spec('bool', False, 'publish trajectory_msgs/JointTrajectory on '
                               + JOINT_TRAJECTORY),
    'heading_hold': Spec('bool', False, 'feed the odometry yaw (' + ODOM + ') back into the '
                         'turning rate: take the body velocity command on '
                         + HEADING_HOLD_CMD_VEL + ' and publish it, angular.z corrected, on '
                         + CMD_VEL, read_only=True),
    'heading_hold_gain_per_s': Spec('float', DEFAULT_GAIN_PER_S, 'heading hold: rad/s of '
                                    'turning added per rad of heading error (1/s)',
                                    0.0, 100.0),
    'heading_hold_max_rad_s': Spec('float', DEFAULT_MAX_CORRECTION_RAD_S, 'heading hold: '
                                   'largest turning rate added (rad/s)', 0.0, 10.0,
                                   low_open=True),
}
"""Every parameter of the ``hexapod_bridge`` node (the two ``publish_*`` switches and the heading
hold's gain and limit may change at run time)."""

HEXAPOD_SIM_SPECS: Dict[str, Spec] = {
    'description_file': Spec('str', '', 'robot description YAML (the format of '
                             'config/hexapod.yaml); empty: the built-in default robot',
                             read_only=True),
    'control_period_s': Spec('float', 0.005, 'simulated time advanced per tick (s); the '
                             'physics steps the whole number of its own steps nearest to it',
                             0.0001, 1.0, read_only=True),
    'step_on_command': Spec('bool', False, 'advance one control period per accepted command '
                            'instead of on a timer (with lockstep legs and bridge the walk is '
                            'then deterministic and independent of the machine speed)',
                            read_only=True),
    'publish_clock': Spec('bool', False, 'publish the simulated time on /clock and stamp '
                          'everything with it (run the other nodes with use_sim_time); the '
                          'ticks are then paced at real_time_factor', read_only=True),
    'real_time_factor': Spec('float', 1.0, 'with publish_clock (and without step_on_command): '
                             'simulated s per wall s to aim for', 0.01, 100.0, read_only=True),
    'contact_force_threshold_n': Spec('float', CONTACT_FORCE_THRESHOLD_N, 'a foot is in '
                                      'contact when its normal '
                                      'force exceeds this (N)', 0.0, 10000.0),
    'diagnostics_period_s': Spec('float', 1.0, 'period of the /diagnostics report (s, node '
                                 'clock)', 0.05, 3600.0, read_only=True),
}
"""Every parameter of the simulator node."""

NODE_TABLES: Dict[str, Mapping[str, Spec]] = {'leg_node': LEG_NODE_SPECS,
                                              'recorder': RECORDER_SPECS,
                                              'hexapod_bridge': BRIDGE_SPECS,
                                              'hexapod_sim': HEXAPOD_SIM_SPECS}
"""The parameter table of each kind of node, by executable name."""

ROS_KEYS: FrozenSet[str] = frozenset({'use_sim_time'})
"""Parameters that rclpy declares on every node itself."""

NODE_KEYS: FrozenSet[str] = frozenset(
    name for table in NODE_TABLES.values() for name in table if name not in SPECS) | ROS_KEYS
"""Keys of a params file that belong to a node, not to the model."""


def params_from_file(path: Union[str, Path], node: Optional[str] = None) -> Params:
    """Read the model parameters of a params file that may also configure the nodes.

    As :meth:`Params.from_yaml`, with the keys of every node table (:data:`NODE_KEYS`)
    ignored: a file that a node accepts is accepted here too; any other unknown key raises.
    """
    return Params.from_yaml(path, node, ignore=NODE_KEYS)


def read_only_names(specs: Mapping[str, Spec]) -> FrozenSet[str]:
    """Return the names in ``specs`` that are fixed at start."""
    return frozenset(name for name, spec in specs.items() if spec.read_only)


def leg_node_defaults(leg: str) -> Dict[str, Any]:
    """Return the default of every leg-node parameter for ``leg`` (the per-leg ones filled)."""
    i = LEGS.index(leg)
    out = {name: spec.default for name, spec in LEG_NODE_SPECS.items()}
    out['leg'] = leg
    out['initial_position'] = DEFAULT_INITIAL_POSITIONS_MM[i]
    return out


def check(specs: Mapping[str, Spec], name: str, value: Any) -> ParamValue:
    """Validate ``value`` of parameter ``name`` of a node with table ``specs``.

    Raises:
        ParameterError: an unknown name, or a value outside what the table allows.

    """
    if name not in specs:
        raise ParameterError(f'unknown parameter {name!r}; known: {", ".join(specs)}')
    return check_value(name, specs[name], value)


def _default_text(spec: Spec) -> str:
    if spec.default is None:
        return 'per leg'
    if spec.kind == 'floats':
        return '[' + ', '.join(f'{v:g}' for v in spec.default) + ']'
    if spec.kind == 'strs':
        return ', '.join(f'`{v}`' for v in spec.default) if spec.default else '(none)'
    if spec.kind == 'bool':
        return 'true' if spec.default else 'false'
    if spec.kind == 'str':
        if spec.default:
            return f'`{spec.default}`'
        return '(required)' if spec.choices else "`''`"  # empty text is a value of its own
    return f'{spec.default:g}'


def markdown_table(specs: Mapping[str, Spec], names: Optional[Iterable[str]] = None,
                   skip: AbstractSet[str] = frozenset()) -> str:
    """Return a Markdown table of ``specs`` (name, default, allowed, fixed, meaning).

    ``names`` picks and orders the rows (default: all), ``skip`` leaves some out.
    """
    rows = ['| parameter | default | allowed | fixed at start | meaning |',
            '|---|---|---|---|---|']
    for name in (names if names is not None else specs):
        if name in skip:
            continue
        spec = specs[name]
        rows.append(f'| `{name}` | {_default_text(spec)} | {spec.allowed()} | '
                    f'{"yes" if spec.read_only else "no"} | {spec.description} |')
    return '\n'.join(rows) + '\n'
