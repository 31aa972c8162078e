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

"""The robot description: a six-legged body with 3-DOF legs, read from ``config/hexapod.yaml``.

Frames and conventions (used by the kinematics, the bridge and the simulator alike):

- **Body frame**: origin at the body centre, ``x`` forward, ``y`` left, ``z`` up. In
  stance the ground is the plane ``z = -stance_height_m``.
- **Mount frame** of a leg: origin at the leg's mount point ``mount_m`` (body frame),
  rotated about ``z`` by ``mount_yaw_rad`` (left legs ``+pi/2``, right legs ``-pi/2`` by
  default: ``x'`` points outward).
- **Chain** (axes in :mod:`~leg_controller.kinematics.geometry`): coxa hinge about
  ``COXA_AXIS`` at the mount; the coxa link runs ``coxa_m`` along the coxa frame's ``x``;
  femur hinge about ``FEMUR_AXIS`` there; the femur link runs ``femur_m`` along ``x``;
  tibia hinge about ``TIBIA_AXIS``; the tibia link runs ``tibia_m`` along ``x`` to the
  foot. All joint angles 0: the leg is straight and horizontal along the mount's ``x'``. A
  positive femur or tibia angle raises the link beyond it (so a standing leg has a
  positive femur and a negative tibia angle).
- **Joint order** of every 18-vector (commands, joint states):
  :attr:`RobotDescription.joint_names`, by default legs ``L1 L2 L3 R1 R2 R3``, each coxa,
  femur, tibia; the YAML's ``joint_order`` may list the 18 names in another order (that of
  the robot's controller).

The YAML is a plain mapping (no ``ros__parameters``): top-level scalars, ``body``,
``leg_defaults`` (lengths and joint limits shared by all legs), ``legs`` (per leg mount,
yaw, neutral foot, and any override of the defaults, e.g. joint names) and ``sim``
(actuators, contact and physics constants for the simulator). Every key is optional;
missing keys take the defaults of this module. Errors name the key, the value and the
allowed range (:class:`DescriptionError`).
"""

from dataclasses import dataclass
import math
from pathlib import Path
from typing import Any, cast, Dict, List, Mapping, Optional, Tuple, Union

from leg_controller.kinematics.geometry import JOINTS, JointSpec, LegGeometry
from leg_controller.kinematics.leg import solve_ik
from leg_controller.model.topology import LEGS
from leg_controller.schema import check_value, ParameterError, Spec


class DescriptionError(ParameterError):
    """A robot description value of the wrong type, out of range, or an unknown key."""


@dataclass(frozen=True)
class BodySpec:
    """The rigid body the legs hang on.

    Attributes:
        length_m: extent along ``x`` (m).
        width_m: extent along ``y`` (m).
        height_m: extent along ``z`` (m).
        mass_kg: mass of the body without legs (kg).

    """

    length_m: float
    width_m: float
    height_m: float
    mass_kg: float


@dataclass(frozen=True)
class SimSpec:
    """Constants the physics simulator needs and the kinematics do not.

    Attributes:
        timestep_s: physics step (s).
        kp_nm_rad: position servo stiffness (N m/rad).
        damping_nm_s_rad: joint damping (N m s/rad).
        force_limit_nm: largest actuator torque (N m).
        foot_friction: sliding friction coefficient of the feet on the floor.
        foot_radius_m: radius of the spherical foot (m).
        leg_mass_kg: mass of one leg (coxa, femur, tibia together; kg).

    """

    timestep_s: float
    kp_nm_rad: float
    damping_nm_s_rad: float
    force_limit_nm: float
    foot_friction: float
    foot_radius_m: float
    leg_mass_kg: float


def _num(default: float, description: str, low: Optional[float], high: Optional[float],
         low_open: bool = False) -> Spec:
    return Spec('float', float(default), description, low, high, low_open)


TOP_SPECS: Dict[str, Spec] = {
    'stride_scale': _num(3.0, 'robot mm of foot travel per model mm', 0.0, 20.0, True),
    'stance_height_m': _num(0.09, 'body centre above the ground in stance (m)', 0.0, 2.0, True),
    'step_height_m': _num(0.03, 'peak lift of a full swing (m)', 0.0, 1.0, True),
    'max_lift_ratio': _num(0.5, 'peak lift at most this fraction of the swing length (limits '
                           'the lift of short swings)', 0.0, 10.0, True),
}
"""Top-level scalars of the description."""

