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

"""Terrain for the simulated world: spec strings, ground geometry as data, MJCF pieces.

Pure code: :func:`parse_terrain` reads a spec,
:func:`terrain_geometry` turns it (and a seed) into a :class:`Terrain`, the ground as
boxes and heightfields with :meth:`Terrain.height_at` (the local ground height), and
:func:`mjcf_fragment` writes the ``<asset>`` and ``<worldbody>`` elements MuJoCo needs.
**Not wired in yet**: :func:`leg_controller.sim.mjcf.build_mjcf` still writes its own
floor plane, and ``hexapod_sim``, ``run_closed_loop``, the body metrics and
``hexapod render`` know nothing of terrain; that is the next increment.

Spec strings (lengths in metres, angles in degrees; ranges are for the default robot,
about 0.16 m of foot reach and a 30 mm step height):

- ``flat``: the plane ``z = 0`` (the same geom as the robot model's floor).
- ``slope:DEG``: a ramp rising (``DEG > 0``) or falling along ``+x``, DEG in [-20, 20].
- ``rough:AMPLITUDE_M[:CELL_M]``: a heightfield, vertex heights uniform in
  ``[0, AMPLITUDE_M]``, AMPLITUDE_M in (0, 0.06], vertex spacing CELL_M in [0.01, 0.5]
  (default 0.05).
- ``blocks:HEIGHT_M[:SIZE_M]``: square cells of side SIZE_M in [0.02, 0.3] (default 0.08,
  about half the foot reach, as FlyGym's blocks are to the fly's leg); the cells of a
  checkerboard are raised to heights uniform in ``[HEIGHT_M / 2, HEIGHT_M]``, HEIGHT_M
  in (0, 0.06], the others stay at 0.
- ``gaps:WIDTH_M[:SPACING_M]``: gaps across the whole width, WIDTH_M in (0, 0.12] (a
  gap wider than the foot reach cannot be stepped over), separated by SPACING_M of ground
  in [0.05, 1.0] (default 0.2). A gap has no bottom.
- ``stairs:HEIGHT_M[:DEPTH_M]``: up to :data:`STAIR_STEPS` steps of rise HEIGHT_M in
  (0, 0.06] and tread DEPTH_M in [0.05, 0.5] (default 0.2), a landing of one more tread
  at the top, one step fewer down to 0, then flat ground (as many steps as fit, at least
  one).
- ``mixed``: the sections of :data:`MIXED_SECTIONS` in sequence, each a quarter of the
  feature length.

Layout (world frame, ``x`` the walking direction, robot started at the origin): the
ground covers ``x`` in ``[-RUNUP_M, length_m]`` and ``|y| <= width_m / 2``; it is flat
at ``z = 0`` up to ``x = FEATURE_START_M`` and has the features beyond. Outside that
rectangle there is no ground (except for ``flat``, an infinite plane).
"""

from dataclasses import dataclass, field
import math
from typing import Dict, List, Optional, Sequence, Tuple
import xml.etree.ElementTree as ET

import numpy as np

from leg_controller.schema import check_value, ParameterError, Spec
from leg_controller.sim.mjcf import FLOOR_NAME

KINDS = ('flat', 'slope', 'rough', 'blocks', 'gaps', 'stairs', 'mixed')
"""The terrain kinds, in the order of the spec syntax."""
SLOPE_LIMIT_DEG = 20.0
"""Largest ramp angle either way (deg)."""
HEIGHT_LIMIT_M = 0.06
"""Largest rough amplitude, block height and stair rise (m; twice the step height)."""
GAP_LIMIT_M = 0.12
"""Largest gap width (m; below the foot reach)."""
DEFAULT_CELL_M = 0.05
"""Default heightfield vertex spacing of ``rough`` (m)."""
DEFAULT_BLOCK_M = 0.08
"""Default block side of ``blocks`` (m)."""
DEFAULT_SPACING_M = 0.2
"""Default ground between gaps of ``gaps`` (m)."""
DEFAULT_TREAD_M = 0.2
"""Default tread depth of ``stairs`` (m)."""
STAIR_STEPS = 4
"""Most steps up (and as many down) of ``stairs``."""
MIXED_SECTIONS = ('rough:0.015', 'blocks:0.02', 'gaps:0.04', 'stairs:0.02:0.1')
"""The sections of ``mixed``, in walking order."""
RUNUP_M = 0.5
"""Ground behind the start (m)."""
FEATURE_START_M = 0.35
"""Where the features begin, ahead of the start (m; clear of the front feet)."""
GROUND_THICKNESS_M = 0.05
"""Thickness of the ground boxes and of a heightfield's base (m)."""
NO_GROUND = -math.inf
""":meth:`Terrain.height_at` where there is no ground (a gap, off the terrain)."""


