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

"""``hexapod run --sim``: the bridge and the simulated body beside the legs and the recorder.

The parameters of the two extra nodes come from their tables
(:data:`~leg_controller.tables.BRIDGE_SPECS`,
:data:`~leg_controller.tables.HEXAPOD_SIM_SPECS`) and the run's options:

- **lockstep** (the default of ``hexapod run``): lockstep legs, a lockstep bridge (one
  command per complete tick) and a simulator with ``step_on_command`` (one control period
  of physics per command). The walk is deterministic and independent of the machine's
  speed; the stamps of legs and body are simulated time.
- **realtime**: legs and bridge on timers at ``rate_hz``, the simulator on its own timer at
  the same period. With ``sim_time`` the simulator publishes ``/clock`` (paced at real time
  when the machine keeps up, slower when not) and the legs and the bridge run with
  ``use_sim_time``, so that a slow machine walks slower but correctly.

Start order (:class:`SimBody`): the simulator, then the bridge; once the simulator reports
the bridge's command publisher matched (and the recorder on its three state topics) the
legs start. In lockstep they wait before tick 0 for the start gate of
:class:`~leg_controller.nodes.sim_watch.SimWatch`, which opens when the body velocity
(``cmd_vel``, if asked for) is acknowledged by every leg. After the last tick the run waits
until the simulator has stepped the last command.
"""

from pathlib import Path
import time
from typing import Any, Dict, Optional

from leg_controller.model.params import Params
from leg_controller.model.topology import LEGS
from leg_controller.topics import (
    FOOT_CONTACTS, JOINT_GROUP_COMMANDS, JOINT_STATES, ODOM, resolve)

SIM_DIAGNOSTICS_PERIOD_S = 0.25
"""Status period of the simulator in a run (s): the bring-up waits on its status."""
EXTRA_START_SUBSCRIBERS = 2
"""Lockstep: subscribers of each leg's state beyond monitor and recorder (bridge, gate)."""
SIM_QUIET_S = 5.0
"""Lockstep: the simulator is done when it has not advanced for this long (s)."""
SIM_TOPICS = (JOINT_STATES, ODOM, FOOT_CONTACTS)
"""What the simulator publishes once per tick (relative names)."""


def default_description_file() -> Optional[Path]:
    """Return ``config/hexapod.yaml`` of this source tree or colcon install (None: neither)."""
    here = Path(__file__).resolve().parents[2] / 'config' / 'hexapod.yaml'
    if here.is_file():
        return here
    try:
        from ament_index_python.packages import get_package_share_directory
        shared = Path(get_package_share_directory('leg_controller')) / 'config' / 'hexapod.yaml'
    except Exception:  # noqa: BLE001 - no ament index (a plain pip install)
        return None
    return shared if shared.is_file() else None


def description_file(opts: Any) -> str:
    """Return the description file the run's nodes get ('' = the built-in default robot)."""
    if opts.description_file is not None:
        return str(opts.description_file)
    found = default_description_file()
    return str(found) if found is not None else ''


def check_options(opts: Any) -> None:
    """Raise :class:`~leg_controller.app.options.RunError` for sim options that cannot run."""
    import math

    from leg_controller.app.options import RunError

    if not opts.sim:
        for name, value in (('--sim-time', opts.sim_time), ('--cmd-vel', opts.cmd_vel),
                            ('--description', opts.description_file)):
            if value:
                raise RunError(f'{name} needs --sim')
        return
    if tuple(opts.legs) != tuple(LEGS) or opts.remote_recorder or opts.single_process:
        raise RunError('--sim starts all six legs, the bridge and the simulator on this host '
                       '(not with --legs, --only-recorder, --remote-recorder or '
                       '--single-process)')
    if opts.sim_time and opts.mode != 'realtime':
        raise RunError('--sim-time needs --mode realtime (lockstep has no clock: the '
                       'simulator steps once per command)')
    if opts.cmd_vel is not None and (len(opts.cmd_vel) != 2 or not all(
            math.isfinite(float(v)) for v in opts.cmd_vel)):
        raise RunError(f'--cmd-vel {opts.cmd_vel!r}: expected 2 finite numbers VX,WZ '
                       '(m/s, rad/s)')
    if opts.description_file is not None:
        from leg_controller.kinematics.description import DescriptionError, load_description
        from leg_controller.model.params import ParameterError
        try:
            load_description(opts.description_file)
        except (DescriptionError, ParameterError, OSError) as exc:
            raise RunError(f'--description {str(opts.description_file)!r}: {exc}') from None


def sim_leg_parameters(opts: Any) -> Dict[str, Any]:
    """Return what a run with the simulator adds to each leg's parameters ({} without).

    The whole parameter set of a leg is :func:`leg_controller.app.bringup.leg_parameters`.
    """
    if not opts.sim:
        return {}
    out: Dict[str, Any] = {'cmd_vel_description_file': description_file(opts)}
    if opts.sim_time:
        out['use_sim_time'] = True
    return out


def bridge_parameters(opts: Any, params: Params) -> Dict[str, Any]:
    """Return the ``hexapod_bridge`` parameters of the run (BRIDGE_SPECS names)."""
    out: Dict[str, Any] = {'description_file': description_file(opts), 'mode': opts.mode,
                           'rate_hz': float(opts.rate_hz), 'dt_s': float(params.dt_s)}
    if opts.sim_time:
        out['use_sim_time'] = True
    return out


