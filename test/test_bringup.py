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

"""The bring-up: one parameter set for both renderings, a Graph that watches and stops in order.

The children here are tiny Python scripts (no ROS), so that each behaviour (a child dying,
a kill and a restart, the stop order around the drain) is seen on its own.
"""

import os
from pathlib import Path
import signal
import sys
import time

import pytest
import yaml

from leg_controller.app.bringup import (
    complete_options, Graph, leg_parameters, next_bag_dir, parameter_overrides, ros_arguments,
    run_graph)
from leg_controller.app.options import RunError, RunOptions
from leg_controller.model import LEGS, Params
from leg_controller.supervisor import exit_description
from leg_controller.tables import LEG_NODE_SPECS

pytestmark = pytest.mark.graph

ON_SIGINT = ('import signal, sys, time\n'
             'def stop(*_):\n'
             '    open(sys.argv[1], "a").write(sys.argv[2] + "\\n")\n'
             '    sys.exit(0)\n'
             'signal.signal(signal.SIGINT, stop)\n'
             'open(sys.argv[1] + "." + sys.argv[2], "w").close()\n'
             'time.sleep(60)\n')
"""A child that notes its name in a file when SIGINT stops it (``<file>.<name>``: ready)."""


def test_both_renderings_of_the_leg_parameters_are_the_same_values():
    opts = RunOptions(mode='lockstep', ticks=123, initial_positions_mm=(1.5, -2, 3, 4, 5, 6),
                      initial_phases=(0, 1, 0, 0, 1, 0), namespace='robot1')
    for leg in LEGS:
        params = leg_parameters(leg, opts)
        assert set(params) <= set(LEG_NODE_SPECS)
        args = ros_arguments(f'leg_{leg}', opts.namespace, params)
        assert args[:5] == ['--ros-args', '-r', f'__node:=leg_{leg}', '-r', '__ns:=/robot1']
        from_args = {}
        for flag, item in zip(args[5::2], args[6::2]):
            assert flag == '-p'
            name, value = item.split(':=', 1)
            from_args[name] = yaml.safe_load(value)  # as rcl reads a -p value
        overrides = {p.name: p.value for p in parameter_overrides(params)}
        assert from_args == overrides == params
        for name, value in params.items():  # and the types are those of the table
            kind = LEG_NODE_SPECS[name].kind
            assert type(value) is {'float': float, 'int': int, 'str': str}[kind], name
    assert leg_parameters('R2', opts)['initial_phase'] == 1
    assert leg_parameters('L1', opts)['max_ticks'] == 123
    # the recorder only: the monitor takes the progress from the recorder's status
    assert leg_parameters('L1', opts)['start_subscribers'] == 1
    unrecorded = leg_parameters('L1', RunOptions(record=False))  # then the monitor subscribes
    assert unrecorded['start_subscribers'] == 1
    assert 'start_influence_subscribers' not in unrecorded  # gone with the Influence topic


def test_text_parameters_stay_text_when_rendered_as_ros_arguments():
    """An empty text (rcl refused ``-p description_file:=``) or one YAML reads as a number."""
    texts = ['', 'true', '1.5', 'a: b', "it's", 'say "hi"', '/tmp/x y']
    args = ros_arguments('n', '', {f'p{i}': t for i, t in enumerate(texts)})
    items = args[args.index('__ns:=/') + 1:]
    assert items[::2] == ['-p'] * len(texts)
    got = [yaml.safe_load(item.split(':=', 1)[1]) for item in items[1::2]]
    assert got == texts
    listed = ros_arguments('n', '', {'topics': ('', 'true')})[-1].split(':=', 1)[1]
    assert yaml.safe_load(listed) == ['', 'true']
    # plain text stays plain (a leg node reads its own -p leg:=ID before rcl does)
    assert ros_arguments('n', '', {'leg': 'L1'})[-1] == 'leg:=L1'


def test_complete_options_returns_a_new_value_and_names_bad_options():
    opts = RunOptions(duration_s=1.0)
    done = complete_options(opts, Params())
    assert done.ticks == 200 and opts.ticks is None
    assert complete_options(RunOptions(mode='realtime', ticks=400), Params()).duration_s == 2.0
    with pytest.raises(RunError, match='lockstep needs'):
        complete_options(RunOptions(), Params())
    with pytest.raises(RunError, match='initial positions'):
        complete_options(RunOptions(ticks=5, initial_positions_mm=(1.0, 2.0)), Params())


