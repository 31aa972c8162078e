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

"""Typed, validated model parameters: exactly the names and defaults of MODEL.md's table.

One :class:`Params` instance is the complete model configuration. The same names are the
YAML keys of ``config/stick_insect.yaml`` (``/**: ros__parameters:``) and the ROS parameters
of every leg node. Each parameter's kind, default, allowed range and meaning is stated once,
in :data:`SPECS`; validation and the ROS parameter descriptors both read it.
"""

from dataclasses import dataclass, fields, replace as dc_replace
from pathlib import Path
from typing import AbstractSet, Any, Dict, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

from leg_controller.model.topology import LEGS, NUM_LEGS
from leg_controller.schema import check_value, ParameterError, ParamValue, read_params_file, Spec

UPDATE_ORDERS = ('synchronous', 'sequential')


def _f(default: float, description: str, low: Optional[float] = None,
       high: Optional[float] = None, low_open: bool = False, high_open: bool = False,
       read_only: bool = False) -> Spec:
    return Spec('float', float(default), description, low, high, low_open, high_open,
                read_only=read_only)


def _fs(default: Tuple[float, ...], description: str, low: Optional[float] = None,
        high: Optional[float] = None, low_open: bool = False) -> Spec:
    return Spec('floats', tuple(float(v) for v in default), description, low, high,
                low_open, False, len(default))


SPECS: Dict[str, Spec] = {
    'dt_s': _f(0.005, 'tick length in s (200 Hz)', 0.0, 1.0, low_open=True, read_only=True),
    'aep_mm': _f(10.0, 'intrinsic anterior extreme position (AEP) in mm, leg frame',
                 -100.0, 100.0),
    'pep_mm': _f(-10.0, 'intrinsic posterior extreme position (PEP) in mm, leg frame',
                 -100.0, 100.0),
    'pep_limit_mm': _f(-18.0, 'posterior mechanical limit in mm: a leg here must swing',
                       -200.0, 100.0),
    'min_stroke_mm': _f(5.0, 'effective PEP is at most aep_mm - min_stroke_mm (mm)', 0.0, 200.0),
    'protraction_velocity_mm_s': _f(100.0, 'swing speed vp in mm/s', 0.0, 10000.0,
                                    low_open=True),
    'retraction_ratio': _f(0.5, 'stance speed as a fraction of vp (vr / vp)', 0.0, 10.0,
                           low_open=True),
    'retraction_scale': _fs((1.0,) * NUM_LEGS,
                            'per-leg factor on vr, order L1 L2 L3 R1 R2 R3', 0.0, 10.0,
                            low_open=True),
    'm1_shift_mm': _f(8.0, 'mechanism 1: PEP shift (mm, caudal) while the caudal leg swings',
                      0.0, 200.0),
    'm1_contra_shift_mm': _f(0.0, 'mechanism 1, contralateral: PEP shift (mm) while the partner '
                             'swings (0 = off)', 0.0, 200.0),
    'm2_shift_mm': _f(4.0, 'mechanism 2: PEP shift (mm, rostral) at the start of stance',
                      0.0, 200.0),
    'm2_onset_mm': _f(1.0, 'mechanism 2: retracted distance (mm) at which it starts', 0.0, 200.0),
    'm2_width_mm': _f(3.0, 'mechanism 2: retracted distance (mm) over which it lasts',
                      0.0, 200.0),
    'm2_contra_strength': _fs((1.0, 1.0, 1.0), 'mechanism 2, contralateral: strength per '
                              'segment, front middle rear', 0.0, 10.0),
    'm3_ipsi_gain': _f(0.5, 'mechanism 3: gain as a fraction of the step amplitude', 0.0, 10.0),
    'm3_width': _f(0.15, 'mechanism 3: width of the sigmoid in normalised position',
                   0.0, 10.0, low_open=True),
    'm3_inhibition': _f(0.3, 'mechanism 3: largest inhibition as a fraction of the gain',
                        0.0, 1.0),
    'm3_contra_strength': _fs((1.0, 0.5, 0.25), 'mechanism 4: contralateral strength per '
                              'segment (fraction of the minimal form), front middle rear',
                              0.0, 10.0),
    'contra_po_floor': _f(0.0, 'mechanism 4: lower bound of the normalised PO position', 0.0, 1.0),
    'targeting': Spec('bool', True, 'mechanism 5 (AEP targeting) on or off'),
    'target_gap_mm': _f(2.0, 'mechanism 5: gap (mm) behind the rostral foot', -100.0, 100.0),
    'target_fixed_mm': _f(11.0, 'mechanism 5: fixed forward target (mm, leg frame)',
                          -100.0, 100.0),
    'segment_origin_mm': _fs((0.0, -20.0, -40.0), 'leg frame origins on the body axis (mm), '
                             'front middle rear', -1000.0, 1000.0),
    'foot_lateral_mm': _fs((20.0, 20.0, 20.0), 'lateral foot distance from the body axis (mm), '
                           'front middle rear (stability)', 0.0, 1000.0, low_open=True),
    'com_x_mm': _f(-20.0, 'centre of mass on the body axis (mm, stability)', -1000.0, 1000.0),
    'touchdown_from_contact': Spec('bool', False, 'sensory touch-down (beyond MODEL.md): a '
                                   'swinging leg also ends its swing when its foot reports '
                                   'ground contact, once min_swing_progress of the swing is '
                                   'done (a leg node subscribes to the contacts only then)',
                                   read_only=True),
    'min_swing_progress': _f(0.5, 'sensory touch-down: fraction of the swing (0 at lift-off, 1 '
                             'at the AEP threshold) before which contact is ignored',
                             0.0, 1.0),
    'update_order': Spec('str', 'synchronous', 'synchronous (graph) or sequential (Box 2 loop)',
                         choices=UPDATE_ORDERS, read_only=True),
}
"""Every model parameter: kind, default, description, allowed range and read-only-ness.

``dt_s`` and ``update_order`` are read-only: a running graph cannot change its time step or
its update order consistently in all legs at once. ``touchdown_from_contact`` is read-only
too: a leg node subscribes to the foot contacts only when it is on (so that a leg without it
spends nothing on them), and subscriptions are made at start."""

