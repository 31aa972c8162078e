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

"""A process supervisor with the vocabulary of ros2/launch's ``ExecuteProcess``.

Knows processes, not legs (:mod:`leg_controller.app.graph` composes it into a ROS graph).
Each child is started in a session of its own and has a policy:

- ``on_exit`` (what an exit nobody asked for does): ``fail`` raises
  :class:`SupervisorError` (launch's ``required``, without the shutdown); ``continue``
  records the death and goes on without it; ``respawn`` starts it again after
  ``respawn_delay_s`` (launch's ``respawn`` and ``respawn_delay``); ``respawn_if_killed``
  respawns a child killed by a signal but fails like ``fail`` when it exited by itself (it
  said why and ended, e.g. a recorder whose disk is full).
- ``respawn_max_retries``: how many times a child is respawned at most (launch's
  parameter; launch's default -1, forever, is allowed but not the default here: a child
  that dies in a loop must not be restarted forever). After the last one its next death
  is final: a ``gave_up`` event says so and the child counts as lost.
- ``sigterm_timeout_s`` and ``sigkill_timeout_s`` (launch's ``sigterm_timeout`` and
  ``sigkill_timeout``): stopping sends SIGINT, then SIGTERM if the child has not exited
  after ``sigterm_timeout_s``, then SIGKILL after another ``sigkill_timeout_s``.

Children stop by rising rank (:meth:`Supervisor.stop`), one SIGINT to every child of a
rank at once. Deaths, restarts and give-ups are events (:class:`ProcessEvent`). Pure Python: no
ROS, unit-tested with plain processes.
"""

from dataclasses import dataclass
import math
import os
from pathlib import Path
import select
import signal
import subprocess
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence

STOP_TIMEOUT_S = 15.0
"""Default ``sigterm_timeout_s`` and ``sigkill_timeout_s`` (launch: 5 s each). A node
flushes its reliable writers before it exits (up to 10 s, see leg_node's ``flush``), so
the escalation waits longer than that."""
DEFAULT_STOP_RANK = 50
"""Rank of a child that is given none (lower ranks stop first)."""
ON_EXIT = ('fail', 'continue', 'respawn', 'respawn_if_killed')
"""What an unasked exit of a child does (see the module docstring)."""
DEFAULT_RESPAWN_MAX_RETRIES = 10
"""Default ``respawn_max_retries``: a child is respawned at most 10 times in one run. A
child that needs more is broken; with the default 1 s delay and a start of 1-3 s, a child
that crashes at start is given up after about half a minute instead of never. -1: forever
(launch's default)."""

RespawnHook = Callable[[str], Optional[List[str]]]
"""Called with the child's name before a respawn; may return the command to start instead."""


class SupervisorError(RuntimeError):
    """A child that must not exit did (the message names it and its exit)."""


def exit_description(code: Optional[int]) -> str:
    """Return ``exit code N`` or ``killed by SIGNAME`` for a Popen return code."""
    if code is None:
        return 'still running'
    if code < 0:
        try:
            return f'killed by {signal.Signals(-code).name}'
        except ValueError:
            return f'killed by signal {-code}'
    return f'exit code {code}'


def stop_process(proc: 'subprocess.Popen[Any]', sigterm_timeout_s: float = STOP_TIMEOUT_S,
                 sigkill_timeout_s: Optional[float] = None, signalled: bool = False) -> int:
    """Stop ``proc`` as launch does: SIGINT, SIGTERM, SIGKILL; return its exit code.

    SIGTERM follows after ``sigterm_timeout_s``, SIGKILL after another
    ``sigkill_timeout_s`` (default: the same). With ``signalled`` the SIGINT was sent
    already and is not repeated (a second SIGINT during a clean shutdown could cut it short).
    """
    waits = (sigterm_timeout_s, sigterm_timeout_s if sigkill_timeout_s is None
             else sigkill_timeout_s)
    for sig, wait_s in zip((signal.SIGINT, signal.SIGTERM), waits):
        if proc.poll() is not None:
            break
        if not (signalled and sig == signal.SIGINT):
            proc.send_signal(sig)
        try:
            return proc.wait(timeout=wait_s)
        except subprocess.TimeoutExpired:
            continue
    if proc.poll() is None:
        proc.send_signal(signal.SIGKILL)
    return proc.wait()


