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

"""The ``recorder`` node: serialized messages of the graph into a rosbag2-compatible bag.

Topics whose names match one of the ``topics`` glob patterns (``*`` matches within one name
segment, ``**`` across segments; relative patterns are resolved in the recorder's namespace,
as topic names are, so by default a recorder in ``/robot1`` records ``/robot1/legs/*/state``,
``/robot1/cmd_vel``, ``/robot1/hexapod/**`` and the absolute
``/diagnostics``) are found by a discovery timer and subscribed with raw
(serialized) subscriptions, once the topic has a publisher, with the history of
:data:`leg_controller.nodes.qos.RECORDER_QOS` and reliability and durability adapted to the
publishers' offers as rosbag2 does (:func:`adapt_request_to_offers`). The subscriptions are
polled (:mod:`leg_controller.nodes.polling`): every ``poll_period_s`` a timer takes what
arrived on each of them, instead of one executor wake-up per message. Each message's bytes,
its log time and the publisher's source timestamp (publish time) go to a
:class:`~leg_controller.bag.writer.BagWriter`; a failure is logged and counted, never raised.
Log time is when the message was received (rmw's receive timestamp, system clock), or the
node's clock at the take when that clock is simulated time (``use_sim_time``).
The offered QoS of the publishers present when a topic is first subscribed is stored in the
bag, in rosbag2's format.

Status: a ``diagnostic_msgs/DiagnosticArray`` on ``/diagnostics`` every
:data:`STATUS_PERIOD_S` with one ``DiagnosticStatus`` named ``recorder`` (hardware_id = the
node's full name) whose key/values are: one entry per recorded topic (key = topic name,
value = messages written), ``total``, ``errors``, ``bag`` (the bag directory), and for
each recorded topic of type ``coordinator_msgs/msg/LegState`` the live progress of that leg,
key ``phases <topic>`` (:data:`~leg_controller.runtime.progress.STATUS_KEY_PREFIX`), value
the leg's first state, the states at which its phase changed and its newest state as
:meth:`leg_controller.runtime.progress.PhaseRecord.encode` writes them (``hexapod run`` shows
its progress from these, so that it need not subscribe to every state itself). The recorder
does not record its own status messages (``/diagnostics`` messages whose statuses all come
from this node are skipped). Tools wait on these counts before stopping the recorder.

Stopping: SIGINT and SIGTERM (they end the spin loop between spins, see
:mod:`leg_controller.runtime.signals`) both end in :meth:`Recorder.destroy_node`, which
closes the bag (last chunk, summary, footer, final ``metadata.yaml``). After SIGKILL the
bag holds every chunk closed until then (at most ``chunk_duration_s + flush_period_s`` of
data is lost); repair it with ``hexapod recover``. When the bag cannot be written (a full
disk), the recorder closes it with its complete chunks
(:meth:`~leg_controller.bag.writer.BagWriter.close_after_error`), reports that on
``/diagnostics`` and stderr and exits with code 1.
"""

from datetime import datetime
import importlib
import sys
from typing import Any, Dict, List, Optional, Sequence, Set

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import InvalidParameterValueException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message

from leg_controller.bag.qos_yaml import profile_to_dict
from leg_controller.bag.writer import BagWriter
from leg_controller.nodes.conversions import leg_state_progress
from leg_controller.nodes.descriptors import declare_table
from leg_controller.nodes.main import run_node
from leg_controller.nodes.polling import PolledCallbackGroup, take_pending
from leg_controller.nodes.qos import DIAGNOSTICS_QOS, RECORDER_QOS
from leg_controller.runtime.progress import PhaseRecord, STATUS_KEY_PREFIX
from leg_controller.tables import RECORDER_SPECS
from leg_controller.topics import DIAGNOSTICS, glob_to_regex, resolve

DEFAULT_TOPICS = list(RECORDER_SPECS['topics'].default)
"""Topics recorded by default (glob patterns; relative ones in the recorder's namespace)."""

STATUS_NAME = 'recorder'
"""Name of the recorder's DiagnosticStatus."""

STATUS_PERIOD_S = 0.5
"""Period of the status on ``/diagnostics`` (s)."""

DISCOVERY_PERIOD_S = 0.2
"""Period of the topic discovery timer (s)."""

LEG_STATE_TYPE = 'coordinator_msgs/msg/LegState'
"""Topics of this type also feed the live progress (``phases <topic>`` in the status)."""