def _length(description: str, low: float, high: float, low_open: bool = False) -> Spec:
    return Spec('float', low, description, low, high, low_open=low_open)


_RANGES: Dict[str, Tuple[Tuple[str, Spec], Optional[Tuple[str, Spec, float]]]] = {
    # kind: (first value: name, range), (optional second value: name, range, default)
    'slope': (('DEG', _length('ramp angle (deg)', -SLOPE_LIMIT_DEG, SLOPE_LIMIT_DEG)), None),
    'rough': (('AMPLITUDE_M', _length('vertex height range (m)', 0.0, HEIGHT_LIMIT_M, True)),
              ('CELL_M', _length('vertex spacing (m)', 0.01, 0.5), DEFAULT_CELL_M)),
    'blocks': (('HEIGHT_M', _length('largest block height (m)', 0.0, HEIGHT_LIMIT_M, True)),
               ('SIZE_M', _length('block side (m)', 0.02, 0.3), DEFAULT_BLOCK_M)),
    'gaps': (('WIDTH_M', _length('gap width (m)', 0.0, GAP_LIMIT_M, True)),
             ('SPACING_M', _length('ground between gaps (m)', 0.05, 1.0), DEFAULT_SPACING_M)),
    'stairs': (('HEIGHT_M', _length('step rise (m)', 0.0, HEIGHT_LIMIT_M, True)),
               ('DEPTH_M', _length('tread depth (m)', 0.05, 0.5), DEFAULT_TREAD_M)),
}
"""The values of each kind and their ranges (checked by the schema's ``check_value``)."""
LENGTH_SPEC = _length('where the ground ends ahead of the start (m)', 1.0, 50.0)
WIDTH_SPEC = _length('extent of the ground across (m)', 0.3, 20.0)
_SYNTAX = ('flat, slope:DEG, rough:AMPLITUDE_M[:CELL_M], blocks:HEIGHT_M[:SIZE_M], '
           'gaps:WIDTH_M[:SPACING_M], stairs:HEIGHT_M[:DEPTH_M], mixed')
_CONTACT = ('1', '2')   # contype, conaffinity: those of the robot model's floor


@dataclass(frozen=True)
class TerrainSpec:
    """A parsed terrain spec (see the module docstring for the kinds and ranges).

    Attributes:
        kind: one of :data:`KINDS`.
        value: the first number: DEG for ``slope`` (deg), else AMPLITUDE_M, HEIGHT_M or
            WIDTH_M (m); 0 for ``flat`` and ``mixed``.
        period_m: the second number (m): CELL_M, SIZE_M, SPACING_M or DEPTH_M, its default
            when omitted; 0 for ``flat``, ``slope`` and ``mixed``.

    """

    kind: str
    value: float = 0.0
    period_m: float = 0.0

    def __str__(self) -> str:
        """Return the canonical spec string (parses back to an equal spec)."""
        if self.kind in ('flat', 'mixed'):
            return self.kind
        if self.kind == 'slope':
            return f'slope:{self.value!r}'
        return f'{self.kind}:{self.value!r}:{self.period_m!r}'


