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

"""The MuJoCo hexapod: MJCF from the description, physics readings, contacts, determinism."""

import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from leg_controller.kinematics.description import default_description, description_from_mapping
from leg_controller.kinematics.leg import forward_kinematics
from leg_controller.model.topology import LEGS
from leg_controller.sim.mjcf import (
    actuator_name, build_mjcf, foot_geom_name, neutral_joint_positions, start_height_m)
from leg_controller.sim.physics import HexapodPhysics, total_weight_n

pytestmark = pytest.mark.unit


def _renamed_description():
    """Return a description with PhantomX-style joint names in sorted (not leg-major) order."""
    sides = {'L': 'l', 'R': 'r'}
    segs = ('front', 'middle', 'rear')
    legs, names = {}, []
    for leg in LEGS:
        base = f'{sides[leg[0]]}_{segs[int(leg[1]) - 1]}'
        legs[leg] = {'joints': {k: {'name': f'{base}_{k}_joint'}
                                for k in ('coxa', 'femur', 'tibia')}}
        names += [f'{base}_{k}_joint' for k in ('coxa', 'femur', 'tibia')]
    return description_from_mapping({
        'legs': legs, 'joint_order': sorted(names),
        'sim': {'kp_nm_rad': 20.0, 'force_limit_nm': 1.5, 'foot_friction': 0.7,
                'timestep_s': 0.002}})


@pytest.fixture(scope='module')
def standing():
    """Return the default robot after 1 s standing in its neutral stance."""
    physics = HexapodPhysics(default_description())
    physics.settle(1.0)
    return physics


def test_mjcf_carries_the_description() -> None:
    desc = _renamed_description()
    xml = build_mjcf(desc)
    root = ET.fromstring(xml)
    option = root.find('option')
    assert option.get('integrator') == 'implicitfast'
    assert float(option.get('timestep')) == 0.002
    model = mujoco.MjModel.from_xml_string(xml)
    assert model.nu == 18
    limits = {j.name: j for g in desc.legs for j in g.joints}
    for i, name in enumerate(desc.joint_names):
        # Actuators in command order, each on its joint, with the YAML's gain and limits.
        assert mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, i) == actuator_name(name)
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        assert jid >= 0 and model.actuator_trnid[i, 0] == jid
        assert model.jnt_type[jid] == mujoco.mjtJoint.mjJNT_HINGE
        assert tuple(model.jnt_range[jid]) == (limits[name].min_rad, limits[name].max_rad)
        assert model.jnt_limited[jid]
        assert model.actuator_gainprm[i, 0] == 20.0
        assert tuple(model.actuator_forcerange[i]) == (-1.5, 1.5)
        assert tuple(model.actuator_ctrlrange[i]) == tuple(model.jnt_range[jid])
    for leg in LEGS:
        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, foot_geom_name(leg))
        assert model.geom_friction[gid, 0] == 0.7
        assert model.geom_size[gid, 0] == desc.sim.foot_radius_m
    assert sum(model.body_mass) == pytest.approx(desc.total_mass_kg, rel=1e-12)


def test_foot_contacts_use_the_description_friction() -> None:
    """The feet's friction decides the contact, even on a floor of other friction."""
    desc = _renamed_description()          # foot_friction 0.7
    root = ET.fromstring(build_mjcf(desc))
    floor = [g for g in root.iter('geom') if g.get('name') == 'floor'][0]
    floor.set('friction', '2.0 0.005 0.0001')
    model = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding='unicode'))
    data = mujoco.MjData(model)
    leg_major = [n for g in desc.legs for n in g.joint_names]   # the tree's joint order
    neutral = dict(zip(leg_major, neutral_joint_positions(desc)))
    data.qpos[7:] = [neutral[n] for n in leg_major]
    data.ctrl[:] = [neutral[n] for n in desc.joint_names]        # actuators: command order
    mujoco.mj_step(model, data, nstep=20)
    assert data.ncon >= 6
    feet = {mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, foot_geom_name(leg))
            for leg in LEGS}
    for i in range(data.ncon):
        c = data.contact[i]
        assert {int(c.geom1), int(c.geom2)} & feet      # only feet touch the floor
        assert c.friction[0] == 0.7


