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

"""``leg_node``: one leg of the hexapod, one relaxation oscillator, one ROS 2 node.

The node ``leg_<ID>`` publishes its state on ``legs/<ID>/state``
(``coordinator_msgs/msg/LegState``, with the threshold shifts each mechanism contributed in
the tick that made it), and subscribes only to the state topics of its (at most three)
neighbours. Topic names are relative (:mod:`leg_controller.topics`): a leg started in
namespace ``/robot1`` hears only the legs of that namespace. This module is wiring only:
the model is :class:`leg_controller.model.LegController`, the two drivers (parameter
``mode``) are pure classes, and :func:`main` goes through
:func:`leg_controller.nodes.main.run_node`.

- ``lockstep`` (:class:`~leg_controller.runtime.lockstep.LockstepDriver`): no clock; tick k
  is computed as soon as the neighbours' states of tick k-1 are in; six lockstep nodes
  equal :func:`leg_controller.model.simulate` (``synchronous`` order) bit for bit. Header
  stamps are simulated time ``tick * dt_s``.
- ``realtime`` (:class:`~leg_controller.runtime.realtime.RealtimeDriver`): a timer at
  ``rate_hz`` on the node's clock (``use_sim_time`` works); ticks are ``1 / rate_hz`` long
  (a params file whose ``dt_s`` differs is refused), use the latest neighbour states and
  stay at most ``max_lead_ticks`` ahead of every present neighbour; a neighbour silent for
  ``neighbour_timeout_s`` is absent (neutral) and reported on ``/diagnostics`` at once. At
  start (and so after a restart) the leg publishes its initial state at once but steps only
  once it is coupled both ways, or after ``start_wait_s``. Header stamps: the node clock's
  time when the tick was taken.

One publisher per neighbour topic: a second one (another graph on the same domain and
namespace) is reported on ``/diagnostics`` (level WARN, ``<role>_publishers``) and logged.
In lockstep a second copy of a neighbour's tick stops the leg: it logs an error naming the
neighbour, the tick and what differed, reports it (level ERROR) and the process exits with
:data:`EXIT_TICK_CONFLICT`. In realtime repeated ticks are normal (a restarted neighbour
counts from 0 again), so there only the publisher count tells.

Walking speed: ``geometry_msgs/Twist`` on ``cmd_vel`` (:mod:`leg_controller.model.command`):
in model units, or with ``cmd_vel_description_file`` the robot's body velocity
(:func:`leg_controller.kinematics.body_twist.twist_geometry`). Foot contact: with
``touchdown_from_contact`` the leg uses its own entry of ``hexapod/foot_contacts``
(:mod:`leg_controller.model.contact`); a report older than ``contact_timeout_s`` is stale
and the leg falls back to the AEP threshold; a stance contact loss is counted and logged.
"""

import sys
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from rcl_interfaces.msg import SetParametersResult
from rclpy.duration import Duration
from rclpy.exceptions import ParameterUninitializedException
from rclpy.parameter import Parameter

from coordinator_msgs.msg import FootContacts, LegState
from leg_controller.kinematics.body_twist import twist_geometry
from leg_controller.kinematics.description import load_description
from leg_controller.model.command import retraction_from_twist
from leg_controller.model.contact import ContactWatch
from leg_controller.model.controller import LegController, LegSnapshot, StepResult
from leg_controller.model.params import ParameterError, Params, SPECS
from leg_controller.model.topology import LEGS, neighbours
from leg_controller.nodes.conversions import diagnostic_array, snapshot_from_cdr, snapshot_to_cdr
from leg_controller.nodes.descriptors import declare_table
from leg_controller.nodes.main import (
    check_params_file, EXECUTORS, make_executor, parameter_argument, params_files,
    parse_node_options, resolve_executor, run_node)
from leg_controller.nodes.polling import PolledCallbackGroup, PollingNode, take_pending
from leg_controller.nodes.qos import (
    COMMAND_QOS, DIAGNOSTICS_QOS, FOOT_CONTACTS_INPUT_QOS, LEG_STATE_QOS, lockstep_publisher_qos,
    REALTIME_NEIGHBOUR_QOS, realtime_publisher_qos)
from leg_controller.nodes.transport import use_transport
from leg_controller.runtime.leg import (
    changed_parameters, cmd_vel_description, leg_report, LegContacts, LogLine, REJECTIONS,
    speed_ratios, tick_log)
