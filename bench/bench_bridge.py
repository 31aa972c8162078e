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

"""Cost and latency of the hexapod bridge (leg states -> 18 joint targets).

Measures in one run on this machine:

* compute: CPU time per command of :class:`leg_controller.runtime.bridge.BridgeCore` in
  lockstep (six states offered, foot targets, IK with clamping, speed limit) over a
  ``simulate()`` walk, against the baseline of one model tick of the six legs
  (six :class:`~leg_controller.model.LegController` steps, what the leg nodes compute per
  tick), and the ratio;
* graph: a realtime ``hexapod_bridge`` node at ``rate_hz`` fed by six stand-in
  publishers (one timer node, same process, one SingleThreadedExecutor) for ``seconds``:
  commands received per second by a stand-in controller subscriber, and the bridge's own
  latency p50/p99 (newest state stamp to publication, as on ``/diagnostics``).

Usage: ``python bench/bench_bridge.py [--quick] [--smoke] [--rate-hz 200] [--out FILE]``.
The JSON goes to stdout (``make bench`` captures it), the table to stderr.
"""

import argparse
import os
from pathlib import Path
import sys
import time
from typing import Any, Dict, List, Optional

import numpy as np

from leg_controller.kinematics.description import default_description
from leg_controller.model import LegController, LEGS, LegSnapshot, neighbours, Params, simulate
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM
from leg_controller.runtime.bridge import BridgeCore

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchio import emit  # noqa: E402,I100 - the bench directory is not a package


def _states(params: Params, steps: int) -> List[List[LegSnapshot]]:
    tr = simulate(params, steps=steps, initial_positions=DEFAULT_INITIAL_POSITIONS_MM)
    vr = params.retraction_velocities_mm_s()
    return [[LegSnapshot(leg, k, bool(tr.phase[k, i]), float(tr.position[k, i]), 0.0,
                         float(vr[i]), params.protraction_velocity_mm_s,
                         float(tr.pep_threshold[k, i]), float(tr.aep_threshold[k, i]))
             for i, leg in enumerate(LEGS)] for k in range(tr.ticks)]


def bench_compute(steps: int, repeats: int) -> Dict[str, Any]:
    """Return CPU microseconds per bridge command and per six-leg model tick."""
    params = Params()
    states = _states(params, steps)
    desc = default_description()

    def bridge() -> None:
        core = BridgeCore(desc, 'lockstep', params.dt_s, 1.0)
        for k, tick in enumerate(states):
            for s in tick:
                core.offer(s, 0.0, k * params.dt_s)

    def model() -> None:
        legs = {leg: LegController(leg, params, x) for leg, x in
                zip(LEGS, DEFAULT_INITIAL_POSITIONS_MM)}
        roles = {leg: neighbours(leg) for leg in LEGS}
        for _ in range(steps):
            snaps = {leg: c.state for leg, c in legs.items()}
            for leg, c in legs.items():
                c.step({r: (snaps[n] if n else None) for r, n in roles[leg].items()})

    out: Dict[str, Any] = {}
    for name, fn, count in (('bridge', bridge, len(states)), ('model_tick', model, steps)):
        fn()
        cpu = []
        for _ in range(repeats):
            c0 = time.process_time()
            fn()
            cpu.append(time.process_time() - c0)
        out[name] = {'cpu_us_best': min(cpu) / count * 1e6,
                     'cpu_us_median': float(np.median(cpu)) / count * 1e6, 'count': count}
    out['ratio_bridge_to_model_tick'] = (out['bridge']['cpu_us_best']
                                         / out['model_tick']['cpu_us_best'])
    return out


