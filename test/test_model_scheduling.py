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

"""Pure rules of a leg node: the lockstep inbox, neighbour liveness, the Twist mapping."""

import pytest

from leg_controller.model import LegController, ParameterError, Params
from leg_controller.model.command import retraction_from_twist
from leg_controller.runtime.scheduling import (
    LockstepInbox, NeighbourWatch, PublisherWatch, realtime_steps, realtime_tick_s, StartGate,
    TickClock, TickConflict)

pytestmark = pytest.mark.unit


def snap(leg, tick, x=0.0):
    c = LegController(leg, Params(), x)
    s = c.state
    from dataclasses import replace
    return replace(s, tick=tick)


def moved(snapshot, position_mm):
    """Return ``snapshot`` with another position only (a conflicting copy of its tick)."""
    from dataclasses import replace
    return replace(snapshot, position_mm=position_mm)


def test_inbox_releases_a_tick_only_when_every_neighbour_sent_it():
    box = LockstepInbox({'caudal': 'L2', 'contra': 'R1'})
    assert box.offer('caudal', snap('L2', 0), 0)
    assert box.take(0) is None                 # contra's tick 0 still missing
    assert box.offer('caudal', snap('L2', 1), 0)   # early states are buffered
    assert box.offer('contra', snap('R1', 0), 0)
    got = box.take(0)
    assert got is not None and got['caudal'].tick == 0 and got['contra'].tick == 0
    assert box.take(1) is None
    assert box.buffered() == {'caudal': 1, 'contra': 0}
    assert box.offer('contra', snap('R1', 1), 1) and box.take(1) is not None
    assert not box.offer('contra', snap('R1', 0), 2)   # stale (before the last one used)
    assert box.stale == 1
    with pytest.raises(ValueError, match='offered as contra, expected R1'):
        box.offer('contra', snap('L3', 2), 1)
    with pytest.raises(ValueError, match="no neighbour in role 'rostral'"):
        box.offer('rostral', snap('L1', 2), 1)


def test_inbox_with_max_ahead_refuses_states_too_far_ahead_and_says_why():
    box = LockstepInbox({'caudal': 'L2', 'contra': 'R1'}, max_ahead=1)
    assert box.refusal('caudal', snap('L2', 5), 5) is None
    assert box.refusal('caudal', snap('L2', 6), 5) is None        # one tick ahead: fine
    assert box.refusal('caudal', snap('L2', 7), 5) == 'ahead'
    assert box.refusal('caudal', snap('L2', 4), 5) == 'stale'
    assert box.offer('caudal', snap('L2', 5), 5)
    assert box.refusal('caudal', snap('L2', 5), 5) == 'duplicate'
    assert box.refusal('caudal', moved(snap('L2', 5), 1.0), 5) == 'conflicting'
    assert not box.offer('caudal', snap('L2', 2**63), 5)
    assert (box.ahead, box.buffered()) == (1, {'caudal': 1, 'contra': 0})
    with pytest.raises(ValueError, match='offered as contra, expected R1'):
        box.refusal('contra', snap('L3', 5), 5)
    with pytest.raises(ValueError, match='max_ahead'):
        LockstepInbox({'caudal': 'L2'}, max_ahead=-1)
    assert LockstepInbox({'caudal': 'L2'}).refusal('caudal', snap('L2', 10**9), 0) is None


def test_a_second_identical_copy_of_a_held_tick_is_a_conflict_naming_neighbour_and_tick():
    box = LockstepInbox({'caudal': 'L2', 'contra': 'R1'}, max_ahead=1)
    assert box.offer('caudal', snap('L2', 5), 5)
    with pytest.raises(TickConflict, match=r'caudal neighbour L2 sent tick 5 twice '
                                           r'\(an identical duplicate\)') as info:
        box.offer('caudal', snap('L2', 5), 5)
    assert (info.value.leg, info.value.tick, info.value.differing) == ('L2', 5, ())
    assert box.buffered() == {'caudal': 1, 'contra': 0}   # the first copy is kept


