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

"""Bring-up without the ROS launch tools: one :class:`Graph` that every caller shares.

A :class:`Graph` (a context manager) owns an rclpy context and executor in this process and
the children it starts: node processes by executable name (:data:`EXECUTABLES`: the leg
node, the recorder; a bridge or a simulator add theirs), in-process nodes, and any other
command. It waits for conditions while watching its children (:meth:`Graph.spin_until`):
a child that dies unasked raises, is noted, or is respawned after a delay, as the child's
policy says. It can kill and restart a child, and stops everything in order:
children by rising :data:`STOP_RANKS` (legs first, the recorder last, after ``drain``
said it holds every message), then its own nodes and context.

The parameters of a leg come from one place, :func:`leg_parameters`, rendered either as
``--ros-args -p`` arguments (:func:`ros_arguments`) or as rclpy ``parameter_overrides``
(:func:`parameter_overrides`). :func:`run_graph`, behind ``hexapod run``, is a Graph with a
monitor, the recorder and six legs (or those of them that run on this host, when the graph
is spread over several: :mod:`leg_controller.runtime.multihost`; with ``sim``, also the bridge and
the simulated body: :mod:`leg_controller.app.simrun`), plus progress on a terminal. Nothing
here changes the caller's options or ``os.environ``: children get their environment
explicitly.
"""

from dataclasses import dataclass, field
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, TextIO

import numpy as np
import yaml

from leg_controller.app import simrun
from leg_controller.app.graph_check import claim_graph
from leg_controller.app.options import (
    CHECK_PERIOD_S, DRAIN_TIMEOUT_S, RECORDER_TIMEOUT_S, REMOTE_END_GRACE_S,
    REMOTE_QUIET_S, REMOTE_REPORT_PERIOD_S, REMOTE_STARTUP_TIMEOUT_S, RunError, RunOptions,
    STALL_TIMEOUT_S, STARTUP_TIMEOUT_S)
from leg_controller.model.metrics import GAIT_WINDOW_S, live_gait_window
from leg_controller.model.params import (
    Params, read_params_file, SPECS)
from leg_controller.model.topology import LEGS
from leg_controller.nodes.transport import TRANSPORTS
from leg_controller.runtime.modes import MODES
from leg_controller.runtime.multihost import (
    monitor_name, start_subscribers, waiting_description, watched_legs)
from leg_controller.supervisor import exit_description, SigintLatch, stop_process, STOP_TIMEOUT_S
from leg_controller.tables import params_from_file
from leg_controller.topics import normalise_namespace

EXECUTABLES: Dict[str, str] = {
    'leg_node': 'leg_controller.nodes.leg_node',
    'recorder': 'leg_controller.nodes.recorder',
    'hexapod_bridge': 'leg_controller.nodes.hexapod_bridge',
    'hexapod_sim': 'leg_controller.nodes.hexapod_sim',
}
"""Python module of each node executable a Graph starts by name (``python -m MODULE``)."""

STOP_RANKS: Dict[str, int] = {'leg_node': 0, 'hexapod_bridge': 10, 'hexapod_sim': 20,
                              'recorder': 100}
"""Order of stopping (lowest first) per executable; others get :data:`DEFAULT_STOP_RANK`.

The recorder stops last, so that it stores what the others published until they stopped;
the bridge and the simulator stop after the legs (their last states still become commands).
"""
DEFAULT_STOP_RANK = 50
DRAIN_RANK = STOP_RANKS['recorder']
"""Before children of this rank or above are stopped, :meth:`Graph.stop` waits for ``drain``."""


def spin_until(executor: Any, condition: Callable[[], bool], timeout_s: float = 10.0,
               period_s: float = 0.02) -> bool:
    """Spin ``executor`` until ``condition()`` holds or ``timeout_s`` passed; return it."""
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() >= deadline:
            return condition()
        executor.spin_once(timeout_sec=period_s)
    return True


def spin_for(executor: Any, seconds: float, period_s: float = 0.02) -> None:
    """Spin ``executor`` for ``seconds`` (wall clock)."""
    spin_until(executor, lambda: False, seconds, period_s)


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
    from rclpy.parameter import Parameter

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


ON_EXIT = ('fail', 'continue', 'respawn', 'respawn_if_killed')
"""What a Graph does when a child exits unasked (see :meth:`Graph.start`)."""


@dataclass
class _Child:
    name: str
    argv: List[str]
    rank: int
    log: Optional[Path]
    process: 'subprocess.Popen[Any]'
    expected_exit: bool = False
    on_exit: str = 'fail'
    respawn_delay_s: float = 1.0
    before_respawn: Optional[Callable[[str], Optional[List[str]]]] = None
    reported: bool = False
    respawn_at: Optional[float] = None
    """When to start it again (s since the graph was entered, as event times), or None."""