from leg_controller.runtime.lockstep import LockstepDriver
from leg_controller.runtime.multihost import lockstep_waiting_message
from leg_controller.runtime.realtime import realtime_dt_s, RealtimeDriver
from leg_controller.runtime.scheduling import PublisherWatch
from leg_controller.tables import (
    LEG_DEPRECATED_DESCRIPTION_FILE, leg_node_defaults, LEG_NODE_OWN_SPECS, LEG_NODE_SPECS,
    read_only_names)
from leg_controller.topics import CMD_VEL, DIAGNOSTICS, FOOT_CONTACTS, state_topic

__all__ = ['EXECUTORS', 'LegControllerNode', 'main', 'make_executor', 'REJECTIONS']
"""``EXECUTORS`` and ``make_executor`` live in :mod:`leg_controller.nodes.main`,
``REJECTIONS`` in :mod:`leg_controller.runtime.leg` (kept here for callers of 0.2.0)."""

EXIT_TICK_CONFLICT = 3
"""Exit status of a lockstep leg stopped by a second copy of a neighbour's tick."""
WAIT_LOG_PERIOD_S = 5.0
"""Lockstep: a leg that made no progress for this long logs what it still waits for (s)."""
FLUSH_TIMEOUT_S = 10.0
"""Longest wait at exit for the reliable subscribers to acknowledge (see ``flush``)."""
STOPPED_AT = 'stopped at tick'
"""What the leg logs when it ends, followed by its last tick (tools read it from the log)."""
READ_ONLY = read_only_names(LEG_NODE_SPECS)
"""Parameters fixed at start (their descriptors say ``read_only``)."""


def _node_name(leg: str) -> str:
    return f'leg_{leg}'


