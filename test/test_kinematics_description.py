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

"""Robot description: config/hexapod.yaml, defaults, renaming, and validation errors."""

import math
import pathlib

import pytest

from leg_controller.kinematics.description import (
    default_description, description_from_mapping, DescriptionError, load_description,
    to_mapping)
from leg_controller.model.params import Params
from leg_controller.model.topology import LEGS

pytestmark = pytest.mark.unit

REPO = pathlib.Path(__file__).resolve().parent.parent
CONFIG = REPO / 'config' / 'hexapod.yaml'


def test_config_file_equals_the_code_defaults() -> None:
    assert load_description(CONFIG) == default_description()


def test_defaults_follow_the_stated_proportions() -> None:
    d = default_description()
    assert [g.leg for g in d.legs] == list(LEGS)
    # Mount x: segment_origin_mm centred and scaled by 6 (stated in the module and YAML).
    origins = Params().segment_origin_mm
    centre = sum(origins) / 3.0
    for g in d.legs:
        seg = LEGS.index(g.leg) % 3
        assert g.mount_m[0] == pytest.approx((origins[seg] - centre) * 6e-3)
        assert abs(g.mount_m[1]) == pytest.approx(0.06)
        assert math.copysign(1.0, g.mount_m[1]) == (1.0 if g.leg[0] == 'L' else -1.0)
    assert 1.5 <= d.total_mass_kg <= 2.0
    assert d.body.length_m == pytest.approx(0.30)
    assert d.joint_names[:3] == ('L1_coxa_joint', 'L1_femur_joint', 'L1_tibia_joint')
    assert d.joint_names[-1] == 'R3_tibia_joint'
    assert len(set(d.joint_names)) == 18


def test_round_trip_through_the_yaml_structure() -> None:
    d = default_description()
    assert description_from_mapping(to_mapping(d)) == d


def test_phantomx_style_names_and_order() -> None:
    sides = {'L': 'l', 'R': 'r'}
    segs = ('front', 'middle', 'rear')
    legs = {}
    names = []
    for leg in LEGS:
        base = f'{sides[leg[0]]}_{segs[int(leg[1]) - 1]}'
        legs[leg] = {'joints': {k: {'name': f'{base}_{k}_joint'}
                                for k in ('coxa', 'femur', 'tibia')}}
        names += [f'{base}_{k}_joint' for k in ('coxa', 'femur', 'tibia')]
    order = sorted(names)
    d = description_from_mapping({'legs': legs, 'joint_order': order})
    assert d.leg('L1').joint_names == (
        'l_front_coxa_joint', 'l_front_femur_joint', 'l_front_tibia_joint')
    assert d.joint_names == tuple(order)
    # command_index maps leg-major slots to the command order.
    idx = d.command_index()
    assert [names[i] for i in idx] == order


def test_per_leg_override_of_shared_limits() -> None:
    d = description_from_mapping({
        'leg_defaults': {'joints': {'coxa': {'max_velocity_rad_s': 5.0}}},
        'legs': {'R2': {'joints': {'coxa': {'max_velocity_rad_s': 6.0}}}}})
    assert d.leg('L1').joints[0].max_velocity_rad_s == 5.0
    assert d.leg('R2').joints[0].max_velocity_rad_s == 6.0
    assert d.leg('R2').joints[1].max_velocity_rad_s == 12.0  # the default


@pytest.mark.parametrize('doc, words', [
    ({'stride_scale': 0.0}, ["'stride_scale' = 0.0", 'below the allowed range', '(0.0, 20.0]']),
    ({'stance_height_m': 'high'}, ["'stance_height_m' = 'high'", 'expected a number']),
    ({'sim': {'kp_nm_rad': float('nan')}}, ["'sim.kp_nm_rad'", 'not finite']),
    ({'body': {'mass_kg': -1}}, ["'body.mass_kg' = -1", 'below']),
    ({'legs': {'L4': {}}}, ["'L4'", "in 'legs'", 'L1, L2, L3, R1, R2, R3']),
    ({'legs': {'L1': {'mount_m': [0.1, 0.2]}}}, ["'legs.L1.mount_m'", 'expected 3 values']),
    ({'legs': {'L1': {'femur_m': 0}}}, ["'legs.L1.femur_m' = 0", 'below']),
    ({'legs': {'L2': {'joints': {'tibia': {'min_rad': 0.5}}}}},
     ["'legs.L2.joints.tibia.min_rad' = 0.5", "must be below 'max_rad' = 0.0"]),
    ({'legs': {'L1': {'joints': {'knee': {}}}}}, ["'knee'", 'coxa, femur, tibia']),
    ({'legs': {'R1': {'joints': {'coxa': {'name': 'L1_coxa_joint'}}}}},
     ['unique', "'L1_coxa_joint'"]),
    ({'legs': {'L1': {'joints': {'coxa': {'name': 'a b'}}}}}, ["'legs.L1.joints.coxa.name'"]),
    ({'joint_order': ['L1_coxa_joint']}, ["'joint_order'", 'each of the 18']),
    ({'leg_defaults': {'joints': {'coxa': {'name': 'x'}}}}, ['per leg']),
    ({'colour': 'red'}, ["'colour'", 'top level', 'stride_scale']),
    ({'legs': {'L1': {'neutral_foot_m': [0.12, 0.5]}}},
     ["'legs.L1.neutral_foot_m'", 'not reachable']),
])
def test_invalid_values_name_key_value_and_range(doc: dict, words: list) -> None:
    with pytest.raises(DescriptionError) as err:
        description_from_mapping(doc)
    for w in words:
        assert w in str(err.value)


def test_file_errors(tmp_path: pathlib.Path) -> None:
    with pytest.raises(DescriptionError, match='cannot read'):
        load_description(tmp_path / 'missing.yaml')
    bad = tmp_path / 'bad.yaml'
    bad.write_text('[1, 2', encoding='utf-8')
    with pytest.raises(DescriptionError, match='not valid YAML'):
        load_description(bad)
    lst = tmp_path / 'list.yaml'
    lst.write_text('- 1\n', encoding='utf-8')
    with pytest.raises(DescriptionError, match='must be a mapping'):
        load_description(lst)
