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

"""The analyze, plot, figure and sweep subcommands on small simulations and bad inputs."""

import json
import subprocess
import sys

import numpy as np
from PIL import Image
import pytest

from leg_controller import cli
from leg_controller.analysis import steps, style, summary
from leg_controller.model import metrics, Params
from bag_rig import write_trajectory_bag  # noqa: I100,I201 - a helper of the tests

pytestmark = pytest.mark.unit


def not_blank(path, size):
    with Image.open(path) as image:
        assert image.size == size
        assert np.asarray(image.convert('L'), dtype=np.float64).var() > 100.0


def test_analyze_json_equals_direct_metrics(tmp_path, capsys):
    out = tmp_path / 'm.json'
    code = cli.main(['analyze', '--simulate', 'default', '--steps', '800', '--seed', '3',
                     '--after', '1.0', '--json', str(out)])
    assert code == 0
    printed = capsys.readouterr().out
    assert 'gait:' in printed and 'static stability' in printed and 'L2/L3' in printed
    doc = json.loads(out.read_text(encoding='utf-8'))
    traj = summary.simulate_run(Params(), steps=800, seed=3)
    direct = metrics.compute_gait_metrics(traj, after_s=1.0, geometry=Params()).to_dict()
    assert doc.pop('source') == 'simulation (default)'
    assert doc == direct


def test_plot_simulation(tmp_path, capsys):
    png = tmp_path / 'p.png'
    assert cli.main(['plot', '--simulate', 'default', '--ratio', '1.0', '--steps', '600',
                     '-o', str(png)]) == 0
    not_blank(png, style.figure_size_px(steps.WIDTH_IN, steps.HEIGHT_IN))
    assert 'vr/vp = 1' in capsys.readouterr().out


def test_figure_and_sweep(tmp_path):
    assert cli.main(['figure', 'fig4', '-o', str(tmp_path), '--json']) == 0
    not_blank(tmp_path / 'fig4.png', style.figure_size_px(4.6 * 3, 9.0))
    numbers = json.loads((tmp_path / 'fig4.json').read_text(encoding='utf-8'))
    assert numbers['overlapping_starts'][0] == [1]
    assert cli.main(['figure', 'phases', '--starts', '6', '-o', str(tmp_path)]) == 0
    assert (tmp_path / 'phases.png').is_file()
    assert cli.main(['sweep', 'default', '--vary', 'retraction_ratio=0.5:1.0:2',
                     '--vary', 'com_x_mm=-25:-15:2', '--starts', '2', '--steps', '400',
                     '--after', '1', '--metric', 'ipsi_overlaps', '--quiet',
                     '-o', str(tmp_path / 'sw')]) == 0
    rows = (tmp_path / 'sw' / 'sweep.csv').read_text(encoding='utf-8').splitlines()
    assert len(rows) == 1 + 4
    not_blank(tmp_path / 'sw' / 'sweep_ipsi_overlaps.png', style.figure_size_px(7.0, 5.0))


@pytest.mark.parametrize('argv, message', [
    (['analyze', 'no/such/bag'], 'does not exist'),
    (['plot', 'no/such/bag'], 'does not exist'),
    (['analyze'], 'either a BAG or --simulate'),
    (['plot', '--simulate', 'missing.yaml'], 'parameter file'),
    (['plot', '--simulate', 'default', '-o', 'x.jpg'], '.png or .svg'),
    (['sweep', 'default', '--vary', 'speed=0:1:3'], 'unknown numeric parameter'),
    (['sweep', 'default', '--vary', 'retraction_ratio=0:1'], 'start:stop:count'),
    (['sweep', 'default', '--vary', 'retraction_ratio=0.2:1:2', '--metric', 'x'],
     'unknown --metric'),
    (['sweep', 'default', '--vary', 'retraction_ratio=0:1:2', '--quiet'], 'retraction_ratio'),
    (['figure', 'phases', '--starts', '0'], '--starts'),
])
def test_bad_inputs_exit_2_with_one_line(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert message in err
    assert 'Traceback' not in err
    assert len(err.strip().splitlines()) == 1


def test_not_a_bag_file_is_a_clear_error(tmp_path, capsys):
    fake = tmp_path / 'run.mcap'
    fake.write_bytes(b'this is not an mcap file')
    assert cli.main(['analyze', str(fake)]) == 2
    err = capsys.readouterr().err
    assert err.startswith('hexapod analyze: error:') and 'Traceback' not in err


def test_cli_does_not_import_matplotlib():
    code = ('import sys; from leg_controller import cli; cli.build_parser(); '
            'import leg_controller.model.metrics, leg_controller.model.stability; '
            'print("matplotlib" in sys.modules)')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True, timeout=60)
    assert out.stdout.strip() == 'False'


