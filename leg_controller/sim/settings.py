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

"""Parameters of the ``hexapod_sim`` node, as data (pure Python, no rclpy).

:data:`HEXAPOD_SIM_SPECS` states each parameter's kind, default, meaning and range once;
the node declares its ROS parameters from it (descriptors with the range and the
read-only flag of :data:`HEXAPOD_SIM_READ_ONLY`) and checks every value with
:func:`check_sim_parameter`.
"""

import math
from typing import Any, Dict, FrozenSet

from leg_controller.model.params import ParameterError, ParamValue, Spec

HEXAPOD_SIM_SPECS: Dict[str, Spec] = {
    'description_file': Spec('str', '', 'robot description YAML (the format of '
                             'config/hexapod.yaml); empty: the built-in default robot'),
    'control_period_s': Spec('float', 0.005, 'simulated time advanced per tick (s); the '
                             'physics steps the whole number of its own steps nearest to it',
                             0.0001, 1.0),
    'step_on_command': Spec('bool', False, 'advance one control period per accepted command '
                            'instead of on a timer (with lockstep legs and bridge the walk is '
                            'then deterministic and independent of the machine speed)'),
    'publish_clock': Spec('bool', False, 'publish the simulated time on /clock and stamp '
                          'everything with it (run the other nodes with use_sim_time); the '
                          'ticks are then paced at real_time_factor'),
    'real_time_factor': Spec('float', 1.0, 'with publish_clock (and without step_on_command): '
                             'simulated s per wall s to aim for', 0.01, 100.0),
    'contact_force_threshold_n': Spec('float', 0.05, 'a foot is in contact when its normal '
                                      'force exceeds this (N)', 0.0, 10000.0),
    'diagnostics_period_s': Spec('float', 1.0, 'period of the /diagnostics report (s, wall '
                                 'or simulated time as the stamps)', 0.05, 3600.0),
}
"""Every parameter of the simulator node."""

HEXAPOD_SIM_READ_ONLY: FrozenSet[str] = frozenset(
    {'description_file', 'control_period_s', 'step_on_command', 'publish_clock',
     'real_time_factor', 'diagnostics_period_s'})
"""Parameters fixed at start (the others may change at run time)."""


def allowed_text(spec: Spec) -> str:
    """Describe the allowed values of ``spec`` in words (a free string: any text)."""
    if spec.kind == 'str' and not spec.choices:
        return 'any string'
    return spec.allowed()


def check_sim_parameter(name: str, value: Any) -> ParamValue:
    """Return ``value`` of the simulator parameter ``name`` checked against its Spec.

    Raises:
        ParameterError: an unknown name, a value of the wrong type or outside the range;
            the message names the parameter, the value and what is allowed.

    """
    spec = HEXAPOD_SIM_SPECS.get(name)
    if spec is None:
        raise ParameterError(f'unknown parameter {name!r} of hexapod_sim; known: '
                             f'{", ".join(HEXAPOD_SIM_SPECS)}')

    def bad(why: str) -> ParameterError:
        return ParameterError(f'parameter {name!r} = {value!r} is invalid: {why}; allowed: '
                              f'{allowed_text(spec)}')

    if spec.kind == 'bool':
        if not isinstance(value, bool):
            raise bad(f'expected true or false, got {type(value).__name__}')
        return value
    if spec.kind == 'str':
        if not isinstance(value, str):
            raise bad(f'expected a string, got {type(value).__name__}')
        if spec.choices and value not in spec.choices:
            raise bad('not an allowed choice')
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise bad(f'expected a number, got {type(value).__name__}')
    f = float(value)
    if not math.isfinite(f):
        raise bad('not finite')
    if (spec.low is not None and f < spec.low) or (spec.high is not None and f > spec.high):
        raise bad('outside the allowed range')
    return f
