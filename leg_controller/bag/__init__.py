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

"""Reading and writing rosbag2-compatible MCAP gait logs (no ROS runtime needed).

- :mod:`leg_controller.bag.writer`: :class:`BagWriter`, a bag directory as rosbag2 for
  Jazzy writes it, crash-safe up to the last closed chunk;
- :mod:`leg_controller.bag.reader`: :func:`read_bag`, :func:`trajectory_from_bag`,
  :func:`influences_from_bag`, :class:`BagError`;
- :mod:`leg_controller.bag.repair`: :func:`recover` for a bag whose writer was killed;
- :mod:`leg_controller.bag.msgdefs`, :mod:`leg_controller.bag.qos_yaml`,
  :mod:`leg_controller.bag.metadata`: schema text, QoS YAML and ``metadata.yaml``.

The names above are importable from this package; the submodules load on first use.
"""

import importlib
from typing import Any

_EXPORTS = {
    'BagWriter': 'writer',
    'read_bag': 'reader',
    'trajectory_from_bag': 'reader',
    'influences_from_bag': 'reader',
    'leg_states_from_bag': 'reader',
    'Bag': 'reader',
    'BagError': 'reader',
    'recover': 'repair',
    'message_definition': 'msgdefs',
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    """Load the submodule that defines ``name`` on first access."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
    return getattr(importlib.import_module(f'{__name__}.{module}'), name)
