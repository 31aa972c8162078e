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

"""Terrain specs, their ground geometry and its MJCF, checked against MuJoCo's ray cast.

The MJCF of every kind must compile, and :meth:`Terrain.height_at` must equal what
``mujoco.mj_ray`` finds straight down at a grid of points (no hit where it says there is
no ground). Grid points avoid box edges by their odd spacing.
"""

import math
from typing import List

import mujoco
import numpy as np
import pytest

from leg_controller.experiments.terrain import (
    DEFAULT_BLOCK_M, DEFAULT_CELL_M, DEFAULT_SPACING_M, DEFAULT_TREAD_M, mjcf_fragment,
    NO_GROUND, parse_terrain, Terrain, terrain_geometry, TerrainSpec)
from leg_controller.schema import ParameterError
from leg_controller.sim.mjcf import FLOOR_NAME

pytestmark = pytest.mark.unit

SPECS = ['flat', 'slope:12', 'slope:-8', 'rough:0.03', 'rough:0.02:0.1', 'blocks:0.04',
         'gaps:0.08', 'stairs:0.03', 'mixed']
RANDOM = ['rough:0.03', 'blocks:0.04', 'mixed']


def test_parse_every_kind_with_defaults() -> None:
    assert parse_terrain('flat') == TerrainSpec('flat')
    assert parse_terrain(' Mixed ') == TerrainSpec('mixed')
    assert parse_terrain('slope:12.5') == TerrainSpec('slope', 12.5)
    assert parse_terrain('slope:-20') == TerrainSpec('slope', -20.0)
    assert parse_terrain('rough:0.02') == TerrainSpec('rough', 0.02, DEFAULT_CELL_M)
    assert parse_terrain('rough:0.02:0.1') == TerrainSpec('rough', 0.02, 0.1)
    assert parse_terrain('blocks:0.03') == TerrainSpec('blocks', 0.03, DEFAULT_BLOCK_M)
    assert parse_terrain('gaps:0.05') == TerrainSpec('gaps', 0.05, DEFAULT_SPACING_M)
    assert parse_terrain('gaps:0.05:0.3') == TerrainSpec('gaps', 0.05, 0.3)
    assert parse_terrain('stairs:0.02') == TerrainSpec('stairs', 0.02, DEFAULT_TREAD_M)
    assert parse_terrain('stairs:0.02:0.15') == TerrainSpec('stairs', 0.02, 0.15)


@pytest.mark.parametrize('spec', SPECS)
def test_canonical_text_round_trips(spec: str) -> None:
    parsed = parse_terrain(spec)
    assert parse_terrain(str(parsed)) == parsed


@pytest.mark.parametrize('spec, message', [
    ('hills:0.1', "unknown terrain kind 'hills'"),
    ('', "unknown terrain kind ''"),
    ('flat:1', 'terrain flat takes no values'),
    ('slope', 'expected slope:DEG'),
    ('slope:5:1', 'expected slope:DEG'),
    ('slope:steep', "DEG must be a number, got 'steep'"),
    ('slope:25', "'slope DEG' = 25.0 is invalid: above the allowed range"
     '; allowed: a finite number in [-20.0, 20.0]'),
    ('slope:nan', "'slope DEG' = nan is invalid: not finite"),
    ('rough:0', "'rough AMPLITUDE_M' = 0.0 is invalid: below the allowed range"
     '; allowed: a finite number in (0.0, 0.06]'),
    ('rough:0.1', "'rough AMPLITUDE_M' = 0.1 is invalid: above"),
    ('rough:0.02:0.001', "'rough CELL_M' = 0.001 is invalid: below the allowed range"
     '; allowed: a finite number in [0.01, 0.5]'),
    ('blocks:-0.01', "'blocks HEIGHT_M' = -0.01 is invalid: below"),
    ('blocks:0.02:1', "'blocks SIZE_M' = 1.0 is invalid: above"),
    ('gaps:0.2', "'gaps WIDTH_M' = 0.2 is invalid: above the allowed range"
     '; allowed: a finite number in (0.0, 0.12]'),
    ('gaps:0.05:0.01', "'gaps SPACING_M' = 0.01 is invalid: below"),
    ('stairs:0.1', "'stairs HEIGHT_M' = 0.1 is invalid: above"),
    ('stairs:0.02:0.01', "'stairs DEPTH_M' = 0.01 is invalid: below"),
    ('stairs:0.02:0.1:3', 'expected stairs:HEIGHT_M[:DEPTH_M]'),
])
def test_bad_specs_raise_with_a_clear_message(spec: str, message: str) -> None:
    with pytest.raises(ParameterError) as info:
        parse_terrain(spec)
    assert message in str(info.value)
    assert isinstance(info.value, ValueError)


def test_unknown_kind_lists_the_syntax() -> None:
    with pytest.raises(ParameterError) as info:
        parse_terrain('ice')
    for kind in ('flat', 'slope:DEG', 'rough:AMPLITUDE_M[:CELL_M]', 'blocks:HEIGHT_M[:SIZE_M]',
                 'gaps:WIDTH_M[:SPACING_M]', 'stairs:HEIGHT_M[:DEPTH_M]', 'mixed'):
        assert kind in str(info.value)