def _value(kind: str, name: str, spec: Spec, text: str) -> float:
    """Read ``text`` as a number and check it against ``spec`` (the schema's checker)."""
    try:
        value = float(text)
    except ValueError:
        raise ParameterError(f'terrain {kind}: {name} must be a number, got {text!r}') from None
    return _checked(f'{kind} {name}', spec, value)


def _checked(name: str, spec: Spec, value: float) -> float:
    checked = check_value(name, spec, value)
    if not isinstance(checked, float):  # a 'float' spec gives a float
        raise ParameterError(f'{name} = {value!r} is not a number')
    return checked


def parse_terrain(spec: str) -> TerrainSpec:
    """Parse a terrain spec string (syntax and ranges in the module docstring).

    Raises:
        ParameterError: an unknown kind, a missing, extra or non-numeric value, or a value
            out of its range; the message names the value and what is allowed.

    """
    if not isinstance(spec, str):
        raise ParameterError(f'terrain spec must be text ({_SYNTAX}), got {spec!r}')
    parts = [p.strip() for p in spec.strip().split(':')]
    kind = parts[0].lower()
    if kind not in KINDS:
        raise ParameterError(f'unknown terrain kind {parts[0]!r} in {spec!r}; allowed: {_SYNTAX}')
    args = parts[1:]
    if kind in ('flat', 'mixed'):
        if args:
            raise ParameterError(f'terrain {kind} takes no values, got {spec!r}')
        return TerrainSpec(kind)
    first, second = _RANGES[kind]
    most = 1 if second is None else 2
    usage = f'{kind}:{first[0]}' + ('' if second is None else f'[:{second[0]}]')
    if not 1 <= len(args) <= most:
        raise ParameterError(f'terrain {spec!r}: expected {usage}')
    value = _value(kind, first[0], first[1], args[0])
    if second is None:
        return TerrainSpec(kind, value)
    name2, spec2, default = second
    period = default if len(args) < 2 else _value(kind, name2, spec2, args[1])
    return TerrainSpec(kind, value, period)


@dataclass(frozen=True)
class Box:
    """A box of ground.

    Attributes:
        centre_m: centre ``(x, y, z)`` in the world (m).
        half_m: half sizes along the box's own axes (m).
        pitch_rad: rotation about the world ``y`` axis (rad; positive raises the box's
            ``+x`` end, as a ramp up along ``+x``); 0 for a level box.

    """

    centre_m: Tuple[float, float, float]
    half_m: Tuple[float, float, float]
    pitch_rad: float = 0.0

    def quat(self) -> Tuple[float, float, float, float]:
        """Return the orientation as a unit quaternion ``(w, x, y, z)``."""
        h = -0.5 * self.pitch_rad      # right-handed about +y lowers +x: negate
        return (math.cos(h), 0.0, math.sin(h), 0.0)


