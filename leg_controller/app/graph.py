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

"""The ROS graph of a run: the process supervisor plus what it knows of legs and nodes.

A :class:`Graph` (a context manager) owns an rclpy context and executor in this process and
a :class:`~leg_controller.supervisor.Supervisor` for its children: node processes by
executable name (:data:`EXECUTABLES`: the leg node, the recorder; a bridge or a simulator
add theirs), in-process nodes (the monitor, in-process legs), and any other command. It
waits for conditions while watching its children (:meth:`Graph.spin_until`), and stops
everything in order: children by rising :data:`STOP_RANKS` (legs first, the recorder last,
after ``drain`` said it holds every message), then its own nodes and context.

The parameters of a leg come from one place, :func:`leg_parameters`, rendered either as
``--ros-args -p`` arguments (:func:`ros_arguments`) or as rclpy ``parameter_overrides``
(:func:`parameter_overrides`). Nothing here changes the caller's options or
``os.environ``: children get their environment explicitly.
"""

import json
import os
from pathlib import Path
import signal
import sys
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence

import rclpy
from rclpy.parameter import Parameter
import yaml

from leg_controller.app import simrun
from leg_controller.app.options import CHECK_PERIOD_S, DRAIN_TIMEOUT_S, RunError, RunOptions
from leg_controller.model.params import read_params_file
from leg_controller.model.topology import LEGS
from leg_controller.nodes.leg_node import LegControllerNode
from leg_controller.nodes.main import make_executor, spin_until
from leg_controller.nodes.monitor import Monitor
from leg_controller.runtime.multihost import start_subscribers
from leg_controller.supervisor import (
    DEFAULT_STOP_RANK, ProcessEvent, Supervisor, SupervisorError)
from leg_controller.topics import normalise_namespace

ChildEvent = ProcessEvent
"""A death, restart or give-up of a child (the supervisor's event; the 0.2.0 name)."""

EXECUTABLES: Dict[str, str] = {
    'leg_node': 'leg_controller.nodes.leg_node',
    'recorder': 'leg_controller.nodes.recorder',
    'hexapod_bridge': 'leg_controller.nodes.hexapod_bridge',
    'hexapod_sim': 'leg_controller.nodes.hexapod_sim',
}
"""Python module of each node executable a Graph starts by name (``python -m MODULE``)."""

STOP_RANKS: Dict[str, int] = {'leg_node': 0, 'hexapod_bridge': 10, 'hexapod_sim': 20,
                              'recorder': 100}
"""Order of stopping (lowest first) per executable; others get ``DEFAULT_STOP_RANK``.

The recorder stops last, so that it stores what the others published until they stopped;
the bridge and the simulator stop after the legs (their last states still become commands).
"""
DRAIN_RANK = STOP_RANKS['recorder']
"""Before children of this rank or above are stopped, :meth:`Graph.stop` waits for ``drain``."""


# ----------------------------------------------------------------------------- parameters
def _reads_as_itself(text: str) -> bool:
    try:
        return bool(text) and yaml.safe_load(text) == text
    except yaml.YAMLError:
        return False


def _ros_value(value: Any) -> str:
    """Return ``value`` as written after ``-p name:=`` (YAML, as rcl parses it).

    Text that YAML reads back as itself is written plain (``L1``: what a leg node's own
    look at ``-p leg:=`` expects); other text as a double-quoted scalar (JSON's escapes are
    YAML's), so that an empty text (rcl refuses ``-p name:=``) or one that reads as another
    type (``true``, ``1.5``) stays text.
    """
    if isinstance(value, str):
        return value if _reads_as_itself(value) else json.dumps(value)
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(_ros_value(v) for v in value) + ']'
    return str(value)


def ros_arguments(node_name: str, namespace: str, params: Mapping[str, Any]) -> List[str]:
    """Return ``--ros-args`` naming the node, its namespace and ``-p`` of every parameter."""
    args = ['--ros-args', '-r', f'__node:={node_name}',
            '-r', f'__ns:={normalise_namespace(namespace) or "/"}']
    for name, value in params.items():
        args += ['-p', f'{name}:={_ros_value(value)}']
    return args


def parameter_overrides(params: Mapping[str, Any]) -> List[Any]:
    """Return ``params`` as rclpy ``Parameter`` objects (``parameter_overrides``)."""
    return [Parameter(k, value=list(v) if isinstance(v, tuple) else v)
            for k, v in params.items()]


