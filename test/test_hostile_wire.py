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

"""Hostile input on the wire: fuzzed ``LegState``, ``Twist``, ``FootContacts`` to a live leg.

One leg node (L2, three neighbours) runs in-process, in lockstep and in realtime mode; a
peer node publishes on its neighbours' state topics and on ``cmd_vel``, and listens to what
the leg publishes. Hypothesis draws the messages: each hostile one carries exactly one
defect (a NaN or infinite field, a phase that is neither STANCE nor SWING, a leg name that is
unknown or not the topic's, a position beyond ``POSITION_LIMIT_MM``, a tick beyond
``MAX_TICK``, a speed <= 0, a negative retracted distance, and in lockstep a tick that is
stale (before the last one used) or more than one tick ahead); the honest ones are random
but valid (any phase, positions anywhere within the limit, speeds up to 1e300 mm/s, and in
realtime ticks that jump and go backwards).

``FootContacts`` (hexapod/foot_contacts): each hostile report has one defect (arrays of
different lengths, an unknown or repeated leg name, a NaN, infinite or negative force, no
entry for the leg); the honest ones name any subset of the legs that holds the node's, in
any order, with any flags and forces from 0 to 1e300 N. The leg must reject exactly the
hostile ones, take every honest one (its own entry) and not move.

Every spin of the executor runs inside the test, so an exception in a callback fails it.
The number of examples is fixed (``EXAMPLES_*``), so the test time is bounded.

Sync without sleeps: DDS delivers one writer's messages in order and the leg handles them in
order, so after a batch the peer sends one marker per topic used (a ``LegState`` with phase
7, rejected as ``state_invalid``; a NaN ``Twist``) and waits until the leg's rejection count
has grown by the number of messages it must reject. A hostile message that was accepted
would leave the count short and fail the wait.

Mechanical bound of the published position (docs/MODEL.md, "The oscillator"): a stance leg
lifts off once ``x <= pep_limit_mm`` (and moves back by ``vr * dt`` in the tick that takes
it there), a swing leg touches down once ``x > AEP'``, where the AEP target is at most
``target_fixed_mm`` (mechanism 5: ``min(..., target_fixed_mm)``) and ``aep_mm`` for a front
leg. So ``pep_limit_mm - vr_max * dt <= x <= max(x0, aep_mm, target_fixed_mm) + vp * dt``,
with ``vr_max = max_speed_ratio * vp`` (the cmd_vel limit) and ``dt`` the longest tick
(``dt_s`` in lockstep, ``max(max_tick_s, 1 / rate_hz)`` in realtime).
"""

import functools
import math
import time
import traceback

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from hypothesis import given, HealthCheck, Phase, settings
from hypothesis import strategies as st
import pytest
from rcl_interfaces.msg import Log
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from coordinator_msgs.msg import FootContacts, LegState
from leg_controller import topics
from leg_controller.model.controller import MAX_TICK, POSITION_LIMIT_MM
from leg_controller.model.topology import LEGS, neighbours
from leg_controller.nodes.leg_node import REJECTIONS
from leg_controller.nodes.main import spin_until
from leg_controller.nodes.qos import COMMAND_QOS, DIAGNOSTICS_QOS, LEG_STATE_QOS, SIM_STATE_QOS
from leg_rig import leg_with_neighbour_peer  # noqa: I100,I201 - a helper of the tests

pytestmark = pytest.mark.node

LEG = 'L2'
ROLES = {role: leg for role, leg in neighbours(LEG).items() if leg is not None}
FLOAT_FIELDS = ('position', 'velocity', 'retraction_velocity', 'protraction_velocity',
                'retracted_distance', 'pep_threshold', 'aep_threshold')
EXAMPLES_LOCKSTEP = 150
EXAMPLES_REALTIME = 100
EXAMPLES_CONTACTS = 120
WAIT_S = 5.0

