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

"""The process supervisor (leg_controller.supervisor) with plain processes, without ROS.

Children are ``python -c`` scripts that exit, sleep, or ignore signals, so that each term
of launch's vocabulary is seen on its own: SIGINT first, SIGTERM after
``sigterm_timeout_s``, SIGKILL after ``sigkill_timeout_s``; ``respawn`` after
``respawn_delay_s``, at most ``respawn_max_retries`` times, then the child is lost.
"""

import signal
import sys
import time

import pytest

from leg_controller.supervisor import (
    DEFAULT_RESPAWN_MAX_RETRIES, exit_description, ProcessEvent, Supervisor, SupervisorError)

pytestmark = pytest.mark.unit

SLEEPER = [sys.executable, '-c', 'import time; time.sleep(60)']
CRASHER = [sys.executable, '-c', 'raise SystemExit(7)']


def _ignoring(*signals: str) -> list:
    """Return a child that ignores ``signals`` (names) and notes in stdout that it is ready."""
    code = ('import signal, sys, time\n'
            + ''.join(f'signal.signal(signal.{s}, signal.SIG_IGN)\n' for s in signals)
            + 'print("ready", flush=True)\ntime.sleep(60)\n')
    return [sys.executable, '-c', code]


def _ready(sup: Supervisor, name: str) -> bool:
    return 'ready' in sup.tail(name)


def test_a_crash_loop_is_respawned_at_most_respawn_max_retries_times(tmp_path):
    seen = []
    sup = Supervisor(log_dir=tmp_path, on_event=seen.append)
    try:
        sup.start('crasher', CRASHER, on_exit='respawn', respawn_delay_s=0.0,
                  respawn_max_retries=3)
        assert sup.wait_until(lambda: any(e.kind == 'gave_up' for e in sup.events), 30.0)
        for _ in range(3):  # nothing more happens: no respawn is scheduled after giving up
            sup.check()
        kinds = [e.kind for e in sup.events]
        assert kinds == ['died', 'restarted'] * 3 + ['died', 'gave_up']
        assert all(e.code == 7 for e in sup.events if e.kind == 'died')
        gave_up = sup.events[-1]
        assert gave_up.retries == 3
        assert 'crasher died again' in gave_up.describe()
        assert 'not restarted any more (respawn_max_retries = 3)' in gave_up.describe()
        assert sup.lost() == ['crasher'] and sup.given_up() == ['crasher']
        assert seen == sup.events
    finally:
        sup.stop_all()


def test_respawn_max_retries_zero_gives_up_at_once_and_minus_one_is_forever(tmp_path):
    sup = Supervisor(log_dir=tmp_path)
    try:
        sup.start('none', CRASHER, on_exit='respawn', respawn_delay_s=0.0,
                  respawn_max_retries=0)
        sup.start('forever', CRASHER, on_exit='respawn', respawn_delay_s=0.0,
                  respawn_max_retries=-1)
        restarts = lambda: sum(e.kind == 'restarted' and e.name == 'forever'  # noqa: E731
                               for e in sup.events)
        assert sup.wait_until(lambda: restarts() >= DEFAULT_RESPAWN_MAX_RETRIES + 2, 60.0)
        assert [e.kind for e in sup.events if e.name == 'none'] == ['died', 'gave_up']
        assert 'forever' not in sup.given_up()
    finally:
        sup.stop_all()


def test_the_respawn_delay_is_kept(tmp_path):
    sup = Supervisor(log_dir=tmp_path)
    try:
        first = sup.start('sleeper', SLEEPER, on_exit='respawn', respawn_delay_s=0.6)
        first.kill()
        assert sup.wait_until(lambda: len(sup.events) == 2, 30.0)
        died, restarted = sup.events
        assert (died.kind, died.code, restarted.kind) == ('died', -signal.SIGKILL, 'restarted')
        assert restarted.time_s - died.time_s >= 0.6
        assert restarted.pid == sup.pids()['sleeper'] != first.pid
    finally:
        sup.stop_all()


def test_stop_escalates_sigint_sigterm_sigkill_after_the_timeouts(tmp_path):
    sup = Supervisor(log_dir=tmp_path)
    try:
        sup.start('polite', SLEEPER)
        sup.start('deaf_to_int', _ignoring('SIGINT'), rank=1, sigterm_timeout_s=0.3)
        sup.start('deaf', _ignoring('SIGINT', 'SIGTERM'), rank=2, sigterm_timeout_s=0.3,
                  sigkill_timeout_s=0.3)
        assert sup.wait_until(lambda: _ready(sup, 'deaf_to_int') and _ready(sup, 'deaf'),
                              30.0)
        t0 = time.monotonic()
        codes = sup.stop()
        took = time.monotonic() - t0
    finally:
        sup.stop_all()
    assert codes == {'polite': -signal.SIGINT, 'deaf_to_int': -signal.SIGTERM,
                     'deaf': -signal.SIGKILL}
    assert 0.9 <= took < 10.0  # 0.3 s for the second rank, 0.3 + 0.3 s for the third
    assert exit_description(codes['deaf']) == 'killed by SIGKILL'


def test_fail_raises_naming_the_child_and_continue_goes_on(tmp_path):
    sup = Supervisor(log_dir=tmp_path)
    try:
        sup.start('may_die', CRASHER, on_exit='continue')
        assert sup.wait_until(lambda: bool(sup.events), 30.0)
        assert [(e.name, e.kind, e.code) for e in sup.events] == [('may_die', 'died', 7)]
        sup.start('must_live', [sys.executable, '-c', 'print("bye"); raise SystemExit(3)'])
        with pytest.raises(SupervisorError, match='must_live exited early with exit code 3'):
            sup.wait_until(lambda: False, 30.0)
        assert 'bye' in sup.tail('must_live')
    finally:
        sup.stop_all()


def test_a_bad_policy_is_named():
    sup = Supervisor()
    for policy, words in (({'on_exit': 'ignore'}, 'is not one of fail, continue, respawn'),
                          ({'respawn_delay_s': -1.0}, 'respawn delay'),
                          ({'sigterm_timeout_s': float('inf')}, 'sigterm timeout'),
                          ({'respawn_max_retries': -2}, 'respawn_max_retries')):
        with pytest.raises(SupervisorError, match=words):
            sup.start('x', SLEEPER, **policy)
    assert sup.names() == []
    assert ProcessEvent(1.0, 'x', 'restarted', pid=5).describe() == \
        'x restarted at 1.0 s (pid 5)'
