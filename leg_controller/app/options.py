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


"""What ``hexapod run`` runs: :class:`RunOptions`, its error and its time limits.

Shared by the application's modules (:mod:`~leg_controller.app.bringup`,
:mod:`~leg_controller.app.simrun`, :mod:`~leg_controller.app.graph_check`), which import it
and not each other's internals.
"""

from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence, Tuple

from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM
from leg_controller.model.topology import LEGS
from leg_controller.runtime.modes import DEFAULT_MODE, DEFAULT_RATE_HZ
from leg_controller.supervisor import DEFAULT_RESPAWN_MAX_RETRIES

STARTUP_TIMEOUT_S = 60.0
"""Wall-clock limit for all nodes to discover each other."""
RECORDER_TIMEOUT_S = 30.0
"""Wall-clock limit for the recorder to report its first status."""
REMOTE_STARTUP_TIMEOUT_S = 600.0
"""Wall-clock limit for the legs to connect when some of the graph runs on other hosts
(they are started by hand there)."""
REMOTE_REPORT_PERIOD_S = 5.0
"""How often a host whose graph runs partly elsewhere says what it still waits for (s)."""
REMOTE_QUIET_S = 1.0
"""Realtime, recording only: after the duration, record until the legs (on other hosts)
have been silent this long (s) ..."""
REMOTE_END_GRACE_S = 30.0
"""... but at most this much longer (s)."""
STALL_TIMEOUT_S = 30.0
"""Lockstep: give up when no leg advanced for this long (wall clock)."""
DRAIN_TIMEOUT_S = 30.0
"""Limit for the recorder to report every message before it is stopped anyway (lockstep:
a bag still short of the exact counts then is an error, :func:`recorder_shortfall`)."""
STOP_TIMEOUT_S = 15.0
"""How long a child may take to exit after each of SIGINT, SIGTERM (then SIGKILL)."""
CHECK_PERIOD_S = 0.1
"""How often :meth:`Graph.spin_until` looks whether a child died (s)."""
CHECK_WAIT_S = 3.0
"""How long :func:`run_graph` looks for another graph on its domain and namespace before it
starts anything (s; :func:`leg_controller.app.graph_check.claim_graph` says why it must wait)."""


class RunError(RuntimeError):
    """The graph could not be started or did not finish (the message says why)."""


@dataclass(frozen=True)
class RunOptions:
    """What :func:`run_graph` runs (see ``hexapod run --help``)."""

    params_file: Optional[Path] = None
    mode: str = DEFAULT_MODE
    ticks: Optional[int] = None
    duration_s: Optional[float] = None
    rate_hz: float = DEFAULT_RATE_HZ
    initial_positions_mm: Sequence[float] = DEFAULT_INITIAL_POSITIONS_MM
    initial_phases: Sequence[int] = (0, 0, 0, 0, 0, 0)
    out_dir: Optional[Path] = None
    domain_id: Optional[int] = None
    single_process: bool = False
    record: bool = True
    executor: str = 'auto'
    transport: str = 'udp'
    """Transport of the leg processes (:data:`~leg_controller.nodes.transport.TRANSPORTS`):
    ``udp`` in both modes by default. ``rmw`` (shared memory on one host) costs less per
    message, but a process killed while holding its shared-memory port's lock stalls the
    processes that send to it, and the stale ports outlive it (README, "Known limits")."""
    extra_leg_args: Sequence[str] = ()
    namespace: str = ''
    respawn: bool = False
    respawn_delay_s: float = 1.0
    respawn_max_retries: int = DEFAULT_RESPAWN_MAX_RETRIES
    """Most respawns of one leg (or recorder) in a run; then it is lost for good (-1:
    forever, launch's default; why 10: the supervisor's ``DEFAULT_RESPAWN_MAX_RETRIES``)."""
    check_wait_s: float = CHECK_WAIT_S
    legs: Sequence[str] = LEGS
    """The legs that run here (a graph spread over several hosts runs the others there)."""
    remote_recorder: bool = False
    """Another host records this graph: lockstep legs here wait for its recorder."""

    sim: bool = False
    """Also start the bridge and the simulated body (:mod:`leg_controller.app.simrun`)."""
    sim_time: bool = False
    """With ``sim`` in realtime: the simulator publishes ``/clock``, legs and bridge follow."""
    cmd_vel: Optional[Tuple[float, float]] = None
    """Body velocity ``(linear.x m/s, angular.z rad/s)`` published on ``cmd_vel``."""
    description_file: Optional[Path] = None
    """Robot description of bridge, simulator and legs (None: the built-in hexapod)."""
