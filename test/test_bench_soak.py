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

"""The soak benchmark's pure helpers: memory growth from samples, the message count check.

The soak itself (minutes of walking) is a benchmark, not a test; these check the rules it
applies to its samples, on hand-made numbers.
"""

import ast
import os
import pathlib
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / 'bench'))

from bench_soak import (  # noqa: E402,I100
    check_counts, count_check, first_report_after, KINDS, parse_published_line, read_rss_kib,
    rss_growth)

pytestmark = pytest.mark.unit


def test_growth_is_measured_from_the_first_sample_after_the_baseline():
    # start-up growth (before 60 s) does not count; 100 -> 104 KiB after it is 4 %
    t = [0, 10, 20, 30, 40, 50, 60, 70, 80, 90]
    rss = [50, 80, 95, 99, 100, 100, 100, 101, 103, 104]
    g = rss_growth(t, rss, baseline_s=60.0)
    assert (g['baseline_rss_kib'], g['final_rss_kib'], g['growth_percent']) == (100, 104, 4.0)
    assert g['passed'] is True and g['samples_after_baseline'] == 4
    assert g['max_rss_kib_after_baseline'] == 104
    assert g['slope_kib_per_min'] == pytest.approx(8.4)  # 1.4 KiB per 10 s, least squares


def test_growth_of_five_percent_or_more_fails():
    assert rss_growth([0, 60, 600], [10, 100, 105], 60.0)['passed'] is False
    assert rss_growth([0, 60, 600], [10, 100, 104.9], 60.0)['passed'] is True
    # a baseline that falls between samples takes the next one
    assert rss_growth([0, 50, 70, 600], [1, 2, 100, 106], 60.0)['baseline_rss_kib'] == 100


def test_growth_without_a_sample_after_the_baseline_or_a_gone_process_is_not_judged():
    assert rss_growth([0, 10], [100, 200], 60.0)['passed'] is None
    gone = rss_growth([0, 60, 70, 80], [100, 100, None, 100], 60.0)
    assert gone['passed'] is None and gone['gone_at_s'] == 70.0
    with pytest.raises(ValueError, match='rise'):
        rss_growth([0, 10, 10], [1, 2, 3], 5.0)
    with pytest.raises(ValueError, match='samples'):
        rss_growth([0, 10], [1], 5.0)


def test_rss_of_this_process_is_read_and_a_missing_process_gives_none():
    assert read_rss_kib(os.getpid()) > 1000  # a Python process with numpy: MiBs
    assert read_rss_kib(2 ** 22 + 12345) is None  # above the kernel's pid_max limit


def test_count_check_passes_only_when_every_published_message_is_in_the_bag():
    # the leg published 10, 4 of them before the report at t = 100
    publish = [30, 52, 80, 99, 110, 120, 130, 140, 150, 160]
    ok = count_check(publish, report_ns=100, published_at_report=4, published_final=10)
    assert ok['passed'] is True and 'why' not in ok
    assert (ok['recorded'], ok['not_recorded'], ok['after_report'], ok['before_report']) == (
        10, 0, 6, 4)
    # one of the 4 before the report missing (published before the recorder subscribed)
    early = count_check(publish[1:], 100, 4, 10)
    assert early['passed'] is False and early['not_recorded'] == 1
    assert '1 messages published before the report' in early['why']
    publish = publish[1:]
    # one message after the report missing: fails, whatever the total says
    lost = count_check([m for m in publish if m != 130], 100, 4, 10)
    assert lost['passed'] is False and 'missing' in lost['why']
    assert lost['after_report'] == 5 and lost['expected_after_report'] == 6
    # more in the bag than the leg published (another graph on the domain): fails
    extra = count_check(publish + [170], 100, 4, 10)
    assert extra['passed'] is False and 'more' in extra['why']
    before = count_check([1, 2, 3, 4, 5, 110, 120, 130, 140, 150, 160], 100, 4, 10)
    assert before['passed'] is False  # 5 before a report that had counted 4


