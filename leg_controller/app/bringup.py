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

"""``hexapod run``: the application, composed on :class:`~leg_controller.app.graph.Graph`.

:func:`run_graph` is a Graph with a monitor, the recorder and six legs (or those of them
that run on this host, when the graph is spread over several:
:mod:`leg_controller.runtime.multihost`; with ``sim``, also the bridge and the simulated
body: :mod:`leg_controller.app.simrun`), plus progress on a terminal. SIGINT follows the
policy of :mod:`leg_controller.runtime.signals`: latched, raised between spins, the graph
stopped in order, exit 130. The Graph and its renderings of the leg parameters live in
:mod:`leg_controller.app.graph` (imported here for the callers of 0.2.0); the process
supervision in :mod:`leg_controller.supervisor`.
"""

from dataclasses import dataclass, field
import os
from pathlib import Path
import sys
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, TextIO

import numpy as np

from leg_controller.app import simrun
from leg_controller.app.graph import (  # noqa: F401 (the 0.2.0 names of bringup)
    ChildEvent, EXECUTABLES, Graph, leg_parameters, parameter_overrides, ros_arguments,
    STOP_RANKS)
from leg_controller.app.graph_check import claim_graph
from leg_controller.app.options import (
    DRAIN_TIMEOUT_S, RECORDER_TIMEOUT_S, REMOTE_END_GRACE_S, REMOTE_QUIET_S,
    REMOTE_REPORT_PERIOD_S, REMOTE_STARTUP_TIMEOUT_S, RunError, RunOptions, STALL_TIMEOUT_S,
    STARTUP_TIMEOUT_S)
from leg_controller.model.metrics import GAIT_WINDOW_S, live_gait_window
from leg_controller.model.params import ParameterError, Params, read_params_file, SPECS
from leg_controller.model.topology import LEGS
from leg_controller.nodes.main import resolve_executor, spin_for, spin_until  # noqa: F401
from leg_controller.nodes.transport import TRANSPORTS
from leg_controller.runtime.modes import MODES
from leg_controller.runtime.multihost import monitor_name, waiting_description, watched_legs
from leg_controller.runtime.realtime import realtime_dt_s
from leg_controller.runtime.signals import SignalLatch
from leg_controller.tables import check, LEG_NODE_SPECS, params_from_file
from leg_controller.topics import normalise_namespace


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
        for leg in LEGS:
            params_from_file(opts.params_file, f'leg_{leg}')
            values = read_params_file(opts.params_file, f'leg_{leg}')
            for name, value in values.items():
                if name in LEG_NODE_SPECS and name not in SPECS:  # the model's: just checked
                    check(LEG_NODE_SPECS, name, value)
            if opts.mode == 'realtime' and 'dt_s' in values:  # as the leg would refuse it
                try:
                    realtime_dt_s(opts.rate_hz, float(values['dt_s']))
                except ParameterError as exc:
                    raise RunError(f'--params {str(opts.params_file)!r}, leg_{leg}: {exc} '
                                   '(or --rate-hz)') from None
    opts = complete_options(opts, params)
    simrun.check_options(opts)
    if not (opts.respawn_delay_s >= 0.0 and np.isfinite(opts.respawn_delay_s)):
        raise RunError(f'respawn delay {opts.respawn_delay_s!r} s must be finite and >= 0')
    if opts.respawn_max_retries < -1:
        raise RunError(f'--respawn-max-retries {opts.respawn_max_retries} must be >= 0 '
                       '(or -1: forever)')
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

    progress = _Progress(stream)
    interrupted = False
    stopped_early = ''
    dt = params.dt_s if opts.mode == 'lockstep' else 1.0 / opts.rate_hz
    n = int(opts.ticks or 0)
    bags: List[Path] = [out_dir] if out_dir is not None else []
    killed_bags: List[Path] = []

    def on_event(event: ChildEvent) -> None:
        progress.say(f'hexapod run: {event.describe()}')

    with SignalLatch() as sigint, Graph(
            namespace=opts.namespace, domain_id=opts.domain_id, env=child_env,
            executor=resolve_executor(opts.executor),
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
                      'respawn_delay_s': opts.respawn_delay_s,
                      'respawn_max_retries': opts.respawn_max_retries}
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
                                 respawn_max_retries=opts.respawn_max_retries,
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