def leg_parameters(leg: str, opts: RunOptions) -> Dict[str, Any]:
    """Return the node parameters of ``leg`` that ``opts`` sets (the params file aside).

    The legs wait in lockstep for the recorder (here, whose status the monitor reads, or on
    another host, with this host's monitor) or without one for the monitor to subscribe
    before tick 0 (:func:`~leg_controller.runtime.multihost.start_subscribers`).
    """
    i = LEGS.index(leg)
    extra = start_subscribers(opts.record, opts.remote_recorder)
    out: Dict[str, Any] = {
        'leg': leg, 'mode': opts.mode, 'rate_hz': float(opts.rate_hz),
        'initial_position': float(opts.initial_positions_mm[i]),
        'initial_phase': int(opts.initial_phases[i]),
        'start_subscribers': extra}
    if opts.mode == 'lockstep' and opts.ticks:
        out['max_ticks'] = int(opts.ticks)
    if opts.sim:
        out = simrun.with_sim_subscribers(opts, out)
    return out


class Graph:
    """Children (processes and in-process nodes) of one ROS graph, started and stopped here.

    What a child's unasked exit does is its policy (``on_exit``, ``respawn_delay_s``,
    ``respawn_max_retries``, ``sigterm_timeout_s``, ``sigkill_timeout_s``: see
    :mod:`leg_controller.supervisor`); a ``fail`` raises :class:`RunError`. Deaths, restarts
    and give-ups are kept in :attr:`events`.

    Args:
        namespace: namespace of every node started (``''``: the root).
        domain_id: ROS domain of the graph, children and in-process nodes alike (``None``:
            ``ROS_DOMAIN_ID`` of ``env``, else the default).
        env: environment of the children (default: a copy of ``os.environ``); never
            written back. The in-process nodes' discovery settings (such as
            ``ROS_AUTOMATIC_DISCOVERY_RANGE``) are those of this process: rclpy reads them
            from its environment.
        executor: kind of the in-process executor (``events`` or ``single``).
        log_dir: write each child's output to ``<log_dir>/<name>.log`` (default: inherit).
        on_wait: called with a description on each round of :meth:`spin_until` (progress).
        on_event: called with each :class:`ChildEvent` (a death, a restart) as it happens.
        interrupted: asked after each spin; True raises ``KeyboardInterrupt`` there (see
            :class:`~leg_controller.runtime.signals.SignalLatch`).

    """

    def __init__(self, *, namespace: str = '', domain_id: Optional[int] = None,
                 env: Optional[Mapping[str, str]] = None, executor: str = 'single',
                 log_dir: Optional[Path] = None,
                 on_wait: Optional[Callable[[str], None]] = None,
                 on_event: Optional[Callable[[ChildEvent], None]] = None,
                 interrupted: Optional[Callable[[], bool]] = None) -> None:
        self.namespace = normalise_namespace(namespace)
        self._interrupted = interrupted
        child_env = dict(os.environ if env is None else env)
        if domain_id is not None:
            child_env['ROS_DOMAIN_ID'] = str(int(domain_id))
        elif child_env.get('ROS_DOMAIN_ID', '').isdigit():
            domain_id = int(child_env['ROS_DOMAIN_ID'])
        self.processes = Supervisor(child_env, log_dir, on_event)
        self._domain_id = domain_id
        self._executor_kind = executor
        self._on_wait = on_wait
        self._nodes: Dict[str, Any] = {}
        self._node_ranks: Dict[str, int] = {}
        self.context: Any = None
        self.executor: Any = None

    @property
    def env(self) -> Dict[str, str]:
        """Return the environment of the children."""
        return self.processes.env

    @property
    def events(self) -> List[ChildEvent]:
        """Return the deaths, restarts and give-ups of the children, in order."""
        return self.processes.events

    # ------------------------------------------------------------------ context manager
    def __enter__(self) -> 'Graph':
        """Initialise an rclpy context of its own and an executor in this process."""
        self.processes.reset_clock()
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self._domain_id)
        self.executor = make_executor(self._executor_kind, self.context)
        return self

    def __exit__(self, *exc: Any) -> None:
        """Stop every child still running, destroy the nodes, shut the context down."""
        try:
            self.stop()
        finally:
            self.processes.stop_all()
            self.executor.shutdown()
            for node in self._nodes.values():
                node.destroy_node()
            rclpy.try_shutdown(context=self.context)

    # ------------------------------------------------------------------------ starting
    def start(self, name: str, argv: Sequence[str], rank: int = DEFAULT_STOP_RANK,
              **policy: Any) -> Any:
        """Start ``argv`` as child ``name`` (in its own session); return the Popen.

        ``policy``: see :meth:`leg_controller.supervisor.Supervisor.start`.
        """
        try:
            return self.processes.start(name, argv, rank, **policy)
        except SupervisorError as exc:
            raise RunError(str(exc)) from None

    def node_argv(self, executable: str, node_name: str, params: Mapping[str, Any],
                  *, before_ros_args: Sequence[str] = (),
                  after_ros_args: Sequence[str] = ()) -> List[str]:
        """Return the command of node ``node_name`` of ``executable`` (:data:`EXECUTABLES`)."""
        if executable not in EXECUTABLES:
            raise RunError(f'unknown executable {executable!r}; known: '
                           f'{", ".join(EXECUTABLES)}')
        return ([sys.executable, '-m', EXECUTABLES[executable], *before_ros_args]
                + ros_arguments(node_name, self.namespace, params) + list(after_ros_args))

    def start_node(self, executable: str, node_name: str, params: Mapping[str, Any],
                   *, before_ros_args: Sequence[str] = (),
                   after_ros_args: Sequence[str] = (), **policy: Any) -> Any:
        """Start node ``node_name`` of ``executable`` as a process (``policy``: see start)."""
        argv = self.node_argv(executable, node_name, params, before_ros_args=before_ros_args,
                              after_ros_args=after_ros_args)
        return self.start(node_name, argv, STOP_RANKS.get(executable, DEFAULT_STOP_RANK),
                          **policy)

    def recorder_argv(self, out_dir: Path, custom: Mapping[str, str],
                      **params: Any) -> List[str]:
        """Return the command of the recorder writing ``out_dir`` with ``custom``."""
        return self.node_argv('recorder', 'recorder', {
            'output': str(out_dir),
            'custom_data': [f'{k}={v}' for k, v in custom.items()], **params})

    def start_recorder(self, out_dir: Path, custom: Mapping[str, str], *,
                       policy: Optional[Mapping[str, Any]] = None, **params: Any) -> Any:
        """Start the recorder writing ``out_dir`` with ``custom`` in its metadata."""
        return self.start('recorder', self.recorder_argv(out_dir, custom, **params),
                          STOP_RANKS['recorder'], **dict(policy or {}))

    def start_legs(self, opts: RunOptions, in_process: bool = False,
                   **policy: Any) -> None:
        """Start the legs ``opts.legs`` as :func:`leg_parameters` says, as processes or in-process.

        ``policy``: what an unasked exit of a leg process does (see :meth:`start`).
        """
        for leg in opts.legs:
            params = leg_parameters(leg, opts)
            if not in_process:
                file_args = (['--params-file', str(opts.params_file)]
                             if opts.params_file is not None else [])
                self.start_node('leg_node', f'leg_{leg}', params,
                                before_ros_args=['--executor', opts.executor,
                                                 '--transport', opts.transport],
                                after_ros_args=file_args + list(opts.extra_leg_args),
                                **policy)
                continue
            values = read_params_file(opts.params_file, f'leg_{leg}') \
                if opts.params_file else {}
            values.update(params)
            self.add_node(f'leg_{leg}', LegControllerNode(
                leg, parameter_overrides=parameter_overrides(values), context=self.context,
                namespace=self.namespace or '/'), STOP_RANKS['leg_node'])

    def add_node(self, name: str, node: Any, rank: int = DEFAULT_STOP_RANK) -> Any:
        """Spin ``node`` (created on :attr:`context`) here; it is destroyed at the exit."""
        self._nodes[name] = node
        self._node_ranks[name] = rank
        self.executor.add_node(node)
        return node

    def node(self, name: str) -> Any:
        """Return the in-process node ``name`` (e.g. ``hexapod_monitor`` of run_graph)."""
        return self._nodes[name]

    def create_node(self, name: str) -> Any:
        """Return a plain rclpy node of this graph (e.g. an observer of a test)."""
        return self.add_node(name, rclpy.create_node(
            name, context=self.context, namespace=self.namespace or '/'))

    def add_monitor(self, legs: Sequence[str] = LEGS, from_recorder: bool = False,
                    node_name: str = 'hexapod_monitor') -> Any:
        """Return the graph's :class:`~leg_controller.nodes.monitor.Monitor` of ``legs``.

        ``from_recorder``: it takes the legs' progress from the recorder's status and
        subscribes to no state topic. ``node_name``: its ROS name (one per host:
        :func:`~leg_controller.runtime.multihost.monitor_name`); :meth:`node` finds it as
        ``hexapod_monitor`` whatever its name.
        """
        return self.add_node('hexapod_monitor', Monitor(
            legs=legs, from_recorder=from_recorder, node_name=node_name,
            context=self.context, namespace=self.namespace or '/'))

    # ------------------------------------------------------------------------- watching
    def pids(self) -> Dict[str, int]:
        """Return the process id of every child process, by name."""
        return self.processes.pids()

    def exited(self) -> Dict[str, int]:
        """Return the exit code of every child that has exited, by name."""
        return self.processes.exited()

    def check_alive(self) -> None:
        """Handle children that exited unasked and respawns that are due (see the class).

        Raises:
            RunError: a child with ``on_exit='fail'`` exited (naming it and its code), or
                an in-process leg stopped on a tick conflict.

        """
        for name, node in self._nodes.items():  # an in-process leg stopped by a conflict
            if getattr(node, 'failure', None):
                raise RunError(f'{name} stopped: {node.failure}')
        try:
            self.processes.check()
        except SupervisorError as exc:
            raise RunError(str(exc)) from None

    def set_policy(self, names: Sequence[str], **policy: Any) -> None:
        """Change what an unasked exit of each child of ``names`` does (see :meth:`start`)."""
        try:
            self.processes.set_policy(names, **policy)  # in-process legs cannot die alone
        except SupervisorError as exc:
            raise RunError(str(exc)) from None

    def lost(self) -> List[str]:
        """Return the children that died unasked and are not (yet) running again."""
        return self.processes.lost()

    def tail(self, name: str, lines: int = 15) -> str:
        """Return the last lines of the log of child ``name`` ('' without a log)."""
        return self.processes.tail(name, lines)

    def spin_once(self, timeout_s: float = 0.05) -> None:
        """Run the in-process callbacks that are due (waiting at most ``timeout_s``)."""
        self.executor.spin_once(timeout_sec=timeout_s)
        self._raise_if_interrupted()

    def _raise_if_interrupted(self) -> None:
        if self._interrupted is not None and self._interrupted():
            raise KeyboardInterrupt

    def spin_until(self, condition: Callable[[], bool], timeout_s: float, what: str = '',
                   check: bool = True) -> bool:
        """Spin until ``condition()`` or the timeout; return it.

        With ``check``, a child that dies meanwhile raises :class:`RunError` (looked at
        every :data:`CHECK_PERIOD_S`, not at every message: this process may be receiving
        a thousand messages per second).
        """
        last_check = [0.0]

        def done() -> bool:
            self._raise_if_interrupted()
            now = time.monotonic()
            if check and now - last_check[0] >= CHECK_PERIOD_S:
                last_check[0] = now
                self.check_alive()
            if self._on_wait is not None and what:
                self._on_wait(what)
            return condition()

        return spin_until(self.executor, done, timeout_s, 0.05)

    def spin_for(self, seconds: float) -> None:
        """Spin for ``seconds`` (wall clock); a child that dies meanwhile raises."""
        self.spin_until(lambda: False, seconds)

    # ------------------------------------------------------------------------- stopping
    def kill(self, name: str, sig: int = signal.SIGKILL) -> int:
        """Send ``sig`` to child ``name`` (it may exit now), wait; return its exit code."""
        return self.processes.kill(name, sig)

    def restart(self, name: str) -> Any:
        """Start child ``name`` again with the command it was last started with."""
        try:
            return self.processes.restart(name)
        except SupervisorError as exc:
            raise RunError(str(exc)) from None

    def stop_children(self, names: Sequence[str]) -> Dict[str, int]:
        """Stop ``names``: one SIGINT to each at once, then wait; return the exit codes."""
        return self.processes.stop_children(names)

    def _drainable(self) -> bool:
        """Return True if a node of rank :data:`DRAIN_RANK` or above is still there."""
        return any(rank >= DRAIN_RANK for rank in self._node_ranks.values()) or \
            self.processes.running_from(DRAIN_RANK)

    def stop(self, drain: Optional[Callable[[], bool]] = None,
             drain_timeout_s: float = DRAIN_TIMEOUT_S) -> Dict[str, int]:
        """Stop every child by rising rank; return the exit codes.

        In-process nodes of a rank stop ticking (``stop()``) with the processes of that
        rank; they are destroyed at the exit. Before the first rank at or above
        :data:`DRAIN_RANK` (the recorder), spin until ``drain()`` holds (or the timeout).
        """
        codes: Dict[str, int] = {}
        ranks = sorted(set(self.processes.ranks()) | set(self._node_ranks.values()))
        drained = drain is None
        for rank in ranks:
            if not drained and rank >= DRAIN_RANK:
                if self._drainable():  # a recorder that died stores nothing more
                    self.spin_until(drain, drain_timeout_s, 'waiting for the recorder to '
                                    'store every message', check=False)
                drained = True
            for name, node_rank in self._node_ranks.items():
                if node_rank == rank and hasattr(self._nodes[name], 'stop'):
                    self._nodes[name].stop()
            codes.update(self.processes.stop_rank(rank))
        return codes