class LegControllerNode(PollingNode):
    """One leg controller node (see the module docstring).

    Args:
        leg: which leg; default from the ``leg`` parameter (``--ros-args -p leg:=L1``).
        **kwargs: passed to ``rclpy.node.Node`` (e.g. ``parameter_overrides``, ``context``).

    Raises:
        ParameterError: a parameter value is invalid (names the parameter and the range).

    """

    def __init__(self, leg: Optional[str] = None, **kwargs: Any) -> None:
        super().__init__(_node_name(leg) if leg else 'leg_node', **kwargs)
        values = self._declare_and_read(leg)
        leg = self._leg
        self._roles = {r: n for r, n in neighbours(leg).items() if n is not None}
        self._controller = LegController(leg, self._params, float(values['initial_position']),
                                         int(values['initial_phase']) == 1)
        self._rejected = {kind: 0 for kind in REJECTIONS}
        self._speed_clamped = False
        self._stopped = False
        # why a lockstep leg stopped on a second copy of a neighbour's tick (None: it did not)
        self.failure: Optional[str] = None
        self._publisher_watch = PublisherWatch(list(self._roles))
        self._published = {'states': 0, 'steps': 0}
        realtime = self._mode == 'realtime'
        self._lockstep = None if realtime else LockstepDriver(
            self._controller, self._roles, int(values['max_ticks']), self._step)
        self._realtime = RealtimeDriver(
            self._controller, self._roles, rate_hz=self._rate_hz,
            max_lead=int(values['max_lead_ticks']), max_steps=int(values['max_steps_per_tick']),
            join_after_s=float(values['join_after_s']),
            neighbour_timeout_s=float(values['neighbour_timeout_s']),
            start_wait_s=float(values['start_wait_s']), step=self._step) if realtime else None
        self._start_subscribers = int(values['start_subscribers'])
        # lockstep: the writer keeps a whole run for a recorder that lags; realtime: the
        # last seconds for a recorder that discovers this leg late (see qos.py)
        pub_qos = (realtime_publisher_qos(self._rate_hz) if realtime
                   else lockstep_publisher_qos(int(values['max_ticks'])))
        self._state_pub = self.create_publisher(LegState, state_topic(leg), pub_qos)
        self._diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS, DIAGNOSTICS_QOS)
        # Realtime ticks take the neighbours' states themselves (see nodes/polling.py);
        # lockstep ticks are driven by their arrival.
        group = PolledCallbackGroup() if realtime else None
        self._subs = {
            role: self.create_subscription(LegState, state_topic(n),
                                           lambda data, role=role: self._on_neighbour(role, data),
                                           REALTIME_NEIGHBOUR_QOS if realtime else LEG_STATE_QOS,
                                           callback_group=group, raw=True)
            for role, n in self._roles.items()}
        self._cmd_sub = self.create_subscription(Twist, CMD_VEL, self._on_cmd_vel, COMMAND_QOS)
        self._contacts = LegContacts(leg, float(values['contact_timeout_s']))
        # Only a leg that uses them hears the contacts (the flag is fixed at start).
        self._contact_sub = (self.create_subscription(
            FootContacts, FOOT_CONTACTS, self._on_foot_contacts, FOOT_CONTACTS_INPUT_QOS)
            if self._params.touchdown_from_contact else None)
        self._timers = [self.create_timer(1.0, self._publish_diagnostics)]
        if realtime:
            self._timers.append(self.create_timer(1.0 / self._rate_hz, self._on_tick))
        else:
            self._start_timer = self.create_timer(0.02, self._try_start)
            self._timers += [self._start_timer,
                             self.create_timer(WAIT_LOG_PERIOD_S, self._log_waiting)]
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.add_post_set_parameters_callback(self._on_parameters_set)
        self.get_logger().info(
            f'leg {leg} ({self._mode}), neighbours '
            f'{", ".join(f"{r}={n}" for r, n in self._roles.items())}, start at '
            f'{float(values["initial_position"]):.3f} mm '
            f'{"swing" if int(values["initial_phase"]) else "stance"}')

    # ------------------------------------------------------------------ parameters
    def _declare_and_read(self, leg: Optional[str]) -> Dict[str, Any]:
        """Declare the table; set the leg, mode, rate, model and cmd_vel limits; return it."""
        leg_value = declare_table(self, {'leg': LEG_NODE_SPECS['leg']}, {'leg': leg or ''})['leg']
        if leg and leg_value != leg:
            raise ParameterError(f"parameter 'leg' = {leg_value!r} contradicts the node "
                                 f'created for {leg}')
        self._leg = str(leg_value)
        defaults = leg_node_defaults(self._leg)
        values = declare_table(self, {k: v for k, v in LEG_NODE_OWN_SPECS.items() if k != 'leg'},
                               defaults)
        self._mode = str(values['mode'])
        self._rate_hz = float(values['rate_hz'])
        if self._mode == 'realtime':  # the default is the tick: another value was given
            defaults['dt_s'] = realtime_dt_s(self._rate_hz)
        values.update(declare_table(self, SPECS, defaults))
        if self._mode == 'realtime':
            values['dt_s'] = realtime_dt_s(self._rate_hz, values['dt_s'])
        self._ratios = speed_ratios(values['min_speed_ratio'], values['max_speed_ratio'])
        path, deprecated = cmd_vel_description(str(values['cmd_vel_description_file']),
                                               str(values[LEG_DEPRECATED_DESCRIPTION_FILE]),
                                               LEG_DEPRECATED_DESCRIPTION_FILE)
        if deprecated:
            self.get_logger().warning(deprecated)
        self._twist_geometry = (twist_geometry(load_description(path), self._leg) if path
                                else None)
        self._params = Params.from_mapping({k: values[k] for k in SPECS})
        return values

    def _after_change(self, params: List[Parameter]) -> Tuple[Params, Tuple[float, float]]:
        return changed_parameters(self._params, self._ratios,
                                  [(p.name, p.value) for p in params], LEG_NODE_SPECS)

    def _on_set_parameters(self, params: List[Parameter]) -> SetParametersResult:
        """Validate a run-time change (rclpy has refused read-only ones already)."""
        try:
            self._after_change(params)
        except ParameterError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _on_parameters_set(self, params: List[Parameter]) -> None:
        """Apply a validated run-time change to the controller and the cmd_vel limits."""
        candidate, self._ratios = self._after_change(params)
        names = {p.name for p in params}
        if candidate is not self._params:
            self._params = candidate
            self._controller.set_params(candidate)
            if names & {'retraction_ratio', 'retraction_scale'}:
                self._controller.set_retraction_velocity(
                    candidate.retraction_velocity_mm_s(self._leg))
        self.get_logger().info(
            'parameters changed: ' + ', '.join(f'{p.name}={p.value!r}' for p in params))

    def stop(self) -> None:
        """Stop ticking and publishing (the node stays valid until it is destroyed)."""
        self._stopped = True
        if self._lockstep is not None:
            self._lockstep.stop()
        for timer in self._timers:
            timer.cancel()

    def flush(self, timeout_s: float = FLUSH_TIMEOUT_S) -> bool:
        """Wait until every reliable subscriber acknowledged what this leg published.

        Returns as soon as all have (at once, normally). The limit must outlast one repair
        round of the reliable protocol: over UDP a lost datagram is sent again only after
        the writer's next heartbeat, every 3 s by Fast DDS's default (``heartbeatPeriod``),
        so a leg that left after 2 s could take the last states of a run with it before the
        recorder had them.
        """
        return bool(self._state_pub.wait_for_all_acked(Duration(seconds=timeout_s)))

    # -------------------------------------------------------------------- topics
    @property
    def mode(self) -> str:
        """Return ``lockstep`` or ``realtime``."""
        return self._mode

    @property
    def controller(self) -> LegController:
        """Return this leg's model-core controller."""
        return self._controller

    @property
    def rejected(self) -> Dict[str, int]:
        """Return the number of rejected messages per kind (see :data:`REJECTIONS`)."""
        return dict(self._rejected)

    @property
    def contacts(self) -> ContactWatch:
        """Return this leg's foot-contact input (reports, staleness, contact losses)."""
        return self._contacts.watch

    @property
    def published(self) -> Dict[str, int]:
        """Return how many ``states`` this leg has published, and how many of them ``steps``.

        A step is a state a model tick made (``LegState.stepped``); the others are tick 0
        and the repeats of a waiting leg.
        """
        return dict(self._published)

    @property
    def bad_messages(self) -> int:
        """Return the number of rejected messages of all kinds."""
        return sum(self._rejected.values())

    def _reject(self, kind: str, detail: str) -> None:
        """Count a rejected message; log only the first of each kind."""
        self._rejected[kind] += 1
        if self._rejected[kind] == 1:
            self.get_logger().warning(
                f'rejected a message ({kind}): {detail}; further ones of this kind are only '
                f'counted (/diagnostics: rejected_{kind})')

    def _publish(self, snapshot: LegSnapshot, result: Optional[StepResult],
                 now_ns: Optional[int] = None) -> None:
        """Publish a state (with the shifts of the step that made it) as CDR bytes.

        Stamps: in lockstep the simulated time ``tick * dt_s``; in realtime ``now_ns``, the
        time the tick was taken. No message object is filled in for rclpy to convert
        (:func:`~leg_controller.nodes.conversions.snapshot_to_cdr`: about a tenth of a
        realtime leg's main thread in a profile).
        """
        if self._lockstep is not None:
            stamp_ns = int(round(snapshot.tick * self._params.dt_s * 1e9))
        else:
            stamp_ns = self.get_clock().now().nanoseconds if now_ns is None else now_ns
        self._state_pub.publish(snapshot_to_cdr(snapshot, stamp_ns, result))
        self._published['states'] += 1
        if result is not None:
            self._published['steps'] += 1

    def _publish_steps(self, steps: Sequence[StepResult], now_ns: Optional[int] = None) -> None:
        for result in steps:
            self._publish(result.state, result, now_ns)

    def _on_neighbour(self, role: str, data: bytes, now_s: Optional[float] = None) -> None:
        """Take a neighbour's serialized state (realtime: ``now_s`` is the tick's time).

        The subscriptions are raw: the state is read in place from the CDR bytes
        (:func:`~leg_controller.nodes.conversions.snapshot_from_cdr`), with the checks of a
        deserialized message, at a third of the cost.
        """
        expected = self._roles[role]
        try:
            snap, stamp_s = snapshot_from_cdr(data)
        except ValueError as exc:
            self._reject('state_invalid', f'on the state topic of {expected}: {exc}')
            return
        if snap.leg != expected:
            self._reject('state_wrong_leg', f'a LegState of {snap.leg} on the state topic of '
                         f'{expected}')
            return
        if self._realtime is not None:
            self._realtime.heard(role, snap, self._now_s() if now_s is None else now_s,
                                 stamp_s)
            return
        if self._lockstep is None:  # not reached: a leg has one of the two drivers
            return
        offered = self._lockstep.offer(role, snap)
        if offered.rejected is not None:
            self._reject(*offered.rejected)
        if offered.conflict is not None:  # stop for good, saying why
            self.failure = (f'{offered.conflict}; stopped at tick '
                            f'{self._controller.state.tick} (choose another ROS_DOMAIN_ID or '
                            'namespace for one of the graphs)')
            self.get_logger().error(self.failure)
            self._publish_diagnostics()
            self.stop()
        self._publish_steps(offered.steps)

    def _try_start(self) -> None:
        """Lockstep: publish tick 0 once every neighbour (and extra subscriber) is matched."""
        if self._lockstep is None or self._lockstep.started:  # a lockstep timer only
            return
        wanted = len(self._roles) + self._start_subscribers
        if self._state_pub.get_subscription_count() < wanted:
            return
        if any(s.get_publisher_count() < 1 for s in self._subs.values()):
            return
        self._start_timer.cancel()
        self._publish(self._controller.state, None)
        self._publish_steps(self._lockstep.start())

    def _log_waiting(self) -> None:
        """Lockstep: log what this leg waits for, when it made no progress for a period."""
        if self._lockstep is None:  # a lockstep timer only
            return
        missing = self._lockstep.stalled()
        if missing is None:
            return
        started = self._lockstep.started
        neighbours = [(self._roles[role], sub.topic_name, sub.get_publisher_count(),
                       role not in missing) for role, sub in self._subs.items()]
        subscribers = [
            (self._state_pub.topic_name, self._state_pub.get_subscription_count(),
             len(self._roles) + self._start_subscribers, 'neighbours, monitor(s), recorder')]
        message = lockstep_waiting_message(started, self._controller.state.tick, neighbours,
                                           subscribers)
        if message:
            self.get_logger().warning(message)

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_tick(self) -> None:
        """Realtime: one timer callback of the driver with the latest neighbour states."""
        if self._realtime is None:  # a realtime timer only
            return
        now_ns = self.get_clock().now().nanoseconds  # the tick's time, read once
        now = now_ns * 1e-9
        for role, sub in self._subs.items():
            # the history holds the newest state only: one take, not a second empty one
            for data, _info in take_pending(sub, REALTIME_NEIGHBOUR_QOS.depth):
                self._on_neighbour(role, data, now)
        tick = self._realtime.tick(now, self._hears_me)
        if tick.first:
            self._publish(self._controller.state, None, now_ns)
        self._log(tick_log(tick, self._roles, self._realtime, now))
        self._publish_steps(tick.steps, now_ns)
        if tick.heartbeat:
            # waiting for a neighbour: say "still at this tick", so that this leg's own
            # neighbours do not take it for absent while it waits
            self._publish(self._controller.state, None, now_ns)
        if tick.changes:
            self._publish_diagnostics()  # a change is reported at once, not within 1 s

    def _hears_me(self) -> Dict[str, bool]:
        """Return, per role, whether that neighbour's node subscribes to this leg's state."""
        ns = self.get_namespace()
        nodes = {(i.node_namespace, i.node_name)
                 for i in self.get_subscriptions_info_by_topic(self._state_pub.topic_name)}
        return {role: (ns, _node_name(leg)) in nodes for role, leg in self._roles.items()}

    def _log(self, lines: Sequence[LogLine]) -> None:
        # one call site per severity: rclpy refuses a second severity at the same call site
        for level, text in lines:
            if level == 'warning':
                self.get_logger().warning(text)
            else:
                self.get_logger().info(text)

    def _on_foot_contacts(self, msg: FootContacts) -> None:
        try:
            self._contacts.heard(msg.legs, msg.contact, msg.normal_force_n, self._now_s())
        except ValueError as exc:
            self._reject('foot_contacts_invalid', str(exc))

    def _step(self, states: Mapping[str, Optional[LegSnapshot]]) -> StepResult:
        """Compute one tick with this leg's foot contact (logging freshness and losses)."""
        contact, lines = self._contacts.for_tick(self._controller.state, self._now_s())
        self._log(lines)
        return self._controller.step(states, contact=contact)

    def _on_cmd_vel(self, msg: Twist) -> None:
        try:
            cmd = retraction_from_twist(self._params, self._leg, float(msg.linear.x),
                                        float(msg.angular.z), *self._ratios,
                                        self._twist_geometry)
        except ParameterError as exc:
            self._reject('cmd_vel_invalid', str(exc))
            return
        if cmd.clamped:
            self.get_logger().warning(
                f'cmd_vel asks {cmd.requested_mm_s:.1f} mm/s for {self._leg}; limited to '
                f'{cmd.retraction_velocity_mm_s:.1f} mm/s (speed ratio '
                f'{self._ratios[0]}..{self._ratios[1]})', throttle_duration_sec=5.0)
        self._speed_clamped = cmd.clamped
        self._controller.set_retraction_velocity(cmd.retraction_velocity_mm_s)

    def _check_publishers(self) -> List[str]:
        """Count the publishers of each neighbour topic; log the changes; return the crowded.

        Called with the diagnostics (1 Hz), not per tick: a second graph is there for good.
        """
        changes = self._publisher_watch.update(
            {role: sub.get_publisher_count() for role, sub in self._subs.items()})
        for role, n, many in changes:
            topic = self._subs[role].topic_name
            if many:
                names = sorted(f'{i.node_namespace.rstrip("/")}/{i.node_name}'
                               for i in self.get_publishers_info_by_topic(topic))
                self.get_logger().warning(
                    f'{n} publishers on {topic}, the state topic of {role} neighbour '
                    f'{self._roles[role]} ({", ".join(names)}): another graph on this ROS '
                    "domain and namespace? Its states mix with the neighbour's")
            else:
                self.get_logger().info(f'{topic} has {n} publisher(s) again')
        return self._publisher_watch.crowded()

    def _publish_diagnostics(self) -> None:
        crowded = self._check_publishers()
        report = leg_report(
            mode=self._mode, state=self._controller.state, roles=self._roles,
            started=(self._realtime or self._lockstep).started,  # type: ignore[union-attr]
            realtime=self._realtime, failure=self.failure, crowded=crowded,
            publishers=self._publisher_watch.counts(), speed_limited=self._speed_clamped,
            touchdown_from_contact=self._params.touchdown_from_contact,
            contacts=self._contacts, contact_touchdowns=self._controller.contact_touchdowns,
            published=self._published, rejected=self._rejected, now_s=self._now_s())
        self._diag_pub.publish(diagnostic_array(
            self.get_clock().now().to_msg(), f'leg_controller: leg_{self._leg}',
            self.get_fully_qualified_name(), report.warn, report.message, report.values,
            error=report.error))


