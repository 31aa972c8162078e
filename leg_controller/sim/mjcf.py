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

"""The MJCF (MuJoCo XML) model of a hexapod, generated from a :class:`RobotDescription`.

One function, :func:`build_mjcf`, writes the whole model; names that the physics wrapper
looks up are given by the small helpers below, so they are written once.

What the model holds (frames and joint conventions are those of
:mod:`leg_controller.kinematics.description`):

- the floor: a plane at ``z = 0``;
- the body ``base_link``: a free body (6 DOF), a box of the description's size and mass,
  started at ``stance_height_m + foot_radius_m`` above the floor (the foot sphere's centre
  is the kinematic foot point, so its lowest point touches the floor when the body centre
  stands at ``stance_height_m`` above the foot points);
- per leg: coxa, femur and tibia links (capsules sharing the leg's mass by length) on
  hinges about the description's axes, named with the description's joint names and
  limited to its ranges, with its joint damping; a spherical foot with the description's
  friction (it takes precedence over the floor's) and a site at the foot point;
- one position servo per joint, in command order (:attr:`RobotDescription.joint_names`):
  stiffness ``kp_nm_rad``, torque limited to ``force_limit_nm``, control range equal to
  the joint range;
- a chase camera that follows the body's centre of mass at a fixed offset;
- ``implicitfast`` integration at ``timestep_s``.

Only the feet and the body collide, and only with the floor (links are visual): the
contacts that the simulator reports are foot contacts by construction.
"""

import math
from typing import List, Sequence
import xml.etree.ElementTree as ET

from leg_controller.kinematics.description import RobotDescription
from leg_controller.kinematics.geometry import COXA_AXIS, FEMUR_AXIS, JOINTS, TIBIA_AXIS
from leg_controller.kinematics.leg import solve_ik

BODY_NAME = 'base_link'
"""Name of the free body (the odometry's child frame)."""
FREE_JOINT_NAME = 'base_free'
"""Name of the body's free joint."""
FLOOR_NAME = 'floor'
"""Name of the floor geom."""
CHASE_CAMERA = 'chase'
"""Name of the chase camera."""
LINK_RADIUS_M = 0.008
"""Radius of the link capsules (m; visual only, they do not collide)."""
ARMATURE_KG_M2 = 0.0002
"""Reflected rotor inertia added to every joint (kg m^2; a small servo's gearbox). It keeps
the light distal links stable at a 1-2 ms step without changing the walk."""
CAMERA_OFFSET_M = (-0.38, -0.42, 0.26)
"""Chase camera position relative to the body's centre of mass (m, world axes)."""
OFFSCREEN_SIZE_PX = (1280, 960)
"""Largest frame (width, height) that can be rendered off screen from this model."""
SHADOW_MAP_PX = 2048
"""Shadow map size (pixels; MuJoCo's default 4096 costs software renderers much time)."""

_AXES = {'coxa': COXA_AXIS, 'femur': FEMUR_AXIS, 'tibia': TIBIA_AXIS}
_CONTACT_FLOOR = ('1', '2')   # contype, conaffinity of the floor
_CONTACT_BODY = ('2', '1')    # feet and body: collide with the floor, never with each other
_CONTACT_NONE = ('0', '0')


def foot_geom_name(leg: str) -> str:
    """Return the name of ``leg``'s foot geom."""
    return f'{leg}_foot'


def foot_site_name(leg: str) -> str:
    """Return the name of the site at ``leg``'s foot point."""
    return f'{leg}_foot_site'


def actuator_name(joint_name: str) -> str:
    """Return the name of the position servo of the joint ``joint_name``."""
    return f'{joint_name}_servo'


def _num(v: float) -> str:
    """Format a number for MJCF (round-trip exact)."""
    return repr(float(v))


def _vec(values: Sequence[float]) -> str:
    return ' '.join(_num(v) for v in values)


def neutral_joint_positions(desc: RobotDescription) -> Sequence[float]:
    """Return the 18 joint angles (rad, leg-major order) of the neutral stance.

    Leg-major order is ``L1 coxa, L1 femur, L1 tibia, L2 coxa, ...`` (the order of the
    joints in the model tree).
    """
    out: List[float] = []
    for g in desc.legs:
        foot = (g.neutral_foot_m[0], g.neutral_foot_m[1], -desc.stance_height_m)
        out.extend(solve_ik(g, foot).q_rad)
    return out


def start_height_m(desc: RobotDescription) -> float:
    """Return the body centre's height above the floor in the neutral stance (m)."""
    return desc.stance_height_m + desc.sim.foot_radius_m


def _contact(elem: ET.Element, kind: Sequence[str]) -> None:
    elem.set('contype', kind[0])
    elem.set('conaffinity', kind[1])


def _assets(root: ET.Element) -> None:
    asset = ET.SubElement(root, 'asset')
    ET.SubElement(asset, 'texture', name='grid', type='2d', builtin='checker', width='512',
                  height='512', rgb1='0.78 0.80 0.82', rgb2='0.62 0.65 0.68')
    ET.SubElement(asset, 'material', name='grid', texture='grid', texrepeat='10 10',
                  reflectance='0.05')
    ET.SubElement(asset, 'texture', name='sky', type='skybox', builtin='gradient',
                  rgb1='0.55 0.70 0.90', rgb2='0.95 0.97 1.0', width='256', height='256')