FINITE = st.floats(allow_nan=False, allow_infinity=False)
NON_FINITE = st.sampled_from([math.nan, math.inf, -math.inf])
SPEED = st.floats(min_value=0.0, max_value=1e300, exclude_min=True)


def fuzz_settings(examples):
    """Return the hypothesis settings of a fuzz test: ``examples`` fixed, derandomised."""
    return settings(max_examples=examples, deadline=None, database=None, derandomize=True,
                    phases=(Phase.explicit, Phase.generate),
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def wait_for(ex, condition, timeout_s=WAIT_S):
    """Spin ``ex`` until ``condition()`` (the one spin_until, with this file's limit)."""
    return spin_until(ex, condition, timeout_s, 0.005)


@st.composite
def valid_state(draw, leg, tick):
    """Return a LegState that a leg accepts (any values a validating receiver lets in)."""
    msg = LegState()
    msg.leg = leg
    msg.tick = tick
    msg.header.frame_id = f'leg_{leg}'
    msg.phase = draw(st.sampled_from([LegState.STANCE, LegState.SWING]))
    msg.position = draw(st.floats(min_value=-POSITION_LIMIT_MM, max_value=POSITION_LIMIT_MM))
    msg.velocity = draw(FINITE)
    msg.retraction_velocity = draw(SPEED)
    msg.protraction_velocity = draw(SPEED)
    msg.retracted_distance = draw(st.floats(min_value=0.0, max_value=1e300))
    msg.pep_threshold = draw(FINITE)
    msg.aep_threshold = draw(FINITE)
    return msg


CONTENT_DEFECTS = ('non_finite', 'phase', 'unknown_leg', 'wrong_leg', 'absurd_position',
                   'speed', 'retracted', 'absurd_tick')
TICK_DEFECTS = ('jump', 'stale')
"""A second copy of a held or just used tick is not among them: it stops a lockstep leg
(test/test_isolation.py)."""


@st.composite
def hostile_state(draw, leg, tick, lockstep=True):
    """Return (kind it must be rejected as, LegState with exactly that one defect).

    What is drawn does not depend on ``tick`` (hypothesis replays a choice sequence and must
    get the same draws): a stale tick is drawn as a fraction of ``tick - 1`` (``tick`` must
    be >= 2: tick ``tick - 1`` was just used, a copy of it would stop the leg).
    """
    defect = draw(st.sampled_from(CONTENT_DEFECTS + (TICK_DEFECTS if lockstep else ())))
    msg = draw(valid_state(leg, tick))
    kind = 'state_invalid'
    if defect == 'non_finite':
        setattr(msg, draw(st.sampled_from(FLOAT_FIELDS)), draw(NON_FINITE))
    elif defect == 'phase':
        msg.phase = draw(st.integers(2, 255))
    elif defect == 'unknown_leg':
        msg.leg = draw(st.text(st.characters(codec='utf-8', exclude_characters='\x00'),
                               max_size=12).filter(lambda s: s not in LEGS))
    elif defect == 'wrong_leg':
        msg.leg = draw(st.sampled_from([x for x in LEGS if x != leg]))
        kind = 'state_wrong_leg'
    elif defect == 'absurd_position':
        size = draw(st.floats(min_value=POSITION_LIMIT_MM, exclude_min=True,
                              allow_infinity=False))
        msg.position = size if draw(st.booleans()) else -size
    elif defect == 'speed':
        setattr(msg, draw(st.sampled_from(['retraction_velocity', 'protraction_velocity'])),
                draw(st.floats(max_value=0.0, allow_nan=False, allow_infinity=False)))
    elif defect == 'retracted':
        msg.retracted_distance = draw(st.floats(max_value=0.0, exclude_max=True,
                                                allow_infinity=False))
    elif defect == 'absurd_tick':
        msg.tick = draw(st.integers(MAX_TICK + 1, 2**64 - 1))
    elif defect == 'stale':
        msg.tick = int(draw(st.floats(0.0, 1.0, exclude_max=True)) * (tick - 1))
        kind = 'state_stale_tick'
    elif defect == 'jump':
        msg.tick = tick + 2 + draw(st.integers(0, MAX_TICK - 2**40))
        kind = 'state_tick_jump'
    return kind, msg


@st.composite
def valid_contacts(draw, leg):
    """Return a FootContacts report that ``leg`` accepts: its own entry among any others."""
    others = draw(st.lists(st.sampled_from([x for x in LEGS if x != leg]), unique=True))
    legs = draw(st.permutations(others + [leg]))
    msg = FootContacts()
    msg.legs = list(legs)
    msg.contact = draw(st.lists(st.booleans(), min_size=len(legs), max_size=len(legs)))
    msg.normal_force_n = draw(st.lists(st.floats(min_value=0.0, max_value=1e300),
                                       min_size=len(legs), max_size=len(legs)))
    return msg


CONTACT_DEFECTS = ('length', 'unknown_leg', 'repeated_leg', 'non_finite', 'negative',
                   'missing')


@st.composite
def hostile_contacts(draw, leg):
    """Return a FootContacts report with exactly one defect (rejected as invalid)."""
    defect = draw(st.sampled_from(CONTACT_DEFECTS))
    msg = draw(valid_contacts(leg))
    n = len(msg.legs)
    i = draw(st.integers(0, n - 1))
    if defect == 'length':
        field = draw(st.sampled_from(['contact', 'normal_force_n']))
        values = list(getattr(msg, field))
        extra = draw(st.integers(1, 3))
        grown = values + ([True] * extra if field == 'contact' else [1.0] * extra)
        setattr(msg, field, grown if draw(st.booleans()) or n == 0 else values[:-1])
    elif defect == 'unknown_leg':
        msg.legs[i] = draw(st.text(st.characters(codec='utf-8', exclude_characters='\x00'),
                                   max_size=12).filter(lambda s: s not in LEGS))
    elif defect == 'repeated_leg':
        msg.legs = list(msg.legs) + [msg.legs[i]]
        msg.contact = list(msg.contact) + [True]
        msg.normal_force_n = list(msg.normal_force_n) + [1.0]
    elif defect == 'non_finite':
        msg.normal_force_n[i] = draw(NON_FINITE)
    elif defect == 'negative':
        msg.normal_force_n[i] = draw(st.floats(max_value=0.0, exclude_max=True,
                                               allow_infinity=False))
    else:  # missing: the report has no entry for this leg
        keep = [j for j, name in enumerate(msg.legs) if name != leg]
        msg.legs = [msg.legs[j] for j in keep]
        msg.contact = [msg.contact[j] for j in keep]
        msg.normal_force_n = [msg.normal_force_n[j] for j in keep]
    return msg


def bad_twist():
    """Return a Twist whose linear.x or angular.z is not finite (the node must reject it)."""
    def build(x, z, which):
        t = Twist()
        t.linear.x, t.angular.z = (x, z) if which else (z, x)
        return t
    return st.builds(build, NON_FINITE, st.one_of(FINITE, NON_FINITE), st.booleans())


def good_twist():
    """Return a finite Twist (accepted; the speed it asks is limited by the node)."""
    def build(x, z):
        t = Twist()
        t.linear.x, t.angular.z = x, z
        return t
    return st.builds(build, FINITE, FINITE)


def recorded(failures):
    """Decorate a hypothesis example body so that its failures are appended to ``failures``.

    After a failure hypothesis runs the failing example again, but the live node has moved
    on, so that run fails differently ("flaky"); the first failure is the one that matters
    (:func:`run_reporting_first_failure`).
    """
    def wrap(example):
        @functools.wraps(example)
        def recording(*args, **kwargs):
            try:
                return example(*args, **kwargs)
            except Exception:  # noqa: B902 - recorded, then raised again
                failures.append(traceback.format_exc())
                raise
        return recording
    return wrap


def run_reporting_first_failure(test, failures):
    try:
        test()
    except Exception:  # noqa: B902
        if failures:
            pytest.fail('first failure:\n' + failures[0], pytrace=False)
        raise


def marker(leg):
    msg = LegState()
    msg.leg = leg
    msg.phase = 7
    return msg


class Rig:
    """The leg node, a peer with its neighbours' publishers and listeners, an executor."""

    def __init__(self, context, mode):
        # touch-down from contact on, so that the leg hears hexapod/foot_contacts (no
        # report arrives in the state tests: the contact is unknown, the threshold rules)
        self.node, self.peer, self.ex, self.pubs = leg_with_neighbour_peer(
            context, LEG, 'hostile_peer', mode, realtime_rate_hz=100.0,
            overrides=[Parameter('touchdown_from_contact', value=True)])
        self.cmd = self.peer.create_publisher(Twist, topics.CMD_VEL, COMMAND_QOS)
        self.contacts = self.peer.create_publisher(FootContacts, topics.FOOT_CONTACTS,
                                                   SIM_STATE_QOS)
        self.states = []
        self.diagnostics = []
        self.logs = []
        own = topics.state_topic(LEG)
        # A lockstep leg starts once its state topic has as many subscribers as neighbours.
        self.subs = [self.peer.create_subscription(LegState, own, self.states.append,
                                                   LEG_STATE_QOS)]
        self.subs += [self.peer.create_subscription(LegState, own, lambda _m: None,
                                                    LEG_STATE_QOS)
                      for _ in range(len(ROLES) - 1)]
        self.subs.append(self.peer.create_subscription(
            DiagnosticArray, topics.DIAGNOSTICS, self.diagnostics.append, DIAGNOSTICS_QOS))
        self.subs.append(self.peer.create_subscription(
            Log, '/rosout', self.logs.append,
            QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)))
        assert wait_for(self.ex, lambda: all(p.get_subscription_count() > 0
                                             for p in self.pubs.values())
                        and self.cmd.get_subscription_count() > 0
                        and self.contacts.get_subscription_count() > 0)
        self.checked = 0
        self.expected = {kind: 0 for kind in REJECTIONS}

    def close(self):
        self.ex.shutdown()
        self.node.destroy_node()
        self.peer.destroy_node()

    def bounds_mm(self):
        p = self.node.controller.params
        if self.node.mode == 'lockstep':
            dt = p.dt_s
        else:
            dt = 1.0 / self.node.get_parameter('rate_hz').value
            if self.node.has_parameter('max_tick_s'):  # a late tick may integrate this much
                dt = max(dt, self.node.get_parameter('max_tick_s').value)
        vr_max = self.node.get_parameter('max_speed_ratio').value * p.protraction_velocity_mm_s
        x0 = self.node.get_parameter('initial_position').value
        return (p.pep_limit_mm - vr_max * dt,
                max(x0, p.aep_mm, p.target_fixed_mm) + p.protraction_velocity_mm_s * dt)

    def send_one_by_one(self, items):
        """Realtime: publish ``[(role, msg, kind or None)]`` one at a time, each taken.

        A realtime leg may keep only the newest state per neighbour between two ticks, so a
        message is sent only after the one before it was taken: a hostile one once its
        rejection is counted (sent again after 3 ticks without, at most 5 times: the QoS
        may be best effort), a valid one after two of the leg's ticks.
        """
        for role, msg, kind in items:
            before = self.node.rejected
            for _attempt in range(5):
                ticks = len(self.states)
                self.pubs[role].publish(msg)
                if kind is None:
                    assert wait_for(self.ex, lambda: len(self.states) >= ticks + 2)
                    break
                # 3 ticks: 3 timer periods too (a paced leg that catches up publishes many
                # states in one callback, before it takes the next message)
                until = time.monotonic() + 3.0 / self.node.get_parameter('rate_hz').value
                if wait_for(self.ex, lambda: self.node.bad_messages > sum(before.values())
                            or (len(self.states) >= ticks + 3
                                and time.monotonic() >= until)):
                    if self.node.bad_messages > sum(before.values()):
                        break
            now = self.node.rejected
            got = {k: now[k] - before[k] for k in REJECTIONS if now[k] != before[k]}
            assert got == ({kind: 1} if kind else {}), (
                f'{msg} was counted as {got}, expected {kind}')
            if kind:
                self.expected[kind] += 1

    def send_and_sync(self, states, twists, kinds=()):
        """Publish ``[(role, msg)]`` and twists, then markers; wait until all are handled.

        ``kinds``: what the hostile ones among ``states`` and ``twists`` must be rejected
        as. Checked per batch (hypothesis may run a batch again after a failure).
        """
        expected = {kind: 0 for kind in REJECTIONS}
        for kind in kinds:
            expected[kind] += 1
        before = self.node.rejected
        for role, msg in states:
            self.pubs[role].publish(msg)
        for t in twists:
            self.cmd.publish(t)
        roles = sorted({role for role, _ in states})
        for role in roles:
            self.pubs[role].publish(marker(ROLES[role]))
        expected['state_invalid'] += len(roles)
        if twists:
            t = Twist()
            t.linear.x = math.nan
            self.cmd.publish(t)
            expected['cmd_vel_invalid'] += 1
        target = sum(before.values()) + sum(expected.values())

        def got():
            now = self.node.rejected
            return {kind: now[kind] - before[kind] for kind in REJECTIONS}
        assert wait_for(self.ex, lambda: self.node.bad_messages >= target), (
            f'the leg rejected {got()}, expected {expected}: a hostile message was '
            'accepted (or lost)')
        assert got() == expected
        for kind in REJECTIONS:
            self.expected[kind] += expected[kind]

    def check_published(self):
        """Every state published since the last check is finite and within the bounds."""
        low, high = self.bounds_mm()
        p = self.node.controller.params
        vp = p.protraction_velocity_mm_s
        ratios = (self.node.get_parameter('min_speed_ratio').value,
                  self.node.get_parameter('max_speed_ratio').value)
        for i in range(max(self.checked, 1), len(self.states)):
            step = self.states[i].tick - self.states[i - 1].tick
            if self.node.mode == 'lockstep':
                assert step == 1, 'a tick skipped'
            else:  # may repeat a tick while it waits for a neighbour, or join theirs
                assert step >= 0, 'the tick went back'
        for s in self.states[self.checked:]:
            assert s.leg == LEG
            for name in FLOAT_FIELDS:
                assert math.isfinite(getattr(s, name)), (name, s)
            assert low <= s.position <= high, (s.position, low, high)
            assert s.phase in (LegState.STANCE, LegState.SWING)
            assert s.retracted_distance >= 0.0
            assert ratios[0] * vp - 1e-9 <= s.retraction_velocity <= ratios[1] * vp + 1e-9
        self.checked = len(self.states)
        for inf in self.influences:
            for name in ('m1_caudal_mm', 'm2_caudal_mm', 'm3_rostral_mm', 'm1_contra_mm',
                         'm2_contra_mm', 'm4_contra_mm', 'pep_unclamped_mm'):
                assert math.isfinite(getattr(inf, name)), (name, inf)

    @property
    def influences(self):  # noqa: ANN201
        """Return the states a tick made: they carry the shifts the leg applied."""
        return [s for s in self.states if s.stepped]

    def check_reported(self):
        """/diagnostics carries the counts; /rosout has one warning per rejected kind."""
        def reported():
            for arr in self.diagnostics[-5:]:
                for status in arr.status:
                    if not status.hardware_id.endswith(f'leg_{LEG}'):  # (full name or not)
                        continue
                    values = {kv.key: kv.value for kv in status.values}
                    if values.get('bad_messages') == str(sum(self.expected.values())):
                        return values
            return None
        assert wait_for(self.ex, lambda: reported() is not None, 5.0), \
            'no /diagnostics with the final count'
        values = reported()
        for kind in REJECTIONS:
            assert values[f'rejected_{kind}'] == str(self.expected[kind]), kind

        def warnings(kind):
            return [m for m in self.logs if m.name == f'leg_{LEG}'
                    and f'rejected a message ({kind})' in m.msg]
        seen = [k for k in REJECTIONS if self.expected[k]]
        assert wait_for(self.ex, lambda: all(warnings(k) for k in seen), 5.0)
        for kind in REJECTIONS:
            assert len(warnings(kind)) == (1 if self.expected[kind] else 0), kind


