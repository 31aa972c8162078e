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

"""The leg drivers (runtime/lockstep.py, runtime/realtime.py) without ROS.

Six lockstep drivers that pass their states to each other in any order equal
``simulate()`` bit for bit (the node graph's claim, test_graph_lockstep, here without
processes); a second copy of a tick stops a driver; a stalled driver says what it waits
for. A realtime driver publishes tick 0 at once, steps only once the gate opens, paces by
its clock and against its neighbours, joins them when far behind, and sends heartbeats
while it waits. ``realtime_dt_s`` refuses a ``dt_s`` that is not ``1 / rate_hz``.
"""

from dataclasses import replace
import random
from typing import Dict, List, Tuple

import numpy as np
import pytest

from leg_controller.model import LEGS, Params, simulate
from leg_controller.model.controller import LegController, LegSnapshot
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM, ParameterError
from leg_controller.model.topology import neighbours
from leg_controller.runtime.lockstep import LockstepDriver
from leg_controller.runtime.realtime import realtime_dt_s, RealtimeDriver

pytestmark = pytest.mark.unit


def _roles(leg: str) -> Dict[str, str]:
    return {r: n for r, n in neighbours(leg).items() if n is not None}


def _lockstep_graph(ticks: int) -> Tuple[Dict[str, LockstepDriver], Dict[str, LegController]]:
    params = Params()
    controllers = {leg: LegController(leg, params, DEFAULT_INITIAL_POSITIONS_MM[i])
                   for i, leg in enumerate(LEGS)}
    drivers = {leg: LockstepDriver(c, _roles(leg), ticks, lambda s, c=c: c.step(s))
               for leg, c in controllers.items()}
    return drivers, controllers


@pytest.mark.parametrize('seed', [0, 1])
def test_six_lockstep_drivers_equal_simulate_bit_for_bit(seed):
    ticks = 300
    drivers, controllers = _lockstep_graph(ticks)
    rng = random.Random(seed)
    published: Dict[str, List[LegSnapshot]] = {leg: [] for leg in LEGS}
    outbox: List[Tuple[str, LegSnapshot]] = []  # (sender, state) not yet delivered

    def publish(leg: str, snap: LegSnapshot) -> None:
        published[leg].append(snap)
        outbox.append((leg, snap))

    for leg in rng.sample(list(LEGS), len(LEGS)):  # started in any order
        publish(leg, controllers[leg].state)
        for result in drivers[leg].start():
            publish(leg, result.state)
    while outbox:  # delivered in a random order, as processes would
        sender, snap = outbox.pop(rng.randrange(len(outbox)))
        for leg, driver in drivers.items():
            for role, n in _roles(leg).items():
                if n == sender:
                    offered = driver.offer(role, snap)
                    assert offered.rejected is None and offered.conflict is None
                    for result in offered.steps:
                        publish(leg, result.state)
    ref = simulate(Params(), steps=ticks, initial_positions=DEFAULT_INITIAL_POSITIONS_MM)
    for i, leg in enumerate(LEGS):
        states = published[leg]
        assert [s.tick for s in states] == list(range(ticks + 1))
        assert drivers[leg].finished and drivers[leg].stalled() is None
        for name, field in (('position', 'position_mm'), ('pep_threshold', 'pep_threshold_mm'),
                            ('aep_threshold', 'aep_threshold_mm')):
            got = np.array([getattr(s, field) for s in states])
            assert np.array_equal(got, getattr(ref, name)[:, i]), (leg, name)
        assert np.array_equal(np.array([s.swing for s in states]), ref.phase[:, i] == 1)


def test_a_second_copy_of_a_tick_stops_a_lockstep_driver_and_stale_ones_are_refused():
    drivers, controllers = _lockstep_graph(0)
    l2 = drivers['L2']
    roles = {n: r for r, n in _roles('L2').items()}
    assert l2.stalled() == set()  # not started: waits for its subscribers
    assert l2.start() == []
    assert l2.stalled() is None  # the first period counts as progress
    assert l2.stalled() == set(roles.values())  # no progress: waits for every neighbour
    first = controllers['L1'].state
    assert l2.offer(roles['L1'], first).steps == []
    assert l2.stalled() == {roles['L3'], roles['R2']}
    conflict = l2.offer(roles['L1'], first).conflict  # the same tick again: two publishers
    assert conflict is not None and conflict.tick == 0 and 'sent tick 0 twice' in str(conflict)
    assert l2.stopped and l2.offer(roles['L3'], controllers['L3'].state).steps == []
    other = drivers['L3']
    other.start()
    ahead = replace(controllers['L2'].state, tick=5)
    offered = other.offer({n: r for r, n in _roles('L3').items()}['L2'], ahead)
    assert offered.rejected is not None and offered.rejected[0] == 'state_tick_jump'