@dataclass(frozen=True)
class HeightField:
    """A heightfield patch (MuJoCo's ``hfield``), level, centred at ``centre_m``.

    Attributes:
        centre_m: ``(x, y)`` of its centre in the world (m); its base is at ``z = 0``.
        half_m: ``(x, y)`` half extents (m).
        elevation_m: vertex heights above ``z = 0`` (m), shape ``(nrow, ncol)``: row ``r``
            at ``y = cy - hy + 2 hy r / (nrow - 1)``, column ``c`` at
            ``x = cx - hx + 2 hx c / (ncol - 1)``; its minimum is 0. (MuJoCo's
            ``elevation`` attribute lists rows from ``+y`` down: the fragment flips them.)

    """

    centre_m: Tuple[float, float]
    half_m: Tuple[float, float]
    elevation_m: np.ndarray

    @property
    def nrow(self) -> int:
        """Return the number of rows (along ``y``)."""
        return int(self.elevation_m.shape[0])

    @property
    def ncol(self) -> int:
        """Return the number of columns (along ``x``)."""
        return int(self.elevation_m.shape[1])

    @property
    def top_m(self) -> float:
        """Return the highest vertex (m; MuJoCo's ``elevation_z``)."""
        return float(np.max(self.elevation_m))

    def surface_m(self, x_m: float, y_m: float) -> Optional[float]:
        """Return the surface height at ``(x_m, y_m)`` (m), None off the patch.

        Linear on MuJoCo's triangles: each cell is split along its diagonal from vertex
        ``(r, c)`` to ``(r + 1, c + 1)``, so this is the surface the physics and
        ``mj_ray`` see. (A bilinear patch agrees at the vertices and cell edges but is off
        inside a cell by up to a quarter of the height range of its four vertices.)
        """
        cx, cy = self.centre_m
        hx, hy = self.half_m
        if abs(x_m - cx) > hx or abs(y_m - cy) > hy:
            return None
        u = (x_m - cx + hx) / (2.0 * hx) * (self.ncol - 1)
        v = (y_m - cy + hy) / (2.0 * hy) * (self.nrow - 1)
        c = min(int(u), self.ncol - 2)
        r = min(int(v), self.nrow - 2)
        fu, fv = u - c, v - r
        e = self.elevation_m
        a, d = e[r, c], e[r + 1, c + 1]
        if fu >= fv:      # lower-right triangle (r, c), (r, c + 1), (r + 1, c + 1)
            return float(a + fu * (e[r, c + 1] - a) + fv * (d - e[r, c + 1]))
        return float(a + fv * (e[r + 1, c] - a) + fu * (d - e[r + 1, c]))


@dataclass(frozen=True)
class Terrain:
    """The ground as data (see the module docstring for the layout).

    Attributes:
        spec: what it was made from.
        seed: the seed of ``np.random.default_rng`` it was made with.
        x_range_m: ``(x_min, x_max)`` of the ground (m).
        width_m: extent along ``y``, centred on ``y = 0`` (m).
        plane: True for ``flat``: an infinite plane at ``z = 0``, no boxes or fields.
        boxes: the ground boxes.
        fields: the heightfield patches.

    """

    spec: TerrainSpec
    seed: int
    x_range_m: Tuple[float, float]
    width_m: float
    plane: bool = False
    boxes: Tuple[Box, ...] = field(default_factory=tuple)
    fields: Tuple[HeightField, ...] = field(default_factory=tuple)

    def height_at(self, x_m: float, y_m: float) -> float:
        """Return the ground height under ``(x_m, y_m)`` (m): the highest surface there.

        Exact for boxes (level or pitched), on a heightfield linear on its
        triangles (as MuJoCo collides with it). Where there is no
        ground (in a gap, off the terrain) it returns :data:`NO_GROUND` (``-inf``).
        """
        if self.plane:
            return 0.0
        best = NO_GROUND
        for b in self.boxes:
            top = _box_top_m(b, x_m, y_m)
            if top is not None and top > best:
                best = top
        for f in self.fields:
            s = f.surface_m(x_m, y_m)
            if s is not None and s > best:
                best = s
        return best


def _box_top_m(b: Box, x_m: float, y_m: float) -> Optional[float]:
    """Return where a vertical line at ``(x_m, y_m)`` first meets ``b`` from above."""
    cx, cy, cz = b.centre_m
    hx, hy, hz = b.half_m
    if abs(y_m - cy) > hy:
        return None
    c, s = math.cos(b.pitch_rad), math.sin(b.pitch_rad)
    dx = x_m - cx
    # Box frame: u along its x axis (cos, sin) in world (x, z), w along (-sin, cos).
    # A point at height z: u = c dx + s dz, w = -s dx + c dz with dz = z - cz; find the
    # largest dz with |u| <= hx and |w| <= hz (slab intersection along dz).
    lo, hi = -math.inf, math.inf
    for coef, off, half in ((s, c * dx, hx), (c, -s * dx, hz)):
        if coef == 0.0:
            if abs(off) > half:
                return None
            continue
        a, bnd = (-half - off) / coef, (half - off) / coef
        lo, hi = max(lo, min(a, bnd)), min(hi, max(a, bnd))
    if lo > hi:
        return None
    return cz + hi


