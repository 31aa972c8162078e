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

"""Step-pattern plots and the paper's figures: files of the right size that are not blank."""

import numpy as np
from PIL import Image
import pytest

from leg_controller.analysis import figures, steps, style, synthetic
from leg_controller.model import metrics, Params

pytestmark = pytest.mark.unit


def assert_picture(path, size):
    """Check that the PNG exists, has ``size`` pixels and is not blank (grey variance)."""
    assert path.is_file()
    with Image.open(path) as image:
        assert image.size == size
        grey = np.asarray(image.convert('L'), dtype=np.float64)
    # A blank white canvas has variance 0; a figure with axes, text and traces has
    # dark pixels on white, variance well above 100 grey levels squared.
    assert grey.var() > 100.0
    assert path.stat().st_size < 200_000


def test_step_pattern_png_and_svg(tmp_path):
    traj = synthetic.ideal_gait(40, 20, synthetic.scaled_offsets(synthetic.TRIPOD_OFFSETS, 20),
                                400, 0.005)
    png = steps.plot_step_pattern(traj, tmp_path / 'tripod.png', title='tripod',
                                  mark_pairs=metrics.CONTRA_PAIRS)
    assert_picture(png, style.figure_size_px(steps.WIDTH_IN, steps.HEIGHT_IN))
    svg = steps.plot_step_pattern(traj, tmp_path / 'tripod.svg')
    assert svg.read_text(encoding='utf-8').lstrip().startswith('<?xml')
    with pytest.raises(ValueError, match='.png or .svg'):
        steps.plot_step_pattern(traj, tmp_path / 'tripod.jpg')


def test_swing_intervals_are_the_swings():
    # L1 swings on ticks [10, 20) and [60, 70) at dt 0.005 s.
    traj = synthetic.from_swings({'L1': [(10, 20), (60, 70)]}, 100, 0.005)
    got = steps.swing_intervals_s(traj, 'L1')
    assert np.allclose(got, [(0.05, 0.05), (0.30, 0.05)])
    assert steps.swing_intervals_s(traj, 'R3') == []


def test_excitation_triangle_corners():
    # vr/vp = 0.5: uPO = 0.5, A = 20 mm. The full-strength shift peaks where
    # A (uPO - u) / uPO = u A, i.e. u = 1/3, at 20/3 mm; it is 0 at u = 0 and u = uPO.
    tri = figures.excitation_triangle_mm(Params(), 1.0, samples=301)
    peak = tri[np.argmax(tri[:-2, 1])]
    assert peak[0] == pytest.approx(-10.0 + 20.0 / 3.0, abs=0.05)
    assert peak[1] == pytest.approx(-10.0 + 20.0 / 3.0, abs=0.05)
    assert tri[0].tolist() == [-10.0, -10.0]
    assert tri[-3].tolist() == [0.0, -10.0]
    half = figures.excitation_triangle_mm(Params(), 0.5, samples=301)
    assert np.max(half[:, 1]) - (-10.0) == pytest.approx(10.0 / 3.0, abs=0.05)


def test_fig3_small(tmp_path):
    out = figures.fig3(Params(), tmp_path / 'fig3.png', ratios=(0.5, 1.0), transient_s=1.0,
                       window_s=2.0)
    assert_picture(tmp_path / 'fig3.png', style.figure_size_px(14.0, 5.6))
    assert out['ratio'] == [0.5, 1.0]
    assert all(g in metrics.GAIT_LABELS for g in out['gait'])


def test_fig4_reproduces_the_pair_claims(tmp_path):
    out = figures.fig4(Params(), tmp_path / 'fig4.png')
    assert_picture(tmp_path / 'fig4.png', style.figure_size_px(4.6 * 3, 9.0))
    by = {(k, inh): starts for k, inh, starts in
          zip(out['strength'], out['inhibition'], out['overlapping_starts'])}
    # MODEL.md (Fig. 4): full strength overlaps only from the exactly symmetric start
    # (start 1, both legs at the AEP); weaker forms overlap from other starts too; adding
    # contralateral inhibition removes those.
    assert by[(1.0, False)] == [1]
    assert len(by[(0.5, False)]) > 1 and len(by[(0.25, False)]) > 1
    assert by[(0.5, True)] == [1] and by[(0.25, True)] == [1]


def test_fig5_and_phases(tmp_path):
    out = figures.fig5(Params(), tmp_path / 'fig5.png', duration_s=3.0)
    assert_picture(tmp_path / 'fig5.png', style.figure_size_px(10.0, 15.0))
    assert out['panel'] == ['a', 'b', 'c']
    assert figures.fig5_start(Params())[3:].tolist() == pytest.approx(
        (np.array(figures.FIG5_LEFT_MM) - 0.2).tolist())
    ph = figures.phases(Params(), tmp_path / 'phases.png', starts=8, duration_s=6.0)
    assert_picture(tmp_path / 'phases.png', style.figure_size_px(11.0, 4.6))
    assert set(ph['pairs']) == {metrics.pair_key(a, b) for a, b in metrics.ADJACENT_PAIRS}
    assert all(0.0 <= v['mean'] < 1.0 for v in ph['pairs'].values())


def test_lag_figure(tmp_path):
    out = figures.lag(Params(), tmp_path / 'lag.png', ratios=(0.2, 1.0), starts=2,
                      duration_s=6.0, transient_s=2.0)
    assert_picture(tmp_path / 'lag.png', style.figure_size_px(7.5, 5.2))
    # A slower retraction gives a longer step period (stance lasts A / vr).
    assert out['period_mean_s'][0] > out['period_mean_s'][1]
    assert np.isfinite(out['slope'])