@dataclass(frozen=True)
class ChildEvent:
    """A child that died unasked (``died``) or was started again (``restarted``)."""

    time_s: float
    """Seconds since the graph was entered (wall clock)."""
    name: str
    kind: str
    code: Optional[int] = None
    """Exit code of ``died`` (negative: killed by that signal)."""
    pid: Optional[int] = None
    """Process id of the new process of ``restarted``."""

    def describe(self) -> str:
        """Return one line saying what happened (the exit code or signal by name)."""
        if self.kind == 'died':
            return f'{self.name} died at {self.time_s:.1f} s: {exit_description(self.code)}'
        return f'{self.name} restarted at {self.time_s:.1f} s (pid {self.pid})'


class Graph:
    """Children (processes and in-process nodes) of one ROS graph, started and stopped here.

    A child that exits unasked is handled as its ``on_exit`` (:meth:`start`) says: ``fail``
    raises :class:`RunError`; ``continue`` records the death and goes on without it;
    ``respawn`` records it and starts the child again after its ``respawn_delay_s`` (as
    ROS launch's ``respawn``); ``respawn_if_killed`` respawns a child killed by a signal but
    fails like ``fail`` when the child exited by itself (it said why and ended: e.g. a
    recorder whose disk is full, which a new recorder on the same disk would not mend).
    Deaths and restarts are kept in :attr:`events`.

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
            :class:`SigintLatch`).

    """

    def __init__(self, *, namespace: str = '', domain_id: Optional[int] = None,
                 env: Optional[Mapping[str, str]] = None, executor: str = 'single',
                 log_dir: Optional[Path] = None,
                 on_wait: Optional[Callable[[str], None]] = None,
                 on_event: Optional[Callable[['ChildEvent'], None]] = None,
                 interrupted: Optional[Callable[[], bool]] = None) -> None:
        self.namespace = normalise_namespace(namespace)
        self._interrupted = interrupted
        self.env = dict(os.environ if env is None else env)
        if domain_id is not None:
            self.env['ROS_DOMAIN_ID'] = str(int(domain_id))
        elif self.env.get('ROS_DOMAIN_ID', '').isdigit():
            domain_id = int(self.env['ROS_DOMAIN_ID'])
        self._domain_id = domain_id
        self._executor_kind = executor
        self._log_dir = log_dir
        self._on_wait = on_wait
        self._on_event = on_event
        self.events: List[ChildEvent] = []
        self._t0 = time.monotonic()
        self._children: Dict[str, _Child] = {}
        self._nodes: Dict[str, Any] = {}
        self._node_ranks: Dict[str, int] = {}
        self.context: Any = None
        self.executor: Any = None

    # ------------------------------------------------------------------ context manager
    def __enter__(self) -> 'Graph':
        """Initialise an rclpy context of its own and an executor in this process."""
        import rclpy

        from leg_controller.nodes.leg_node import make_executor

        self._t0 = time.monotonic()
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self._domain_id)
        self.executor = make_executor(self._executor_kind, self.context)
        return self

    def __exit__(self, *exc: Any) -> None:
        """Stop every child still running, destroy the nodes, shut the context down."""
        import rclpy

        try:
            self.stop()
        finally:
            for child in self._children.values():
                if child.process.poll() is None:
                    stop_process(child.process)
            self.executor.shutdown()
            for node in self._nodes.values():
                node.destroy_node()
            rclpy.try_shutdown(context=self.context)

    # ------------------------------------------------------------------------ starting
    def start(self, name: str, argv: Sequence[str], rank: int = DEFAULT_STOP_RANK, *,
              on_exit: str = 'fail', respawn_delay_s: float = 1.0,
              before_respawn: Optional[Callable[[str], Optional[List[str]]]] = None) -> Any:
        """Start ``argv`` as child ``name`` (in its own session); return the Popen.

        ``on_exit`` (:data:`ON_EXIT`) says what an unasked exit does (see the class).
        ``before_respawn(name)`` runs before a respawn; it may return the command to start
        instead (e.g. a recorder writing the next bag).
        """
        if on_exit not in ON_EXIT:
            raise RunError(f'on_exit {on_exit!r} is not one of {", ".join(ON_EXIT)}')
        if not (respawn_delay_s >= 0.0 and np.isfinite(respawn_delay_s)):
            raise RunError(f'respawn delay {respawn_delay_s!r} s must be finite and >= 0')
        if name in self._children and self._children[name].process.poll() is None:
            raise RunError(f'{name} runs already')
        proc = self._popen(name, argv)
        self._children[name] = _Child(name, list(argv), rank, self._log(name), proc,
                                      on_exit=on_exit, respawn_delay_s=respawn_delay_s,
                                      before_respawn=before_respawn)
        return proc

    def _log(self, name: str) -> Optional[Path]:
        return self._log_dir / f'{name}.log' if self._log_dir is not None else None

    def _popen(self, name: str, argv: Sequence[str]) -> Any:
        log = self._log(name)
        out = open(log, 'a') if log is not None else None
        try:
            return subprocess.Popen(list(argv), env=self.env, stdout=out,
                                    stderr=subprocess.STDOUT if out else None,
                                    start_new_session=True)
        finally:
            if out is not None:
                out.close()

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
            from leg_controller.nodes.leg_node import LegControllerNode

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
        import rclpy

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
        from leg_controller.nodes.monitor import Monitor

        return self.add_node('hexapod_monitor', Monitor(
            legs=legs, from_recorder=from_recorder, node_name=node_name,
            context=self.context, namespace=self.namespace or '/'))

    # ------------------------------------------------------------------------- watching
    def pids(self) -> Dict[str, int]:
        """Return the process id of every child process, by name."""
        return {name: c.process.pid for name, c in self._children.items()}

    def exited(self) -> Dict[str, int]:
        """Return the exit code of every child that has exited, by name."""
        out = {}
        for name, child in self._children.items():
            code = child.process.poll()
            if code is not None:
                out[name] = code
        return out

    def _event(self, name: str, kind: str, code: Optional[int] = None,
               pid: Optional[int] = None) -> None:
        event = ChildEvent(time.monotonic() - self._t0, name, kind, code, pid)
        self.events.append(event)
        if self._on_event is not None:
            self._on_event(event)

    def check_alive(self) -> None:
        """Handle children that exited unasked and respawns that are due (see the class).

        Raises:
            RunError: a child with ``on_exit='fail'`` exited (naming it and its code).

        """
        for name, node in self._nodes.items():  # an in-process leg stopped by a conflict
            if getattr(node, 'failure', None):
                raise RunError(f'{name} stopped: {node.failure}')
        for name, child in self._children.items():
            code = child.process.poll()
            if code is None or child.expected_exit:
                continue
            if child.on_exit == 'fail' or (child.on_exit == 'respawn_if_killed'
                                           and code >= 0):
                raise RunError(f'{name} exited early with {exit_description(code)}'
                               + (f':\n{self.tail(name)}' if child.log else
                                  ' (see its messages above)'))
            if not child.reported:
                child.reported = True
                self._event(name, 'died', code)
                if child.on_exit in ('respawn', 'respawn_if_killed'):
                    # from the reported death (event time: s since the graph was entered)
                    child.respawn_at = self.events[-1].time_s + child.respawn_delay_s
        for name, child in list(self._children.items()):
            if child.respawn_at is not None \
                    and time.monotonic() - self._t0 >= child.respawn_at \
                    and not child.expected_exit:
                self._respawn(child)

    def _respawn(self, child: _Child) -> None:
        argv = child.before_respawn(child.name) if child.before_respawn else None
        if argv is not None:
            child.argv = list(argv)
        child.process = self._popen(child.name, child.argv)
        child.reported = False
        child.respawn_at = None
        self._event(child.name, 'restarted', pid=child.process.pid)

    def set_policy(self, names: Sequence[str], **policy: Any) -> None:
        """Change what an unasked exit of each child of ``names`` does (see :meth:`start`)."""
        for name in names:
            if name not in self._children:
                continue  # e.g. in-process legs: they cannot die on their own
            child = self._children[name]
            on_exit = policy.get('on_exit', child.on_exit)
            if on_exit not in ON_EXIT:
                raise RunError(f'on_exit {on_exit!r} is not one of {", ".join(ON_EXIT)}')
            child.on_exit = on_exit
            child.respawn_delay_s = float(policy.get('respawn_delay_s', child.respawn_delay_s))
            child.before_respawn = policy.get('before_respawn', child.before_respawn)

    def lost(self) -> List[str]:
        """Return the children that died unasked and are not (yet) running again."""
        return [n for n, c in self._children.items()
                if not c.expected_exit and c.process.poll() is not None]

    def tail(self, name: str, lines: int = 15) -> str:
        """Return the last lines of the log of child ``name`` ('' without a log)."""
        log = self._children[name].log
        try:
            return '\n'.join(log.read_text(errors='replace').splitlines()[-lines:]) \
                if log else ''
        except OSError:
            return ''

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
        child = self._children[name]
        child.expected_exit = True
        child.process.send_signal(sig)
        return child.process.wait(timeout=STOP_TIMEOUT_S)

    def restart(self, name: str) -> Any:
        """Start child ``name`` again with the command it was last started with."""
        child = self._children[name]
        if child.process.poll() is None:
            raise RunError(f'{name} still runs')
        return self.start(name, child.argv, child.rank, on_exit=child.on_exit,
                          respawn_delay_s=child.respawn_delay_s,
                          before_respawn=child.before_respawn)

    def stop_children(self, names: Sequence[str]) -> Dict[str, int]:
        """Stop ``names``: one SIGINT to each at once, then wait; return the exit codes."""
        children = [self._children[n] for n in names]
        for child in children:
            child.expected_exit = True
            if child.process.poll() is None:
                child.process.send_signal(signal.SIGINT)
        return {c.name: stop_process(c.process, signalled=True) for c in children}

    def _drainable(self) -> bool:
        """Return True if a node of rank :data:`DRAIN_RANK` or above is still there."""
        return any(rank >= DRAIN_RANK for rank in self._node_ranks.values()) or any(
            c.rank >= DRAIN_RANK and c.process.poll() is None
            for c in self._children.values())

    def stop(self, drain: Optional[Callable[[], bool]] = None,
             drain_timeout_s: float = DRAIN_TIMEOUT_S) -> Dict[str, int]:
        """Stop every child by rising rank; return the exit codes.

        In-process nodes of a rank stop ticking (``stop()``) with the processes of that
        rank; they are destroyed at the exit. Before the first rank at or above
        :data:`DRAIN_RANK` (the recorder), spin until ``drain()`` holds (or the timeout).
        """
        codes: Dict[str, int] = {}
        ranks = sorted({c.rank for c in self._children.values() if not c.expected_exit}
                       | set(self._node_ranks.values()))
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
            codes.update(self.stop_children(
                [n for n, c in self._children.items() if c.rank == rank
                 and not c.expected_exit]))
        return codes


