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

"""The body read from a bag equals the body of the walk that was written into it.

An open-loop walk (``run_open_loop``, no ROS graph) is written as the simulator's three
topics, with the joints of each JointState and the legs of each FootContacts in a
shuffled order (a reader must go by name). :func:`body_of_bag` must then give the numbers
:func:`body_metrics` gives for the walk itself: pose and contact numbers exactly; the feet
come from forward kinematics of the joint angles instead of the physics foot geoms: on this
walk they differ by at most 0.52 mm (measured), so the feet agree within 1 mm, the margin
within 1 mm and the mean stance slip (a difference of feet) within 5 % (measured: 1.8 %).
"""

import numpy as np
import pytest

from leg_controller.analysis.body import body_of_bag, body_series_from_bag
from leg_controller.analysis.body_metrics import body_metrics, BodySeries, commanded_speed_mm_s
from leg_controller.experiments.openloop import run_open_loop
from leg_controller.kinematics.description import default_description
from leg_controller.model import Params, simulate
from leg_controller.model.params import DEFAULT_INITIAL_POSITIONS_MM
from leg_controller.model.topology import LEGS
from leg_controller.sim.physics import HexapodPhysics

pytestmark = pytest.mark.unit

TICKS = 400


def write_body_bag(directory, record, shuffle_seed: int = 4) -> None:
    """Write ``record`` as ``joint_states``, ``odom``, ``hexapod/foot_contacts``."""
    from nav_msgs.msg import Odometry
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    from coordinator_msgs.msg import FootContacts
    from leg_controller.bag.qos_yaml import default_offer, dump_qos_string
    from leg_controller.bag.writer import BagWriter
    rng = np.random.default_rng(shuffle_seed)
    joint_order = rng.permutation(len(record.joint_names))
    leg_order = rng.permutation(len(LEGS))
    topics = {'/joint_states': 'sensor_msgs/msg/JointState',
              '/odom': 'nav_msgs/msg/Odometry',
              '/hexapod/foot_contacts': 'coordinator_msgs/msg/FootContacts'}
    with BagWriter(directory, custom_data={'sim': 'hexapod_sim'}) as writer:
        for topic, type_name in topics.items():
            writer.add_topic(topic, type_name, dump_qos_string([default_offer()]))
        for k, t in enumerate(record.time_s):
            ns = int(round(float(t) * 1e9))
            js = JointState(name=[record.joint_names[i] for i in joint_order])
            js.position = [float(record.joint_positions_rad[k, i]) for i in joint_order]
            odom = Odometry()
            p, q = record.body_position_m[k], record.body_quaternion_wxyz[k]
            odom.pose.pose.position.x, odom.pose.pose.position.y, odom.pose.pose.position.z = (
                float(v) for v in p)
            o = odom.pose.pose.orientation
            o.w, o.x, o.y, o.z = (float(v) for v in q)
            fc = FootContacts(legs=[LEGS[i] for i in leg_order])
            fc.contact = [bool(record.contact[k, i]) for i in leg_order]
            fc.normal_force_n = [float(record.normal_force_n[k, i]) for i in leg_order]
            for msg, topic in ((js, '/joint_states'), (odom, '/odom'),
                               (fc, '/hexapod/foot_contacts')):
                msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 1_000_000_000)
                writer.write(topic, serialize_message(msg), ns, ns)


@pytest.fixture(scope='module')
def walk():
    params = Params()
    desc = default_description()
    record = run_open_loop(HexapodPhysics(desc), simulate(
        params, steps=TICKS, initial_positions=DEFAULT_INITIAL_POSITIONS_MM), params,
        settle_s=0.0)
    return desc, params, record


def test_the_bag_gives_the_numbers_of_the_walk(walk, tmp_path) -> None:
    desc, params, record = walk
    bag = tmp_path / 'body'
    write_body_bag(bag, record)
    series = body_series_from_bag(bag)
    assert series is not None and series.samples == record.time_s.shape[0]
    np.testing.assert_array_equal(series.contact, record.contact)
    np.testing.assert_array_equal(series.normal_force_n, record.normal_force_n)
    np.testing.assert_allclose(series.foot_position_m, record.foot_position_m, atol=1e-3)
    commanded = commanded_speed_mm_s(desc, params)
    want = body_metrics(BodySeries.from_record(record), commanded, after_s=0.5).to_dict()
    got = body_of_bag(bag, after_s=0.5)
    assert got is not None and got['commanded_from'] == 'stride_scale * vr'
    for key in ('speed_mm_s', 'commanded_speed_mm_s', 'distance_mm', 'height_mean_mm',
                'height_std_mm', 'roll_rms_deg', 'pitch_rms_deg', 'falls',
                'unstable_fraction', 'mean_supporting_feet', 'samples'):
        assert got[key] == pytest.approx(want[key], rel=1e-9, abs=1e-9), key
    assert got['slip_mean_mm_s'] == pytest.approx(want['slip_mean_mm_s'], rel=0.05)
    assert got['min_margin_mm'] == pytest.approx(want['min_margin_mm'], abs=1.0)