def monitor_name_of(opts: RunOptions) -> str:
    """Run ``opts`` and return the ROS name its monitor node had while the legs walked."""
    names = []
    with open(os.devnull, 'w') as quiet:
        run_graph(opts, stream=quiet,
                  on_ready=lambda graph: names.append(graph.node('hexapod_monitor').get_name()))
    assert len(names) == 1
    return names[0]


def test_run_graph_changes_neither_options_nor_environment():
    env_before = dict(os.environ)
    opts = RunOptions(duration_s=0.1, single_process=True, record=False,
                      domain_id=int(os.environ['ROS_DOMAIN_ID']))
    names = []
    with open(os.devnull, 'w') as quiet:
        result = run_graph(opts, stream=quiet, on_ready=lambda graph: names.append(
            graph.node('hexapod_monitor').get_name()))
    assert result.ticks == {leg: 20 for leg in LEGS}  # 0.1 s of 5 ms ticks
    assert opts.ticks is None
    assert dict(os.environ) == env_before
    # all six legs but no recorder here (it may run on another host): a name of its own
    assert names == ['hexapod_monitor_L1_L2_L3_R1_R2_R3']


def test_run_graph_names_the_monitor_of_a_part_of_the_legs_after_them():
    """Each host of a spread graph runs its own monitor, named for its legs (multihost)."""
    opts = RunOptions(mode='realtime', duration_s=0.3, single_process=True, record=False,
                      legs=('L1', 'L2', 'L3'), domain_id=int(os.environ['ROS_DOMAIN_ID']))
    assert monitor_name_of(opts) == 'hexapod_monitor_L1_L2_L3'


def test_a_dead_child_is_detected_and_named(tmp_path):
    with Graph(log_dir=tmp_path) as graph:
        graph.start('short_lived', [sys.executable, '-c', 'print("bye"); raise SystemExit(3)'])
        with pytest.raises(RunError, match='short_lived exited early with exit code 3'):
            graph.spin_until(lambda: False, 30.0)
        assert graph.exited() == {'short_lived': 3}
        assert 'bye' in graph.tail('short_lived')


def test_kill_and_restart_a_child(tmp_path):
    with Graph(log_dir=tmp_path) as graph:
        first = graph.start('sleeper', [sys.executable, '-c', 'import time; time.sleep(60)'])
        assert graph.kill('sleeper') == -9
        graph.spin_for(0.2)  # a killed child is no error
        second = graph.restart('sleeper')
        assert second.pid != first.pid and second.poll() is None
        assert graph.pids() == {'sleeper': second.pid}
    assert second.poll() is not None  # stopped at the exit


def test_stop_goes_by_rank_and_drains_before_the_recorder_rank(tmp_path):
    order = tmp_path / 'order.txt'
    seen = {}
    with Graph(log_dir=tmp_path) as graph:
        for name, rank in (('recorder_like', 100), ('leg_like', 0), ('bridge_like', 50)):
            graph.start(name, [sys.executable, '-c', ON_SIGINT, str(order), name], rank)
        assert graph.spin_until(lambda: all(
            (tmp_path / f'order.txt.{n}').exists() for n in graph.pids()), 30.0)

        def drained() -> bool:
            seen['exited'] = sorted(graph.exited())
            return True

        codes = graph.stop(drain=drained)
    assert order.read_text().split() == ['leg_like', 'bridge_like', 'recorder_like']
    assert seen['exited'] == ['bridge_like', 'leg_like']  # the recorder rank still ran
    assert codes == {'leg_like': 0, 'bridge_like': 0, 'recorder_like': 0}


SLEEPER = [sys.executable, '-c', 'import time; time.sleep(60)']


def test_a_child_that_may_die_is_reported_once_and_the_graph_goes_on(tmp_path):
    seen = []
    with Graph(log_dir=tmp_path, on_event=seen.append) as graph:
        graph.start('leg_like', SLEEPER, on_exit='continue')
        graph.start('other', SLEEPER)
        os.kill(graph.pids()['leg_like'], signal.SIGKILL)
        assert graph.spin_until(lambda: bool(graph.events), 30.0)
        graph.spin_for(0.5)  # no second report, no restart, no error
        assert [(e.name, e.kind, e.code) for e in graph.events] == [
            ('leg_like', 'died', -signal.SIGKILL)]
        assert seen == graph.events
        assert graph.events[0].describe().startswith('leg_like died at ')
        assert graph.events[0].describe().endswith(': killed by SIGKILL')
        assert graph.lost() == ['leg_like']
        assert graph.exited() == {'leg_like': -signal.SIGKILL}  # the other still runs