# ------------------------------------------------------------------------------ hexapod run
@dataclass
class RunResult:
    """What a finished run produced."""

    bag_dir: Optional[Path]
    ticks: Dict[str, int]
    interrupted: bool
    recorder_counts: Dict[str, int] = field(default_factory=dict)
    after_s: float = 0.0
    """Transient left out of the summary (and of the live label): :func:`summary_after_s`."""
    events: List[ChildEvent] = field(default_factory=list)
    """Deaths and restarts of the graph's processes, in order."""
    bags: List[Path] = field(default_factory=list)
    """Every bag the run wrote (the recorder restarted: :func:`next_bag_dir`), recovered."""
    stopped_early: str = ''
    """Why the run stopped before its end ('' when it did not): a lockstep leg died."""
    shortfall: Dict[str, Any] = field(default_factory=dict)
    """Lockstep: topics of the bag that lack messages the legs published, as
    :func:`recorder_shortfall` says (``{}``: the bag holds every message)."""


def default_out_dir() -> Path:
    """Return ``bags/run_<date>_<time>`` (local time) under the working directory."""
    return Path('bags') / time.strftime('run_%Y%m%d_%H%M%S')


class _Progress:
    """Live progress on one line of a terminal (or a line every few seconds otherwise)."""

    def __init__(self, stream: TextIO) -> None:
        self._stream = stream
        self._tty = stream.isatty()
        self._last = 0.0

    def due(self) -> bool:
        """Return True when a progress line would be shown now (so it is worth building)."""
        return time.monotonic() - self._last > (0.1 if self._tty else 5.0)

    def show(self, text: str, force: bool = False) -> None:
        now = time.monotonic()
        if self._tty:
            if force or now - self._last > 0.1:
                self._stream.write('\r' + text.ljust(79)[:120])
                self._stream.flush()
                self._last = now
        elif force or now - self._last > 5.0:
            self._stream.write(text + '\n')
            self._stream.flush()
            self._last = now

    def say(self, line: str) -> None:
        """Write ``line`` on a line of its own at once (an event, not progress)."""
        self._stream.write(('\r' + ' ' * 79 + '\r' if self._tty else '') + line + '\n')
        self._stream.flush()

    def done(self) -> None:
        if self._tty:
            self._stream.write('\n')
            self._stream.flush()