def test_bad_sizes_and_stairs_that_do_not_fit_raise() -> None:
    with pytest.raises(ParameterError, match="'terrain length_m' = 0.5 is invalid"):
        terrain_geometry(parse_terrain('flat'), 0, length_m=0.5)
    with pytest.raises(ParameterError, match="'terrain width_m' = 0.1 is invalid"):
        terrain_geometry(parse_terrain('flat'), 0, width_m=0.1)
    with pytest.raises(ParameterError, match='too short for one step up and down'):
        terrain_geometry(parse_terrain('stairs:0.02:0.5'), 0, length_m=1.2)


def _same(a: Terrain, b: Terrain) -> bool:
    if a.boxes != b.boxes or len(a.fields) != len(b.fields):
        return False
    return all(np.array_equal(f.elevation_m, g.elevation_m) for f, g in zip(a.fields, b.fields))


@pytest.mark.parametrize('spec', SPECS)
def test_same_seed_same_terrain(spec: str) -> None:
    a = terrain_geometry(parse_terrain(spec), 7)
    b = terrain_geometry(parse_terrain(spec), 7)
    assert _same(a, b)
    assert mjcf_fragment(a) == mjcf_fragment(b)


@pytest.mark.parametrize('spec', RANDOM)
def test_other_seed_other_terrain(spec: str) -> None:
    a = terrain_geometry(parse_terrain(spec), 7)
    b = terrain_geometry(parse_terrain(spec), 8)
    assert not _same(a, b)


def _compile(terrain: Terrain) -> 'mujoco.MjModel':
    return mujoco.MjModel.from_xml_string(f'<mujoco>{mjcf_fragment(terrain)}</mujoco>')


def _ray_heights(model: 'mujoco.MjModel', points: List[List[float]]) -> List[float]:
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    geom = np.zeros(1, np.int32)
    out = []
    for x, y in points:
        dist = mujoco.mj_ray(model, data, np.array([x, y, 5.0]), np.array([0.0, 0.0, -1.0]),
                             None, 1, -1, geom)
        out.append(5.0 - dist if dist >= 0 else NO_GROUND)
    return out


@pytest.mark.parametrize('spec', SPECS)
def test_height_at_agrees_with_mujoco_ray_cast(spec: str) -> None:
    terrain = terrain_geometry(parse_terrain(spec), 3)
    model = _compile(terrain)
    x0, x1 = terrain.x_range_m
    half = 0.5 * terrain.width_m
    points = [[float(x), float(y)]
              for x in np.linspace(x0 + 0.013, x1 - 0.017, 151)
              for y in np.linspace(-half + 0.011, half - 0.019, 11)]
    rays = _ray_heights(model, points)
    mine = [terrain.height_at(x, y) for x, y in points]
    # MuJoCo stores heightfield data in float32: micrometre agreement there.
    tol = 1e-6 if terrain.fields else 1e-9
    for (x, y), r, h in zip(points, rays, mine):
        if r == NO_GROUND or h == NO_GROUND:
            assert r == h, f'{spec} at ({x:.3f}, {y:.3f}): ray {r}, height_at {h}'
        else:
            assert r == pytest.approx(h, abs=tol), f'{spec} at ({x:.3f}, {y:.3f})'
    assert len(set(mine)) > 1 or spec == 'flat'


def test_flat_is_the_floor_at_zero() -> None:
    terrain = terrain_geometry(parse_terrain('flat'), 0)
    model = _compile(terrain)
    assert model.ngeom == 1
    assert mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, 0) == FLOOR_NAME
    assert model.geom_type[0] == mujoco.mjtGeom.mjGEOM_PLANE
    far = [[0.0, 0.0], [12.3, -4.5], [-30.0, 20.0]]
    assert _ray_heights(model, far) == [0.0, 0.0, 0.0]
    assert [terrain.height_at(x, y) for x, y in far] == [0.0, 0.0, 0.0]


def test_features_have_the_shapes_the_spec_asks_for() -> None:
    slope = terrain_geometry(parse_terrain('slope:10'), 0)
    rise = slope.height_at(2.35, 0.0) - slope.height_at(1.35, 0.0)
    assert rise == pytest.approx(math.tan(math.radians(10.0)))
    assert slope.height_at(0.0, 0.0) == 0.0
    stairs = terrain_geometry(parse_terrain('stairs:0.03:0.2'), 0)
    tops = [stairs.height_at(0.35 + 0.2 * k + 0.1, 0.0) for k in range(9)]
    assert tops == pytest.approx([0.03, 0.06, 0.09, 0.12, 0.12, 0.09, 0.06, 0.03, 0.0])
    gaps = terrain_geometry(parse_terrain('gaps:0.08:0.2'), 0)
    assert gaps.height_at(0.35 + 0.1, 0.0) == 0.0
    assert gaps.height_at(0.35 + 0.24, 0.0) == NO_GROUND
    assert gaps.height_at(0.35 + 0.38, 0.0) == 0.0
    rough = terrain_geometry(parse_terrain('rough:0.03'), 0)
    elev = rough.fields[0].elevation_m
    assert elev.min() == 0.0 and 0.02 < elev.max() <= 0.03
    blocks = terrain_geometry(parse_terrain('blocks:0.04'), 0)
    raised = [b.centre_m[2] + b.half_m[2] for b in blocks.boxes[2:]]
    assert min(raised) >= 0.02 and max(raised) <= 0.04
    assert terrain_geometry(parse_terrain('rough:0.03'), 0).height_at(5.0, 0.0) == NO_GROUND