@pytest.fixture
def lockstep_rig(context):
    rig = Rig(context, 'lockstep')
    yield rig
    rig.close()


@pytest.fixture
def realtime_rig(context):
    rig = Rig(context, 'realtime')
    yield rig
    rig.close()


def test_lockstep_leg_rejects_hostile_states_and_commands_without_changing(lockstep_rig):
    rig = lockstep_rig
    node = rig.node
    assert wait_for(rig.ex, lambda: len(rig.states) == 1), 'the leg did not publish tick 0'
    for tick in (0, 1):  # ticks 1 and 2 first, so that a stale tick (< 1) exists
        for role, leg in ROLES.items():
            rig.pubs[role].publish(LegState(leg=leg, tick=tick, position=1.0,
                                            retraction_velocity=50.0,
                                            protraction_velocity=100.0))
        assert wait_for(rig.ex, lambda: len(rig.states) == tick + 2), \
            f'the leg did not compute tick {tick + 1}'
    examples = []
    failures = []

    @fuzz_settings(EXAMPLES_LOCKSTEP)
    @given(data=st.data())
    @recorded(failures)
    def one_tick(data):
        # Everything is drawn before anything is sent: hypothesis may abandon an example
        # in the middle of its draws (too much data), and then nothing must have been sent.
        k = node.controller.state.tick
        order = data.draw(st.permutations(sorted(ROLES)))
        first = order[0]
        honest = {role: data.draw(valid_state(ROLES[role], k)) for role in order}
        hostile = data.draw(st.lists(
            st.sampled_from(sorted(ROLES)).flatmap(lambda role: st.tuples(
                st.just(role), hostile_state(ROLES[role], k))),
            min_size=1, max_size=8))
        twists = data.draw(st.lists(bad_twist(), max_size=3))
        good = data.draw(st.lists(good_twist(), max_size=2))
        kinds = [kind for _role, (kind, _msg) in hostile] + ['cmd_vel_invalid'] * len(twists)
        # One neighbour's honest state of tick k is held (a second copy of it would stop
        # the leg: test/test_isolation.py).
        rig.send_and_sync([(first, honest[first])], [])
        before = node.controller.state
        rig.send_and_sync([(role, msg) for role, (_kind, msg) in hostile], twists, kinds)
        assert node.controller.state == before  # nothing rejected changed the leg
        assert node.controller.state.tick == k
        # The other neighbours' honest states of tick k (and a good command): one tick.
        for t in good:
            rig.cmd.publish(t)
        for role in order[1:]:
            rig.pubs[role].publish(honest[role])
        assert wait_for(rig.ex, lambda: len(rig.states) == k + 2), \
            f'the leg did not compute tick {k + 1}'
        rig.check_published()
        examples.append(len(hostile) + len(twists))

    run_reporting_first_failure(one_tick, failures)
    assert len(examples) == EXAMPLES_LOCKSTEP
    assert node.controller.state.tick == EXAMPLES_LOCKSTEP + 2
    rig.check_reported()
    print(f'lockstep: {len(examples)} examples, {sum(examples)} hostile messages, '
          f'rejected {node.rejected}')


