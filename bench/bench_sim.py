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

"""Real-time factor of the simulated hexapod's physics, without ROS.

Measures in one run on this machine, single-threaded, for the default robot description
at its physics step (1 ms) and at 2 ms:

* ``physics``: the baseline: MuJoCo stepping the walking robot, the joint targets of
  each 5 ms control period precomputed (``set_joint_targets`` + ``step`` only);
* ``physics_and_readings``: the same plus what the ``hexapod_sim`` node reads each
  period (joint positions, velocities, efforts, body state, foot contacts);
* ``open_loop``: the whole core path of a walk
  (:func:`leg_controller.experiments.openloop.run_open_loop`: model states -> foot
  trajectory -> IK -> physics -> samples);
* ``node`` (1 ms step only): the ``hexapod_sim`` node in this process with
  ``step_on_command``, fed the same targets as ``Float64MultiArray`` messages by a second
  node that sends the next command when the odometry of the previous one arrives (one
  round trip through rclpy per control period; wall time, as the round trip waits).

The real-time factor (RTF) is simulated seconds per second (CPU time of the process, best
of the repeats after a warm-up; the best wall-clock RTF is reported alongside: the machine
is shared). Ratios are to the ``physics`` baseline of the same step. The walk is the
default walk at ``vr / vp = 0.5``.

Usage: ``python bench/bench_sim.py [--quick] [--smoke] [--out build/bench/sim.json]``.
The JSON goes to stdout (``make bench`` captures it) and to ``--out`` if given; the table
goes to stderr.
"""

import argparse
from pathlib import Path
import platform
import sys
import time
from typing import Any, Callable, Dict, List

import mujoco
import numpy as np

from leg_controller.experiments.openloop import run_open_loop
from leg_controller.kinematics.description import (
    default_description, description_from_mapping, to_mapping)
from leg_controller.model import Params, simulate
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM
from leg_controller.sim.physics import HexapodPhysics

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchio import emit  # noqa: E402,I100 - the bench directory is not a package

CONTROL_PERIOD_S = 0.005
RATIO = 0.5


def _timed(make: Callable[[], HexapodPhysics], run: Callable[[HexapodPhysics], float],
           repeats: int) -> Dict[str, float]:
    """Time ``run`` (returns simulated s) on a fresh ``make()`` each time: RTFs.

    One warm-up run first; building the model (``make``) is not timed.
    """
    run(make())
    cpu: List[float] = []
    wall: List[float] = []
    simulated = 0.0
    for _ in range(repeats):
        physics = make()
        w0, c0 = time.perf_counter(), time.process_time()
        simulated = run(physics)
        c1, w1 = time.process_time(), time.perf_counter()
        cpu.append(c1 - c0)
        wall.append(w1 - w0)
    return {'simulated_s': simulated, 'cpu_best_s': min(cpu), 'wall_best_s': min(wall),
            'rtf': simulated / min(cpu), 'rtf_cpu_median': simulated / float(np.median(cpu)),
            'rtf_wall_best': simulated / min(wall)}


def bench_step(timestep_s: float, duration_s: float, repeats: int) -> Dict[str, Any]:
    """RTF of the three configurations at physics step ``timestep_s``."""
    mapping = to_mapping(default_description())
    mapping['sim']['timestep_s'] = timestep_s
    desc = description_from_mapping(mapping)
    params = Params(retraction_ratio=RATIO)
    steps = int(round(duration_s / params.dt_s))
    trajectory = simulate(params, steps=steps, initial_positions=DEFAULT_INITIAL_POSITIONS_MM)
    # The joint targets of the walk, computed once (not timed).
    record = run_open_loop(HexapodPhysics(desc), trajectory, params, settle_s=0.0)
    targets = record.joint_targets_rad[1:]
    simulated = record.time_s[-1] - record.time_s[0]

    def physics_only(physics: HexapodPhysics, read: bool) -> float:
        n = physics.steps_for(CONTROL_PERIOD_S)
        for q in targets:
            physics.set_joint_targets(q)
            physics.step(n)
            if read:
                physics.joint_positions_rad()
                physics.joint_velocities_rad_s()
                physics.joint_efforts_nm()
                physics.body_state()
                physics.foot_contacts()
        return physics.time_s

    def open_loop(physics: HexapodPhysics) -> float:
        r = run_open_loop(physics, trajectory, params, settle_s=0.0)
        return float(r.time_s[-1] - r.time_s[0])

    def make() -> HexapodPhysics:
        return HexapodPhysics(desc)

    rows = {'physics': _timed(make, lambda p: physics_only(p, False), repeats),
            'physics_and_readings': _timed(make, lambda p: physics_only(p, True), repeats),
            'open_loop': _timed(make, open_loop, repeats)}
    base = rows['physics']['rtf']
    for row in rows.values():
        row['ratio_to_physics'] = row['rtf'] / base
    speed = (record.body_position_m[-1, 0] - record.body_position_m[0, 0]) / simulated
    commanded = desc.stride_scale * params.retraction_velocities_mm_s()[0] * 1e-3
    return {'timestep_s': timestep_s, 'walk_s': simulated, **rows,
            'walk_speed_ratio': speed / commanded}