def test_a_conflicting_copy_of_a_held_or_just_used_tick_names_the_differing_fields():
    box = LockstepInbox({'caudal': 'L2', 'contra': 'R1'}, max_ahead=1)
    assert box.offer('caudal', moved(snap('L2', 5), 2.0), 5)
    with pytest.raises(TickConflict, match=r'tick 5 twice \(conflicting with the first copy '
                                           r'in position_mm\)'):
        box.offer('caudal', moved(snap('L2', 5), 3.0), 5)
    assert box.offer('contra', snap('R1', 5), 5) and box.take(5) is not None
    # tick 5 is used; the receiver needs 6 now: a copy of 5 is still recognised (identical
    # or not), one of 4 is only stale (nothing left to compare it with)
    with pytest.raises(TickConflict, match='contra neighbour R1 sent tick 5 twice') as info:
        box.offer('contra', moved(snap('R1', 5), -1.0), 6)
    assert info.value.differing == ('position_mm',)
    with pytest.raises(TickConflict, match='an identical duplicate'):
        box.offer('caudal', moved(snap('L2', 5), 2.0), 6)
    assert not box.offer('caudal', snap('L2', 4), 6) and box.stale == 1
    assert box.buffered() == {'caudal': 0, 'contra': 0}


def test_publisher_watch_reports_when_a_second_publisher_comes_and_goes():
    watch = PublisherWatch(['caudal', 'contra'])
    assert watch.update({'caudal': 1, 'contra': 1}) == []
    assert watch.update({'caudal': 2, 'contra': 1}) == [('caudal', 2, True)]
    assert watch.update({'caudal': 3, 'contra': 1}) == []          # still more than one
    assert watch.crowded() == ['caudal'] and watch.counts() == {'caudal': 3, 'contra': 1}
    assert watch.update({'caudal': 1, 'contra': 0}) == [('caudal', 1, False)]
    assert watch.crowded() == []


def test_a_received_state_beyond_the_position_or_tick_limit_is_refused():
    from dataclasses import replace

    from leg_controller.model.controller import MAX_TICK, POSITION_LIMIT_MM
    edge = replace(snap('L2', MAX_TICK), position_mm=-POSITION_LIMIT_MM)
    edge.validate()  # the limits themselves are allowed (position: initial_position's range)
    with pytest.raises(ValueError, match='position_mm = 1000.5 is beyond'):
        replace(edge, position_mm=POSITION_LIMIT_MM + 0.5).validate()
    with pytest.raises(ValueError, match='tick = 4611686018427387905 is beyond'):
        replace(edge, tick=MAX_TICK + 1).validate()


def ticks(w, t0, t1, dt=0.01):
    """Update ``w`` at every tick from ``t0`` to ``t1`` (inclusive); return the changes."""
    changes = []
    for k in range(int(round((t1 - t0) / dt)) + 1):
        changes += w.update(t0 + k * dt)
    return changes


def test_watch_marks_silent_neighbours_absent_and_back():
    w = NeighbourWatch({'rostral': 'L1', 'contra': 'R2'}, timeout_s=0.1)
    assert w.update(0.0) == []
    assert w.states() == {'rostral': None, 'contra': None}
    w.heard('rostral', snap('L1', 3), 1.0)
    w.heard('contra', snap('R2', 3), 1.0)
    assert sorted(w.update(1.0)) == [('contra', True), ('rostral', True)]
    assert w.states()['rostral'].tick == 3
    assert ticks(w, 1.01, 1.08) == []
    w.heard('contra', snap('R2', 4), 1.08)
    assert ticks(w, 1.09, 1.15) == [('rostral', False)]  # silent for > 0.1 s
    assert w.states()['rostral'] is None and w.absent() == ['rostral']
    assert w.age_s('rostral', 1.15) == pytest.approx(0.15)
    w.heard('rostral', snap('L1', 0), 1.16)               # a restarted leg rejoins
    w.heard('contra', snap('R2', 5), 1.16)
    assert w.update(1.16) == [('rostral', True)]
    with pytest.raises(ValueError, match='timeout'):
        NeighbourWatch({}, 0.0)
    with pytest.raises(ValueError, match='deaf_after_s'):
        NeighbourWatch({}, 0.1, deaf_after_s=0.2)


