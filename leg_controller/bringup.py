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

"""Bring-up without the ROS launch tools: six leg nodes, the recorder, and a monitor.

:func:`run_graph` starts the six ``leg_node`` processes (or, with ``single_process``, six
nodes on one executor in this process) and the ``recorder`` process, waits until every leg
is connected, shows progress, stops at the end (or on Ctrl-C), shuts everything down in
order (legs first, then the recorder once it has every message) and returns where the bag
is. The ``hexapod run`` subcommand is a thin wrapper around it.
"""

from dataclasses import dataclass, field
import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from typing import Callable, Dict, List, Optional, Sequence, TextIO

import numpy as np

from leg_controller.model.metrics import classify_swing_counts
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM, Params
from leg_controller.model.topology import LEGS, senders

RECORDER_STATUS = 'recorder'
STARTUP_TIMEOUT_S = 60.0
"""Wall-clock limit for all nodes to discover each other."""
STALL_TIMEOUT_S = 30.0
"""Lockstep: give up when no leg advanced for this long (wall clock)."""
DRAIN_TIMEOUT_S = 30.0
"""Limit for the recorder to report every message before it is stopped anyway."""


class RunError(RuntimeError):
    """The graph could not be started or did not finish (the message says why)."""


@dataclass
class RunOptions:
    """What :func:`run_graph` runs (see ``hexapod run --help``)."""

    params_file: Optional[Path] = None
    mode: str = 'lockstep'
    ticks: Optional[int] = None
    duration_s: Optional[float] = None
    rate_hz: float = 200.0
    initial_positions_mm: Sequence[float] = DEFAULT_INITIAL_POSITIONS_MM
    initial_phases: Sequence[int] = (0, 0, 0, 0, 0, 0)
    out_dir: Optional[Path] = None
    domain_id: Optional[int] = None
    single_process: bool = False
    record: bool = True
    executor: str = 'auto'
    extra_leg_args: Sequence[str] = ()


@dataclass
class RunResult:
    """What a finished run produced."""

    bag_dir: Optional[Path]
    ticks: Dict[str, int]
    interrupted: bool
    recorder_counts: Dict[str, int] = field(default_factory=dict)


def _ros_float(v: float) -> str:
    return repr(float(v))


def leg_arguments(leg: str, opts: RunOptions, params: Params, extra_subscribers: int) -> List[str]:
    """Return the ``--ros-args`` of one leg node for ``opts``."""
    i = LEGS.index(leg)
    args = ['--executor', opts.executor,
            '--ros-args', '-r', f'__node:=leg_{leg}', '-p', f'leg:={leg}',
            '-p', f'mode:={opts.mode}', '-p', f'rate_hz:={_ros_float(opts.rate_hz)}',
            '-p', f'initial_position:={_ros_float(opts.initial_positions_mm[i])}',
            '-p', f'initial_phase:={int(opts.initial_phases[i])}',
            '-p', f'start_subscribers:={extra_subscribers}',
            '-p', f'start_influence_subscribers:={1 if opts.record else 0}']
    if opts.mode == 'lockstep' and opts.ticks:
        args += ['-p', f'max_ticks:={int(opts.ticks)}']
    if opts.params_file is not None:
        args += ['--params-file', str(opts.params_file)]
    return args + list(opts.extra_leg_args)


def recorder_arguments(out_dir: Path, custom: Dict[str, str]) -> List[str]:
    """Return the ``--ros-args`` of the recorder writing ``out_dir``."""
    entries = ','.join(f'"{k}={v}"' for k, v in custom.items())
    return ['--ros-args', '-r', '__node:=recorder', '-p', f'output:={out_dir}',
            '-p', f'custom_data:=[{entries}]']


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

    def done(self) -> None:
        if self._tty:
            self._stream.write('\n')
            self._stream.flush()