def test_analyze_and_plot_a_bag(tmp_path, capsys):
    import coordinator_msgs.msg  # noqa: F401  (built by the bootstrap: a failure is a bug)
    params = Params().replace(retraction_ratio=0.4)
    traj = summary.simulate_run(params, steps=500, seed=5)
    bag = tmp_path / 'run'
    write_trajectory_bag(bag, traj, 0.4)
    out = tmp_path / 'bag.json'
    assert cli.main(['analyze', str(bag), '--after', '0.5', '--json', str(out)]) == 0
    doc = json.loads(out.read_text(encoding='utf-8'))
    assert doc.pop('source') == str(bag)
    assert doc.pop('duplicate_ticks') == {}   # every tick once
    # The bag holds exactly the simulated run, so the numbers are those of the run itself.
    direct = metrics.compute_gait_metrics(traj, after_s=0.5, geometry=Params()).to_dict()
    assert doc == direct
    png = tmp_path / 'bag.png'
    assert cli.main(['plot', str(bag), '-o', str(png)]) == 0
    not_blank(png, style.figure_size_px(steps.WIDTH_IN, steps.HEIGHT_IN))
    # The speed ratio comes from the bag's custom_data.
    assert 'vr/vp = 0.4' in capsys.readouterr().out


def test_a_bag_without_body_topics_has_no_body(tmp_path, capsys):
    """Leg states only (no joint_states, odom, foot contacts): no "body" key, no error."""
    import coordinator_msgs.msg  # noqa: F401  (built by the bootstrap: a failure is a bug)
    from leg_controller.analysis.body import body_of_bag, NO_BODY
    traj = summary.simulate_run(Params(), steps=300, seed=3)
    bag = tmp_path / 'legs_only'
    write_trajectory_bag(bag, traj, 0.5)
    out = tmp_path / 'legs_only.json'
    assert cli.main(['analyze', str(bag), '--json', str(out)]) == 0
    assert 'body' not in json.loads(out.read_text(encoding='utf-8'))
    assert NO_BODY in capsys.readouterr().out
    assert body_of_bag(bag) is None


def test_analyze_picks_the_namespace_of_a_bag_with_two_graphs(tmp_path, capsys):
    import coordinator_msgs.msg  # noqa: F401  (built by the bootstrap: a failure is a bug)
    params = Params().replace(retraction_ratio=0.4)
    first = summary.simulate_run(params, steps=300, seed=5)
    second = summary.simulate_run(params, steps=300, seed=6)
    bag = tmp_path / 'two'
    write_trajectory_bag(bag, first, 0.4, namespaces=('/robot1', '/robot2'), others=(second,))
    capsys.readouterr()
    assert cli.main(['analyze', str(bag)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and '/robot1' in err[0] and '/robot2' in err[0]
    assert '--namespace' in err[0]
    for ns, run in (('robot1', first), ('/robot2', second)):
        out = tmp_path / f'{ns.strip("/")}.json'
        assert cli.main(['analyze', str(bag), '--namespace', ns, '--json', str(out)]) == 0
        doc = json.loads(out.read_text(encoding='utf-8'))
        doc.pop('source')
        assert doc.pop('duplicate_ticks') == {}   # two graphs, but in different namespaces
        assert doc == metrics.compute_gait_metrics(run, geometry=Params()).to_dict()
