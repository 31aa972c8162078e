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
  runs on one machine (or a demo next to a test run) never see each other's nodes. Under
  pytest-xdist, worker ``gw<k>`` takes the run's domain plus ``10 * k`` (modulo 100, in
  1..100; from a ``ROS_DOMAIN_ID`` the caller set too), so tests running at the same time
  in two workers never share one: 10 apart, because a test may use a few domains from its
  own (test_bench_graph.py passes it as bench_graph.py's ``--domain-base``, which uses 4).

Every test has exactly one tier marker (``unit``, ``node``, ``graph``, ``slow``; see
pytest.ini and docs/how-to/developing.md): a test file sets one with ``pytestmark``, and a
tier marker on a test (or a class, or a parameter) replaces the one of its file. A test
without a tier, or with two at the same level, fails the collection.
"""

import os
import pathlib
import sys
from typing import List

import pytest

REPO_ROOT = pathlib.Path(__file__).resolve().parent.parent
"""The repository root (the directory holding package.xml and setup.py)."""

_BUILD = REPO_ROOT / 'build'

os.environ.setdefault('HOME', str(_BUILD / 'home'))
os.environ.setdefault('ROS_LOG_DIR', str(_BUILD / 'ros_log'))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
# Domains 1..100 (0 is the default everyone else uses; all are valid on Linux).
os.environ.setdefault('ROS_DOMAIN_ID', str(1 + os.getpid() % 100))
_WORKER = os.environ.get('PYTEST_XDIST_WORKER', '')  # 'gw0', 'gw1', ... under pytest-xdist
if _WORKER.startswith('gw') and _WORKER[2:].isdigit() \
        and os.environ.get('ROS_DOMAIN_ID_OF_RUN') is None:
    # a worker inherits the controller's domain: the workers of one run take the next ones
    os.environ['ROS_DOMAIN_ID_OF_RUN'] = os.environ['ROS_DOMAIN_ID']
    os.environ['ROS_DOMAIN_ID'] = str(
        1 + (int(os.environ['ROS_DOMAIN_ID']) - 1 + 10 * int(_WORKER[2:])) % 100)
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


TIERS = ('unit', 'node', 'graph', 'slow')
"""The test tiers (pytest markers registered in pytest.ini); every test has exactly one."""


@pytest.hookimpl(tryfirst=True)  # before -m deselects by marker
def pytest_collection_modifyitems(config: pytest.Config, items: List[pytest.Item]) -> None:
    """Give every test exactly one tier: its closest tier marker; refuse tests without one.

    A tier marker on a test (or its class, or a parameter) replaces the file's
    ``pytestmark`` tier for that test: the farther tier markers are taken off the file and
    class nodes and the chosen one is put on each test, so ``-m`` sees one tier per test.
    """
    problems = []
    chosen = {}
    for item in items:
        by_node = {}
        for node, mark in item.iter_markers_with_node():
            if mark.name in TIERS:
                by_node.setdefault(node.nodeid, (node, set()))[1].add(mark.name)
        if not by_node:
            problems.append(f'{item.nodeid}: no tier marker')
            continue
        # iter_markers_with_node goes from the test outwards: the first node is the closest
        _node, names = next(iter(by_node.values()))
        if len(names) > 1:
            problems.append(f'{item.nodeid}: several tier markers ({", ".join(sorted(names))})')
            continue
        chosen[item.nodeid] = next(iter(names))
    if problems:
        raise pytest.UsageError(
            'every test needs exactly one tier marker (' + ', '.join(TIERS) + '), e.g. '
            '`pytestmark = pytest.mark.unit` in its file (docs/how-to/developing.md):\n  '
            + '\n  '.join(problems))
    for item in items:
        for node in item.listchain():
            node.own_markers[:] = [m for m in node.own_markers if m.name not in TIERS]
        item.add_marker(chosen[item.nodeid])
    if os.environ.get('PYTEST_XDIST_WORKER'):
        # In an xdist worker (each collects the same list, in the same order): the long
        # graph and slow tests first, so that the many short unit tests fill the end of the
        # run and no worker idles while another finishes one long file.
        rank = {'graph': 0, 'slow': 1, 'node': 2, 'unit': 3}
        items.sort(key=lambda it: rank[chosen[it.nodeid]])
