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

"""The one SIGINT policy (leg_controller.runtime.signals), without ROS.

A latch notes the first signal and is read between spins; later ones are ignored; it
replaces an inherited ``SIG_IGN`` and restores what was there. In a node process:
test/test_node_main.py.
"""

import signal

import pytest

from leg_controller.runtime.signals import interrupt_on_sigint, NODE_SIGNALS, SignalLatch

pytestmark = pytest.mark.unit


def test_the_latch_takes_the_first_signal_once_and_ignores_the_later_ones():
    before = signal.getsignal(signal.SIGINT)
    with SignalLatch() as latch:
        assert not latch.requested and latch.take() is False
        signal.raise_signal(signal.SIGINT)  # would raise KeyboardInterrupt here otherwise
        assert latch.requested
        assert latch.take() is True
        assert latch.take() is False  # once
        signal.raise_signal(signal.SIGINT)  # a second one while stopping: ignored
        assert latch.take() is False and latch.requested
    assert signal.getsignal(signal.SIGINT) is before


def test_the_latch_raises_keyboard_interrupt_once_for_hexapod_run():
    with SignalLatch() as latch:
        latch.raise_if_taken()  # nothing yet
        signal.raise_signal(signal.SIGINT)
        with pytest.raises(KeyboardInterrupt):
            latch.raise_if_taken()
        latch.raise_if_taken()  # raised once only


def test_the_node_latch_takes_sigterm_too_and_replaces_an_ignored_sigint():
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)  # as a background job has it
    try:
        with SignalLatch(NODE_SIGNALS) as latch:
            assert signal.getsignal(signal.SIGINT) != signal.SIG_IGN
            signal.raise_signal(signal.SIGTERM)
            assert latch.take()
        assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN  # restored
        interrupt_on_sigint()  # the hexapod command re-arms it for code that does not spin
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
        with pytest.raises(KeyboardInterrupt):
            signal.raise_signal(signal.SIGINT)
    finally:
        signal.signal(signal.SIGINT, previous)


def test_request_stops_like_a_signal():
    latch = SignalLatch()  # not installed: only request() sets it
    latch.request()
    assert latch.requested and latch.take() and not latch.take()