BODY_SPECS: Dict[str, Spec] = {
    'length_m': _num(0.30, 'body length (m)', 0.0, 10.0, True),
    'width_m': _num(0.12, 'body width (m)', 0.0, 10.0, True),
    'height_m': _num(0.04, 'body height (m)', 0.0, 10.0, True),
    'mass_kg': _num(1.5, 'body mass without legs (kg)', 0.0, 1000.0, True),
}
"""Keys of ``body:``."""

SIM_SPECS: Dict[str, Spec] = {
    'timestep_s': _num(0.001, 'physics step (s)', 0.0, 0.1, True),
    'kp_nm_rad': _num(30.0, 'position servo stiffness (N m/rad)', 0.0, 1e6, True),
    'damping_nm_s_rad': _num(0.5, 'joint damping (N m s/rad)', 0.0, 1e6),
    'force_limit_nm': _num(2.5, 'largest actuator torque (N m)', 0.0, 1e6, True),
    'foot_friction': _num(1.0, 'foot sliding friction coefficient', 0.0, 10.0, True),
    'foot_radius_m': _num(0.01, 'foot sphere radius (m)', 0.0, 1.0, True),
    'leg_mass_kg': _num(0.05, 'mass of one leg (kg)', 0.0, 100.0, True),
}
"""Keys of ``sim:``."""

LENGTH_SPECS: Dict[str, Spec] = {
    'coxa_m': _num(0.05, 'coxa length (m)', 0.0, 10.0, True),
    'femur_m': _num(0.08, 'femur length (m)', 0.0, 10.0, True),
    'tibia_m': _num(0.12, 'tibia length (m)', 0.0, 10.0, True),
}
"""Link lengths (``leg_defaults:`` or a leg's own section)."""

LIMIT_SPECS: Dict[str, Spec] = {
    'min_rad': _num(0.0, 'lower joint limit (rad)', -2 * math.pi, 2 * math.pi),
    'max_rad': _num(0.0, 'upper joint limit (rad)', -2 * math.pi, 2 * math.pi),
    'max_velocity_rad_s': _num(12.0, 'largest commanded joint speed (rad/s)', 0.0, 1000.0, True),
}
"""Keys of a joint (besides ``name``). The default speed, 12 rad/s, is about the no-load speed
of a common hobby servo (Dynamixel AX-12A, 114 rpm); slower servos set theirs."""

DEFAULT_LIMITS_RAD: Dict[str, Tuple[float, float]] = {
    'coxa': (-0.9, 0.9),
    'femur': (-1.5, 1.5),
    'tibia': (-2.8, 0.0),
}
"""Default joint ranges (rad): the coxa swings +-52 deg; the tibia bends only downward."""

DEFAULT_MOUNT_X_M: Tuple[float, float, float] = (0.12, 0.0, -0.12)
"""Front, middle, rear mount ``x`` (m): ``segment_origin_mm`` (0, -20, -40) centred and
scaled by 6 (the insect's equal spacing of the three segments)."""
DEFAULT_MOUNT_Y_M = 0.06
"""Mount distance from the body axis (m)."""
DEFAULT_FOOT_Y_M = 0.16
"""Neutral foot distance from the body axis (m)."""

SECTIONS = ('body', 'leg_defaults', 'legs', 'sim', 'joint_order')
"""Non-scalar top-level keys."""
LEG_KEYS = ('mount_m', 'mount_yaw_rad', 'neutral_foot_m', 'joints') + tuple(LENGTH_SPECS)
"""Keys of a leg's section (``leg_defaults`` may hold the lengths and ``joints``)."""