def test_respawn_waits_the_delay_and_may_start_another_command(tmp_path):
    marker = tmp_path / 'second.txt'
    second = [sys.executable, '-c',
              f'import time; open({str(marker)!r}, "w").close(); time.sleep(60)']
    asked = []

    def before(name):
        asked.append(name)
        return second

    with Graph(log_dir=tmp_path) as graph:
        first = graph.start('rec_like', SLEEPER, on_exit='respawn', respawn_delay_s=0.8,
                            before_respawn=before)
        graph.spin_for(0.2)
        os.kill(first.pid, signal.SIGKILL)
        assert graph.spin_until(lambda: len(graph.events) == 2, 30.0)
        died, restarted = graph.events
        assert (died.name, died.kind, died.code) == ('rec_like', 'died', -signal.SIGKILL)
        assert (restarted.name, restarted.kind) == ('rec_like', 'restarted')
        assert restarted.time_s - died.time_s >= 0.8
        assert restarted.pid == graph.pids()['rec_like'] != first.pid
        assert asked == ['rec_like']
        assert graph.spin_until(marker.exists, 30.0)  # the command before_respawn gave
        assert graph.lost() == []
        # and it is watched again: a second death is a second event
        os.kill(restarted.pid, signal.SIGTERM)
        assert graph.spin_until(lambda: len(graph.events) >= 3, 30.0)
        assert graph.events[2].code == -signal.SIGTERM


def test_respawn_if_killed_respawns_a_signal_and_fails_on_an_own_exit(tmp_path):
    # A recorder that ends by itself (full disk: exit 1) must end the run, not be restarted
    # into a new bag on the same disk over and over; a killed one is restarted.
    with Graph(log_dir=tmp_path) as graph:
        first = graph.start('rec_like', SLEEPER, on_exit='respawn_if_killed',
                            respawn_delay_s=0.0)
        os.kill(first.pid, signal.SIGKILL)
        assert graph.spin_until(lambda: len(graph.events) == 2, 30.0)
        assert [e.kind for e in graph.events] == ['died', 'restarted']
        graph.start('quits', [sys.executable, '-c', 'raise SystemExit(1)'],
                    on_exit='respawn_if_killed', respawn_delay_s=0.0)
        with pytest.raises(RunError, match='quits exited early with exit code 1'):
            graph.spin_until(lambda: False, 30.0)
        assert [e.kind for e in graph.events] == ['died', 'restarted']  # no restart of it


def test_policy_names_a_bad_choice():
    assert exit_description(-9) == 'killed by SIGKILL'
    assert exit_description(3) == 'exit code 3'
    with Graph() as graph:
        with pytest.raises(RunError, match='on_exit .* is not one of fail, continue, respawn, '
                                           'respawn_if_killed'):
            graph.start('x', SLEEPER, on_exit='ignore')
        with pytest.raises(RunError, match='respawn delay'):
            graph.start('x', SLEEPER, on_exit='respawn', respawn_delay_s=-1.0)


def test_next_bag_dir_numbers_siblings(tmp_path):
    first = tmp_path / 'walk'
    assert [next_bag_dir(first, i) for i in range(3)] == [
        first, tmp_path / 'walk_1', tmp_path / 'walk_2']


def test_exit_status_says_whether_anything_died():
    from leg_controller.app.bringup import ChildEvent, RunResult
    from leg_controller.cli.run import exit_status, EXIT_STATUS

    died = ChildEvent(1.0, 'leg_L2', 'died', -9)
    back = ChildEvent(2.0, 'leg_L2', 'restarted', pid=5)
    assert exit_status(RunResult(None, {}, False)) == 0
    assert exit_status(RunResult(None, {}, False, events=[died, back])) == 1
    assert exit_status(RunResult(None, {}, False, events=[died],
                                 stopped_early='lockstep cannot advance')) == 3
    assert exit_status(RunResult(None, {}, True, events=[died])) == 130
    # a lockstep bag holding a tick twice (two graphs mixed) outranks a death
    assert exit_status(RunResult(None, {}, False, events=[died],
                                 stopped_early='lockstep cannot advance'), duplicates=True) == 5
    # a lockstep bag short of what the legs published
    assert exit_status(RunResult(None, {}, False, shortfall={'/legs/L1/state': (3, 4)})) == 6
    for code in (0, 1, 2, 3, 4, 5, 6, 130):  # and --help documents each
        assert f'\n  {code} ' in EXIT_STATUS


