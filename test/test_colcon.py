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

"""The ``ros2 run`` contract: a colcon build of the repository in a separate workspace.

The README's command, ``colcon build --paths <repo> <repo>/coordinator_msgs``, runs in a
temporary workspace with the venv as the underlay (``AMENT_PREFIX_PATH``). The install
must hold ``lib/leg_controller/<exe>`` and the ament index marker of leg_controller.

Running the installed ``leg_node``: the venv already contains coordinator_msgs, and the
ROS wheels' bootstrap orders the library path at random, so a process must never see two
installs of the same message package. The started executable therefore gets the
leg_controller install (its Python package first on ``PYTHONPATH``, its prefix on
``AMENT_PREFIX_PATH``) on top of the venv, and not install/coordinator_msgs; the test
checks that this is the import resolution the process gets. With a system ROS install the
same layout is used through ``source install/setup.bash``.
"""

import os
import pathlib
import signal
import subprocess
import sys
import time
from typing import Dict, Iterator

import pytest

pytestmark = pytest.mark.slow

PYTHON_LIB = f'python{sys.version_info.major}.{sys.version_info.minor}'
VENV = pathlib.Path(sys.prefix)


@pytest.fixture(scope='module')
def colcon_install(repo_root: pathlib.Path,
                   tmp_path_factory: pytest.TempPathFactory) -> Iterator[pathlib.Path]:
    """Build both packages with colcon in a fresh workspace; yield its install/ folder."""
    workspace = tmp_path_factory.mktemp('colcon_ws')
    env = dict(os.environ, AMENT_PREFIX_PATH=str(VENV), CMAKE_PREFIX_PATH=str(VENV))
    result = subprocess.run(
        [str(VENV / 'bin' / 'colcon'), 'build',
         '--paths', str(repo_root), str(repo_root / 'coordinator_msgs'),
         '--cmake-args', f'-DPython3_EXECUTABLE={sys.executable}', '-DBUILD_TESTING=OFF'],
        cwd=workspace, env=env, capture_output=True, text=True, timeout=400)
    assert result.returncode == 0, f'colcon build failed:\n{result.stdout}\n{result.stderr}'
    assert 'Summary: 2 packages finished' in result.stdout, result.stdout
    yield workspace / 'install'


def _node_env(install: pathlib.Path) -> Dict[str, str]:
    """Return an environment with the colcon leg_controller over the venv (see top)."""
    prefix = install / 'leg_controller'
    env = dict(os.environ)
    # Let the child's own ROS-wheel bootstrap compute its library path from the venv.
    env.pop('_ROS_WHEELS_BOOTSTRAP_COMPLETE', None)
    env.pop('LD_LIBRARY_PATH', None)
    env['AMENT_PREFIX_PATH'] = os.pathsep.join([str(prefix), str(VENV)])
    env['PYTHONPATH'] = str(prefix / 'lib' / PYTHON_LIB / 'site-packages')
    return env


def test_install_layout_follows_ros2_run(colcon_install: pathlib.Path) -> None:
    prefix = colcon_install / 'leg_controller'
    for exe in ('leg_node', 'recorder', 'hexapod', 'hexapod_sim', 'hexapod_bridge'):
        path = prefix / 'lib' / 'leg_controller' / exe
        assert path.is_file(), f'{path} missing'
        assert os.access(path, os.X_OK), f'{path} is not executable'
    marker = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / 'leg_controller'
    assert marker.is_file()
    assert (prefix / 'share' / 'leg_controller' / 'package.xml').is_file()
    assert not (prefix / 'bin').exists(), 'executables must live in lib/leg_controller only'
    site = prefix / 'lib' / PYTHON_LIB / 'site-packages'
    assert (site / 'leg_controller' / '__init__.py').is_file()
    assert not (site / 'coordinator_msgs').exists()
    assert not (site / 'test').exists()
    msgs = colcon_install / 'coordinator_msgs'
    assert (msgs / 'share' / 'coordinator_msgs' / 'msg' / 'LegState.msg').is_file()
    assert (msgs / 'share' / 'coordinator_msgs' / 'msg' / 'FootContacts.msg').is_file()
    assert (msgs / 'share' / 'coordinator_msgs' / 'msg' / 'FootContacts.msg').is_file()


def test_venv_has_plain_console_scripts() -> None:
    for exe in ('leg_node', 'recorder', 'hexapod', 'hexapod_sim', 'hexapod_bridge'):
        path = VENV / 'bin' / exe
        assert path.is_file() and os.access(path, os.X_OK), f'{path} missing'
        assert path.read_text(encoding='utf-8').startswith(f'#!{VENV}/bin/python')
    assert not (VENV / 'lib' / 'leg_controller').exists()


def test_node_environment_uses_one_coordinator_msgs(colcon_install: pathlib.Path) -> None:
    code = ('import coordinator_msgs, leg_controller; '
            'print(coordinator_msgs.__file__); print(leg_controller.__file__)')
    # cwd outside the repository: `python -c` puts the working directory first on sys.path
    result = subprocess.run([sys.executable, '-c', code], env=_node_env(colcon_install),
                            cwd=colcon_install, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    msgs_file, package_file = result.stdout.split()
    assert pathlib.Path(msgs_file).is_relative_to(VENV)
    assert pathlib.Path(package_file).is_relative_to(colcon_install / 'leg_controller')


@pytest.mark.timeout(180)
def test_installed_leg_node_starts_named_node(colcon_install: pathlib.Path) -> None:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    exe = colcon_install / 'leg_controller' / 'lib' / 'leg_controller' / 'leg_node'
    proc = subprocess.Popen([str(exe), '--ros-args', '-p', 'leg:=L1'],
                            env=_node_env(colcon_install), cwd=colcon_install,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('colcon_probe', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    found = False
    try:
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and proc.poll() is None:
            if 'leg_L1' in node.get_node_names():
                found = True
                break
            executor.spin_once(timeout_sec=0.1)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        try:
            out, err = proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, err = proc.communicate()
    assert found, f'no node leg_L1 appeared (exit {proc.returncode}):\n{out}\n{err}'
    assert proc.returncode == 0, f'leg_node did not exit 0 on SIGINT:\n{out}\n{err}'