def leg_from_arguments(argv: Sequence[str]) -> Optional[str]:
    """Return the leg given as ``-p leg:=ID`` (or ``--param leg:=ID``) in ``argv``, if any.

    The node is named ``leg_<ID>`` from its creation on (so params-file sections and
    ``ros2 node list`` use that name); a ``-r __node:=...`` remap still wins.
    """
    return parameter_argument(argv, 'leg')


def _make_node(argv: Sequence[str]) -> LegControllerNode:
    leg = leg_from_arguments(argv)
    if leg is not None and leg not in LEGS:
        raise ParameterError(f"parameter 'leg' = {leg!r} is invalid; allowed: one of "
                             f'{", ".join(LEGS)}')
    node = LegControllerNode(leg)
    for path in params_files(argv):
        check_params_file(path, node, 'a leg')
    return node


def _finish(node: LegControllerNode) -> None:
    """Let reliable subscribers (the recorder) take the last messages before leaving."""
    node.stop()
    if not node.flush():
        node.get_logger().warning(
            f'not every reliable subscriber acknowledged within {FLUSH_TIMEOUT_S:g} s: '
            'the last states may be missing there')
    node.get_logger().info('{stopped} {tick}: published {states} states ({steps} steps), '
                           'last tick {tick}'.format(stopped=STOPPED_AT,
                                                     tick=node.controller.state.tick,
                                                     **node.published))


def main(args: Optional[List[str]] = None) -> int:
    """Run one leg node until SIGINT/SIGTERM; exit 1 with a message on an invalid parameter.

    Exits :data:`EXIT_TICK_CONFLICT` when a lockstep neighbour's tick came twice.
    """
    argv = list(sys.argv if args is None else args)
    options = parse_node_options('leg_node', 'One leg of the hexapod.', argv)
    use_transport(options.transport)
    return run_node('leg_node', lambda: _make_node(argv), args,
                    errors=(ParameterError, ParameterUninitializedException),
                    executor=resolve_executor(options.executor),
                    done=lambda node: node.failure is not None, finish=_finish,
                    exit_status=lambda node: EXIT_TICK_CONFLICT
                    if node is not None and node.failure is not None else 0)


if __name__ == '__main__':
    sys.exit(main())