def _leg(parent: ET.Element, desc: RobotDescription, index: int) -> None:
    g = desc.legs[index]
    sim = desc.sim
    total = g.coxa_m + g.femur_m + g.tibia_m
    half = 0.5 * g.mount_yaw_rad
    body = parent
    lengths = (g.coxa_m, g.femur_m, g.tibia_m)
    for k, (kind, joint, length) in enumerate(zip(JOINTS, g.joints, lengths)):
        attrs = {'name': f'{g.leg}_{kind}_link'}
        if k == 0:
            attrs['pos'] = _vec(g.mount_m)
            attrs['quat'] = _vec((math.cos(half), 0.0, 0.0, math.sin(half)))
        else:
            attrs['pos'] = _vec((lengths[k - 1], 0.0, 0.0))
        body = ET.SubElement(body, 'body', attrs)
        ET.SubElement(body, 'joint', name=joint.name, type='hinge', axis=_vec(_AXES[kind]),
                      limited='true', range=_vec((joint.min_rad, joint.max_rad)),
                      damping=_num(sim.damping_nm_s_rad), armature=_num(ARMATURE_KG_M2))
        link = ET.SubElement(body, 'geom', name=f'{g.leg}_{kind}_geom', type='capsule',
                             fromto=_vec((0.0, 0.0, 0.0, length, 0.0, 0.0)),
                             size=_num(LINK_RADIUS_M), mass=_num(sim.leg_mass_kg * length / total),
                             rgba='0.25 0.35 0.55 1' if g.leg[0] == 'L' else '0.55 0.30 0.25 1')
        _contact(link, _CONTACT_NONE)
    foot = ET.SubElement(body, 'geom', name=foot_geom_name(g.leg), type='sphere',
                         pos=_vec((g.tibia_m, 0.0, 0.0)), size=_num(sim.foot_radius_m),
                         mass='0', priority='1', condim='3',
                         friction=_vec((sim.foot_friction, 0.005, 0.0001)),
                         rgba='0.15 0.15 0.15 1')
    _contact(foot, _CONTACT_BODY)
    ET.SubElement(body, 'site', name=foot_site_name(g.leg), pos=_vec((g.tibia_m, 0.0, 0.0)),
                  size='0.003')


def build_mjcf(desc: RobotDescription) -> str:
    """Return the MJCF XML of the hexapod ``desc`` (see the module docstring)."""
    root = ET.Element('mujoco', model='hexapod')
    ET.SubElement(root, 'compiler', angle='radian', autolimits='true')
    ET.SubElement(root, 'option', timestep=_num(desc.sim.timestep_s), integrator='implicitfast',
                  gravity='0 0 -9.81')
    visual = ET.SubElement(root, 'visual')
    ET.SubElement(visual, 'quality', shadowsize=str(SHADOW_MAP_PX))
    ET.SubElement(visual, 'global', offwidth=str(OFFSCREEN_SIZE_PX[0]),
                  offheight=str(OFFSCREEN_SIZE_PX[1]))
    ET.SubElement(visual, 'headlight', ambient='0.35 0.35 0.35', diffuse='0.5 0.5 0.5')
    _assets(root)

    world = ET.SubElement(root, 'worldbody')
    ET.SubElement(world, 'light', name='sun', pos='0 0 3', dir='0 0 -1', directional='true')
    floor = ET.SubElement(world, 'geom', name=FLOOR_NAME, type='plane', size='0 0 0.05',
                          material='grid', friction=_vec((desc.sim.foot_friction, 0.005, 0.0001)))
    _contact(floor, _CONTACT_FLOOR)

    body = ET.SubElement(world, 'body', name=BODY_NAME,
                         pos=_vec((0.0, 0.0, start_height_m(desc))))
    ET.SubElement(body, 'freejoint', name=FREE_JOINT_NAME)
    b = desc.body
    torso = ET.SubElement(body, 'geom', name='torso', type='box',
                          size=_vec((0.5 * b.length_m, 0.5 * b.width_m, 0.5 * b.height_m)),
                          mass=_num(b.mass_kg), rgba='0.80 0.78 0.70 1')
    _contact(torso, _CONTACT_BODY)
    ET.SubElement(body, 'site', name='imu', pos='0 0 0', size='0.005')
    ET.SubElement(body, 'camera', name=CHASE_CAMERA, mode='trackcom', pos=_vec(CAMERA_OFFSET_M),
                  xyaxes=_vec(_camera_axes(CAMERA_OFFSET_M)))
    for i in range(len(desc.legs)):
        _leg(body, desc, i)

    actuators = ET.SubElement(root, 'actuator')
    limits = {j.name: j for g in desc.legs for j in g.joints}
    force = desc.sim.force_limit_nm
    for name in desc.joint_names:
        j = limits[name]
        ET.SubElement(actuators, 'position', name=actuator_name(name), joint=name,
                      kp=_num(desc.sim.kp_nm_rad), ctrlrange=_vec((j.min_rad, j.max_rad)),
                      forcerange=_vec((-force, force)))
    ET.indent(root)
    return ET.tostring(root, encoding='unicode')


def _camera_axes(offset: Sequence[float]) -> Sequence[float]:
    """Return MJCF ``xyaxes`` of a camera at ``offset`` looking at the origin (right, up)."""
    dx, dy, dz = (-float(v) for v in offset)      # viewing direction (the camera's -z)
    right = (dy, -dx, 0.0)                        # horizontal, perpendicular to the view
    zx, zy, zz = -dx, -dy, -dz                    # the camera's z; up = z x right
    up = (zy * right[2] - zz * right[1], zz * right[0] - zx * right[2],
          zx * right[1] - zy * right[0])
    return tuple(right) + tuple(up)