def _realtime(leg: str = 'L1', **kwargs):
    controller = LegController(leg, Params(dt_s=0.01), 0.0)
    settings = dict(rate_hz=100.0, max_lead=4, max_steps=100, join_after_s=2.0,
                    neighbour_timeout_s=0.25, start_wait_s=0.0)
    settings.update(kwargs)
    return RealtimeDriver(controller, _roles(leg), step=controller.step, **settings), controller


def _state(leg: str, tick: int) -> LegSnapshot:
    c = LegController(leg, Params(dt_s=0.01), 0.0)
    if tick:
        c.join_tick(tick)
    return c.state


def test_a_realtime_driver_publishes_tick_0_then_paces_by_the_clock():
    driver, controller = _realtime(start_wait_s=0.0)
    first = driver.tick(0.0, lambda: {})
    assert first.first and first.opened is not None  # start_wait_s 0: steps at once
    assert first.steps == []  # nothing due at the start instant
    later = driver.tick(0.055, lambda: {})  # 5 ticks of 10 ms due, no neighbour heard
    assert len(later.steps) == 5 and controller.state.tick == 5
    assert not later.first and later.opened is None


def test_a_realtime_driver_waits_for_a_slow_neighbour_and_heartbeats():
    driver, controller = _realtime(start_wait_s=0.0)
    heartbeats = 0
    for k in range(40):  # the neighbours stay at tick 0 (heard at every tick): present
        now = k * 0.01
        for role, n in _roles('L1').items():
            driver.heard(role, _state(n, 0), now)
        out = driver.tick(now, lambda: {})
        assert controller.state.tick <= 4  # never more than max_lead ahead
        heartbeats += out.heartbeat
    assert controller.state.tick == 4 and sorted(driver.waiting_for) == sorted(
        _roles('L1').values())
    assert heartbeats >= 4  # every neighbour_timeout_s / 5 = 50 ms while it waits
    for k in range(40, 80):  # silent now: absent after 0.25 s of listening, then no wait
        out = driver.tick(k * 0.01, lambda: {})
        if out.changes:
            assert [present for _, present in out.changes] == [False] * 2
            break
    else:
        raise AssertionError('the silent neighbours were never absent')
    assert driver.tick(0.81, lambda: {}).steps  # walks on without them


def test_the_start_gate_holds_a_realtime_driver_until_coupled():
    driver, controller = _realtime(start_wait_s=3.0)
    out = driver.tick(0.0, lambda: {})
    assert out.first and out.opened is None and out.steps == []
    assert sorted(driver.waiting_for) == sorted(_roles('L1').values())
    for role, n in _roles('L1').items():
        driver.heard(role, _state(n, 0), 0.1)
    out = driver.tick(0.2, lambda: {r: True for r in _roles('L1')})
    assert out.opened is not None and not out.opened.missing
    assert driver.tick(0.25, lambda: {}).steps  # stepping now


def test_a_realtime_driver_far_behind_joins_its_neighbours():
    driver, controller = _realtime(start_wait_s=0.0, join_after_s=0.1)
    driver.tick(0.0, lambda: {})
    for role, n in _roles('L1').items():
        driver.heard(role, _state(n, 500), 0.01)
    out = driver.tick(0.02, lambda: {})
    assert out.joined == (0, 500) and driver.joins == 1 and driver.ticks_skipped == 500
    assert controller.state.tick >= 500


def test_realtime_dt_s_is_the_tick_and_refuses_another_value():
    assert realtime_dt_s(200.0) == 1.0 / 200.0
    assert realtime_dt_s(300.0, 1.0 / 300.0) == 1.0 / 300.0
    with pytest.raises(ParameterError, match=r"'dt_s' = 0.005 differs from 1 / rate_hz = 0.01 "
                                             r'\(rate_hz = 100.0\).*rate_hz to 200.0'):
        realtime_dt_s(100.0, 0.005)