@dataclass(frozen=True)
class RobotDescription:
    """A validated hexapod: six legs in the order ``L1 L2 L3 R1 R2 R3`` and their body.

    Build with :func:`load_description`, :func:`description_from_mapping` or
    :func:`default_description`; the constructor validates the whole set again.

    Attributes:
        legs: one :class:`LegGeometry` per leg, in :data:`~leg_controller.model.topology.LEGS`
            order.
        stride_scale: robot mm of foot travel per model mm (the model's 20 mm stroke becomes
            ``20 * stride_scale`` mm).
        stance_height_m: body centre above the ground in stance (m).
        step_height_m: peak foot lift of a full swing (m).
        max_lift_ratio: the lift of a swing is at most this fraction of its length.
        body: the body's size and mass.
        sim: constants of the physics simulator.
        joint_order: the 18 joint names in command order.

    """

    legs: Tuple[LegGeometry, ...]
    stride_scale: float
    stance_height_m: float
    step_height_m: float
    max_lift_ratio: float
    body: BodySpec
    sim: SimSpec
    joint_order: Tuple[str, ...]

    def __post_init__(self) -> None:
        """Check the cross-field rules (leg order, unique names, limits, reachable stance)."""
        if tuple(g.leg for g in self.legs) != LEGS:
            raise DescriptionError(
                f"'legs' = {[g.leg for g in self.legs]!r} is invalid: expected one leg each "
                f'in the order {", ".join(LEGS)}')
        names = [n for g in self.legs for n in g.joint_names]
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise DescriptionError(
                f'joint names must be unique; repeated: {", ".join(repr(n) for n in dupes)}')
        if sorted(self.joint_order) != sorted(names):
            raise DescriptionError(
                f"'joint_order' = {list(self.joint_order)!r} is invalid: it must list each of "
                f'the 18 joint names once: {", ".join(names)}')
        for g in self.legs:
            for kind, j in zip(JOINTS, g.joints):
                if not j.min_rad < j.max_rad:
                    raise DescriptionError(
                        f"'legs.{g.leg}.joints.{kind}.min_rad' = {j.min_rad!r} must be below "
                        f"'max_rad' = {j.max_rad!r}")
            _check_neutral_reachable(self, g)

    @property
    def joint_names(self) -> Tuple[str, ...]:
        """Return the 18 joint names in command order (the order of every 18-vector)."""
        return self.joint_order

    def leg(self, leg: str) -> LegGeometry:
        """Return the geometry of ``leg``."""
        for g in self.legs:
            if g.leg == leg:
                return g
        raise DescriptionError(f'unknown leg {leg!r}: allowed are {", ".join(LEGS)}')

    def command_index(self) -> Tuple[int, ...]:
        """Return, for each slot of the command order, the index in leg-major order.

        Leg-major order is ``L1 coxa, L1 femur, L1 tibia, L2 coxa, ...``; a leg-major
        18-vector ``q`` becomes a command vector as ``q[description.command_index()]``.
        """
        leg_major = [n for g in self.legs for n in g.joint_names]
        return tuple(leg_major.index(n) for n in self.joint_order)

    @property
    def total_mass_kg(self) -> float:
        """Return the mass of body and legs (kg)."""
        return self.body.mass_kg + len(self.legs) * self.sim.leg_mass_kg


def _check_neutral_reachable(desc: RobotDescription, g: LegGeometry) -> None:
    """Raise unless the neutral stance foot of ``g`` is reachable within its joint limits."""
    foot = (g.neutral_foot_m[0], g.neutral_foot_m[1], -desc.stance_height_m)
    result = solve_ik(g, foot)
    if result.clamped:
        raise DescriptionError(
            f"'legs.{g.leg}.neutral_foot_m' = {list(g.neutral_foot_m)!r} with "
            f"'stance_height_m' = {desc.stance_height_m!r} is invalid: the foot "
            f'{[round(v, 4) for v in foot]} m is not reachable within the joint limits '
            f'(nearest reachable point is {result.error_m * 1000.0:.1f} mm away); move the '
            'neutral foot or change the leg lengths or limits')


# ----------------------------------------------------------------------------- reading
def _bad(key: str, value: Any, why: str, allowed: str) -> DescriptionError:
    return DescriptionError(f'{key!r} = {value!r} is invalid: {why}; allowed: {allowed}')


def _number(key: str, value: Any, spec: Spec) -> float:
    """Return ``value`` as a float checked against ``spec``; ``key`` names it in errors."""
    try:
        checked = check_value(key, spec, value)
    except ParameterError as exc:
        raise DescriptionError(str(exc)) from None
    return cast(float, checked)  # a 'float' Spec gives a float


def _vector(key: str, value: Any, length: int, low: float, high: float) -> Tuple[float, ...]:
    spec = Spec('floats', None, '', low, high, length=length)
    if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple)):
        raise _bad(key, value, f'expected a list of {length} numbers', spec.allowed())
    if len(value) != length:
        raise _bad(key, value, f'expected {length} values, got {len(value)}', spec.allowed())
    return tuple(_number(f'{key}[{i}]', v, Spec('float', None, '', low, high))
                 for i, v in enumerate(value))