POLL_PERIOD_S = RECORDER_SPECS['poll_period_s'].default
"""Default period of taking the messages that arrived (s); at most ``RECORDER_QOS.depth``
messages can wait per topic, so a topic may carry up to ``depth / period`` messages/s."""


def parse_custom_data(entries: Sequence[str]) -> Dict[str, str]:
    """Return ``key=value`` strings as a dict; raise ``ValueError`` naming a bad entry."""
    result: Dict[str, str] = {}
    for entry in entries:
        key, sep, value = entry.partition('=')
        if not sep or not key.strip():
            raise ValueError(f'custom_data entry {entry!r} is not of the form key=value')
        result[key.strip()] = value
    return result


def adapt_request_to_offers(offers: Sequence[QoSProfile]) -> QoSProfile:
    """Return the QoS to subscribe with, given the publishers' offered profiles.

    History and depth are those of :data:`RECORDER_QOS` (deep, so that nothing is dropped
    while the recorder is busy). As rosbag2 does: reliable only if every publisher offers
    reliable (a reliable request is incompatible with a best-effort offer), transient local
    only if every publisher offers it (then the recorder also gets what was published
    before it subscribed), else best effort and volatile.
    """
    reliable = bool(offers) and all(
        o.reliability == ReliabilityPolicy.RELIABLE for o in offers)
    transient = bool(offers) and all(
        o.durability == DurabilityPolicy.TRANSIENT_LOCAL for o in offers)
    return QoSProfile(
        history=RECORDER_QOS.history, depth=RECORDER_QOS.depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if transient else DurabilityPolicy.VOLATILE)