def test_watch_does_not_count_its_own_stall_as_silence():
    """A leg frozen for 2 s (SIGSTOP) keeps its live neighbours when it resumes."""
    w = NeighbourWatch({'rostral': 'L1', 'caudal': 'L3'}, timeout_s=0.25)
    w.heard('rostral', snap('L1', 0), 0.0)
    w.heard('caudal', snap('L3', 0), 0.0)
    assert len(ticks(w, 0.0, 0.2, 0.005)) == 2           # both present, silent 0.2 s
    assert w.update(2.2) == []                             # resumed after a 2 s freeze
    assert w.absent() == []
    w.heard('rostral', snap('L1', 440), 2.21)              # L1 is heard again, L3 not
    changes = ticks(w, 2.205, 2.3, 0.005)
    # L3 had been silent 0.2 s before the freeze: absent after 0.05 s more of listening
    assert changes == [('caudal', False)] and w.absent() == ['caudal']
    # stopped right after hearing a neighbour, before the tick's update: still present
    u = NeighbourWatch({'rostral': 'L1'}, timeout_s=0.25)
    ticks(u, 0.0, 0.1, 0.005)
    u.heard('rostral', snap('L1', 20), 0.101)
    assert u.update(2.1) == [('rostral', True)] and u.absent() == []
    assert ticks(u, 2.105, 2.3, 0.005) == []
    assert ticks(u, 2.305, 2.4, 0.005) == [('rostral', False)]
    # without the freeze, the same silence is absent at once (a gap of normal ticks)
    v = NeighbourWatch({'rostral': 'L1'}, timeout_s=0.25)
    v.heard('rostral', snap('L1', 0), 0.0)
    ticks(v, 0.0, 0.2, 0.005)
    assert ticks(v, 0.205, 0.26, 0.005) == [('rostral', False)]


def test_watch_reports_the_age_of_used_states():
    w = NeighbourWatch({'rostral': 'L1'}, timeout_s=1.0)
    assert all(v != v for v in w.age_percentiles_ms(50.0))  # nan before any use
    for i in range(100):
        w.heard('rostral', snap('L1', i), i * 0.01)
        w.update(i * 0.01 + 0.002)
        w.states(i * 0.01 + 0.002 + (0.003 if i == 99 else 0.0))
    p50, p100 = w.age_percentiles_ms(50.0, 100.0)
    assert p50 == pytest.approx(2.0) and p100 == pytest.approx(5.0)


def test_watch_ages_count_from_when_the_sender_computed_the_state():
    # states taken at the tick (received = used) but sent 4 ms earlier: age 4 ms, not 0
    w = NeighbourWatch({'caudal': 'L2'}, timeout_s=0.05)
    for i in range(10):
        now = 1.0 + i * 0.005
        w.heard('caudal', snap('L2', i), now, sent_s=now - 0.004)
        w.update(now)
        w.states(now)
    assert w.age_percentiles_ms(50.0)[0] == pytest.approx(4.0)
    # presence is judged by the receive time: a sender whose clock is 1 s behind is present
    w.heard('caudal', snap('L2', 10), 1.1, sent_s=0.1)
    assert w.update(1.1) == [] and w.absent() == []


