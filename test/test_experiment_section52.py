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

"""``hexapod experiment section52`` at the smoke size, checked against the core.

The JSON must hold every condition with the settings of the smoke size, its counts must be
what :func:`overlap_counts_batch` gives for the same batch simulated again here, and the
table (stdout and the Markdown file) must list every condition. (Was ``bench/bench_section52.py``.)
"""

import contextlib
import io
import json
from typing import Any, Dict, Tuple

import numpy as np
import pytest

from leg_controller.cli import main
from leg_controller.experiments import section52
from leg_controller.model import Params, simulate
from leg_controller.model.metrics import overlap_counts_batch

pytestmark = pytest.mark.unit

SMOKE = section52.SIZES['smoke']


@pytest.fixture(scope='module')
def smoke(tmp_path_factory: Any) -> Tuple[Any, str, int]:
    """Run the CLI once at the smoke size; return (output dir, stdout text, exit code)."""
    out = tmp_path_factory.mktemp('section52')
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        code = main(['experiment', 'section52', '--smoke', '--quiet', '-o', str(out)])
    return out, buffer.getvalue(), code


def _conditions() -> Dict[Tuple[float, str], Tuple[float, ...]]:
    return {(f, n): s for f in section52.LEFT_FASTER for n, s in section52.STRENGTHS.items()}


def test_json_holds_every_condition_at_the_smoke_size(smoke) -> None:  # noqa: ANN001
    out, _text, code = smoke
    assert code == 0
    result = json.loads((out / 'section52.json').read_text(encoding='utf-8'))
    assert result['benchmark'] == 'section_5_2'
    assert result['runs_per_condition'] == SMOKE['runs'] and result['steps'] == SMOKE['steps']
    assert result['seed'] == section52.DEFAULT_SEED
    assert result['after_s'] == section52.AFTER_S and result['min_ticks'] == section52.MIN_TICKS
    got = {(c['left_faster'], c['strengths_name']): tuple(c['m3_contra_strength'])
           for c in result['conditions']}
    assert got == _conditions()
    for c in result['conditions']:
        assert c['retraction_scale'] == [1.0 + c['left_faster']] * 3 + [1.0] * 3
        assert set(c['segments']) == set(section52.SEGMENTS)
        assert c['strongest_coupling'] == ('front' if c['strengths_name'] == 'front-strongest'
                                           else 'rear')
        means = [c['segments'][s]['mean_per_run'] for s in section52.SEGMENTS]
        if c['least_overlaps'] == 'tie':
            assert means.count(min(means)) > 1 and not c['strongest_overlaps_least']
        else:
            assert means[section52.SEGMENTS.index(c['least_overlaps'])] == min(means)
            assert c['strongest_overlaps_least'] == (c['least_overlaps']
                                                     == c['strongest_coupling'])


def test_counts_are_those_of_the_same_batch_simulated_again(smoke) -> None:  # noqa: ANN001
    out, _text, _code = smoke
    result = json.loads((out / 'section52.json').read_text(encoding='utf-8'))
    cond = next(c for c in result['conditions']
                if c['left_faster'] == 0.05 and c['strengths_name'] == 'front-strongest')
    params = Params().replace(retraction_scale=(1.05,) * 3 + (1.0,) * 3,
                              m3_contra_strength=(1.0, 0.5, 0.25))
    traj = simulate(params, steps=SMOKE['steps'], batch=SMOKE['runs'],
                    seed=section52.DEFAULT_SEED)
    for seg, (a, b) in zip(section52.SEGMENTS, section52.PAIRS):
        counts = overlap_counts_batch(traj, a, b, min_ticks=section52.MIN_TICKS,
                                      after_s=section52.AFTER_S)
        entry = cond['segments'][seg]
        assert entry['pair'] == f'{a}/{b}'
        assert entry['total'] == int(counts.sum())
        assert entry['mean_per_run'] == pytest.approx(float(counts.mean()))
        assert entry['runs_without_overlap'] == pytest.approx(float(np.mean(counts == 0)))


def test_table_on_stdout_and_in_markdown(smoke) -> None:  # noqa: ANN001
    out, text, _code = smoke
    assert text.startswith('section 5.2: contralateral overlap episodes per run')
    rows = [line for line in text.splitlines() if line.strip().endswith(('yes', 'no'))]
    assert len(rows) == len(_conditions())
    md = (out / 'section52.md').read_text(encoding='utf-8').splitlines()
    assert len(md) == 2 + len(_conditions())
    assert [line.split('|')[1].strip() for line in md[2:]] == \
        [f'{f * 100:.0f} %' for f in section52.LEFT_FASTER for _ in section52.STRENGTHS]


def test_explicit_sizes_win_and_bad_sizes_are_errors(tmp_path, capsys) -> None:  # noqa: ANN001
    assert main(['experiment', 'section52', '--quick', '--runs', '2', '--steps', '1100',
                 '--quiet', '-o', str(tmp_path)]) == 0
    result = json.loads((tmp_path / 'section52.json').read_text(encoding='utf-8'))
    assert result['runs_per_condition'] == 2 and result['steps'] == 1100
    capsys.readouterr()
    assert main(['experiment', 'section52', '--steps', '500', '--quiet',
                 '-o', str(tmp_path)]) == 2
    assert 'hexapod experiment section52: error:' in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(['experiment', 'section52', '--quick', '--smoke'])
