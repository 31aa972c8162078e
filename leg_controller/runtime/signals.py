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

"""The one SIGINT policy of every entry point: a stop request, acted on between spins.

Every entry point takes SIGINT (the node processes SIGTERM too) as a request to stop,
whatever disposition it inherited: a non-interactive shell starts its background jobs with
SIGINT ignored, and Python keeps ignoring it, so a run went on until killed (commit
ee92cbf). Where rclpy's C++ runs (every spin), the signal only sets a :class:`SignalLatch`
that the loop reads between spins: Python's own handler raised ``KeyboardInterrupt`` in
whatever Python code ran, part of it inside rclpy's C++ (building a taken message, an
EventsExecutor callback), where it became a ``RuntimeError`` or a failed callback and
``hexapod run`` exited 1 instead of 130 (commits dd9d2e1, bf84682). A node then leaves its
loop, flushes and exits 0 (:func:`leg_controller.nodes.main.run_node`); ``hexapod run``
raises ``KeyboardInterrupt`` once there and exits 130. Later signals, while stopping, are
ignored (a second Ctrl-C must not cut a bag or a flush short). Code that does not spin (the
analysis subcommands) keeps Python's ``KeyboardInterrupt``, re-armed by
:func:`interrupt_on_sigint`.

Pure Python (no rclpy), so it is unit-tested on its own.
"""

import signal
import threading
from typing import Any, Dict, Sequence

NODE_SIGNALS = (signal.SIGINT, signal.SIGTERM)
"""What stops a node process: Ctrl-C, and what supervisors send (launch's escalation)."""


class SignalLatch:
    """SIGINT (or ``signals``) as a stop request that the spinning loop reads between spins.

    Installed for the ``with`` block in the main thread (replacing any inherited handler,
    ``SIG_IGN`` included), the previous handlers restored at its end; elsewhere (another
    thread) it installs nothing and only :meth:`request` sets it. The first signal sets
    :attr:`requested`; :meth:`take` returns True once for it; later signals change nothing.

    Args:
        signals: the signals latched (default SIGINT; nodes: :data:`NODE_SIGNALS`).

    """

    def __init__(self, signals: Sequence[int] = (signal.SIGINT,)) -> None:
        self._signals = tuple(signals)
        self._requested = False
        self._taken = False
        self._previous: Dict[int, Any] = {}

    def _on_signal(self, _signum: int, _frame: Any) -> None:
        self._requested = True

    def request(self) -> None:
        """Request the stop as a signal would (e.g. when the context is shut down)."""
        self._requested = True

    @property
    def requested(self) -> bool:
        """Return True from the first signal (or :meth:`request`) on."""
        return self._requested

    def take(self) -> bool:
        """Return True once, for the first stop request since the latch was installed."""
        if self._requested and not self._taken:
            self._taken = True
            return True
        return False

    def raise_if_taken(self) -> None:
        """Raise ``KeyboardInterrupt`` once, for the first request (``hexapod run``)."""
        if self.take():
            raise KeyboardInterrupt

    def __enter__(self) -> 'SignalLatch':
        if threading.current_thread() is threading.main_thread():
            for sig in self._signals:
                self._previous[sig] = signal.signal(sig, self._on_signal)
        return self

    def __exit__(self, *_exc: Any) -> None:
        for sig, previous in self._previous.items():
            signal.signal(sig, previous)
        self._previous = {}


def interrupt_on_sigint() -> None:
    """Let SIGINT raise ``KeyboardInterrupt`` in code that does not spin, even if ignored.

    The ``hexapod`` command calls it first; a spinning part of it installs a
    :class:`SignalLatch` for its loop.
    """
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.default_int_handler)