def run_graph(opts: RunOptions, *, stream: TextIO = sys.stderr,
              on_ready: Optional[Callable[[], None]] = None) -> RunResult:
    """Run the graph as ``opts`` says and return where the bag is (see the module doc)."""
    params = Params.from_yaml(opts.params_file) if opts.params_file else Params()
    if opts.params_file:  # every leg's own section too, before anything starts
        for leg in LEGS:
            Params.from_yaml(opts.params_file, f'leg_{leg}')
    if opts.mode not in ('lockstep', 'realtime'):
        raise RunError(f'mode {opts.mode!r} is not lockstep or realtime')
    if opts.mode == 'lockstep' and not opts.ticks:
        if opts.duration_s:
            opts.ticks = int(round(opts.duration_s / params.dt_s))
        else:
            raise RunError('lockstep needs --ticks N or --duration S')
    if opts.mode == 'realtime' and not opts.duration_s:
        if opts.ticks:
            opts.duration_s = opts.ticks / opts.rate_hz
        else:
            raise RunError('realtime needs --duration S or --ticks N')
    if len(opts.initial_positions_mm) != 6 or not all(
            np.isfinite(float(v)) for v in opts.initial_positions_mm):
        raise RunError('initial positions must be 6 finite numbers (mm), order L1 L2 L3 R1 R2 R3')
    env = os.environ
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    if opts.domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(int(opts.domain_id))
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

    import rclpy  # imported here so that option errors never need a ROS runtime

    from leg_controller.nodes.leg_node import make_executor, resolve_executor
    from leg_controller.nodes.monitor import Monitor

    procs: Dict[str, subprocess.Popen] = {}
    progress = _Progress(stream)
    interrupted = False
    rclpy.init()
    executor = make_executor(resolve_executor(opts.executor, opts.mode))
    monitor = Monitor()
    executor.add_node(monitor)
    leg_nodes = []
    try:
        extra = 1 + (1 if opts.record else 0)  # monitor (+ recorder) must hear tick 0
        if opts.record:
            dt_s = params.dt_s if opts.mode == 'lockstep' else 1.0 / opts.rate_hz
            custom = {'mode': opts.mode, 'dt_s': repr(dt_s),
                      'legs': ' '.join(LEGS), 'tool': 'hexapod run'}
            if opts.ticks and opts.mode == 'lockstep':
                custom['ticks'] = str(opts.ticks)
            custom['retraction_ratio'] = repr(params.retraction_ratio)
            custom['initial_positions_mm'] = ' '.join(
                repr(float(v)) for v in opts.initial_positions_mm)
            procs['recorder'] = subprocess.Popen(
                [sys.executable, '-m', 'leg_controller.nodes.recorder']
                + recorder_arguments(out_dir, custom), start_new_session=True)
            if not _wait(executor, lambda: monitor.recorder_ready(), 30.0, procs, progress,
                         'waiting for the recorder'):
                raise RunError('the recorder did not start (see its messages above)')
        if opts.single_process:
            from rclpy.parameter import Parameter

            from leg_controller.nodes.leg_node import LegControllerNode
            for leg in LEGS:
                i = LEGS.index(leg)
                overrides = [Parameter('mode', value=opts.mode),
                             Parameter('rate_hz', value=float(opts.rate_hz)),
                             Parameter('initial_position',
                                       value=float(opts.initial_positions_mm[i])),
                             Parameter('initial_phase', value=int(opts.initial_phases[i])),
                             Parameter('start_subscribers', value=extra),
                             Parameter('start_influence_subscribers',
                                       value=1 if opts.record else 0)]
                if opts.mode == 'lockstep':
                    overrides.append(Parameter('max_ticks', value=int(opts.ticks or 0)))
                file_values = {}
                if opts.params_file:
                    from leg_controller.model.params import read_params_file
                    file_values = read_params_file(opts.params_file, f'leg_{leg}')
                file_overrides = [Parameter(k, value=(list(v) if isinstance(v, (list, tuple))
                                                      else v))
                                  for k, v in file_values.items()
                                  if k not in {p.name for p in overrides}]
                node = LegControllerNode(leg, parameter_overrides=file_overrides + overrides)
                leg_nodes.append(node)
                executor.add_node(node)
        else:
            for leg in LEGS:
                procs[leg] = subprocess.Popen(
                    [sys.executable, '-m', 'leg_controller.nodes.leg_node']
                    + leg_arguments(leg, opts, params, extra), start_new_session=True)
        if not _wait(executor, monitor.all_connected, STARTUP_TIMEOUT_S, procs, progress,
                     'waiting for the six legs'):
            raise RunError(f'not all legs connected within {STARTUP_TIMEOUT_S:.0f} s: heard '
                           f'from {sorted(monitor.heard())} only')
        if on_ready is not None:
            on_ready()
        dt = params.dt_s if opts.mode == 'lockstep' else 1.0 / opts.rate_hz
        t_start = time.monotonic()
        last_advance = (time.monotonic(), -1)
        while True:
            executor.spin_once(timeout_sec=0.05)
            _check_alive(procs)
            low = monitor.min_tick()
            label = ''
            if progress.due():  # the label costs ~0.2 ms: only build it when it is shown
                recent = monitor.recent_phases()
                label = classify_swing_counts(recent) if recent.shape[0] >= 50 else '-'
            if opts.mode == 'lockstep':
                if label:
                    progress.show(f'tick {low}/{opts.ticks}  t = {low * dt:.2f} s  '
                                  f'gait: {label}')
                if low >= int(opts.ticks or 0):
                    break
                if low != last_advance[1]:
                    last_advance = (time.monotonic(), low)
                elif time.monotonic() - last_advance[0] > STALL_TIMEOUT_S:
                    raise RunError(f'lockstep stalled at tick {low}: a leg stopped answering')
            else:
                elapsed = time.monotonic() - t_start
                if label:
                    progress.show(f't = {elapsed:.1f}/{opts.duration_s:g} s  ticks ~{low}  '
                                  f'gait: {label}  absent: '
                                  f'{monitor.absent_summary() or "none"}')
                if elapsed >= float(opts.duration_s or 0.0):
                    break
        progress.show(f'done: {monitor.min_tick()} ticks', force=True)
    except KeyboardInterrupt:
        interrupted = True
        progress.show('interrupted: stopping the graph', force=True)
    finally:
        progress.done()
        ticks = monitor.ticks()
        counts = {}
        try:
            _stop_legs(procs, leg_nodes)
            if 'recorder' in procs and procs['recorder'].poll() is None:
                exact = opts.mode == 'lockstep' and not interrupted
                n = int(opts.ticks or 0)

                def done() -> bool:
                    if exact:  # ticks 0..N of every state, 1..N of every influence
                        expected = {f'/legs/{leg}/state': n + 1 for leg in LEGS}
                        expected.update({f'/legs/{leg}/influence': n for leg in LEGS})
                        return monitor.recorder_has(expected, quiet_s=0.0,
                                                    settle_s=DRAIN_TIMEOUT_S)
                    # Every message the monitor saw, then no change for a while (the
                    # monitor itself may lag the recorder at high rates).
                    return monitor.recorder_has(monitor.expected_counts())

                _wait(executor, done, DRAIN_TIMEOUT_S, {}, progress,
                      'waiting for the recorder to store every message')
                counts = monitor.recorder_counts()
                _stop(procs.pop('recorder'))
        finally:
            for p in procs.values():
                _stop(p)
            executor.shutdown()
            for node in leg_nodes:
                node.destroy_node()
            monitor.destroy_node()
            rclpy.try_shutdown()
    return RunResult(out_dir, ticks, interrupted, counts)