def complete_options(opts: RunOptions, params: Params) -> RunOptions:
    """Return ``opts`` checked, with ``ticks`` and ``duration_s`` both filled in.

    Raises:
        RunError: an option that cannot run (naming it).

    """
    from dataclasses import replace

    if opts.mode not in MODES:
        raise RunError(f'mode {opts.mode!r} is not lockstep or realtime')
    if opts.transport not in TRANSPORTS:
        raise RunError(f'transport {opts.transport!r} is not one of {", ".join(TRANSPORTS)}')
    ticks, duration_s = opts.ticks, opts.duration_s
    if opts.mode == 'lockstep' and not ticks:
        if not duration_s:
            raise RunError('lockstep needs --ticks N or --duration S')
        ticks = int(round(duration_s / params.dt_s))
    if opts.mode == 'realtime' and not duration_s:
        if not ticks:
            raise RunError('realtime needs --duration S or --ticks N')
        duration_s = ticks / opts.rate_hz
    check_hosts(opts)
    if len(opts.initial_positions_mm) != 6 or not all(
            np.isfinite(float(v)) for v in opts.initial_positions_mm):
        raise RunError('initial positions must be 6 finite numbers (mm), order L1 L2 L3 R1 R2 R3')
    return replace(opts, ticks=ticks, duration_s=duration_s,
                   namespace=normalise_namespace(opts.namespace))