def _mapping(key: str, value: Any) -> Mapping[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise _bad(key, value, f'expected a mapping, got {type(value).__name__}', 'a mapping')
    return value


def _known(key: str, section: Mapping[str, Any], allowed: Tuple[str, ...]) -> None:
    unknown = sorted(str(k) for k in section if k not in allowed)
    if unknown:
        where = f'in {key!r}' if key else 'at the top level'
        raise DescriptionError(
            f'unknown key(s) {", ".join(repr(k) for k in unknown)} {where}; allowed: '
            f'{", ".join(allowed)}')


def _scalars(prefix: str, section: Mapping[str, Any],
             specs: Dict[str, Spec]) -> Dict[str, float]:
    return {k: _number(prefix + k, section.get(k, s.default), s) for k, s in specs.items()}


def default_mount(leg: str) -> Tuple[Tuple[float, float, float], float, Tuple[float, float]]:
    """Return the default mount point (m), mount yaw (rad) and neutral foot (m) of ``leg``."""
    i = LEGS.index(leg)
    sign = 1.0 if leg[0] == 'L' else -1.0
    x = DEFAULT_MOUNT_X_M[i % 3]
    return ((x, sign * DEFAULT_MOUNT_Y_M, 0.0), sign * math.pi / 2.0,
            (x, sign * DEFAULT_FOOT_Y_M))


def _joint(prefix: str, leg: str, kind: str, values: Mapping[str, Any]) -> JointSpec:
    _known(prefix, values, ('name',) + tuple(LIMIT_SPECS))
    name = values.get('name', f'{leg}_{kind}_joint')
    if not isinstance(name, str) or not name.strip() or any(c.isspace() for c in name):
        raise _bad(prefix + '.name', name, 'expected a joint name',
                   'a non-empty string without spaces')
    lo_default, hi_default = DEFAULT_LIMITS_RAD[kind]
    lo = _number(prefix + '.min_rad', values.get('min_rad', lo_default), LIMIT_SPECS['min_rad'])
    hi = _number(prefix + '.max_rad', values.get('max_rad', hi_default), LIMIT_SPECS['max_rad'])
    v = _number(prefix + '.max_velocity_rad_s',
                values.get('max_velocity_rad_s', LIMIT_SPECS['max_velocity_rad_s'].default),
                LIMIT_SPECS['max_velocity_rad_s'])
    return JointSpec(name, lo, hi, v)


def _leg(leg: str, defaults: Mapping[str, Any], own: Mapping[str, Any]) -> LegGeometry:
    prefix = f'legs.{leg}'
    _known(prefix, own, LEG_KEYS)
    mount0, yaw0, foot0 = default_mount(leg)
    lengths = {k: _number(f'{prefix}.{k}', own.get(k, defaults.get(k, s.default)), s)
               for k, s in LENGTH_SPECS.items()}
    mount = _vector(prefix + '.mount_m', own.get('mount_m', list(mount0)), 3, -10.0, 10.0)
    yaw = _number(prefix + '.mount_yaw_rad', own.get('mount_yaw_rad', yaw0),
                  Spec('float', None, '', -2 * math.pi, 2 * math.pi))
    foot = _vector(prefix + '.neutral_foot_m', own.get('neutral_foot_m', list(foot0)), 2,
                   -10.0, 10.0)
    shared_joints = _mapping('leg_defaults.joints', defaults.get('joints'))
    own_joints = _mapping(prefix + '.joints', own.get('joints'))
    _known('leg_defaults.joints', shared_joints, JOINTS)
    _known(prefix + '.joints', own_joints, JOINTS)
    joints = []
    for kind in JOINTS:
        merged: Dict[str, Any] = dict(_mapping(f'leg_defaults.joints.{kind}',
                                               shared_joints.get(kind)))
        if 'name' in merged:
            raise DescriptionError(
                f"'leg_defaults.joints.{kind}.name' is not allowed: joint names are per leg "
                f"(set 'legs.<ID>.joints.{kind}.name')")
        merged.update(_mapping(f'{prefix}.joints.{kind}', own_joints.get(kind)))
        joints.append(_joint(f'{prefix}.joints.{kind}', leg, kind, merged))
    return LegGeometry(leg=leg, mount_m=(mount[0], mount[1], mount[2]), mount_yaw_rad=yaw,
                       coxa_m=lengths['coxa_m'], femur_m=lengths['femur_m'],
                       tibia_m=lengths['tibia_m'], joints=(joints[0], joints[1], joints[2]),
                       neutral_foot_m=(foot[0], foot[1]))


def description_from_mapping(doc: Optional[Mapping[str, Any]]) -> RobotDescription:
    """Build a :class:`RobotDescription` from the YAML structure (missing keys: defaults)."""
    doc = _mapping('', doc) if doc is not None else {}
    _known('', doc, tuple(TOP_SPECS) + SECTIONS)
    top = _scalars('', doc, TOP_SPECS)
    body_map = _mapping('body', doc.get('body'))
    _known('body', body_map, tuple(BODY_SPECS))
    body = BodySpec(**_scalars('body.', body_map, BODY_SPECS))
    sim_map = _mapping('sim', doc.get('sim'))
    _known('sim', sim_map, tuple(SIM_SPECS))
    sim = SimSpec(**_scalars('sim.', sim_map, SIM_SPECS))
    defaults = _mapping('leg_defaults', doc.get('leg_defaults'))
    _known('leg_defaults', defaults, tuple(LENGTH_SPECS) + ('joints',))
    legs_map = _mapping('legs', doc.get('legs'))
    _known('legs', legs_map, LEGS)
    legs = tuple(_leg(leg, defaults, _mapping(f'legs.{leg}', legs_map.get(leg)))
                 for leg in LEGS)
    order_value = doc.get('joint_order')
    if order_value is None or order_value == []:
        order: Tuple[str, ...] = tuple(n for g in legs for n in g.joint_names)
    else:
        if not isinstance(order_value, list) or not all(isinstance(n, str) for n in order_value):
            raise _bad('joint_order', order_value, 'expected a list of joint names',
                       'the 18 joint names, each once')
        order = tuple(order_value)
    return RobotDescription(legs=legs, body=body, sim=sim, joint_order=order, **top)


def default_description() -> RobotDescription:
    """Return the generic default hexapod (the values of ``config/hexapod.yaml``)."""
    return description_from_mapping({})


def load_description(path: Union[str, Path]) -> RobotDescription:
    """Read and validate a robot description YAML file (see the module docstring)."""
    import yaml  # local import: PyYAML is only needed for files

    p = Path(path)
    try:
        text = p.read_text(encoding='utf-8')
    except OSError as exc:
        raise DescriptionError(
            f'cannot read robot description {str(p)!r}: {exc.strerror}') from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise DescriptionError(
            f'robot description {str(p)!r} is not valid YAML: {exc}') from None
    if doc is not None and not isinstance(doc, dict):
        raise DescriptionError(
            f'robot description {str(p)!r} must be a mapping of keys '
            f'({", ".join(tuple(TOP_SPECS) + SECTIONS)})')
    return description_from_mapping(doc)


def to_mapping(desc: RobotDescription) -> Dict[str, Any]:
    """Return the YAML structure of ``desc`` (every value explicit; inverse of reading)."""
    legs: Dict[str, Any] = {}
    for g in desc.legs:
        joints: Dict[str, Any] = {}
        for kind, j in zip(JOINTS, g.joints):
            joints[kind] = {'name': j.name, 'min_rad': j.min_rad, 'max_rad': j.max_rad,
                            'max_velocity_rad_s': j.max_velocity_rad_s}
        legs[g.leg] = {'mount_m': list(g.mount_m), 'mount_yaw_rad': g.mount_yaw_rad,
                       'neutral_foot_m': list(g.neutral_foot_m), 'coxa_m': g.coxa_m,
                       'femur_m': g.femur_m, 'tibia_m': g.tibia_m, 'joints': joints}
    order: List[str] = list(desc.joint_order)
    return {
        'stride_scale': desc.stride_scale, 'stance_height_m': desc.stance_height_m,
        'step_height_m': desc.step_height_m, 'max_lift_ratio': desc.max_lift_ratio,
        'body': {k: getattr(desc.body, k) for k in BODY_SPECS},
        'legs': legs, 'joint_order': order,
        'sim': {k: getattr(desc.sim, k) for k in SIM_SPECS},
    }
