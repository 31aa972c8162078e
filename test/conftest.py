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

"""Shared test setup: an environment in which rclpy works and stays on this machine.

Set at import time (so every test and every subprocess a test starts inherits it), each
only where the caller has not set it already:

* ``HOME`` and ``ROS_LOG_DIR``: ``rclpy.init()`` fails without a home or log directory.
* ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``: discovery never leaves the machine.
* ``ROS_DOMAIN_ID``: one domain per pytest run (derived from its process id), so two test
  runs on one machine (or a demo next to a test run) never see each other's nodes.
"""

import os
import pathlib
import sys

import pytest

REPO_ROOT = pathlib.Path(__file__).resolve().parent.parent
"""The repository root (the directory holding package.xml and setup.py)."""

_BUILD = REPO_ROOT / 'build'

os.environ.setdefault('HOME', str(_BUILD / 'home'))
os.environ.setdefault('ROS_LOG_DIR', str(_BUILD / 'ros_log'))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
# Domains 1..100 (0 is the default everyone else uses; all are valid on Linux).
os.environ.setdefault('ROS_DOMAIN_ID', str(1 + os.getpid() % 100))
for _directory in (os.environ['HOME'], os.environ['ROS_LOG_DIR']):
    os.makedirs(_directory, exist_ok=True)


@pytest.fixture(scope='session')
def repo_root() -> pathlib.Path:
    """Return the repository root."""
    return REPO_ROOT


@pytest.fixture(scope='session')
def venv_python() -> str:
    """Return the interpreter running the tests (the venv's python under `make test`)."""
    return sys.executable


@pytest.fixture
def context():
    """Yield an initialised rclpy Context of its own (in-process node tests), then shut it."""
    import rclpy  # here, not at the top: the environment above must be set first

    ctx = rclpy.context.Context()
    rclpy.init(context=ctx)
    yield ctx
    rclpy.try_shutdown(context=ctx)