def check_hosts(opts: RunOptions) -> None:
    """Check which legs run here and who records (a graph spread over several hosts).

    Raises:
        RunError: an unknown or repeated leg, nothing to run, or two recorders.

    """
    unknown = [leg for leg in opts.legs if leg not in LEGS]
    if unknown or len(set(opts.legs)) != len(opts.legs):
        raise RunError(f'legs {" ".join(opts.legs)}: each one of {" ".join(LEGS)}, once')
    if not opts.legs and not opts.record:
        raise RunError('no legs and no recorder: nothing to run here')
    if opts.record and opts.remote_recorder:
        raise RunError('--remote-recorder: another host records, so this one must not '
                       '(add --no-recorder)')
    if opts.single_process and not opts.legs:
        raise RunError('--single-process runs legs in this process; there are none here')


def next_bag_dir(first: Path, index: int) -> Path:
    """Return bag ``index`` of a run whose first bag is ``first``: ``first``, ``first_1``, ...

    A recorder that dies is restarted into the next of these (a sibling directory, so each
    is a complete bag of its own that every tool opens as it is).
    """
    return first if index == 0 else first.with_name(f'{first.name}_{index}')


def recorder_shortfall(expected: Mapping[str, int],
                       stored: Mapping[str, int]) -> Dict[str, Any]:
    """Return ``{topic: (stored, expected)}`` of every topic holding fewer than expected."""
    return {topic: (int(stored.get(topic, 0)), int(n)) for topic, n in sorted(expected.items())
            if int(stored.get(topic, 0)) < int(n)}


def shortfall_message(bag_dir: Optional[Path], shortfall: Mapping[str, Any]) -> str:
    """Return the error that names every topic of ``shortfall`` and how many it lacks."""
    lacking = '; '.join(f'{topic} lacks {n - have} of {n} ({have} stored)'
                        for topic, (have, n) in shortfall.items())
    return (f'error: the recorder did not store every message the legs published '
            f'(bag {bag_dir}): {lacking}')


def stored_counts(bag_dir: Path, fallback: Mapping[str, int]) -> Dict[str, int]:
    """Return the message count per topic of the closed bag ``bag_dir``.

    ``fallback`` (the recorder's last reported counts) when the bag cannot be opened.
    """
    from leg_controller.bag.reader import BagError, read_bag

    try:
        return dict(read_bag(bag_dir).counts)
    except (BagError, OSError):
        return dict(fallback)


def recover_bag(bag_dir: Path) -> str:
    """Make the bag of a killed recorder readable (``hexapod recover``); return what it did."""
    from leg_controller.bag.repair import recover

    if not (bag_dir / 'metadata.yaml').exists() and not any(bag_dir.glob('*.mcap')):
        return f'{bag_dir}: nothing was written'
    report = recover(bag_dir)
    if report.was_complete:
        return f'{bag_dir}: complete'
    return f'{bag_dir}: recovered {report.message_count} messages'


