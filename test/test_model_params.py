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

"""Parameters: MODEL.md's names and defaults, the params file, and validation errors."""

from pathlib import Path

import pytest

from leg_controller.model import ParameterError, Params, SPECS
from leg_controller.model.params import EXTENSION_KEYS
from leg_controller.tables import params_from_file

pytestmark = pytest.mark.unit

CONFIG = Path(__file__).resolve().parent.parent / 'config' / 'stick_insect.yaml'

# Source: the table "Parameter names" of ../shared/MODEL.md (copied by hand, checked below).
MODEL_MD_DEFAULTS = {
    'dt_s': 0.005, 'aep_mm': 10.0, 'pep_mm': -10.0, 'pep_limit_mm': -18.0,
    'min_stroke_mm': 5.0, 'protraction_velocity_mm_s': 100.0, 'retraction_ratio': 0.5,
    'retraction_scale': (1.0,) * 6, 'm1_shift_mm': 8.0, 'm1_contra_shift_mm': 0.0,
    'm2_shift_mm': 4.0, 'm2_onset_mm': 1.0, 'm2_width_mm': 3.0,
    'm2_contra_strength': (1.0, 1.0, 1.0), 'm3_ipsi_gain': 0.5, 'm3_width': 0.15,
    'm3_inhibition': 0.3, 'm3_contra_strength': (1.0, 0.5, 0.25), 'contra_po_floor': 0.0,
    'targeting': True, 'target_gap_mm': 2.0, 'target_fixed_mm': 11.0,
    'segment_origin_mm': (0.0, -20.0, -40.0), 'foot_lateral_mm': (20.0, 20.0, 20.0),
    'com_x_mm': -20.0, 'update_order': 'synchronous',
}


def test_defaults_are_model_md_table():
    p = Params()
    assert set(SPECS) - set(EXTENSION_KEYS) == set(MODEL_MD_DEFAULTS)
    # The extension beyond MODEL.md (sensory touch-down) is off by default.
    assert p.touchdown_from_contact is False
    for name, value in MODEL_MD_DEFAULTS.items():
        assert getattr(p, name) == value, name


def test_float_defaults_are_floats():
    # A ROS parameter declared with an int default becomes an integer parameter.
    for name, spec in SPECS.items():
        if spec.kind == 'float':
            assert isinstance(spec.default, float), name
        if spec.kind == 'floats':
            assert all(isinstance(v, float) for v in spec.default), name


def test_config_file_holds_the_defaults():
    assert Params.from_yaml(CONFIG) == Params()


def test_node_section_is_merged_and_node_keys_ignored_when_the_caller_names_them(tmp_path):
    f = tmp_path / 'p.yaml'
    f.write_text('/**:\n  ros__parameters:\n    retraction_ratio: 0.3\n    mode: lockstep\n'
                 'leg_L1:\n  ros__parameters:\n    initial_position: 4.0\n'
                 '    retraction_ratio: 0.4\n')
    node_keys = {'mode', 'initial_position'}
    assert Params.from_yaml(f, ignore=node_keys).retraction_ratio == 0.3
    assert Params.from_yaml(f, node='leg_L1', ignore=node_keys).retraction_ratio == 0.4
    # the model knows only its own names: a node key it was not told of is unknown
    with pytest.raises(ParameterError, match="unknown parameter.*'mode'"):
        Params.from_yaml(f)
    # tables.params_from_file tells it every node table's keys
    assert params_from_file(f, 'leg_L1') == Params(retraction_ratio=0.4)


@pytest.mark.parametrize('kwargs, words', [
    ({'pep_mm': 12.0}, ['pep_mm', '12.0', 'aep_mm']),
    ({'protraction_velocity_mm_s': 0.0}, ['protraction_velocity_mm_s', '0.0', '(0.0,']),
    ({'retraction_ratio': -0.5}, ['retraction_ratio', '-0.5', 'allowed']),
    ({'m2_shift_mm': -1.0}, ['m2_shift_mm', '-1.0', '[0.0, 200.0]']),
    ({'m3_contra_strength': (1.0, -0.5, 0.25)}, ['m3_contra_strength', 'list of 3']),
    ({'retraction_scale': (1.0, 1.0)}, ['retraction_scale', 'expected 6 values']),
    ({'targeting': 'yes'}, ['targeting', 'true or false']),
    ({'m1_shift_mm': '8'}, ['m1_shift_mm', 'expected a number, got str']),
    ({'m1_shift_mm': True}, ['m1_shift_mm', 'expected a number, got bool']),
    ({'dt_s': float('nan')}, ['dt_s', 'not finite']),
    ({'update_order': 'random'}, ['update_order', "'synchronous', 'sequential'"]),
    ({'pep_limit_mm': -5.0}, ['pep_limit_mm', 'pep_mm']),
    ({'min_stroke_mm': 25.0}, ['min_stroke_mm', 'amplitude']),
])
def test_invalid_values_name_key_value_and_range(kwargs, words):
    with pytest.raises(ParameterError) as info:
        Params(**kwargs)
    for w in words:
        assert w in str(info.value)


def test_replace_validates_and_rejects_unknown():
    p = Params()
    assert p.replace(retraction_ratio=0.2).retraction_ratio == 0.2
    assert p.retraction_ratio == 0.5  # frozen: the original is unchanged
    with pytest.raises(ParameterError, match='retraction_ratio'):
        p.replace(retraction_ratio=0.0)
    with pytest.raises(ParameterError, match="unknown parameter.*'speed'"):
        p.replace(speed=1.0)


def test_unknown_key_in_file_is_rejected(tmp_path):
    f = tmp_path / 'p.yaml'
    f.write_text('/**:\n  ros__parameters:\n    m9_shift_mm: 1.0\n')
    with pytest.raises(ParameterError, match="unknown parameter.*'m9_shift_mm'"):
        Params.from_yaml(f)


@pytest.mark.parametrize('text, words', [
    ('just a string\n', ['must map node names']),
    ('/**:\n  ros__parameters: [1, 2]\n', ['ros__parameters']),
    ('other_node:\n  ros__parameters: {}\n', ["no '/**' section"]),
    ('/**: {ros__parameters: {a: [}\n', ['not valid YAML']),
])
def test_bad_params_files(tmp_path, text, words):
    f = tmp_path / 'p.yaml'
    f.write_text(text)
    with pytest.raises(ParameterError) as info:
        Params.from_yaml(f)
    for w in words:
        assert w in str(info.value)


def test_missing_file_names_the_path(tmp_path):
    with pytest.raises(ParameterError, match='cannot read params file .*nope.yaml'):
        Params.from_yaml(tmp_path / 'nope.yaml')


def test_per_leg_retraction_velocity():
    p = Params(retraction_ratio=0.4, retraction_scale=(1.0, 1.0, 1.0, 1.1, 1.1, 1.1))
    vr = p.retraction_velocities_mm_s()
    assert vr.shape == (6,)
    assert vr[0] == pytest.approx(40.0) and vr[3] == pytest.approx(44.0)
    assert p.retraction_velocity_mm_s('R2') == pytest.approx(44.0)