def sim_parameters(opts: Any, params: Params) -> Dict[str, Any]:
    """Return the ``hexapod_sim`` parameters of the run (HEXAPOD_SIM_SPECS names)."""
    lockstep = opts.mode == 'lockstep'
    return {'description_file': description_file(opts),
            'control_period_s': float(params.dt_s if lockstep else 1.0 / opts.rate_hz),
            'step_on_command': lockstep, 'publish_clock': bool(opts.sim_time),
            'diagnostics_period_s': SIM_DIAGNOSTICS_PERIOD_S}


def custom_data(opts: Any) -> Dict[str, str]:
    """Return the bag metadata (``custom_data``) a run with the simulator adds."""
    if not opts.sim:
        return {}
    out = {'sim': 'hexapod_sim', 'description_file': description_file(opts),
           'sim_time': str(bool(opts.sim_time)).lower()}
    if opts.cmd_vel is not None:
        out['cmd_vel'] = ','.join(repr(float(v)) for v in opts.cmd_vel)
    return out


def with_sim_subscribers(opts: Any, leg_params: Dict[str, Any]) -> Dict[str, Any]:
    """Return ``leg_params`` with the bridge and the gate among the start subscribers."""
    if not opts.sim:
        return leg_params
    out = dict(leg_params)
    out['start_subscribers'] = int(out.get('start_subscribers', 0)) + EXTRA_START_SUBSCRIBERS
    out.update(sim_leg_parameters(opts))
    return out


class SimBody:
    """The simulator, the bridge and the watcher of one run (see the module docstring).

    Args:
        graph: the run's :class:`~leg_controller.app.bringup.Graph` (entered).
        opts: the run's completed :class:`~leg_controller.app.options.RunOptions`.
        params: the model parameters of the run (``dt_s``).

    """

    def __init__(self, graph: Any, opts: Any, params: Params) -> None:
        from leg_controller.nodes.sim_watch import SimWatch

        self._graph = graph
        self._opts = opts
        self._params = params
        self.watch = graph.add_node('hexapod_sim_watch', SimWatch(
            cmd_vel=opts.cmd_vel, repeat=opts.mode == 'realtime', context=graph.context,
            namespace=graph.namespace or '/'), 0)

    def start(self, monitor: Any) -> None:
        """Start the simulator and the bridge; wait until they are matched.

        With a recorder, also until it records the simulator's topics and the commands
        (``monitor``: the run's :class:`~leg_controller.nodes.monitor.Monitor`).

        Raises:
            RunError: a process died, or they did not connect within the startup limit.

        """
        from leg_controller.app.options import RunError, STARTUP_TIMEOUT_S

        graph, opts = self._graph, self._opts
        graph.start_node('hexapod_sim', 'hexapod_sim', sim_parameters(opts, self._params))
        graph.start_node('hexapod_bridge', 'hexapod_bridge',
                         bridge_parameters(opts, self._params))
        wanted = int(opts.record)
        commands = resolve(JOINT_GROUP_COMMANDS, graph.namespace)

        def ready() -> bool:
            return self.watch.sim_ready(wanted) and (
                not opts.record or commands in monitor.recorder_counts())

        if not graph.spin_until(ready, STARTUP_TIMEOUT_S,
                                'waiting for the simulator and the bridge'):
            raise RunError(f'the simulator and the bridge did not connect within '
                           f'{STARTUP_TIMEOUT_S:.0f} s (simulator status: '
                           f'{self.watch.sim_status() or "none"})')

    def release(self) -> None:
        """Once the legs run: send the body velocity, then open the start gate.

        Raises:
            RunError: the legs did not subscribe to ``cmd_vel`` or did not acknowledge it.

        """
        from leg_controller.app.options import RunError, STARTUP_TIMEOUT_S

        watch = self.watch
        if self._opts.cmd_vel is not None:
            if not self._graph.spin_until(lambda: watch.cmd_vel_subscribers() >= len(LEGS),
                                          STARTUP_TIMEOUT_S, 'waiting for the legs'):
                raise RunError(f'only {watch.cmd_vel_subscribers()} of the six legs '
                               f'subscribed to cmd_vel within {STARTUP_TIMEOUT_S:.0f} s')
            if not watch.send_cmd_vel():
                raise RunError('the legs did not acknowledge the body velocity on cmd_vel')
        watch.open_gate()

    def started(self) -> None:
        """Close the start gate (every leg has started)."""
        self.watch.close_gate()

    def wait_last_command(self, ticks: int) -> bool:
        """Lockstep: spin until the simulator stepped the command of tick ``ticks``.

        The bridge sends ``ticks + 1`` commands (ticks 0 to N). Returns False if the
        simulator stopped advancing short of them for :data:`SIM_QUIET_S` (the run then
        stops anyway, and says so).
        """
        last = [self.watch.sim_ticks(), time.monotonic()]

        def done() -> bool:
            now, seen = time.monotonic(), self.watch.sim_ticks()
            if seen != last[0]:
                last[:] = [seen, now]
            return seen >= ticks + 1 or now - last[1] > SIM_QUIET_S

        self._graph.spin_until(done, float('inf'), "waiting for the simulator's last step")
        return self.watch.sim_ticks() >= ticks + 1

    def expected_counts(self, ticks: int) -> Dict[str, int]:
        """Lockstep: the messages per topic the recorder must hold after ``ticks`` ticks."""
        ns = self._graph.namespace
        out = {resolve(topic, ns): ticks + 1 for topic in SIM_TOPICS}
        out[resolve(JOINT_GROUP_COMMANDS, ns)] = ticks + 1
        return out