@dataclass(frozen=True)
class ProcessEvent:
    """What happened to a child: ``died`` (unasked), ``restarted`` or ``gave_up``.

    ``gave_up``: it died after its last respawn (``respawn_max_retries``) and stays down.
    """

    time_s: float
    """Seconds since the supervisor started (wall clock)."""
    name: str
    kind: str
    code: Optional[int] = None
    """Exit code of ``died`` (negative: killed by that signal)."""
    pid: Optional[int] = None
    """Process id of the new process of ``restarted``."""
    retries: Optional[int] = None
    """``gave_up``: the ``respawn_max_retries`` that were used up."""

    def describe(self) -> str:
        """Return one line saying what happened (the exit code or signal by name)."""
        if self.kind == 'died':
            return f'{self.name} died at {self.time_s:.1f} s: {exit_description(self.code)}'
        if self.kind == 'gave_up':
            return (f'{self.name} died again at {self.time_s:.1f} s after {self.retries} '
                    f'respawn(s): not restarted any more (respawn_max_retries = '
                    f'{self.retries}); it is lost')
        return f'{self.name} restarted at {self.time_s:.1f} s (pid {self.pid})'


@dataclass
class _Child:
    name: str
    cmd: List[str]
    rank: int
    log: Optional[Path]
    process: 'subprocess.Popen[Any]'
    on_exit: str = 'fail'
    respawn_delay_s: float = 1.0
    respawn_max_retries: int = DEFAULT_RESPAWN_MAX_RETRIES
    before_respawn: Optional[RespawnHook] = None
    sigterm_timeout_s: float = STOP_TIMEOUT_S
    sigkill_timeout_s: float = STOP_TIMEOUT_S
    expected_exit: bool = False
    reported: bool = False
    respawns: int = 0
    given_up: bool = False
    respawn_at: Optional[float] = None
    """When to start it again (s since the start, as event times), or None."""


def _check_policy(policy: Mapping[str, Any]) -> None:
    on_exit = policy.get('on_exit', 'fail')
    if on_exit not in ON_EXIT:
        raise SupervisorError(f'on_exit {on_exit!r} is not one of {", ".join(ON_EXIT)}')
    for key in ('respawn_delay_s', 'sigterm_timeout_s', 'sigkill_timeout_s'):
        value = float(policy.get(key, 0.0))
        if not (value >= 0.0 and value != float('inf')):
            what = key[:-2].replace('_', ' ')
            raise SupervisorError(f'{what} {value!r} s must be finite and >= 0')
    retries = policy.get('respawn_max_retries', 0)
    if int(retries) != retries or retries < -1:
        raise SupervisorError(f'respawn_max_retries {retries!r} must be an integer >= -1 '
                              '(-1: forever)')


POLICY_KEYS = ('on_exit', 'respawn_delay_s', 'respawn_max_retries', 'before_respawn',
               'sigterm_timeout_s', 'sigkill_timeout_s')
"""The per-child policy (see the module docstring)."""