def run_graph(opts: RunOptions, *, stream: TextIO = sys.stderr,
              on_ready: Optional[Callable[[Graph], None]] = None,
              env: Optional[Mapping[str, str]] = None) -> RunResult:
    """Run the graph as ``opts`` says and return where the bag is.

    Starts the monitor and the recorder, then the six legs; waits until every leg is
    connected (then calls ``on_ready`` with the graph); shows progress until the last tick
    or the end of the duration (or Ctrl-C); stops the legs, waits until the recorder holds
    every message and stops it. Before anything starts it refuses (raises
    :class:`~leg_controller.app.graph_check.GraphOccupied`) when another graph runs on its domain
    and namespace (it looks for ``opts.check_wait_s``: see
    :func:`~leg_controller.app.graph_check.claim_graph`). ``env`` is the children's environment
    (default: this process's, with ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` unless set).

    Once walking, a process that dies is reported at once (one line on ``stream``). A leg:
    with ``opts.respawn`` it is started again after ``opts.respawn_delay_s``; in realtime
    without it the others walk on without it; in lockstep the graph cannot advance without
    it, so the run stops there (``stopped_early``), keeping the bag. A recorder killed
    by a signal is started again, into the next bag (:func:`next_bag_dir`); every bag of a
    killed recorder is recovered (:func:`recover_bag`) before this returns. A recorder that
    exits by itself (e.g. its disk is full: it closes its bag and says so) ends the run.
    With ``opts.sim`` the simulator and the bridge start before the legs and the run waits
    for the simulator's last step (:class:`leg_controller.app.simrun.SimBody`); either of them
    dying ends the run.
    """
    params = params_from_file(opts.params_file) if opts.params_file else Params()
    if opts.params_file:  # every leg's own section too, before anything starts
        from leg_controller.tables import check, LEG_NODE_SPECS
        for leg in LEGS:
            params_from_file(opts.params_file, f'leg_{leg}')
            for name, value in read_params_file(opts.params_file, f'leg_{leg}').items():
                if name in LEG_NODE_SPECS and name not in SPECS:  # the model's: just checked
                    check(LEG_NODE_SPECS, name, value)
    opts = complete_options(opts, params)
    simrun.check_options(opts)
    if not (opts.respawn_delay_s >= 0.0 and np.isfinite(opts.respawn_delay_s)):
        raise RunError(f'respawn delay {opts.respawn_delay_s!r} s must be finite and >= 0')
    child_env = dict(os.environ if env is None else env)
    child_env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    out_dir = None
    if opts.record:
        out_dir = Path(opts.out_dir) if opts.out_dir else default_out_dir()
        if out_dir.exists():
            raise RunError(f'output {str(out_dir)!r} exists already; choose another --out')
        try:  # here, so that a path that cannot be written fails before anything starts
            out_dir.mkdir(parents=True)
        except OSError as exc:
            raise RunError(f'cannot create the bag directory {str(out_dir)!r}: '
                           f'{exc.strerror or exc}') from None

    from leg_controller.nodes.leg_node import resolve_executor

    progress = _Progress(stream)
    interrupted = False
    stopped_early = ''
    dt = params.dt_s if opts.mode == 'lockstep' else 1.0 / opts.rate_hz
    n = int(opts.ticks or 0)
    bags: List[Path] = [out_dir] if out_dir is not None else []
    killed_bags: List[Path] = []

    def on_event(event: ChildEvent) -> None:
        progress.say(f'hexapod run: {event.describe()}')

    with SigintLatch() as sigint, Graph(
            namespace=opts.namespace, domain_id=opts.domain_id, env=child_env,
            executor=resolve_executor(opts.executor, opts.mode),
            on_wait=lambda what: progress.show(what + ' ...'), on_event=on_event,
            interrupted=sigint.take) as graph:
        claim_graph(graph, legs=opts.legs, recorder=opts.record, wait_s=opts.check_wait_s,
                    created_dir=out_dir)
        monitor = graph.add_monitor(watched_legs(opts.legs, opts.record),
                                    from_recorder=opts.record,
                                    node_name=monitor_name(opts.legs, opts.record))
        exact = opts.mode == 'lockstep'
        body = simrun.SimBody(graph, opts, params) if opts.sim else None

        def exact_counts() -> Dict[str, int]:
            """Lockstep: ticks 0..N of every state (and the body's)."""
            expected = {monitor.topic(leg): n + 1 for leg in LEGS}
            if body is not None:
                expected.update(body.expected_counts(n))
            return expected

        def recorded_everything() -> bool:
            if exact and not interrupted and not graph.events:
                # the exact counts, nothing less (a bag short of them is an error below)
                return monitor.recorder_has(exact_counts(), quiet_s=0.0,
                                            settle_s=float('inf'))
            # Every message the monitor saw, then no change for a while (the monitor itself
            # may lag the recorder at high rates).
            return monitor.recorder_has(monitor.expected_counts())

        def next_recorder(_name: str) -> List[str]:
            killed_bags.append(bags[-1])
            bags.append(next_bag_dir(bags[0], len(bags)))
            monitor.recorder_restarted()
            custom['bag_index'] = str(len(bags) - 1)
            return graph.recorder_argv(bags[-1], custom)

        custom: Dict[str, str] = {}
        # A restarted lockstep leg would begin again at tick 0: lockstep stops instead.
        leg_policy = {'on_exit': 'respawn' if opts.respawn and not exact else 'continue',
                      'respawn_delay_s': opts.respawn_delay_s}
        try:
            if opts.record:
                custom.update({'mode': opts.mode, 'dt_s': repr(dt), 'legs': ' '.join(LEGS),
                               'tool': 'hexapod run'})
                if exact:
                    custom['ticks'] = str(n)
                custom['retraction_ratio'] = repr(params.retraction_ratio)
                custom['initial_positions_mm'] = ' '.join(
                    repr(float(v)) for v in opts.initial_positions_mm)
                custom['namespace'] = opts.namespace
                custom.update(simrun.custom_data(opts))
                graph.start_recorder(out_dir, custom)
                if not graph.spin_until(monitor.recorder_ready, RECORDER_TIMEOUT_S,
                                        'waiting for the recorder'):
                    raise RunError('the recorder did not start (see its messages above)')
            if body is not None:
                body.start(monitor)
            graph.start_legs(opts, in_process=opts.single_process)
            if body is not None:
                body.release()
            if spread_over_hosts(opts):
                wait_for_remote_legs(graph, monitor, opts, progress)
            elif not graph.spin_until(monitor.all_connected, STARTUP_TIMEOUT_S,
                                      'waiting for the six legs'):
                raise RunError(f'not all legs connected within {STARTUP_TIMEOUT_S:.0f} s: '
                               f'heard from {sorted(monitor.heard())} only')
            if body is not None:
                body.started()
            # Walking: a death is reported and survived from here on.
            graph.set_policy([f'leg_{leg}' for leg in opts.legs], **leg_policy)
            if opts.record:
                graph.set_policy(['recorder'], on_exit='respawn_if_killed',
                                 respawn_delay_s=opts.respawn_delay_s,
                                 before_respawn=next_recorder)
            if on_ready is not None:
                on_ready(graph)
            stopped_early = _walk(graph, monitor, opts, dt, progress)
            if body is not None and exact and not stopped_early \
                    and not body.wait_last_command(n):
                progress.say(f'hexapod run: the simulator stepped {body.watch.sim_ticks()} '
                             f'of the {n + 1} commands; the body numbers cover those')
            if stopped_early:
                progress.say(f'hexapod run: {stopped_early}')
            else:
                progress.show(f'done: {monitor.min_tick()} ticks', force=True)
        except KeyboardInterrupt:
            interrupted = True
            progress.show('interrupted: stopping the graph', force=True)
        finally:
            progress.done()
            ticks = monitor.ticks()
            graph.stop(drain=recorded_everything if opts.record else None,
                       drain_timeout_s=DRAIN_TIMEOUT_S)
            counts = monitor.recorder_counts()
            for bag in killed_bags:
                progress.say(f'hexapod run: bag {recover_bag(bag)}')
            shortfall: Dict[str, Any] = {}
            if exact and opts.record and out_dir is not None and not interrupted \
                    and not graph.events and not stopped_early and monitor.min_tick() >= n:
                # the bag as closed, not the last status: what a user will open
                shortfall = recorder_shortfall(exact_counts(), stored_counts(out_dir, counts))
                if shortfall:
                    progress.say(f'hexapod run: {shortfall_message(out_dir, shortfall)}')
    return RunResult(out_dir, ticks, interrupted, counts,
                     summary_after_s(planned_duration_s(opts, dt)), list(graph.events),
                     bags, stopped_early, shortfall)


