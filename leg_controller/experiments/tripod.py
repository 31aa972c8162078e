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

"""A fixed tripod gait table: the baseline to compare the coordination model against.

Not a mechanism of the model and not used by it: this is the central, clocked gait that
most hexapod stacks play, written as a :class:`~leg_controller.model.Trajectory` so that it
drives the body through exactly the same joint path as :func:`~leg_controller.model.simulate`
output. Both tripods (:data:`~leg_controller.model.metrics.TRIPOD_GROUPS`: L1 R2 L3 and
R1 L2 R3) run one cycle half a cycle apart. Each leg:

- stance from the intrinsic AEP ``aep_mm`` back to the intrinsic PEP ``pep_mm`` at the
  stance speed ``vr`` (the mean of :meth:`Params.retraction_velocities_mm_s`), then
- swing forward over the same stroke ``A = aep_mm - pep_mm`` at the swing speed ``vp``,

so the stroke, the speeds and with them the commanded body speed are those of the model
at the same parameters; the cycle lasts ``A / vr + A / vp`` and the duty factor is
``vp / (vp + vr)`` (0.5 at ``vr / vp = 1``, more at slower speeds: then all six feet are
down between the tripods' swings). Thresholds are the intrinsic ones (no targeting).
"""

import math

import numpy as np
import numpy.typing as npt

from leg_controller.model.metrics import TRIPOD_GROUPS
from leg_controller.model.params import Params
from leg_controller.model.topology import LEGS
from leg_controller.model.trajectory import Trajectory

SECOND_TRIPOD: npt.NDArray[np.bool_] = np.array(
    [leg in TRIPOD_GROUPS[1] for leg in LEGS], dtype=np.bool_)
"""Legs of the tripod that runs half a cycle after the first (leg order L1 .. R3)."""


def tripod_duty_factor(params: Params) -> float:
    """Return the stance fraction ``vp / (vp + vr)`` of the tripod table at ``params``."""
    vr = float(np.mean(params.retraction_velocities_mm_s()))
    vp = params.protraction_velocity_mm_s
    return vp / (vp + vr)


def tripod_cycle_s(params: Params) -> float:
    """Return the cycle time ``A / vr + A / vp`` (s) of the tripod table at ``params``."""
    vr = float(np.mean(params.retraction_velocities_mm_s()))
    return params.amplitude_mm / vr + params.amplitude_mm / params.protraction_velocity_mm_s


def tripod_trajectory(params: Params, *, steps: int, phase_offset: float = 0.0) -> Trajectory:
    """Return ``steps + 1`` ticks (``params.dt_s`` apart) of the fixed tripod table.

    Args:
        params: stroke (``aep_mm``, ``pep_mm``), speeds and tick length.
        steps: number of ticks after tick 0.
        phase_offset: where in its cycle (fraction in [0, 1)) the first tripod starts at
            tick 0: 0 is touch-down at the AEP; the other tripod is half a cycle on.

    Returns:
        An unbatched :class:`Trajectory` (shape (steps + 1, 6)); the PEP and AEP thresholds
        are the intrinsic ones throughout.

    Raises:
        ValueError: ``steps`` is not an integer >= 0, or ``phase_offset`` not in [0, 1).

    """
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
        raise ValueError(f'steps = {steps!r} is invalid; allowed: an integer >= 0')
    if not (math.isfinite(phase_offset) and 0.0 <= phase_offset < 1.0):
        raise ValueError(f'phase_offset = {phase_offset!r} is invalid; allowed: a number in '
                         '[0, 1) (fraction of a cycle)')
    duty = tripod_duty_factor(params)
    cycle = tripod_cycle_s(params)
    t = np.arange(int(steps) + 1, dtype=np.float64) * params.dt_s
    first = np.mod(t / cycle + phase_offset, 1.0)
    # Half a cycle on, computed so that at duty 0.5 exactly one tripod swings in every tick
    # (subtracting 0.5 from a number in [0.5, 1) is exact; adding it keeps it >= 0.5).
    second = np.where(first >= 0.5, first - 0.5, first + 0.5)
    phi = np.where(SECOND_TRIPOD[np.newaxis, :], second[:, np.newaxis], first[:, np.newaxis])
    swing = phi >= duty
    amp = params.amplitude_mm
    position = np.where(swing, params.pep_mm + amp * (phi - duty) / (1.0 - duty),
                        params.aep_mm - amp * phi / duty)
    shape = position.shape
    return Trajectory(position=np.ascontiguousarray(position, dtype=np.float64),
                      phase=swing.astype(np.uint8),
                      pep_threshold=np.full(shape, params.pep_mm, dtype=np.float64),
                      aep_threshold=np.full(shape, params.aep_mm, dtype=np.float64),
                      dt=params.dt_s)