class Supervisor:
    """The child processes of one run: started, watched, respawned and stopped here.

    Args:
        env: environment of the children (default: a copy of ``os.environ``); never
            written back.
        log_dir: write each child's output to ``<log_dir>/<name>.log`` (default: inherit).
        on_event: called with each :class:`ProcessEvent` as it happens.

    """

    def __init__(self, env: Optional[Mapping[str, str]] = None,
                 log_dir: Optional[Path] = None,
                 on_event: Optional[Callable[[ProcessEvent], None]] = None) -> None:
        self.env = dict(os.environ if env is None else env)
        self._log_dir = log_dir
        self._on_event = on_event
        self.events: List[ProcessEvent] = []
        self._t0 = time.monotonic()
        self._children: Dict[str, _Child] = {}

    def reset_clock(self) -> None:
        """Count event times from now."""
        self._t0 = time.monotonic()

    # ------------------------------------------------------------------------ starting
    def start(self, name: str, cmd: Sequence[str], rank: int = DEFAULT_STOP_RANK,
              **policy: Any) -> Any:
        """Start ``cmd`` as child ``name`` (in its own session); return the Popen.

        ``policy``: any of :data:`POLICY_KEYS` (see the module docstring); ``on_exit``
        defaults to ``fail``.

        Raises:
            SupervisorError: a bad policy, or ``name`` runs already.

        """
        unknown = set(policy) - set(POLICY_KEYS)
        if unknown:
            raise TypeError(f'unknown policy keys: {", ".join(sorted(unknown))}')
        _check_policy(policy)
        if name in self._children and self._children[name].process.poll() is None:
            raise SupervisorError(f'{name} runs already')
        proc = self._popen(name, cmd)
        self._children[name] = _Child(name, list(cmd), rank, self._log(name), proc,
                                      **policy)
        return proc

    def _log(self, name: str) -> Optional[Path]:
        return self._log_dir / f'{name}.log' if self._log_dir is not None else None

    def _popen(self, name: str, cmd: Sequence[str]) -> Any:
        log = self._log(name)
        out = open(log, 'a') if log is not None else None
        try:
            return subprocess.Popen(list(cmd), env=self.env, stdout=out,
                                    stderr=subprocess.STDOUT if out else None,
                                    start_new_session=True)
        finally:
            if out is not None:
                out.close()

    def set_policy(self, names: Sequence[str], **policy: Any) -> None:
        """Change the policy of each child of ``names`` that there is (see :meth:`start`)."""
        unknown = set(policy) - set(POLICY_KEYS)
        if unknown:
            raise TypeError(f'unknown policy keys: {", ".join(sorted(unknown))}')
        for name in names:
            child = self._children.get(name)
            if child is None:
                continue
            merged = {key: getattr(child, key) for key in POLICY_KEYS}
            merged.update(policy)
            _check_policy(merged)
            for key, value in merged.items():
                setattr(child, key, value)

    # ------------------------------------------------------------------------ watching
    def names(self) -> List[str]:
        """Return the name of every child, in the order started."""
        return list(self._children)

    def rank(self, name: str) -> int:
        """Return the stop rank of child ``name``."""
        return self._children[name].rank

    def pids(self) -> Dict[str, int]:
        """Return the process id of every child, by name."""
        return {name: c.process.pid for name, c in self._children.items()}

    def exited(self) -> Dict[str, int]:
        """Return the exit code of every child that has exited, by name."""
        out = {}
        for name, child in self._children.items():
            code = child.process.poll()
            if code is not None:
                out[name] = code
        return out

    def _event(self, name: str, kind: str, **details: Any) -> ProcessEvent:
        event = ProcessEvent(time.monotonic() - self._t0, name, kind, **details)
        self.events.append(event)
        if self._on_event is not None:
            self._on_event(event)
        return event

    def check(self) -> None:
        """Handle children that exited unasked and respawns that are due.

        Raises:
            SupervisorError: a child with ``on_exit='fail'`` exited (naming it and its code;
                the last lines of its log where there is one), or one with
                ``respawn_if_killed`` exited by itself.

        """
        for name, child in self._children.items():
            code = child.process.poll()
            if code is None or child.expected_exit or child.reported:
                continue
            if child.on_exit == 'fail' or (child.on_exit == 'respawn_if_killed'
                                           and code >= 0):
                raise SupervisorError(f'{name} exited early with {exit_description(code)}'
                                      + (f':\n{self.tail(name)}' if child.log else
                                         ' (see its messages above)'))
            child.reported = True
            died = self._event(name, 'died', code=code)
            if child.on_exit in ('respawn', 'respawn_if_killed'):
                if 0 <= child.respawn_max_retries <= child.respawns:
                    child.given_up = True
                    self._event(name, 'gave_up', retries=child.respawn_max_retries)
                else:  # from the reported death (event time: s since the start)
                    child.respawn_at = died.time_s + child.respawn_delay_s
        for child in list(self._children.values()):
            if child.respawn_at is not None and not child.expected_exit \
                    and time.monotonic() - self._t0 >= child.respawn_at:
                self._respawn(child)

    def _respawn(self, child: _Child) -> None:
        cmd = child.before_respawn(child.name) if child.before_respawn else None
        if cmd is not None:
            child.cmd = list(cmd)
        child.process = self._popen(child.name, child.cmd)
        child.reported = False
        child.respawn_at = None
        child.respawns += 1
        self._event(child.name, 'restarted', pid=child.process.pid)

    def lost(self) -> List[str]:
        """Return the children that died unasked and are not (yet) running again."""
        return [n for n, c in self._children.items()
                if not c.expected_exit and c.process.poll() is not None]

    def given_up(self) -> List[str]:
        """Return the children whose respawns are used up (lost for good)."""
        return [n for n, c in self._children.items() if c.given_up]

    def tail(self, name: str, lines: int = 15) -> str:
        """Return the last lines of the log of child ``name`` ('' without a log)."""
        log = self._children[name].log
        try:
            return '\n'.join(log.read_text(errors='replace').splitlines()[-lines:]) \
                if log else ''
        except OSError:
            return ''

    def wait_until(self, condition: Callable[[], bool], timeout_s: float,
                   period_s: float = 0.05) -> bool:
        """Wait (checking the children) until ``condition()`` or the timeout; return it."""
        deadline = time.monotonic() + timeout_s
        while not condition():
            self.check()
            now = time.monotonic()
            if now >= deadline:
                return condition()
            self._wait_for_a_child(min(period_s, deadline - now, self._next_respawn_s(now)))
        return True

    def _next_respawn_s(self, now: float) -> float:
        """Return the time until the next respawn that is due (inf: none is)."""
        due = [c.respawn_at for c in self._children.values()
               if c.respawn_at is not None and not c.expected_exit]
        return max(0.0, min(due) - (now - self._t0)) if due else math.inf

    def _wait_for_a_child(self, timeout_s: float) -> None:
        """Block until a running child exits or ``timeout_s`` passes, whichever is first.

        Waits on the children's process file descriptors (Linux ``pidfd_open``), so that a
        death is handled as it happens, not at the next period.
        """
        fds = []
        try:
            for child in self._children.values():
                if child.process.returncode is not None or child.expected_exit:
                    continue
                try:
                    fds.append(os.pidfd_open(child.process.pid))
                except ProcessLookupError:  # exited and reaped meanwhile: nothing to wait
                    return
            select.select(fds, [], [], max(0.0, timeout_s))
        finally:
            for fd in fds:
                os.close(fd)

    # ------------------------------------------------------------------------ stopping
    def kill(self, name: str, sig: int = signal.SIGKILL) -> int:
        """Send ``sig`` to child ``name`` (it may exit now), wait; return its exit code."""
        child = self._children[name]
        child.expected_exit = True
        child.process.send_signal(sig)
        return child.process.wait(timeout=child.sigterm_timeout_s)

    def restart(self, name: str) -> Any:
        """Start child ``name`` again with the command and policy it was last started with."""
        child = self._children[name]
        if child.process.poll() is None:
            raise SupervisorError(f'{name} still runs')
        return self.start(name, child.cmd, child.rank,
                          **{key: getattr(child, key) for key in POLICY_KEYS})

    def stop_children(self, names: Sequence[str]) -> Dict[str, int]:
        """Stop ``names``: one SIGINT to each at once, then escalate; return the exit codes."""
        children = [self._children[n] for n in names]
        for child in children:
            child.expected_exit = True
            child.respawn_at = None
            if child.process.poll() is None:
                child.process.send_signal(signal.SIGINT)
        return {c.name: stop_process(c.process, c.sigterm_timeout_s, c.sigkill_timeout_s,
                                     signalled=True) for c in children}

    def ranks(self) -> List[int]:
        """Return the ranks of the children still to stop, lowest first."""
        return sorted({c.rank for c in self._children.values() if not c.expected_exit})

    def running_from(self, rank: int) -> bool:
        """Return True if a child of ``rank`` or above still runs."""
        return any(c.rank >= rank and c.process.poll() is None
                   for c in self._children.values())

    def stop_rank(self, rank: int) -> Dict[str, int]:
        """Stop the children of ``rank`` not stopped yet; return their exit codes."""
        return self.stop_children([n for n, c in self._children.items()
                                   if c.rank == rank and not c.expected_exit])

    def stop(self) -> Dict[str, int]:
        """Stop every child by rising rank; return the exit codes."""
        codes: Dict[str, int] = {}
        for rank in self.ranks():
            codes.update(self.stop_rank(rank))
        return codes

    def stop_all(self) -> None:
        """Stop whatever still runs (the last resort of an exit), without events."""
        for child in self._children.values():
            child.expected_exit = True
            if child.process.poll() is None:
                stop_process(child.process, child.sigterm_timeout_s, child.sigkill_timeout_s)
