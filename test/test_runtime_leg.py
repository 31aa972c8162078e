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


"""The leg node's pure rules (runtime/leg.py): parameters, foot contacts, log lines, report."""

import pytest

from leg_controller.model import LEGS, Params
from leg_controller.model.controller import LegController
from leg_controller.model.params import ParameterError
from leg_controller.model.topology import neighbours
from leg_controller.runtime.leg import (
    changed_parameters, cmd_vel_description, leg_report, LegContacts, REJECTIONS, speed_ratios,
    tick_log)
from leg_controller.runtime.realtime import RealtimeDriver
from leg_controller.tables import LEG_NODE_SPECS

pytestmark = pytest.mark.unit

ROLES = {r: n for r, n in neighbours('L2').items() if n is not None}


def test_speed_ratios_refuse_a_minimum_above_the_maximum():
    assert speed_ratios(0.1, 2) == (0.1, 2.0)
    with pytest.raises(ParameterError, match="'min_speed_ratio' = 3.0 must not exceed"):
        speed_ratios(3, 2)


def test_the_deprecated_description_file_is_taken_with_a_warning_unless_it_contradicts():
    assert cmd_vel_description('a.yaml', '', 'description_file') == ('a.yaml', None)
    path, warning = cmd_vel_description('', 'old.yaml', 'description_file')
    assert path == 'old.yaml' and 'deprecated' in warning and 'cmd_vel_description_file' in warning
    assert cmd_vel_description('old.yaml', 'old.yaml', 'description_file')[0] == 'old.yaml'
    with pytest.raises(ParameterError, match='differ'):
        cmd_vel_description('new.yaml', 'old.yaml', 'description_file')


def test_a_change_is_checked_against_the_table_and_the_cross_parameter_rules():
    params = Params()
    same, ratios = changed_parameters(params, (0.05, 1.0), [('use_sim_time', True)],
                                      LEG_NODE_SPECS)
    assert same is params and ratios == (0.05, 1.0)  # rclpy's own parameter: ignored
    new, ratios = changed_parameters(params, (0.05, 1.0),
                                     [('retraction_ratio', 0.3), ('max_speed_ratio', 2)],
                                     LEG_NODE_SPECS)
    assert new.retraction_ratio == 0.3 and ratios == (0.05, 2.0)
    with pytest.raises(ParameterError, match="'pep_mm'"):  # pep_mm must stay below aep_mm
        changed_parameters(params, (0.05, 1.0), [('pep_mm', 20.0)], LEG_NODE_SPECS)
    with pytest.raises(ParameterError, match="'min_speed_ratio'"):
        changed_parameters(params, (0.05, 1.0), [('min_speed_ratio', 5.0)], LEG_NODE_SPECS)


def test_contacts_say_when_reports_arrive_go_stale_and_a_stance_foot_loses_ground():
    controller = LegController('L1', Params(), 0.0)
    contacts = LegContacts('L1', timeout_s=0.25)
    assert contacts.for_tick(controller.state, 0.0) == (None, [])  # no source: silent
    assert contacts.describe(0.0) == 'none'
    with pytest.raises(ValueError):
        contacts.heard(['L2'], [True], [1.0], 0.0)  # no entry for L1
    contacts.heard(list(LEGS), [True] * 6, [1.0] * 6, 0.0)
    contact, lines = contacts.for_tick(controller.state, 0.1)
    assert contact is True and lines == [('info', 'foot contacts arriving')]
    contact, lines = contacts.for_tick(controller.state, 1.0)  # stale after 0.25 s
    assert contact is None and lines[0][0] == 'warning' and 'no foot contact' in lines[0][1]
    assert contacts.describe(1.0) == 'stale'
    contacts.heard(list(LEGS), [False] * 6, [0.0] * 6, 1.0)
    contact, lines = contacts.for_tick(controller.state, 1.01)  # stance, no contact
    assert contact is False
    assert ('info', 'foot contacts arriving') in lines
    assert any('lost ground contact in stance' in text for level, text in lines)
    assert contacts.watch.losses == 1


def _driver(start_wait_s: float = 0.0) -> RealtimeDriver:
    controller = LegController('L2', Params(), 0.0)
    return RealtimeDriver(controller, ROLES, rate_hz=200.0, max_lead=4, max_steps=100,
                          join_after_s=2.0, neighbour_timeout_s=0.25,
                          start_wait_s=start_wait_s, step=lambda s: controller.step(s))


def test_tick_log_names_the_gate_opening_on_the_time_limit():
    driver = _driver(start_wait_s=0.05)
    never = dict.fromkeys(ROLES, False)
    lines = []
    for k in range(20):
        lines += tick_log(driver.tick(k * 0.01, lambda: never), ROLES, driver, k * 0.01)
    warnings = [text for level, text in lines if level == 'warning']
    assert any('start_wait_s' in text and 'without coupling' in text for text in warnings)


def test_the_report_counts_and_says_why_it_warns():
    driver = _driver()
    report = leg_report(
        mode='realtime', state=driver._controller.state, roles=ROLES, started=False,
        realtime=driver, failure=None, crowded=['caudal'], publishers=dict.fromkeys(ROLES, 2),
        speed_limited=False, touchdown_from_contact=False, contacts=LegContacts('L2', 0.25),
        contact_touchdowns=0, published={'states': 3, 'steps': 2},
        rejected={kind: 1 for kind in REJECTIONS}, now_s=0.0)
    values = dict(report.values)
    assert report.warn and not report.error
    assert report.message == f"more than one publisher on the state topic of {ROLES['caudal']} " \
                             '(caudal)'
    assert values['bad_messages'] == str(len(REJECTIONS))
    assert values['states_published'] == '3' and values['caudal_publishers'] == '2'
    failed = leg_report(
        mode='lockstep', state=driver._controller.state, roles=ROLES, started=True,
        realtime=None, failure='tick 5 of L1 came twice', crowded=[],
        publishers=dict.fromkeys(ROLES, 1), speed_limited=True, touchdown_from_contact=True,
        contacts=LegContacts('L2', 0.25), contact_touchdowns=4, published={}, rejected={},
        now_s=0.0)
    assert failed.error and failed.message == 'tick 5 of L1 came twice'
    assert dict(failed.values)['speed_limited'] == 'true'
    assert 'waiting_for' not in dict(failed.values)  # realtime only
