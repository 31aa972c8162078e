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

"""The model core: pure numpy, importable without rclpy.

Public API:

- :class:`Params` (validated parameters, MODEL.md's names), :class:`ParameterError`;
- :data:`LEGS` and the topology helpers in :mod:`leg_controller.model.topology`;
- :func:`simulate` (the vectorised reference simulator) returning a :class:`Trajectory`;
- :class:`LegController` (one leg's oscillator, used by the leg nodes);
- one pure function per mechanism in :mod:`leg_controller.model.mechanisms`.
"""

from leg_controller.model.controller import LegController, LegSnapshot, StepResult
from leg_controller.model.params import ParameterError, Params, SPECS
from leg_controller.model.simulator import random_initial_positions, simulate
from leg_controller.model.topology import LEGS, neighbour, neighbours, ROLES
from leg_controller.model.trajectory import STANCE, SWING, Trajectory

__all__ = [
    'LEGS', 'LegController', 'LegSnapshot', 'neighbour', 'neighbours', 'ParameterError',
    'Params', 'random_initial_positions', 'ROLES', 'simulate', 'SPECS', 'STANCE',
    'StepResult', 'SWING', 'Trajectory',
]
