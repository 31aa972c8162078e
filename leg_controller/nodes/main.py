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

"""How a node process runs: one ``main`` helper, the executors, argv and params-file checks.

Every rclpy ``main`` of the package (leg, recorder, bridge, simulator) goes through
:func:`run_node`: ``rclpy.init`` without rclpy's signal handlers, the stop policy of
:mod:`leg_controller.runtime.signals` (SIGINT and SIGTERM end the spin loop between
spins), one line ``prog: reason`` and a status for a bad parameter (never a traceback),
and a clean end: the node's last words (a flush), then ``destroy_node``. :func:`spin_until`
is the one wait-while-spinning of product and tests.
"""

import argparse
import re
import sys
import time
from typing import Any, Callable, List, Optional, Sequence, Tuple

import rclpy
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args
import yaml

from leg_controller.model.params import ParameterError
from leg_controller.nodes.transport import TRANSPORTS
from leg_controller.runtime.signals import NODE_SIGNALS, SignalLatch
from leg_controller.topics import glob_to_regex

EXECUTORS = ('auto', 'events', 'single')
"""``events``: rclpy's (experimental) C++ EventsExecutor; ``single``: the classic Python
SingleThreadedExecutor; ``auto`` (default): ``events`` in both modes. The EventsExecutor
costs a fraction of the SingleThreadedExecutor per wake-up, which a realtime leg pays at
every tick, and gives the higher lockstep message rate. A realtime leg's neighbour
subscriptions are polled (:class:`~leg_controller.nodes.polling.PollingNode`), so no
executor takes part in hearing a neighbour, a restarted one included (measurements:
bench/README.md)."""

SPIN_PERIOD_S = 0.1
"""Longest wait of one spin of :func:`run_node` (how soon a stop request is seen)."""


def resolve_executor(kind: str) -> str:
    """Return the concrete executor kind for ``kind`` (``auto``: ``events``)."""
    if kind == 'auto':
        return 'events'
    return kind


def make_executor(kind: str, context: Any = None) -> Executor:
    """Return an executor of ``kind`` (``events`` or ``single``, see :data:`EXECUTORS`)."""
    if kind == 'events':
        from rclpy.experimental import EventsExecutor  # experimental: loaded when asked
        return EventsExecutor(context=context)
    if kind == 'single':
        return SingleThreadedExecutor(context=context)
    raise ValueError(f'executor {kind!r} is not one of {", ".join(EXECUTORS)}')


def spin_until(executor: Any, condition: Callable[[], bool], timeout_s: float = 10.0,
               period_s: float = 0.02) -> bool:
    """Spin ``executor`` until ``condition()`` holds or ``timeout_s`` passed; return it."""
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() >= deadline:
            return condition()
        executor.spin_once(timeout_sec=period_s)
    return True


def spin_for(executor: Any, seconds: float, period_s: float = 0.02) -> None:
    """Spin ``executor`` for ``seconds`` (wall clock)."""
    spin_until(executor, lambda: False, seconds, period_s)


# ------------------------------------------------------------------------ arguments
def parameter_argument(argv: Sequence[str], name: str) -> Optional[str]:
    """Return the value given as ``-p NAME:=VALUE`` (or ``--param``) in ``argv``, if any."""
    for i, arg in enumerate(argv):
        value = None
        if arg in ('-p', '--param') and i + 1 < len(argv):
            value = argv[i + 1]
        elif arg.startswith(f'-p{name}:='):
            value = arg[2:]
        if value is not None and value.startswith(f'{name}:='):
            return value[len(name) + 2:]
    return None


def params_files(argv: Sequence[str]) -> List[str]:
    """Return the paths given as ``--params-file PATH`` in the ROS arguments of ``argv``."""
    return [argv[i + 1] for i, arg in enumerate(argv[:-1]) if arg == '--params-file']


