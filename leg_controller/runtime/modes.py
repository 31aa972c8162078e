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

"""The run modes and the realtime rate, defined once for nodes, tables, CLI and launch files.

- ``lockstep``: every node steps when it has the previous tick of everything it needs;
  deterministic, no clock (the graph equals ``simulate()`` bit for bit);
- ``realtime``: timers at ``rate_hz`` on the node's clock.

The leg node's and the bridge's ``mode`` and ``rate_hz`` parameters
(:mod:`leg_controller.tables`), ``hexapod run --mode/--rate-hz``, the run options of
:mod:`leg_controller.app.options` and the launch files all take their choices and defaults
from here.
"""

from typing import Tuple

LOCKSTEP = 'lockstep'
"""Deterministic stepping on the previous tick of every neighbour, no clock."""
REALTIME = 'realtime'
"""Timers at ``rate_hz``."""
MODES: Tuple[str, ...] = (LOCKSTEP, REALTIME)
"""Values of a node's ``mode`` (leg node, bridge) and of ``hexapod run --mode``."""
DEFAULT_MODE = LOCKSTEP
"""The mode when none is given."""

DEFAULT_RATE_HZ = 200.0
"""Realtime tick rate of legs and bridge when none is given (Hz; the model's dt 5 ms)."""
MIN_RATE_HZ = 1.0
"""Smallest ``rate_hz`` a node accepts (Hz)."""
MAX_RATE_HZ = 5000.0
"""Largest ``rate_hz`` a node accepts (Hz)."""