def _level(x0: float, x1: float, top_m: float, width_m: float,
           bottom_m: Optional[float] = None) -> Box:
    """Return a level box over ``[x0, x1]`` with its top at ``top_m``."""
    base = top_m - GROUND_THICKNESS_M if bottom_m is None else bottom_m
    return Box((0.5 * (x0 + x1), 0.0, 0.5 * (top_m + base)),
               (0.5 * (x1 - x0), 0.5 * width_m, 0.5 * (top_m - base)))


_Parts = Tuple[List[Box], List[HeightField]]


def _section(spec: TerrainSpec, x0: float, x1: float, width_m: float,
             rng: np.random.Generator) -> _Parts:
    """Return the ground of ``spec`` over ``[x0, x1]`` (starting and ending at z = 0)."""
    k = spec.kind
    if k == 'slope':
        theta = math.radians(spec.value)
        if theta == 0.0:
            return [_level(x0, x1, 0.0, width_m)], []
        run = x1 - x0
        length = run / math.cos(theta)
        top_mid = (x0 + 0.5 * run, 0.5 * run * math.tan(theta))
        normal = (-math.sin(theta), math.cos(theta))
        h = 0.5 * GROUND_THICKNESS_M
        centre = (top_mid[0] - h * normal[0], 0.0, top_mid[1] - h * normal[1])
        return [Box(centre, (0.5 * length, 0.5 * width_m, h), theta)], []
    if k == 'rough':
        ncol = max(2, int(round((x1 - x0) / spec.period_m)) + 1)
        nrow = max(2, int(round(width_m / spec.period_m)) + 1)
        elev = rng.uniform(0.0, spec.value, size=(nrow, ncol))
        elev[:, 0] = 0.0      # meet the neighbouring ground at z = 0
        elev[:, -1] = 0.0
        return [], [HeightField((0.5 * (x0 + x1), 0.0), (0.5 * (x1 - x0), 0.5 * width_m),
                                elev)]
    if k == 'blocks':
        boxes = [_level(x0, x1, 0.0, width_m)]
        size = spec.period_m
        nx = int((x1 - x0) // size)
        ny = int(width_m // size)
        y0 = -0.5 * ny * size
        for i in range(nx):
            for j in range(ny):
                if (i + j) % 2:
                    continue
                h = float(rng.uniform(0.5 * spec.value, spec.value))
                bx, by = x0 + (i + 0.5) * size, y0 + (j + 0.5) * size
                boxes.append(Box((bx, by, 0.5 * h), (0.5 * size, 0.5 * size, 0.5 * h)))
        return boxes, []
    if k == 'gaps':
        boxes = []
        x = x0
        while x < x1:
            end = min(x + spec.period_m, x1)
            boxes.append(_level(x, end, 0.0, width_m))
            x = end + spec.value
        return boxes, []
    if k == 'stairs':
        tread = spec.period_m
        steps = min(STAIR_STEPS, int((x1 - x0) // (2.0 * tread)))
        if steps < 1:
            raise ParameterError(
                f'terrain {spec}: {x1 - x0:.3f} m is too short for one step up and down '
                f'with DEPTH_M = {tread!r} (needs {2 * tread:.3f} m)')
        boxes = [_level(x0, x1, 0.0, width_m)]
        tops = list(range(1, steps + 1)) + list(range(steps, 0, -1))
        for n, level in enumerate(tops):
            top = level * spec.value
            a = x0 + n * tread
            boxes.append(_level(a, a + tread, top, width_m, bottom_m=0.0))
        return boxes, []
    raise ParameterError(f'terrain kind {k!r} has no section geometry')


def terrain_geometry(spec: TerrainSpec, seed: int, length_m: float = 4.0,
                     width_m: float = 1.0) -> Terrain:
    """Return the ground of ``spec`` (layout in the module docstring).

    Args:
        spec: a parsed spec (:func:`parse_terrain`).
        seed: seed of ``np.random.default_rng``; the same arguments give the same terrain.
        length_m: where the ground ends ahead of the start, ``x_max`` (m), in [1, 50].
        width_m: extent across, centred on ``y = 0`` (m), in [0.3, 20].

    Raises:
        ParameterError: sizes out of range, or stairs that do not fit.

    """
    length_m = _checked('terrain length_m', LENGTH_SPEC, length_m)
    width_m = _checked('terrain width_m', WIDTH_SPEC, width_m)
    span = (-RUNUP_M, float(length_m))
    if spec.kind == 'flat':
        return Terrain(spec, seed, span, width_m, plane=True)
    rng = np.random.default_rng(seed)
    boxes = [_level(-RUNUP_M, FEATURE_START_M, 0.0, width_m)]
    fields: List[HeightField] = []
    if spec.kind == 'mixed':
        sections: Sequence[TerrainSpec] = [parse_terrain(s) for s in MIXED_SECTIONS]
    else:
        sections = [spec]
    edges = np.linspace(FEATURE_START_M, length_m, len(sections) + 1)
    for sec, a, b in zip(sections, edges[:-1], edges[1:]):
        more_boxes, more_fields = _section(sec, float(a), float(b), width_m, rng)
        boxes.extend(more_boxes)
        fields.extend(more_fields)
    return Terrain(spec, seed, span, width_m, boxes=tuple(boxes), fields=tuple(fields))


def _num(v: float) -> str:
    return repr(float(v))


def _vec(values: Sequence[float]) -> str:
    return ' '.join(_num(v) for v in values)


def hfield_name(index: int) -> str:
    """Return the asset name of the terrain's ``index``-th heightfield."""
    return f'terrain_hfield_{index}'


def mjcf_fragment(terrain: Terrain) -> str:
    """Return the ``<asset>`` and ``<worldbody>`` elements of ``terrain`` as MJCF text.

    Two sibling elements, to be placed inside ``<mujoco>`` (MuJoCo merges repeated
    sections). ``flat`` is the robot model's floor plane (named ``floor``); the other
    kinds are static geoms ``terrain_box_N`` and ``terrain_field_N``, with the floor's
    contact bits. A heightfield's elevation is written normalised to [0, 1] (its minimum
    is 0, so MuJoCo's own normalisation leaves it unchanged) with ``elevation_z`` its top.
    """
    asset = ET.Element('asset')
    world = ET.Element('worldbody')
    common: Dict[str, str] = {'contype': _CONTACT[0], 'conaffinity': _CONTACT[1],
                              'rgba': '0.55 0.52 0.45 1'}
    if terrain.plane:
        ET.SubElement(world, 'geom', name=FLOOR_NAME, type='plane', size='0 0 0.05',
                      contype=_CONTACT[0], conaffinity=_CONTACT[1])
    for i, b in enumerate(terrain.boxes):
        ET.SubElement(world, 'geom', dict(common, name=f'terrain_box_{i}', type='box',
                                          pos=_vec(b.centre_m), size=_vec(b.half_m),
                                          quat=_vec(b.quat())))
    for i, f in enumerate(terrain.fields):
        top = f.top_m
        norm = f.elevation_m / top if top > 0 else f.elevation_m
        ET.SubElement(asset, 'hfield', name=hfield_name(i), nrow=str(f.nrow), ncol=str(f.ncol),
                      size=_vec((f.half_m[0], f.half_m[1], max(top, 1e-6),
                                 GROUND_THICKNESS_M)),
                      elevation=' '.join(_num(v) for v in norm[::-1].ravel()))
        ET.SubElement(world, 'geom', dict(common, name=f'terrain_field_{i}', type='hfield',
                                          hfield=hfield_name(i),
                                          pos=_vec((f.centre_m[0], f.centre_m[1], 0.0))))
    ET.indent(asset)
    ET.indent(world)
    parts = [ET.tostring(e, encoding='unicode') for e in (asset, world) if len(e)]
    return '\n'.join(parts)