def test_model_kinematics_equal_the_description_forward_kinematics() -> None:
    """The MJCF chain (axes, offsets, mount yaw) is the chain of kinematics.leg."""
    desc = default_description()
    physics = HexapodPhysics(desc)
    m, d = physics.model, physics.data
    rng = np.random.default_rng(3)
    limits = physics.joint_limits_rad
    for _ in range(20):
        q = rng.uniform(limits[:, 0], limits[:, 1])
        d.qpos[:7] = [0.3, -0.2, 0.5, math.cos(0.4), 0.0, 0.0, math.sin(0.4)]  # any pose
        for name, value in zip(desc.joint_names, q):
            d.qpos[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)]] = value
        mujoco.mj_kinematics(m, d)
        rot = d.xmat[1].reshape(3, 3)
        feet = physics.foot_contacts().foot_position_m
        by_name = dict(zip(desc.joint_names, q))
        for i, g in enumerate(desc.legs):
            fk = forward_kinematics(g, [by_name[n] for n in g.joint_names])
            in_body = rot.T @ (feet[i] - d.xpos[1])
            np.testing.assert_allclose(in_body, fk, atol=1e-12)


def test_starts_in_the_neutral_stance() -> None:
    desc = default_description()
    physics = HexapodPhysics(desc)
    body = physics.body_state()
    assert body.position_m[2] == start_height_m(desc)
    np.testing.assert_array_equal(body.quaternion_wxyz, [1.0, 0.0, 0.0, 0.0])
    feet = physics.foot_contacts().foot_position_m
    for i, g in enumerate(desc.legs):
        np.testing.assert_allclose(feet[i, :2], g.neutral_foot_m, atol=1e-9)
        assert feet[i, 2] == pytest.approx(desc.sim.foot_radius_m, abs=1e-9)
    leg_major = [n for g in desc.legs for n in g.joint_names]
    expected = dict(zip(leg_major, neutral_joint_positions(desc)))
    np.testing.assert_array_equal(physics.joint_targets_rad(),
                                  [expected[n] for n in desc.joint_names])


def test_standing_feet_carry_the_weight(standing) -> None:
    desc = standing.description
    contacts = standing.foot_contacts()
    assert contacts.contact.all()
    assert contacts.normal_force_n.sum() == pytest.approx(total_weight_n(desc), rel=0.01)
    # Symmetric stance, mounts symmetric about the centre: each foot carries about 1/6.
    assert contacts.normal_force_n.min() > 0.1 * total_weight_n(desc)
    body = standing.body_state()
    assert abs(body.position_m[2] - start_height_m(desc)) < 0.005
    assert body.tilt_rad() < math.radians(0.5)
    assert np.abs(body.linear_velocity_world_m_s).max() < 1e-3


def test_a_lifted_foot_leaves_the_ground() -> None:
    physics = HexapodPhysics(default_description())
    physics.settle(0.3)
    targets = physics.joint_targets_rad()
    femur = physics.description.joint_names.index('L2_femur_joint')
    targets[femur] += 0.4        # positive femur angle raises the femur
    physics.set_joint_targets(targets)
    physics.settle(0.3)
    contacts = physics.foot_contacts()
    i = LEGS.index('L2')
    assert not contacts.contact[i] and contacts.normal_force_n[i] == 0.0
    assert contacts.contact[[j for j in range(6) if j != i]].all()
    assert contacts.foot_position_m[i, 2] > 0.02
    assert contacts.normal_force_n.sum() == pytest.approx(
        total_weight_n(physics.description), rel=0.02)