def test_realtime_leg_rejects_hostile_states_and_stays_within_limits(realtime_rig):
    rig = realtime_rig
    node = rig.node
    silent = 'caudal'  # this neighbour sends only hostile messages: it must stay absent
    honest = sorted(r for r in ROLES if r != silent)
    examples = []
    failures = []

    @fuzz_settings(EXAMPLES_REALTIME)
    @given(data=st.data())
    @recorded(failures)
    def one_batch(data):
        batch = []
        for _ in range(data.draw(st.integers(1, 6))):
            role = data.draw(st.sampled_from(sorted(ROLES)))
            # Ticks that jump and go back (beyond MAX_TICK: rejected as invalid).
            tick = data.draw(st.integers(0, MAX_TICK))
            if role == silent or data.draw(st.booleans()):
                kind, msg = data.draw(hostile_state(ROLES[role], tick, lockstep=False))
            else:
                kind, msg = None, data.draw(valid_state(ROLES[role], tick))
            batch.append((role, msg, kind))
        twists = data.draw(st.lists(bad_twist(), max_size=3))
        good = data.draw(st.lists(good_twist(), max_size=2))
        # (everything drawn before anything is sent, as in the lockstep test)
        for t in good:
            rig.cmd.publish(t)
        rig.send_one_by_one(batch)
        start = len(rig.states)
        rig.send_and_sync([], twists, ['cmd_vel_invalid'] * len(twists))
        assert wait_for(rig.ex, lambda: len(rig.states) >= start + 2)  # still publishing
        rig.check_published()
        examples.append(sum(1 for _r, _m, kind in batch if kind) + len(twists))

    run_reporting_first_failure(one_batch, failures)
    assert len(examples) == EXAMPLES_REALTIME
    rig.check_reported()
    assert rig.influences, 'no influence published'
    assert not any(inf.caudal_present for inf in rig.influences), \
        'a neighbour that sent only rejected states was taken as present'
    assert any(getattr(inf, f'{honest[0]}_present') for inf in rig.influences)
    print(f'realtime: {len(examples)} examples, {sum(examples)} hostile messages, '
          f'rejected {node.rejected}')