def bench_node(duration_s: float) -> Dict[str, Any]:
    """RTF of the hexapod_sim node stepping per command, fed over rclpy (wall time)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from nav_msgs.msg import Odometry
    from std_msgs.msg import Float64MultiArray

    from leg_controller import topics
    from leg_controller.nodes.hexapod_sim import HexapodSimNode
    from leg_controller.nodes.qos import COMMAND_QOS, SIM_STATE_QOS

    desc = default_description()
    params = Params(retraction_ratio=RATIO)
    trajectory = simulate(params, steps=int(round(duration_s / params.dt_s)),
                          initial_positions=DEFAULT_INITIAL_POSITIONS_MM)
    record = run_open_loop(HexapodPhysics(desc), trajectory, params, settle_s=0.0)
    targets = [Float64MultiArray(data=q.tolist()) for q in record.joint_targets_rad[1:]]
    context = rclpy.context.Context()
    rclpy.init(context=context)
    try:
        sim = HexapodSimNode(context=context,
                             parameter_overrides=[Parameter('step_on_command', value=True)])
        driver = rclpy.create_node('bench_sim_driver', context=context)
        pub = driver.create_publisher(Float64MultiArray, topics.JOINT_GROUP_COMMANDS,
                                      COMMAND_QOS)
        sent = [0]

        def next_command(_msg: Any = None) -> None:
            if sent[0] < len(targets):
                pub.publish(targets[sent[0]])
                sent[0] += 1
        driver.create_subscription(Odometry, topics.ODOM, next_command, SIM_STATE_QOS)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(sim)
        executor.add_node(driver)
        end = time.monotonic() + 30.0
        while sim.command_publisher_count() < 1 and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        w0, c0 = time.perf_counter(), time.process_time()
        next_command()
        while sim.commands < len(targets) and time.monotonic() < end + 600.0:
            executor.spin_once(timeout_sec=0.5)
        c1, w1 = time.process_time(), time.perf_counter()
        simulated = sim.physics.time_s
        same = bool(np.array_equal(sim.physics.joint_positions_rad(),
                                   record.joint_positions_rad[-1]))
        executor.shutdown()
        sim.destroy_node()
        driver.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    return {'simulated_s': simulated, 'commands': len(targets), 'wall_s': w1 - w0,
            'cpu_s': c1 - c0, 'rtf_wall': simulated / (w1 - w0), 'rtf': simulated / (c1 - c0),
            'same_joints_as_open_loop': same}


def main(argv: List[str]) -> int:
    """Run the benchmark; print the table to stderr and the JSON to stdout."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--quick', action='store_true', help='2 s walks, 2 repeats')
    parser.add_argument('--smoke', action='store_true', help='0.2 s walks, 1 repeat (tests)')
    parser.add_argument('--out', type=Path, default=None, help='also write the JSON here')
    args = parser.parse_args(argv)
    duration, repeats = (0.2, 1) if args.smoke else (2.0, 2) if args.quick else (10.0, 3)
    results = {str(ts): bench_step(ts, duration, repeats) for ts in (0.001, 0.002)}
    node = bench_node(duration)
    base = results['0.001']['physics']
    node['ratio_to_physics'] = node['rtf'] / base['rtf']
    node['ratio_to_physics_wall'] = node['rtf_wall'] / base['rtf_wall_best']
    result = {'bench': 'sim', 'mujoco': mujoco.__version__, 'python': platform.python_version(),
              'machine': platform.machine(), 'control_period_s': CONTROL_PERIOD_S,
              'walk_ratio': RATIO, 'duration_s': duration, 'repeats': repeats,
              'steps': results, 'node': node}
    lines = [f'{"step":>6} {"config":<22} {"RTF (cpu)":>10} {"RTF (wall)":>10} {"ratio":>6}']
    for ts, row in results.items():
        for name in ('physics', 'physics_and_readings', 'open_loop'):
            r = row[name]
            lines.append(f'{float(ts) * 1e3:>4.0f}ms {name:<22} {r["rtf"]:>10.1f} '
                         f'{r["rtf_wall_best"]:>10.1f} {r["ratio_to_physics"]:>6.2f}')
        lines.append(f'{"":>6} walk speed / commanded: {row["walk_speed_ratio"]:.3f}')
    lines.append(f'{1:>4.0f}ms {"node (rclpy)":<22} {node["rtf"]:>10.1f} '
                 f'{node["rtf_wall"]:>10.1f} {node["ratio_to_physics"]:>6.2f}'
                 f'  same joints as open loop: {node["same_joints_as_open_loop"]}')
    emit(result, '\n'.join(lines), args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