def _wait(executor, condition: Callable[[], bool], timeout_s: float,  # noqa: ANN001
          procs: Dict[str, subprocess.Popen], progress: _Progress, what: str) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        executor.spin_once(timeout_sec=0.05)
        _check_alive(procs)
        progress.show(what + ' ...')
    return condition()


def _check_alive(procs: Dict[str, subprocess.Popen]) -> None:
    for name, p in procs.items():
        code = p.poll()
        if code is not None:
            raise RunError(f'{name} exited early with code {code} (see its messages above)')


def _stop_legs(procs: Dict[str, subprocess.Popen], nodes: list) -> None:
    """Stop the legs: one SIGINT to every process at once, then wait for each to exit.

    In-process legs only stop ticking here (they are destroyed after the executor, so no
    timer of a destroyed node can fire while the recorder drains).
    """
    for leg in LEGS:
        if leg in procs and procs[leg].poll() is None:
            procs[leg].send_signal(signal.SIGINT)
    for leg in LEGS:
        if leg in procs:
            _stop(procs.pop(leg), signalled=True)
    for node in nodes:
        node.stop()


def _stop(p: subprocess.Popen, timeout_s: float = 15.0, signalled: bool = False) -> int:
    """Stop a child with one SIGINT (then SIGTERM, then SIGKILL); return its exit code."""
    if p.poll() is None and not signalled:
        p.send_signal(signal.SIGINT)
    for sig in (None, signal.SIGTERM, signal.SIGKILL):
        if sig is not None and p.poll() is None:
            p.send_signal(sig)
        try:
            return p.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            continue
    return p.wait()


def expected_neighbour_count(leg: str) -> int:
    """Return how many state topics ``leg`` subscribes to (its neighbours)."""
    return len(senders(leg))