def test_leg_rejects_hostile_foot_contacts_and_takes_honest_ones(lockstep_rig):
    rig = lockstep_rig
    node = rig.node
    assert wait_for(rig.ex, lambda: len(rig.states) == 1), 'the leg did not publish tick 0'
    start = node.controller.state
    examples = []
    failures = []

    @fuzz_settings(EXAMPLES_CONTACTS)
    @given(data=st.data())
    @recorded(failures)
    def one_batch(data):
        hostile = data.draw(st.lists(hostile_contacts(LEG), min_size=1, max_size=8))
        honest = data.draw(st.lists(valid_contacts(LEG), min_size=1, max_size=3))
        before, reports = node.rejected, node.contacts.reports
        for msg in hostile:
            rig.contacts.publish(msg)
        target = before['foot_contacts_invalid'] + len(hostile)
        assert wait_for(rig.ex, lambda: node.rejected['foot_contacts_invalid'] >= target), \
            'a hostile FootContacts was accepted (or lost)'
        now = node.rejected
        assert {k: now[k] - before[k] for k in REJECTIONS if now[k] != before[k]} == {
            'foot_contacts_invalid': len(hostile)}
        assert node.contacts.reports == reports  # none of them was taken
        for msg in honest:
            rig.contacts.publish(msg)
        assert wait_for(rig.ex, lambda: node.contacts.reports == reports + len(honest)), \
            'an honest FootContacts was rejected (or lost)'
        assert node.rejected == now
        last = honest[-1]
        own = bool(last.contact[list(last.legs).index(LEG)])
        clock_s = node.get_clock().now().nanoseconds * 1e-9
        assert node.contacts.contact(clock_s) in (own, None)  # None: stale under load
        rig.expected['foot_contacts_invalid'] += len(hostile)
        examples.append(len(hostile))

    run_reporting_first_failure(one_batch, failures)
    assert len(examples) == EXAMPLES_CONTACTS
    assert node.controller.state == start  # contacts alone never move a lockstep leg
    rig.check_reported()
    print(f'foot contacts: {len(examples)} examples, {sum(examples)} hostile reports')