def _soak_data(legs, steps_final=5):
    """Return a run and a bag as bench_soak builds them, every leg alike.

    Each leg published 7 states: tick 0 (not a step), tick 1, tick 1 again (the repeat of a
    waiting leg, not a step), ticks 2-5, at t = 10, 20, ... 70 ms; a report at t = 35 ms had
    counted 3 states and 1 step. The state topic's readers all count 7.
    """
    ms = 1_000_000
    state_ns = [t * ms for t in (10, 20, 30, 40, 50, 60, 70)]
    state_ticks = [0, 1, 1, 2, 3, 4, 5]
    step_ns = [t * ms for t in (20, 40, 50, 60, 70)]
    readers = dict.fromkeys(('metadata_yaml', 'reader_summary', 'reader_iterated',
                             'rosbags_connections', 'rosbags_iterated'), 7)
    run = {'leg_exit_counts': {leg: {'states': 7, 'steps': steps_final, 'tick': 5}
                               for leg in legs}}
    bag = {'publish_ns': {leg: {'states': state_ns, 'steps': step_ns} for leg in legs},
           'ticks': {leg: {'states': state_ticks, 'steps': [1, 2, 3, 4, 5]} for leg in legs},
           'reports': {leg: [{'stamp_ns': 35 * ms, 'states': 3, 'steps': 1}]
                       for leg in legs},
           'counts': {f'/legs/{leg}/state': dict(readers) for leg in legs}}
    return run, bag


def test_steps_are_checked_as_the_stepped_states_of_the_state_topic():
    from leg_controller.model.topology import LEGS

    run, bag = _soak_data(LEGS)
    out = check_counts(run, bag)
    assert all(out[leg]['passed'] for leg in LEGS)
    steps = out['L1']['steps']
    assert (steps['recorded'], steps['after_report'], steps['before_report']) == (5, 4, 1)
    assert steps['ticks'] == {'first': 1, 'last': 5, 'repeats': 0, 'holes': 0,
                              'before_first': 0}
    assert 'readers' not in steps  # only the project's reader decodes `stepped`
    states = out['L1']['states']
    assert states['ticks']['repeats'] == 1 and states['readers_agree'] is True
    # the subscription is the first state (tick 0, not a step), 25 ms before the report
    assert out['L1']['report_after_subscription_s'] == 0.025
    # a leg that counted one step more than the bag holds stepped states fails on the steps
    run, bag = _soak_data(LEGS, steps_final=6)
    bad = check_counts(run, bag)['L2']
    assert bad['states']['passed'] is True and bad['steps']['passed'] is False
    assert bad['passed'] is False and 'missing' in bad['steps']['why']
    # a reader of the state topic that disagrees fails the states
    run, bag = _soak_data(LEGS)
    bag['counts']['/legs/R1/state']['rosbags_iterated'] = 6
    assert check_counts(run, bag)['R1']['states']['passed'] is False


def test_count_check_without_counts_fails_and_says_why():
    assert 'exit' in count_check([1, 2], 1, 1, None)['why']
    none = count_check([1, 2], None, None, 2)
    assert none['passed'] is False and 'no /diagnostics report' in none['why']


def test_report_and_exit_line_parsing():
    reports = [{'stamp_ns': 30, 'states': 3}, {'stamp_ns': 10, 'states': 1},
               {'stamp_ns': 20, 'states': 2}]
    assert first_report_after(reports, 15)['states'] == 2
    assert first_report_after(reports, 30) is None
    log = ('[INFO] [1.0] [leg_L1]: leg L1 (realtime)\n'
           '[INFO] [2.0] [leg_L1]: stopped at tick 3029: published 3030 states (3005 steps), '
           'last tick 3029\n')
    assert parse_published_line(log) == {'states': 3030, 'steps': 3005, 'tick': 3029}
    # the last exit line counts (a log appended to by a restarted leg)
    again = log + '[INFO] [9.0] [leg_L1]: published 12 states (0 steps), last tick 0\n'
    assert parse_published_line(again) == {'states': 12, 'steps': 0, 'tick': 0}
    assert parse_published_line('no such line') is None
    # the line of leg_controller 0.1 (with influences) is not taken for the new one
    assert parse_published_line(
        'published 3030 states and 3005 influences, last tick 3029') is None


def test_exit_line_of_the_leg_node_is_parsed():
    # the format string leg_node.main logs at exit ('...'.format(...) with 'published' in it),
    # filled as it fills it
    tree = ast.parse((REPO / 'leg_controller' / 'nodes' / 'leg_node.py').read_text())
    formats = [n.func.value.value for n in ast.walk(tree)
               if isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute)
               and n.func.attr == 'format' and isinstance(n.func.value, ast.Constant)
               and isinstance(n.func.value.value, str) and 'published' in n.func.value.value]
    assert len(formats) == 1
    line = formats[0].format(stopped='stopped at tick', tick=7, states=8, steps=7)
    assert parse_published_line(f'[INFO] [3.0] [leg_R3]: {line}\n') == {
        'states': 8, 'steps': 7, 'tick': 7}
    assert KINDS == ('states', 'steps')  # the keys of the line and of the reports