EXTENSION_KEYS: Tuple[str, ...] = ('touchdown_from_contact', 'min_swing_progress')
"""Model parameters beyond docs/MODEL.md (the shared specification): sensory touch-down
(:func:`leg_controller.model.mechanisms.contact_touchdown`). Off by default, so that the
model is MODEL.md's unless asked otherwise; they are model parameters (not the leg node's)
because they change the oscillator's transition and :func:`~leg_controller.model.simulate`
applies them to given foot contacts too."""


def _check(name: str, value: Any) -> ParamValue:
    """Validate ``value`` for model parameter ``name`` and return it in canonical form."""
    return check_value(name, SPECS[name], value)


@dataclass(frozen=True)
class Params:
    """The complete, validated parameter set of the model (MODEL.md, "Parameter names").

    Construct with keyword arguments (``Params(retraction_ratio=0.3)``); every value is
    checked against :data:`SPECS` and a :class:`ParameterError` names the key, the value
    and the allowed range. Cross-parameter rules: ``pep_mm < aep_mm``,
    ``pep_limit_mm < pep_mm``, ``min_stroke_mm <= aep_mm - pep_mm``. Nothing is clamped.
    """

    dt_s: float = SPECS['dt_s'].default
    aep_mm: float = SPECS['aep_mm'].default
    pep_mm: float = SPECS['pep_mm'].default
    pep_limit_mm: float = SPECS['pep_limit_mm'].default
    min_stroke_mm: float = SPECS['min_stroke_mm'].default
    protraction_velocity_mm_s: float = SPECS['protraction_velocity_mm_s'].default
    retraction_ratio: float = SPECS['retraction_ratio'].default
    retraction_scale: Tuple[float, ...] = SPECS['retraction_scale'].default
    m1_shift_mm: float = SPECS['m1_shift_mm'].default
    m1_contra_shift_mm: float = SPECS['m1_contra_shift_mm'].default
    m2_shift_mm: float = SPECS['m2_shift_mm'].default
    m2_onset_mm: float = SPECS['m2_onset_mm'].default
    m2_width_mm: float = SPECS['m2_width_mm'].default
    m2_contra_strength: Tuple[float, ...] = SPECS['m2_contra_strength'].default
    m3_ipsi_gain: float = SPECS['m3_ipsi_gain'].default
    m3_width: float = SPECS['m3_width'].default
    m3_inhibition: float = SPECS['m3_inhibition'].default
    m3_contra_strength: Tuple[float, ...] = SPECS['m3_contra_strength'].default
    contra_po_floor: float = SPECS['contra_po_floor'].default
    targeting: bool = SPECS['targeting'].default
    target_gap_mm: float = SPECS['target_gap_mm'].default
    target_fixed_mm: float = SPECS['target_fixed_mm'].default
    segment_origin_mm: Tuple[float, ...] = SPECS['segment_origin_mm'].default
    foot_lateral_mm: Tuple[float, ...] = SPECS['foot_lateral_mm'].default
    com_x_mm: float = SPECS['com_x_mm'].default
    touchdown_from_contact: bool = SPECS['touchdown_from_contact'].default
    min_swing_progress: float = SPECS['min_swing_progress'].default
    update_order: str = SPECS['update_order'].default

    def __post_init__(self) -> None:
        """Validate every field and the cross-parameter rules."""
        for f in fields(self):
            object.__setattr__(self, f.name, _check(f.name, getattr(self, f.name)))
        if not self.pep_mm < self.aep_mm:
            raise ParameterError(
                f"parameter 'pep_mm' = {self.pep_mm!r} must be below "
                f"'aep_mm' = {self.aep_mm!r} (iPEP < iAEP)")
        if not self.pep_limit_mm < self.pep_mm:
            raise ParameterError(
                f"parameter 'pep_limit_mm' = {self.pep_limit_mm!r} must be below "
                f"'pep_mm' = {self.pep_mm!r} (the mechanical limit lies behind the PEP)")
        if self.min_stroke_mm > self.aep_mm - self.pep_mm:
            raise ParameterError(
                f"parameter 'min_stroke_mm' = {self.min_stroke_mm!r} must be at most the "
                f'step amplitude aep_mm - pep_mm = {self.aep_mm - self.pep_mm!r}')

    # ----------------------------------------------------------------- construction
    @classmethod
    def from_mapping(cls, values: Mapping[str, Any], *,
                     ignore: AbstractSet[str] = frozenset()) -> 'Params':
        """Build from a mapping of parameter names; unknown keys (not in ``ignore``) raise.

        The model knows only its own names: a caller whose mapping also holds a node's
        parameters names them in ``ignore`` (:func:`leg_controller.tables.params_from_file`
        passes every node table's keys).
        """
        unknown = sorted(k for k in values if k not in SPECS and k not in ignore)
        if unknown:
            raise ParameterError(
                f'unknown parameter(s) {", ".join(repr(k) for k in unknown)}; known model '
                f'parameters are: {", ".join(SPECS)}')
        return cls(**{k: v for k, v in values.items() if k in SPECS})

    @classmethod
    def from_yaml(cls, path: Union[str, Path], node: Optional[str] = None, *,
                  ignore: AbstractSet[str] = frozenset()) -> 'Params':
        """Read a ROS 2 params file (``/**: ros__parameters: {...}``).

        The ``/**`` section holds the model; when ``node`` (e.g. ``'leg_L1'``) is given, its
        own section (``leg_L1:`` or ``/leg_L1:``) is merged on top. Keys in ``ignore`` are
        skipped, any other unknown key raises. A params file that also configures the nodes
        is read with :func:`leg_controller.tables.params_from_file`, which ignores the keys
        of the nodes' parameter tables.
        """
        return cls.from_mapping(read_params_file(path, node), ignore=ignore)

    def replace(self, **changes: Any) -> 'Params':
        """Return a new validated parameter set with ``changes`` applied."""
        unknown = sorted(k for k in changes if k not in SPECS)
        if unknown:
            raise ParameterError(
                f'unknown parameter(s) {", ".join(repr(k) for k in unknown)}; known model '
                f'parameters are: {", ".join(SPECS)}')
        return dc_replace(self, **changes)

    def to_dict(self) -> Dict[str, Any]:
        """Return ``{name: value}`` with lists for the per-leg/per-segment values."""
        out: Dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            out[f.name] = list(v) if isinstance(v, tuple) else v
        return out

    # -------------------------------------------------------------- derived values
    @property
    def amplitude_mm(self) -> float:
        """Return the intrinsic step amplitude ``A = aep_mm - pep_mm`` in mm."""
        return self.aep_mm - self.pep_mm

    @property
    def pep_cap_mm(self) -> float:
        """Return the largest effective PEP, ``aep_mm - min_stroke_mm``, in mm."""
        return self.aep_mm - self.min_stroke_mm

    def retraction_velocities_mm_s(self) -> npt.NDArray[np.float64]:
        """Return the stance speed ``vr`` of each leg in mm/s, shape (6,), order L1..R3."""
        return (self.retraction_ratio * self.protraction_velocity_mm_s
                * np.asarray(self.retraction_scale, dtype=np.float64))

    def retraction_velocity_mm_s(self, leg: str) -> float:
        """Return the stance speed ``vr`` of ``leg`` in mm/s."""
        return float(self.retraction_velocities_mm_s()[LEGS.index(leg)])


DEFAULT_INITIAL_POSITIONS_MM: Tuple[float, ...] = (6.0, -1.0, -8.0, -4.0, 3.0, 9.0)
"""Default start of the leg nodes (mm, L1..R3): left and right sides out of phase, so the
graph walks at once (an exactly symmetric start would stay symmetric, see MODEL.md)."""