def test_twist_mapping_speed_turning_and_limits():
    p = Params()
    cmd = retraction_from_twist(p, 'L1', 0.04, 0.0)
    assert cmd.retraction_velocity_mm_s == pytest.approx(40.0) and not cmd.clamped
    left = retraction_from_twist(p, 'L2', 0.04, 0.5)
    right = retraction_from_twist(p, 'R2', 0.04, 0.5)
    assert left.retraction_velocity_mm_s == pytest.approx(30.0)   # 40 - 0.5 * 20
    assert right.retraction_velocity_mm_s == pytest.approx(50.0)  # 40 + 0.5 * 20
    fast = retraction_from_twist(p, 'R1', 2.0, 0.0)
    assert fast.clamped and fast.retraction_velocity_mm_s == 100.0
    back = retraction_from_twist(p, 'R1', -0.1, 0.0)
    assert back.clamped and back.retraction_velocity_mm_s == pytest.approx(5.0)
    scaled = retraction_from_twist(p.replace(retraction_scale=(1.1,) * 6), 'L3', 0.04, 0.0)
    assert scaled.retraction_velocity_mm_s == pytest.approx(44.0)
    with pytest.raises(ParameterError, match='linear.x'):
        retraction_from_twist(p, 'L1', float('inf'), 0.0)
    with pytest.raises(ValueError, match='unknown leg'):
        retraction_from_twist(p, 'M1', 0.01, 0.0)


def pace(own, due, neighbours, lead=2, steps=4, join=50):
    return realtime_steps(own, due, neighbours, max_lead=lead, max_steps=steps,
                          join_after=join)


def test_realtime_pacing_waits_for_slow_neighbours_and_catches_up():
    assert pace(10, 1, [10, 9]).steps == 1                     # in step: one tick
    assert pace(10, 1, []).steps == 1                          # alone: the clock decides
    assert pace(10, 0, [10]).steps == 0                        # not due yet
    p = pace(12, 1, [10, 11])                                  # 2 ahead of the slowest
    assert p.steps == 0 and p.waiting_for == (0,)
    assert pace(11, 1, [10, 11]).steps == 1                    # may be up to 2 ahead
    assert pace(10, 9, [12, 13]).steps == 4                    # behind the clock: catch up,
    assert pace(10, 9, [10, 13]).steps == 2                    # but never > 2 ahead
    assert pace(10, 9, [10, 13], steps=1).steps == 1           # at most max_steps
    assert pace(10, 1, [40], join=50).steps == 1               # 30 behind: not a joiner
    # a neighbour far behind (a restarted leg at tick 0) is not waited for ...
    p = pace(3000, 1, [0, 2999])
    assert p.steps == 1 and p.join_tick is None and p.waiting_for == ()
    # ... and the restarted leg joins the slowest of its neighbours, then paces normally
    p = pace(3, 5, [3000, 3004])
    assert p.join_tick == 3000 and p.steps == 1
    with pytest.raises(ValueError, match='max_lead'):
        pace(0, 1, [], lead=0)


def test_join_tick_moves_only_the_counter():
    c = LegController('L2', Params(), 3.0)
    c.join_tick(500)
    assert c.state.tick == 500 and c.state.position_mm == 3.0 and not c.state.swing
    assert c.step({}).state.tick == 501
    with pytest.raises(ValueError, match='back'):
        c.join_tick(10)


def test_tick_clock_counts_nominal_ticks_and_forgets_old_debt():
    c = TickClock(0.005, max_debt=10)
    assert c.due(0, 100.0) == 0                                # first call starts the count
    assert c.due(0, 100.0051) == 1
    assert c.due(1, 100.0101) == 1
    assert c.due(2, 100.031) == 4                              # a late callback owes 4
    assert c.due(2, 101.0) == 10                               # after a long pause: at most 10
    assert c.due(12, 101.0) == 0                               # ... and the rest is forgiven
    assert c.due(12, 100.5) == 0                               # clock went back: nothing owed
    c.start(500, 200.0)                                        # joined at tick 500
    assert c.due(500, 200.0149) == 2
    with pytest.raises(ValueError, match='dt_s'):
        TickClock(0.0, 10)