def test_twist_equals_the_rate_of_change_of_the_pose() -> None:
    """Velocities in both frames agree with finite differences of position and orientation."""
    physics = HexapodPhysics(default_description())
    physics.settle(0.2)
    targets = physics.joint_targets_rad()
    names = physics.description.joint_names
    # Swing the coxas of one side: the body turns and shifts.
    for leg in ('L1', 'L2', 'L3'):
        targets[names.index(f'{leg}_coxa_joint')] += 0.3
    physics.set_joint_targets(targets)
    physics.step(40)
    h = physics.timestep_s
    before = physics.body_state()
    physics.step(1)
    mid = physics.body_state()
    physics.step(1)
    after = physics.body_state()
    v_fd = (after.position_m - before.position_m) / (2 * h)
    assert np.linalg.norm(mid.linear_velocity_world_m_s) > 0.01   # it does move
    np.testing.assert_allclose(mid.linear_velocity_world_m_s, v_fd, atol=2e-3)
    rot9 = np.empty(9)
    mujoco.mju_quat2Mat(rot9, mid.quaternion_wxyz)
    rot = rot9.reshape(3, 3)
    np.testing.assert_allclose(rot @ mid.linear_velocity_body_m_s,
                               mid.linear_velocity_world_m_s, atol=1e-12)
    # Angular velocity (world axes) from the quaternion difference: 2 dq q^-1.
    q0, q1 = before.quaternion_wxyz, after.quaternion_wxyz
    dq = np.empty(4)
    mujoco.mju_mulQuat(dq, q1, np.array([q0[0], -q0[1], -q0[2], -q0[3]]))
    w_fd = 2.0 * dq[1:] / (2 * h)
    assert np.linalg.norm(mid.angular_velocity_world_rad_s) > 0.01
    np.testing.assert_allclose(mid.angular_velocity_world_rad_s, w_fd, atol=2e-2)
    np.testing.assert_allclose(rot @ mid.angular_velocity_body_rad_s,
                               mid.angular_velocity_world_rad_s, atol=1e-12)


def test_joint_targets_are_checked_and_clipped() -> None:
    physics = HexapodPhysics(default_description())
    with pytest.raises(ValueError, match=r'shape \(17,\); expected \(18,\)'):
        physics.set_joint_targets(np.zeros(17))
    bad = np.zeros(18)
    bad[4] = math.nan
    with pytest.raises(ValueError, match='not finite: L2_femur_joint'):
        physics.set_joint_targets(bad)
    wide = np.zeros(18)
    wide[0] = 5.0                  # beyond the coxa range
    wide[2] = 0.5                  # beyond the tibia range (max 0)
    assert physics.set_joint_targets(wide) == 2
    limits = physics.joint_limits_rad
    assert physics.joint_targets_rad()[0] == limits[0, 1]
    assert physics.joint_targets_rad()[2] == limits[2, 1]
    with pytest.raises(ValueError, match='steps'):
        physics.step(0)
    with pytest.raises(ValueError, match='joint_noise_rad'):
        HexapodPhysics(default_description(), joint_noise_rad=-1.0)


def _run(seed: int, noise: float) -> np.ndarray:
    physics = HexapodPhysics(default_description(), seed=seed, joint_noise_rad=noise)
    targets = physics.joint_targets_rad()
    for k in range(50):
        targets[1::3] += 0.002 * math.sin(k / 5.0)
        physics.set_joint_targets(targets)
        physics.step(5)
    return np.concatenate([physics.data.qpos, physics.data.qvel])


def test_deterministic_for_a_seed() -> None:
    a, b = _run(1, 0.0), _run(2, 0.0)
    np.testing.assert_array_equal(a, b)              # no noise: the seed plays no part
    c, d, e = _run(7, 0.02), _run(7, 0.02), _run(8, 0.02)
    np.testing.assert_array_equal(c, d)              # same seed: bit-identical
    assert not np.array_equal(c, e)                  # another seed: another start