def test_recorder_shortfall_names_each_topic_and_how_many_it_lacks():
    from leg_controller.app.bringup import recorder_shortfall, shortfall_message

    expected = {'/legs/L1/state': 2001, '/legs/L3/state': 2001, '/legs/R1/state': 2001}
    stored = {'/legs/L1/state': 2001, '/legs/L3/state': 1773}
    shortfall = recorder_shortfall(expected, stored)
    assert shortfall == {'/legs/L3/state': (1773, 2001), '/legs/R1/state': (0, 2001)}
    text = shortfall_message(Path('b'), shortfall)
    assert '/legs/L3/state lacks 228 of 2001' in text
    assert '/legs/R1/state lacks 2001 of 2001' in text
    assert '/legs/L1/state' not in text
    assert recorder_shortfall(expected, {**stored, '/legs/L3/state': 2001,
                                         '/legs/R1/state': 2001}) == {}


def test_lockstep_run_whose_bag_lacks_messages_fails_naming_them(
        tmp_path, monkeypatch, capfd):
    """A bag short of what the legs published: exit 6 naming the topic, not success.

    A real lockstep run of 40 ticks; after the recorder closed its bag, the counts read from
    it (``stored_counts``, checked here to be the bag's real ones) are reported 5 short on
    one topic, as a recorder that lost messages would leave them.
    """
    import leg_controller.app.bringup as bringup
    from leg_controller.cli import main

    real = bringup.stored_counts
    seen = {}

    def short_by_five(bag_dir, fallback):  # noqa: ANN001, ANN202
        counts = real(bag_dir, fallback)
        seen.update(counts)
        return {**counts, '/legs/L3/state': counts['/legs/L3/state'] - 5}

    monkeypatch.setattr(bringup, 'stored_counts', short_by_five)
    code = main(['run', '--ticks', '40', '--out', str(tmp_path / 'bag'), '--no-summary',
                 '--domain-id', os.environ['ROS_DOMAIN_ID']])
    err = capfd.readouterr().err
    assert code == 6, err[-2000:]
    assert seen['/legs/L3/state'] == 41 and seen['/legs/R1/state'] == 41  # the bag's
    assert 'hexapod run: error: the recorder did not store every message' in err
    assert '/legs/L3/state lacks 5 of 41 (36 stored)' in err


def test_lockstep_drain_waits_for_the_exact_counts_then_trusts_the_bag(
        tmp_path, monkeypatch, capfd):
    """The drain waits for every message (here: a status that never reports them all).

    When the recorder's status stays short of the exact counts, the drain waits its whole
    limit (shortened here) instead of calling 30 s of unchanged counts success; what
    decides is the closed bag, complete here, so the run succeeds.
    """
    import leg_controller.app.bringup as bringup
    from leg_controller.cli import main
    from leg_controller.nodes.monitor import Monitor

    reported = Monitor.recorder_counts

    def one_short(self):  # noqa: ANN001, ANN202
        counts = reported(self)
        if '/legs/L1/state' in counts:
            counts['/legs/L1/state'] -= 1
        return counts

    monkeypatch.setattr(Monitor, 'recorder_counts', one_short)
    monkeypatch.setattr(bringup, 'DRAIN_TIMEOUT_S', 4.0)
    t0 = time.monotonic()
    code = main(['run', '--ticks', '40', '--out', str(tmp_path / 'bag'), '--no-summary',
                 '--domain-id', os.environ['ROS_DOMAIN_ID']])
    err = capfd.readouterr().err
    assert code == 0, err[-2000:]
    assert time.monotonic() - t0 >= 4.0  # it waited the drain's limit
    assert ' lacks ' not in err


def test_sigint_latch_turns_the_signal_into_one_interrupt_between_spins():
    """SIGINT during a run only sets the latch; the Graph raises it after the spin returns.

    ``signal.raise_signal`` runs the Python-level handler before it returns, so each
    check below follows its signal directly (no waiting). The latch alone:
    test/test_signals.py.
    """
    from leg_controller.runtime.signals import SignalLatch

    with SignalLatch() as latch:
        with Graph(domain_id=int(os.environ['ROS_DOMAIN_ID']), interrupted=latch.take) as g:
            g.spin_once(0.01)  # nothing pending: returns
            signal.raise_signal(signal.SIGINT)
            with pytest.raises(KeyboardInterrupt):
                g.spin_until(lambda: False, 5.0, check=False)
            g.spin_once(0.01)  # raised once only
