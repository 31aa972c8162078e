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

:data:`HEXAPOD_SIM_SPECS` states each parameter's kind, default, meaning, range and whether
it is fixed at start, once, in the form of :mod:`leg_controller.node_params`; the node
declares its ROS parameters from it
(:func:`leg_controller.nodes.parameters.declare_table`) and checks run-time changes with
:func:`leg_controller.model.params.check_value`.
"""

from typing import Dict

from leg_controller.model.params import Spec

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
    'contact_force_threshold_n': Spec('float', 0.05, 'a foot is in contact when its normal '
                                      'force exceeds this (N)', 0.0, 10000.0),
    'diagnostics_period_s': Spec('float', 1.0, 'period of the /diagnostics report (s, node '
                                 'clock)', 0.05, 3600.0, read_only=True),
}
"""Every parameter of the simulator node."""