def check_params_file(path: str, node: Node, what: str = 'the node') -> None:
    """Raise ``ParameterError`` on a params file that does not fit ``node``.

    That is: no section applies to ``node``, or one sets a parameter ``node`` does not have
    (rclpy ignores both without a word). Sections apply as in rcl: a node name or pattern
    (``*`` one name part, ``**`` any), relative names taken from the root. ``what`` names
    the node kind in the message (where its parameters are documented).
    """
    with open(path, encoding='utf-8') as stream:  # rcl has parsed it: it is valid YAML
        doc = yaml.safe_load(stream)
    if not isinstance(doc, dict):
        doc = {}
    name = node.get_fully_qualified_name()
    applying = [key for key in doc if glob_to_regex(
        str(key) if str(key).startswith('/') else '/' + str(key)).match(name)]
    if not applying:
        raise ParameterError(f'params file {path!r} has no section for {name} (sections: '
                             f'{", ".join(map(str, doc))}; /** applies to every node)')
    unknown = sorted({str(k) for key in applying
                      for k in ((doc[key] or {}).get('ros__parameters') or {})
                      if not node.has_parameter(str(k))})
    if unknown:
        raise ParameterError(f'params file {path!r} sets unknown parameter(s) '
                             f'{", ".join(unknown)} for {name}; see `ros2 param list {name}` '
                             f'or docs/reference/parameters.md for the parameters of {what}')


def parse_node_options(prog: str, description: str, argv: Sequence[str]) -> argparse.Namespace:
    """Parse a node's own (non-ROS) arguments: ``--executor`` and ``--transport``."""
    parser = argparse.ArgumentParser(prog=prog, description=description)
    parser.add_argument('--executor', choices=EXECUTORS, default='auto',
                        help='rclpy executor (default auto: events)')
    parser.add_argument('--transport', choices=TRANSPORTS, default='udp',
                        help='udp (default): Fast DDS over UDPv4 only, also on one host, so '
                             'that a killed neighbour cannot block this node; rmw: whatever '
                             'rmw chooses (shared memory on one host). See '
                             'leg_controller/nodes/transport.py')
    try:
        own = remove_ros_args(list(argv))[1:]
    except RuntimeError:
        # ROS arguments rcl cannot parse (a broken params file): the defaults here, and
        # rclpy.init in run_node says what is wrong in one line and exits 1
        own = []
    return parser.parse_args(own)


def ros_args_error(exc: Exception) -> str:
    """Return rcl's message about bad ROS arguments without its source locations."""
    return re.sub(r', at /\S+:\d+', '', str(exc)).strip()


# ------------------------------------------------------------------------------ main
def _never(_node: Any) -> bool:
    return False


def run_node(prog: str, make_node: Callable[[], Any], args: Optional[List[str]] = None, *,
             errors: Tuple[type, ...] = (ParameterError,), error_status: int = 1,
             executor: str = 'single', done: Callable[[Any], bool] = _never,
             finish: Optional[Callable[[Any], None]] = None,
             exit_status: Optional[Callable[[Any], int]] = None) -> int:
    """Spin the node ``make_node()`` builds until SIGINT or SIGTERM; return the exit status.

    The signals only end the loop (:class:`~leg_controller.runtime.signals.SignalLatch`);
    so does ``done(node)`` and a shutdown of the context. Then ``finish(node)`` (e.g. a
    flush), ``destroy_node`` and ``exit_status(node)`` (default 0) run, later signals
    ignored. A bad parameter (any of ``errors``, or bad ROS arguments) ends it with one line
    ``prog: reason`` and ``error_status`` (bad ROS arguments: 1), never a traceback.
    """
    with SignalLatch(NODE_SIGNALS) as stop:
        try:
            rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        except RuntimeError as exc:  # rcl's RCLError, e.g. on a params file it cannot parse
            print(f'{prog}: {ros_args_error(exc)}', file=sys.stderr)
            return 1
        node = None
        try:
            node = make_node()
            spinner = make_executor(executor)
            spinner.add_node(node)
            # a shutdown of the context ends the loop too; told by a callback, as asking
            # rclpy.ok() before every event (3-4 per lockstep tick) cost ~3 % of a leg's CPU
            node.context.on_shutdown(stop.request)
            while not stop.requested and not done(node):
                spinner.spin_once(timeout_sec=SPIN_PERIOD_S)
            if finish is not None:
                finish(node)
        except errors as exc:
            print(f'{prog}: {exc}', file=sys.stderr)
            return error_status
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        except Exception:  # noqa: B902
            # the context shut down while the executor built its wait set: an RCLError
            # ("context is not valid") that is a normal stop
            if node is None or node.context.ok():
                raise
        finally:
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
        return 0 if exit_status is None else int(exit_status(node))
