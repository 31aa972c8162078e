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

"""Setuptools script of leg_controller, an ament_python package.

The same file serves a colcon workspace (``colcon build``; the ``[develop]`` and
``[install]`` sections of setup.cfg put the executables in ``lib/leg_controller`` for
``ros2 run``) and the project's venv (``pip install -e .``; the console scripts land in
``.venv/bin``).
"""

import glob

from setuptools import find_packages
from setuptools import setup

PACKAGE_NAME = 'leg_controller'

setup(
    name=PACKAGE_NAME,
    version='0.2.0',
    packages=find_packages(exclude=['test', 'test.*', 'coordinator_msgs', 'bench', 'tools']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE_NAME]),
        ('share/' + PACKAGE_NAME, ['package.xml']),
        ('share/' + PACKAGE_NAME + '/launch', sorted(glob.glob('launch/*.launch.py'))),
        ('share/' + PACKAGE_NAME + '/config', sorted(glob.glob('config/*.yaml'))),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='leg_controller maintainers',
    maintainer_email='maintainers@leg-controller.org',
    description='Decentralised Dean & Cruse leg coordination for ROS 2 (one node per leg).',
    license='Apache-2.0',
    python_requires='>=3.10',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'leg_node = leg_controller.nodes.leg_node:main',
            'recorder = leg_controller.nodes.recorder:main',
            'hexapod_bridge = leg_controller.nodes.hexapod_bridge:main',
            'hexapod_sim = leg_controller.nodes.hexapod_sim:main',
            'hexapod = leg_controller.cli:main',
        ],
    },
)