def bench_graph(rate_hz: float, seconds: float) -> Dict[str, Any]:
    """Run a realtime bridge with stand-in legs and a stand-in controller; return rates."""
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    build = Path(__file__).resolve().parent.parent / 'build'
    os.environ.setdefault('HOME', str(build / 'home'))
    os.environ.setdefault('ROS_LOG_DIR', str(build / 'ros_log'))
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from std_msgs.msg import Float64MultiArray

    from coordinator_msgs.msg import LegState
    from leg_controller import topics
    from leg_controller.nodes.conversions import snapshot_to_msg
    from leg_controller.nodes.hexapod_bridge import HexapodBridgeNode
    from leg_controller.nodes.qos import COMMAND_QOS, LEG_STATE_QOS

    params = Params(dt_s=1.0 / rate_hz)
    states = _states(params, int(seconds * rate_hz) + 10)
    ctx = rclpy.context.Context()
    rclpy.init(context=ctx)
    bridge = HexapodBridgeNode(context=ctx, parameter_overrides=[
        Parameter('mode', value='realtime'), Parameter('rate_hz', value=rate_hz)])
    peer = rclpy.create_node('bench_stand_ins', context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(bridge)
    ex.add_node(peer)
    received: List[float] = []
    try:
        pubs = {leg: peer.create_publisher(LegState, topics.state_topic(leg), LEG_STATE_QOS)
                for leg in LEGS}
        sub = peer.create_subscription(Float64MultiArray, topics.JOINT_GROUP_COMMANDS,
                                       lambda _m: received.append(time.monotonic()),
                                       COMMAND_QOS)
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and not (
                sub.get_publisher_count() >= 1
                and all(p.get_subscription_count() >= 1 for p in pubs.values())):
            ex.spin_once(timeout_sec=0.02)
        tick = [0]

        def publish() -> None:
            k = min(tick[0], len(states) - 1)
            stamp = peer.get_clock().now().to_msg()
            for s in states[k]:
                pubs[s.leg].publish(snapshot_to_msg(s, stamp))
            tick[0] += 1
        peer.create_timer(1.0 / rate_hz, publish)
        t0 = time.monotonic()
        received.clear()
        while time.monotonic() - t0 < seconds:
            ex.spin_once(timeout_sec=0.01)
        elapsed = time.monotonic() - t0
        p50, p99 = bridge.core.latency_percentiles_ms(50.0, 99.0)
        return {'rate_hz': rate_hz, 'seconds': elapsed,
                'commands_per_s': len(received) / elapsed,
                'latency_p50_ms': p50, 'latency_p99_ms': p99,
                'clamped_targets': bridge.core.commander.clamped_targets,
                'velocity_limited_joints': bridge.core.commander.velocity_limited_joints}
    finally:
        ex.shutdown()
        bridge.destroy_node()
        peer.destroy_node()
        rclpy.try_shutdown(context=ctx)


def main(argv: Optional[List[str]] = None) -> int:
    """Run the benchmark; print the table to stderr and the JSON to stdout."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--quick', action='store_true', help='fewer ticks, 3 s graph')
    parser.add_argument('--smoke', action='store_true', help='tiny sizes (seconds)')
    parser.add_argument('--rate-hz', type=float, default=200.0, help='realtime rate')
    parser.add_argument('--out', type=Path, default=None, help='also write the JSON here')
    args = parser.parse_args(argv)
    steps, repeats, seconds = (2000, 5, 10.0)
    if args.quick:
        steps, repeats, seconds = (1000, 3, 3.0)
    if args.smoke:
        steps, repeats, seconds = (50, 1, 0.5)
    compute = bench_compute(steps, repeats)
    graph = bench_graph(args.rate_hz, seconds)
    result = {'compute': compute, 'graph': graph}
    table = '\n'.join([
        f'bridge command  {compute["bridge"]["cpu_us_best"]:8.1f} us CPU (best of {repeats})',
        f'six-leg tick    {compute["model_tick"]["cpu_us_best"]:8.1f} us CPU (baseline)',
        f'ratio           {compute["ratio_bridge_to_model_tick"]:8.2f}',
        f'graph at {graph["rate_hz"]:g} Hz: {graph["commands_per_s"]:.1f} commands/s, '
        f'latency p50 {graph["latency_p50_ms"]:.2f} ms, p99 {graph["latency_p99_ms"]:.2f} ms',
    ])
    emit(result, table, args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