def test_realtime_tick_is_the_elapsed_time_limited():
    assert realtime_tick_s(1.0, None, 0.005, 0.02) == 0.005        # first tick: nominal
    assert realtime_tick_s(1.012, 1.0, 0.005, 0.02) == pytest.approx(0.012)  # late timer
    assert realtime_tick_s(2.0, 1.0, 0.005, 0.02) == pytest.approx(0.02)     # stall: capped
    assert realtime_tick_s(0.9, 1.0, 0.005, 0.02) == 0.0            # clock went backwards
    # limit = nominal: a late tick is nominal, an early one (timer realigned) is shorter
    assert realtime_tick_s(1.2, 1.0, 0.005, 0.005) == 0.005
    assert realtime_tick_s(1.003, 1.0, 0.005, 0.005) == pytest.approx(0.003)
    # a limit below the nominal tick never shortens a nominal tick
    assert realtime_tick_s(1.01, 1.0, 0.01, 0.005) == pytest.approx(0.01)


class Graph:
    """Who subscribes to the leg's state, as the graph would answer; counts the questions."""

    def __init__(self, subscribed):  # noqa: ANN001
        self.subscribed = subscribed
        self.asked = 0

    def __call__(self):  # noqa: ANN204
        self.asked += 1
        return self.subscribed


def test_start_gate_opens_when_coupled_both_ways_or_after_the_wait():
    roles = ['caudal', 'contra']
    gate = StartGate(roles, 3.0)
    both = {'caudal': True, 'contra': True}
    graph = Graph({})
    # the first check starts the wait; hearing a neighbour is not enough, and the graph is
    # not asked while someone is unheard
    d = gate.check(10.0, {'caudal': True}, graph)
    assert not d.open and d.unheard == ('contra',) and d.not_hearing == ()
    assert d.missing == ('contra',) and graph.asked == 0
    # ... nor hearing both while one does not subscribe to this leg yet
    graph.subscribed = {'caudal': True}
    d = gate.check(11.0, both, graph)
    assert not d.open and d.unheard == () and d.not_hearing == ('contra',)
    assert graph.asked == 1
    assert not gate.is_open and gate.decision is None
    graph.subscribed = both
    d = gate.check(11.5, both, graph)
    assert d.open and d.missing == () and d.waited_s == 1.5 and d.describe({}) == ''
    # open for good, with the decision that opened it (nothing asked any more)
    assert gate.check(12.0, {}, graph) is d and gate.decision is d and gate.is_open
    assert graph.asked == 2


def test_start_gate_opens_on_the_time_limit_naming_the_missing():
    gate = StartGate(['rostral', 'caudal', 'contra'], 2.0)
    graph = Graph({'rostral': True})
    assert not gate.check(5.0, {'rostral': True}, graph).open
    assert not gate.check(6.999, {'rostral': True}, graph).open
    assert graph.asked == 0
    # at the limit the graph is asked, so that the decision says who does not subscribe
    d = gate.check(7.0, {'rostral': True, 'contra': True}, graph)
    assert d.open and d.unheard == ('caudal',) and d.not_hearing == ('caudal', 'contra')
    assert d.waited_s == 2.0 and graph.asked == 1
    assert d.describe({'rostral': 'L1', 'caudal': 'L3', 'contra': 'R2'}) == (
        'L3 (caudal: not heard, does not subscribe), R2 (contra: does not subscribe)')
    # 0 s: open at the first check; a clock that went backwards waits no less
    assert StartGate(['contra'], 0.0).check(1.0, {}, Graph({})).open
    back = StartGate(['contra'], 1.0)
    back.check(5.0, {}, Graph({}))
    assert not back.check(4.0, {}, Graph({})).open
    with pytest.raises(ValueError, match='start wait'):
        StartGate(['contra'], -1.0)
    with pytest.raises(ValueError, match='start wait'):
        StartGate(['contra'], float('nan'))