class Recorder(Node):
    """Record matching topics into a bag directory (see the module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('recorder', **kwargs)
        values = declare_table(self, RECORDER_SPECS)
        output = str(values['output'])
        patterns = list(values['topics'])
        chunk_duration_s = float(values['chunk_duration_s'])
        flush_period_s = float(values['flush_period_s'])
        poll_period_s = float(values['poll_period_s'])
        custom = parse_custom_data(values['custom_data'])
        if not patterns:
            raise ValueError('topics must list at least one topic pattern')
        if not output:
            stamp = datetime.fromtimestamp(
                Clock(clock_type=ClockType.SYSTEM_TIME).now().nanoseconds / 1e9)
            output = f'bags/{stamp:%Y%m%d-%H%M%S}'
        self._patterns = [glob_to_regex(resolve(p, self.get_namespace())) for p in patterns]
        self._writer = BagWriter(output, chunk_duration_s=chunk_duration_s, custom_data=custom)
        self.bag_path = str(self._writer.directory)
        self._recorded: Dict[str, Any] = {}
        self._polled = PolledCallbackGroup()
        self._diagnostics_topics: Set[str] = set()
        self._progress: Dict[str, PhaseRecord] = {}
        self._errors = 0
        self.failure: Optional[str] = None
        """Why recording stopped (the bag could not be written), or None while it goes on."""
        self._skipped_types: Dict[str, str] = {}
        self._status_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS, DIAGNOSTICS_QOS)
        self._discovery_timer = self.create_timer(DISCOVERY_PERIOD_S, self._discover)
        self._poll_timer = self.create_timer(poll_period_s, self.poll)
        self._flush_timer = self.create_timer(flush_period_s, self._flush)
        self._status_timer = self.create_timer(STATUS_PERIOD_S, self._publish_status)
        self.get_logger().info(f'recording {", ".join(patterns)} into {self.bag_path}')
        self._discover()

    # -- discovery ----------------------------------------------------------------------
    def _wanted(self, topic: str) -> bool:
        return any(p.match(topic) for p in self._patterns)

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self._recorded or topic in self._skipped_types \
                    or not self._wanted(topic):
                continue
            if len(types) != 1:
                self._skipped_types[topic] = ', '.join(types)
                self.get_logger().warning(
                    f'not recording {topic}: it has {len(types)} types ({", ".join(types)})')
                continue
            try:
                self._subscribe(topic, types[0])
            except Exception as exc:  # noqa: B902 - an unknown type must not stop recording
                self._skipped_types[topic] = types[0]
                self._errors += 1
                self.get_logger().error(f'cannot record {topic} ({types[0]}): {exc}')

    def _subscribe(self, topic: str, type_name: str) -> None:
        package, _, base = type_name.partition('/msg/')
        if not base:
            raise ValueError(f'{type_name} is not a message type (pkg/msg/Type)')
        offers = [info for info in self.get_publishers_info_by_topic(topic)
                  if not self._is_self(info.node_name, info.node_namespace)]
        if not offers:
            return  # no publisher yet (only subscribers): look again at the next discovery
        msg_class = getattr(importlib.import_module(f'{package}.msg'), base)
        type_hash = next((str(info.topic_type_hash) for info in offers
                          if str(info.topic_type_hash).startswith('RIHS')), None)
        self._writer.add_topic(topic, type_name, [profile_to_dict(i.qos_profile) for i in offers],
                               type_description_hash=type_hash)
        is_diagnostics = type_name == 'diagnostic_msgs/msg/DiagnosticArray'
        if is_diagnostics:
            self._diagnostics_topics.add(topic)
        if type_name == LEG_STATE_TYPE:
            self._progress[topic] = PhaseRecord()

        def callback(data: bytes, info: Any) -> None:  # only if an executor runs it anyway
            self._on_message(topic, data, info, is_diagnostics)

        qos = adapt_request_to_offers([i.qos_profile for i in offers])
        self._recorded[topic] = self.create_subscription(
            msg_class, topic, callback, qos, raw=True, callback_group=self._polled)
        self.get_logger().info(
            f'recording {topic} ({type_name}, {qos.reliability.name.lower()}, '
            f'{qos.durability.name.lower()})')

    def _is_self(self, name: str, namespace: str) -> bool:
        return name == self.get_name() and namespace == self.get_namespace()

    # -- messages -----------------------------------------------------------------------
    def _is_own_status(self, data: bytes) -> bool:
        msg = deserialize_message(data, DiagnosticArray)
        own = self.get_fully_qualified_name()
        return bool(msg.status) and all(
            s.name == STATUS_NAME and s.hardware_id == own for s in msg.status)

    def _log_time_ns(self, info: Any, sim_time: bool) -> int:
        """Return a message's log time: when it was received, or (sim time) the clock's now."""
        if not sim_time and isinstance(info, dict):
            received = info.get('received_timestamp')
            if isinstance(received, int) and received > 0:
                return received
        return self.get_clock().now().nanoseconds

    def _on_message(self, topic: str, data: bytes, info: Any, is_diagnostics: bool,
                    sim_time: Optional[bool] = None) -> None:
        """Record one message (``sim_time``: the clock runs on /clock; None: ask it)."""
        try:
            if is_diagnostics and self._is_own_status(data):
                return
            publish_time_ns: Optional[int] = None
            if isinstance(info, dict):
                publish_time_ns = info.get('source_timestamp')
            if sim_time is None:
                sim_time = self.get_clock().ros_time_is_active
            self._writer.write(topic, data, self._log_time_ns(info, sim_time),
                               publish_time_ns)
            progress = self._progress.get(topic)
            if progress is not None:
                progress.add(*leg_state_progress(data))
        except OSError as exc:  # the file cannot be written (a full disk)
            self._write_failed(exc)
        except Exception as exc:  # noqa: B902 - a bad message must not stop recording
            self._errors += 1
            self.get_logger().error(f'failed to record a message on {topic}: {exc}',
                                    throttle_duration_sec=1.0)

    def poll(self) -> int:
        """Record every message that arrived since the last poll; return how many."""
        n = 0
        sim_time = self.get_clock().ros_time_is_active  # once per poll, not per message
        for topic, subscription in list(self._recorded.items()):
            if self.failure is not None:
                break
            try:
                taken = take_pending(subscription, RECORDER_QOS.depth)
            except Exception as exc:  # noqa: B902 - e.g. the context is shutting down
                self._errors += 1
                self.get_logger().error(f'failed to take messages on {topic}: {exc}',
                                        throttle_duration_sec=1.0)
                continue
            diagnostics = topic in self._diagnostics_topics
            for data, info in taken:
                self._on_message(topic, data, info, diagnostics, sim_time)
            n += len(taken)
        return n

    def _flush(self) -> None:
        if self.failure is not None:
            return
        try:
            self._writer.poll(self.get_clock().now().nanoseconds)
        except OSError as exc:
            self._write_failed(exc)
        except Exception as exc:  # noqa: B902 - keep recording; the error is counted
            self._errors += 1
            self.get_logger().error(f'failed to flush the bag: {exc}',
                                    throttle_duration_sec=1.0)

    def _write_failed(self, exc: OSError) -> None:
        """Stop recording after a write error: close the bag with its complete chunks."""
        if self.failure is not None:
            return
        self._errors += 1
        reason = exc.strerror or str(exc)
        try:
            kept = self._writer.close_after_error()
            self.failure = (f'cannot write the bag {self.bag_path} ({reason}): closed it with '
                            f'the {kept} messages stored before; recording stopped')
        except OSError as again:
            self.failure = (f'cannot write the bag {self.bag_path} ({reason}), nor end it '
                            f'({again.strerror or again}); recording stopped: run `hexapod '
                            f'recover {self.bag_path}` once there is space')
        for timer in (self._discovery_timer, self._poll_timer, self._flush_timer):
            timer.cancel()
        if self.context.ok():
            self.get_logger().error(self.failure)
            self._publish_status()

    # -- status -------------------------------------------------------------------------
    @property
    def message_counts(self) -> Dict[str, int]:
        """Return the messages written per topic."""
        return self._writer.message_counts

    def status(self) -> DiagnosticStatus:
        """Return the recorder's DiagnosticStatus (counts per topic, total, errors, bag)."""
        counts = self._writer.message_counts
        values: List[KeyValue] = [KeyValue(key=t, value=str(c)) for t, c in sorted(
            counts.items())]
        values += [KeyValue(key='total', value=str(sum(counts.values()))),
                   KeyValue(key='errors', value=str(self._errors)),
                   KeyValue(key='bag', value=self.bag_path)]
        values += [KeyValue(key=STATUS_KEY_PREFIX + t, value=record.encode())
                   for t, record in sorted(self._progress.items())
                   if record.newest is not None]
        level = DiagnosticStatus.OK if self._errors == 0 else DiagnosticStatus.WARN
        message = f'recording {len(counts)} topics' if self._errors == 0 \
            else f'recording {len(counts)} topics, {self._errors} errors'
        if self.failure is not None:
            level, message = DiagnosticStatus.ERROR, self.failure
        return DiagnosticStatus(level=level, name=STATUS_NAME, message=message,
                                hardware_id=self.get_fully_qualified_name(), values=values)

    def _publish_status(self) -> None:
        array = DiagnosticArray()
        array.header.stamp = self.get_clock().now().to_msg()
        array.status = [self.status()]
        self._status_pub.publish(array)

    def close_bag(self) -> None:
        """Record what is still waiting, then close the bag (idempotent)."""
        if not self._writer.closed:
            try:
                self.poll()
            except Exception:  # noqa: B902 - closing must go on; what was taken is kept
                self._errors += 1
            if self._writer.closed:  # the poll hit a write error and closed the bag
                return
            try:
                self._writer.close()
            except OSError as exc:
                self._write_failed(exc)
                return
            total = sum(self._writer.message_counts.values())
            if self.context.ok():
                self.get_logger().info(f'bag closed: {self.bag_path} ({total} messages)')
            else:  # after shutdown rosout is gone; say it on stderr
                print(f'[recorder] bag closed: {self.bag_path} ({total} messages)',
                      file=sys.stderr)

    def destroy_node(self) -> None:
        """Close the bag, then destroy the node."""
        self.close_bag()
        super().destroy_node()


class RecorderStartError(ValueError):
    """The bag directory cannot be created (its path and the system's reason)."""


def _make_recorder() -> Recorder:
    try:
        return Recorder()
    except OSError as exc:
        raise RecorderStartError(f'cannot create the bag {exc.filename or ""}: '
                                 f'{exc.strerror or exc}') from None


def _exit_status(node: Optional[Recorder]) -> int:
    if node is not None and node.failure is not None:
        print(f'recorder: {node.failure}', file=sys.stderr)
        return 1
    return 0


def main(args: Optional[List[str]] = None) -> int:
    """Run the recorder until SIGINT or SIGTERM, then close the bag.

    Exits 2 on bad parameters or a bag directory that cannot be created, 1 when the bag
    could not be written (it is closed with what was stored before, see
    :meth:`Recorder.close_bag`). Signals while the bag closes are ignored
    (:func:`leg_controller.nodes.main.run_node`): they must not cut it short.
    """
    return run_node('recorder', _make_recorder, args,
                    errors=(ValueError, InvalidParameterValueException), error_status=2,
                    done=lambda node: node.failure is not None, exit_status=_exit_status)


if __name__ == '__main__':
    sys.exit(main())