def spread_over_hosts(opts: RunOptions) -> bool:
    """Return True when part of the graph (legs or the recorder) runs on other hosts."""
    return tuple(opts.legs) != tuple(LEGS) or opts.remote_recorder


def wait_for_remote_legs(graph: Graph, monitor: Any, opts: RunOptions,
                         progress: '_Progress') -> None:
    """Spin until the legs this host follows have started, saying what is still missing.

    For a graph spread over several hosts (:func:`spread_over_hosts`): lockstep legs here
    start only once their neighbours (and the recorder) on the other hosts are matched, so
    every :data:`REMOTE_REPORT_PERIOD_S` a line names the legs not yet discovered on any
    host, and whether the recorder has subscribed. Waits :data:`REMOTE_STARTUP_TIMEOUT_S` at most.

    Raises:
        RunError: the time is up (naming what was still missing).

    """
    from leg_controller.nodes.transport import discovery_range

    scope = discovery_range(graph.env)
    peers = graph.env.get('ROS_STATIC_PEERS', '')
    domain = graph.env.get('ROS_DOMAIN_ID', '') or '0'
    recorded = opts.record or opts.remote_recorder

    def describe() -> str:
        publishers = {leg: monitor.publishers_of(leg) for leg in LEGS}
        recorder = (min(monitor.recorder_subscriptions(leg) for leg in opts.legs)
                    if recorded and opts.legs else None)
        return waiting_description(opts.legs, sorted(monitor.heard()), publishers, recorder,
                                   scope, peers, domain)

    last_said = [time.monotonic()]

    def started() -> bool:
        # a line of its own (the progress line of a terminal would cut it), every few s
        if time.monotonic() - last_said[0] >= REMOTE_REPORT_PERIOD_S:
            last_said[0] = time.monotonic()
            progress.say(describe())
        return bool(monitor.all_connected())

    if not graph.spin_until(started, REMOTE_STARTUP_TIMEOUT_S):
        raise RunError(f'the legs did not start within {REMOTE_STARTUP_TIMEOUT_S:.0f} s: '
                       f'{describe()}')


