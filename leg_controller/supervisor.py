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


"""Process supervision: stopping a child in escalating steps, and one SIGINT policy.

Knows processes, not legs: what :mod:`leg_controller.app` composes into a graph.
"""

import signal
import subprocess
import threading
from typing import Any, Optional

STOP_TIMEOUT_S = 15.0
"""How long a child may take to exit after each of SIGINT, SIGTERM (then SIGKILL)."""


class SigintLatch:
    """SIGINT as a flag that :class:`Graph` turns into ``KeyboardInterrupt`` between spins.

    Python's own handler raises ``KeyboardInterrupt`` in whatever Python code runs when the
    signal comes, and part of that code runs inside rclpy's C++: building a taken message,
    an EventsExecutor callback. There the exception surfaces as rclpy's ``RuntimeError``
    ("Unable to convert call argument ...") or as a failed callback, and ``hexapod run``
    exited 1 instead of stopping cleanly with 130 (seen in CI,
    ``test_graph_isolation``). The latch only notes the signal; :meth:`Graph.spin_once`
    and :meth:`Graph.spin_until` raise it once, in plain Python, when the executor has
    returned. Later SIGINTs while the graph stops are ignored (the stop goes on).
    Installed for the ``with`` block in the main thread, the previous handler restored at
    its end; elsewhere (another thread) it changes nothing.
    """

    def __init__(self) -> None:
        self._pending = False
        self._raised = False
        self._previous: Any = None
        self._installed = False

    def _on_signal(self, _signum: int, _frame: Any) -> None:
        if not self._raised:
            self._pending = True

    def take(self) -> bool:
        """Return True once, for the first SIGINT since the latch was installed."""
        if self._pending:
            self._pending = False
            self._raised = True
            return True
        return False

    def __enter__(self) -> 'SigintLatch':
        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._on_signal)
            self._installed = True
        return self

    def __exit__(self, *_exc: Any) -> None:
        if self._installed:
            signal.signal(signal.SIGINT, self._previous)
            self._installed = False


def stop_process(proc: 'subprocess.Popen[Any]', timeout_s: float = STOP_TIMEOUT_S,
                 signalled: bool = False) -> int:
    """Stop ``proc`` with SIGINT, then SIGTERM, then SIGKILL; return its exit code.

    With ``signalled`` the SIGINT was sent already and is not repeated (a second SIGINT
    during a clean shutdown ends a Python process with KeyboardInterrupt).
    """
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        if proc.poll() is not None:
            break
        if not (signalled and sig == signal.SIGINT):
            proc.send_signal(sig)
        try:
            return proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            continue
    return proc.wait()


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