def summary_after_s(duration_s: float) -> float:
    """Return the transient (s) that ``hexapod run``'s summary and live label leave out."""
    return min(5.0, 0.25 * float(duration_s))


def live_label(monitor: Any, opts: RunOptions, dt: float) -> str:
    """Return the live gait label: the summary's label of the window the run is in.

    Same grid (ticks in lockstep, header stamps in realtime), same windows
    (:data:`~leg_controller.model.metrics.GAIT_WINDOW_S` from :func:`summary_after_s`) and
    same classifier as the summary of the bag: see
    :func:`~leg_controller.model.metrics.live_gait_window`.
    """
    by_tick = opts.mode == 'lockstep'
    origin, times, phases = monitor.phase_history(by_tick)
    window = live_gait_window(origin, times, phases, 1.0 if by_tick else dt * 1e9, dt,
                              GAIT_WINDOW_S, summary_after_s(planned_duration_s(opts, dt)))
    if window is None:
        return '-'
    return f'{window[2]} ({window[0]:.1f}-{window[1]:.1f} s)'


def planned_duration_s(opts: RunOptions, dt: float) -> float:
    """Return the length of the run (s) that completed ``opts`` ask for."""
    return int(opts.ticks or 0) * dt if opts.mode == 'lockstep' else float(opts.duration_s or 0)


def _walk(graph: Graph, monitor: Any, opts: RunOptions, dt: float,
          progress: _Progress) -> str:
    """Spin until the last tick (lockstep) or the end of the duration, showing progress.

    Returns '' at the end, or why the run stopped before it (a lockstep leg died).
    """
    t_start = time.monotonic()
    last_advance = (time.monotonic(), -1)
    while True:
        graph.spin_once(0.05)
        graph.check_alive()
        low = monitor.min_tick()
        label = ''
        if progress.due():  # the label takes a while: only build it when it is shown
            label = live_label(monitor, opts, dt) if len(monitor.legs) == len(LEGS) else \
                f'- (follows {" ".join(monitor.legs)})'

        if opts.mode == 'lockstep':
            dead = [e.name for e in graph.events if e.kind == 'died' and e.name != 'recorder']
            if dead:
                return (f'lockstep cannot advance without {", ".join(sorted(set(dead)))}: '
                        f'stopping at tick {low} (the bag is kept)')
            if label:
                progress.show(f'tick {low}/{opts.ticks}  t = {low * dt:.2f} s  gait: {label}')
            if low >= int(opts.ticks or 0):
                return ''
            if low != last_advance[1]:
                last_advance = (time.monotonic(), low)
            elif time.monotonic() - last_advance[0] > STALL_TIMEOUT_S:
                raise RunError(f'lockstep stalled at tick {low}: a leg stopped answering')
        else:
            elapsed = time.monotonic() - t_start
            if opts.sim_time:  # the legs tick on the simulator's clock: simulated seconds
                elapsed = max(monitor.ticks().values(), default=0) / opts.rate_hz
            if label:
                lost = graph.lost()
                progress.show(f't = {elapsed:.1f}/{opts.duration_s:g} s  ticks ~{low}  '
                              f'gait: {label}  absent: {monitor.absent_summary() or "none"}'
                              + (f'  down: {" ".join(lost)}' if lost else ''))
            if elapsed >= float(opts.duration_s or 0.0) and not _remote_legs_walk_on(
                    monitor, opts, elapsed):
                return ''


def _remote_legs_walk_on(monitor: Any, opts: RunOptions, elapsed_s: float) -> bool:
    """Realtime, a host that only records: True while the legs (elsewhere) still publish.

    Such a host records from the moment it heard all six legs for ``--duration``, then on
    until they have been silent for :data:`REMOTE_QUIET_S` (their hosts stopped them), but
    at most :data:`REMOTE_END_GRACE_S` longer.
    """
    if opts.legs:
        return False
    return (monitor.silent_s() < REMOTE_QUIET_S
            and elapsed_s < float(opts.duration_s or 0.0) + REMOTE_END_GRACE_S)
