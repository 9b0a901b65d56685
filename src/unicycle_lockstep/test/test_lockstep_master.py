"""LockstepMaster without DDS: an injected clock and a fake graph drive the state machine."""

from __future__ import annotations

import math

import pytest

from unicycle_lockstep.lockstep_master import (
    EXIT_FAILED,
    EXIT_OK,
    EXIT_STALLED,
    Advance,
    Finish,
    LockstepMaster,
    MasterConfig,
    Prime,
    Publish,
    Refuse,
    Resend,
    RunParams,
    Start,
    jitter_stats,
)
from unicycle_lockstep.master_watch import Endpoint
from unicycle_model.paramset import ParameterError
from unicycle_model.seeds import SEED_MAX
from unicycle_scenario.report import RunReport

PERIOD = 54_945_055   # ns, 18.2 Hz
NS = '/unicycle'
WHEEL, TURNTABLE = f'{NS}/wheel/torque_cmd', f'{NS}/turntable/torque_cmd'
LATERAL = f'{NS}/lateral/torque_gs'
PARTICIPANTS = ('commander', 'longitudinal_controller', 'lateral_controller',
                'friction_compensator')


class FakeGraph:
    """The graph as the middleware would report it."""

    def __init__(self) -> None:
        self.nodes: set[str] = set()
        self.pubs: dict[str, set[str]] = {}
        self.subs: dict[str, int] = {}
        self.extra: dict[str, list[Endpoint]] = {}    # further endpoints (own GIDs)

    def complete(self) -> FakeGraph:
        self.nodes = {'plant', *PARTICIPANTS}
        self.pubs = {WHEEL: {f'{NS}/longitudinal_controller'},
                     LATERAL: {f'{NS}/lateral_controller'},
                     TURNTABLE: {f'{NS}/friction_compensator'},
                     f'{NS}/imu': {f'{NS}/plant'}}
        self.subs = {f'{NS}/imu': 3}
        return self

    def kill(self, name: str) -> None:
        self.nodes.discard(name)
        for pubs in self.pubs.values():
            pubs.discard(f'{NS}/{name}')

    def node_names(self):
        return set(self.nodes)

    def publishers(self, topic):
        return set(self.pubs.get(topic, ())) | {e.fqn for e in self.extra.get(topic, ())}

    def publisher_endpoints(self, topic):
        own = [Endpoint(f.rsplit('/', 1)[1], f.rsplit('/', 1)[0] or '/', f'gid{f}')
               for f in sorted(self.pubs.get(topic, ()))]
        return own + list(self.extra.get(topic, ()))

    def publisher_count(self, topic):
        return len(self.pubs.get(topic, ())) + len(self.extra.get(topic, ()))

    def subscriber_count(self, topic):
        return self.subs.get(topic, 0)

    def topics(self):
        return list(self.pubs)


VERDICTS = {'fall_time': None, 'overspeed_time': 0.0, 'wheel_saturation_time': 0.5}


def config(**changes) -> MasterConfig:
    base = dict(mode='lockstep', period_ns=PERIOD, duration=1.0, participants=PARTICIPANTS,
                inputs={'wheel': WHEEL, 'turntable': TURNTABLE}, watched=(f'{NS}/imu',),
                resend_after=0.5, stall_timeout=5.0, startup_timeout=30.0, end_on_fall=True,
                me=f'{NS}/plant')
    base.update(changes)
    return MasterConfig(**base)


def started(now=0.0, **changes):
    m = LockstepMaster(config(**changes), now, lambda: VERDICTS)
    graph = FakeGraph().complete()
    assert m.tick(now, graph) == [Start(0)]
    return m, graph


def answer(m: LockstepMaster, now: float) -> list:
    """Both commands of the current step arrive."""
    stamp = m.stamp_ns
    assert m.command('wheel', stamp, 'w', now) == []
    out = m.command('turntable', stamp, 't', now)
    return out


# ------------------------------------------------------------------ start-up
def test_start_waits_until_the_graph_has_been_complete_for_the_settle_time():
    m = LockstepMaster(config(settle=0.5), 0.0)
    graph = FakeGraph().complete()
    assert m.tick(0.1, graph) == []                  # complete from 0.1 s
    assert m.tick(0.4, graph) == []
    graph.nodes.discard('lateral_controller')        # incomplete again: the wait restarts
    assert m.tick(0.5, graph) == []
    graph.nodes.add('lateral_controller')
    assert m.tick(0.7, graph) == [] and m.tick(1.1, graph) == []
    assert m.tick(1.2, graph) == [Start(0)]


def test_start_waits_for_the_recorder_to_report_every_topic_matched():
    """A participant in ``ready_from`` (the recorder) must say ``ready: true`` first: a
    late DDS match between two other participants would lose the bag's first steps."""
    rec = f'{NS}/recorder'
    m = LockstepMaster(config(ready_from=(rec,), startup_timeout=1.0), 0.0)
    graph = FakeGraph().complete()
    assert m.tick(0.1, graph) == [] and not m.started                # nothing heard yet
    m.diagnostic(rec, 'waiting for publishers of /unicycle/imu',
                 {'ready': 'false', 'unmatched': f'{NS}/imu'})
    assert m.tick(0.2, graph) == []
    m.diagnostic(rec, 'recording: every topic matched', {'ready': 'true', 'unmatched': ''})
    assert m.tick(0.3, graph) == [Start(0)]
    late = LockstepMaster(config(ready_from=(rec,), startup_timeout=1.0), 0.0)
    late.diagnostic(rec, 'waiting', {'ready': 'false', 'unmatched': f'{NS}/imu'})
    fin = late.tick(2.0, graph)
    assert isinstance(fin[0], Finish) and f'{rec} not ready (unmatched: {NS}/imu)' in \
        fin[0].report.message


def test_start_waits_until_every_edge_is_matched_at_both_ends_then_at_once():
    """Exact readiness: a writer that has not yet matched a reader the graph
    already shows (the fresh-clone race that lost wheel/torque_cmd's step 0) holds the
    start; once every node's own counts reach the topology's, step 0 goes out with no
    settle."""
    lon, rec = f'{NS}/longitudinal_controller', f'{NS}/recorder'
    need = {lon: {f'pub {WHEEL}': 2, f'sub {NS}/imu': 1}, rec: {f'sub {WHEEL}': 1}}
    m = LockstepMaster(config(matches=need, startup_timeout=1.0), 0.0)
    graph = FakeGraph().complete()
    assert m.tick(0.1, graph) == []                                 # nothing reported
    m.diagnostic(rec, 'start-up: endpoints matched so far', {'matched': f'sub {WHEEL}=1'})
    m.diagnostic(lon, 'start-up: endpoints matched so far',
                 {'matched': f'pub {WHEEL}=1;sub {NS}/imu=1'})        # the plant only
    assert m.tick(0.2, graph) == [] and rec in m.matched_at and lon not in m.matched_at
    m.matched(lon, f'pub {WHEEL}=2;sub {NS}/imu=1;sub /clock=0')    # extra keys: ignored
    assert m.tick(0.25, graph) == [Start(0)]
    assert m.matched_at[lon] == 0.25
    late = LockstepMaster(config(matches=need, startup_timeout=1.0), 0.0)
    late.diagnostic(lon, 'x', {'matched': f'pub {WHEEL}=1;garbage;sub {NS}/imu=x'})
    fin = late.tick(2.0, graph)
    assert isinstance(fin[0], Finish)
    assert f'{lon} endpoints not matched: pub {WHEEL} 1/2, sub {NS}/imu 0/1' in \
        fin[0].report.message
    assert f'{rec} endpoints not matched: sub {WHEEL} 0/1' in fin[0].report.message


def test_start_waits_for_every_participant_command_publisher_and_sensor_subscriber():
    m = LockstepMaster(config(), 0.0)
    graph = FakeGraph().complete()
    graph.nodes.discard('lateral_controller')
    assert m.tick(0.1, graph) == [] and not m.started
    graph.nodes.add('lateral_controller')
    graph.subs = {}
    assert m.tick(0.2, graph) == []
    graph.subs = {f'{NS}/imu': 1}
    graph.pubs[TURNTABLE] = set()
    assert m.tick(0.3, graph) == []
    graph.pubs[TURNTABLE] = {f'{NS}/friction_compensator'}
    assert m.tick(0.4, graph) == [Start(0)] and m.started
    assert m.tick(0.41, graph) == []          # started once


def test_startup_timeout_names_the_missing_participants():
    m = LockstepMaster(config(startup_timeout=2.0), 10.0)
    graph = FakeGraph().complete()
    graph.kill('commander')
    graph.pubs[TURNTABLE] = set()
    assert m.tick(11.9, graph) == []
    (fin,) = m.tick(12.1, graph)
    assert isinstance(fin, Finish) and fin.code == EXIT_STALLED
    assert fin.report.status == 'startup_failed' and fin.report.exit_code == EXIT_STALLED
    assert 'participants missing from the graph: commander' in fin.report.message
    assert 'command publishers: wheel 1, turntable 0' in fin.report.message
    assert fin.report.wall_time == pytest.approx(2.1)
    assert m.tick(20.0, graph) == []          # finished: silent


def test_start_waits_for_the_endpoints_the_topology_expects():
    """A node that is in the graph but whose subscription is not yet discovered (a late
    DDS match: the recorder would miss the first steps) holds the start back, and a
    start-up timeout names the short topic."""
    imu = f'{NS}/imu'
    m = LockstepMaster(config(endpoints={imu: (1, 4)}, startup_timeout=2.0), 0.0)
    graph = FakeGraph().complete()            # 3 imu subscribers of 4
    assert m.tick(0.1, graph) == [] and not m.started
    (fin,) = m.tick(2.5, graph)
    assert isinstance(fin, Finish) and fin.report.status == 'startup_failed'
    assert f'endpoints missing: {imu} publishers 1/1, subscribers 3/4' in fin.report.message
    m = LockstepMaster(config(endpoints={imu: (1, 4)}), 0.0)
    graph.subs[imu] = 4
    assert m.tick(0.1, graph) == [Start(0)]


# ------------------------------------------------------------------ lockstep stepping
def test_a_step_advances_once_both_commands_of_its_stamp_arrived():
    m, _ = started()
    assert m.command('wheel', 0, 'w0', 0.1) == []
    (refused,) = m.command('wheel', PERIOD, 'w-future', 0.1)     # not the current stamp
    assert isinstance(refused, Refuse) and 'stamped for step 1 refused at step 0' in refused.reason
    assert m.command('turntable', 0, 't0', 0.1) == [Advance(0, {'wheel': 'w0',
                                                                'turntable': 't0'})]
    assert m.advanced(0.1) == [Publish(1)]
    assert m.command('turntable', 0, 't0', 0.2) == []             # repeat of a done step
    assert m.k == 1 and m.stamp_ns == PERIOD


class Cmd:
    """A command message with a run id (the master reads ``run_id`` when there is one)."""

    def __init__(self, value: str, run_id: int) -> None:
        self.value, self.run_id = value, run_id


def test_a_command_of_another_run_stamped_for_the_current_step_neither_wins_nor_stalls():
    """Run id: a foreign command for the step that is out, arriving before the
    run's own, is refused naming the topic, its run id and the expected one; the step then
    advances with the run's own command."""
    m, _ = started(run_id=42)
    foreign, ours = Cmd('foreign', 7), Cmd('ours', 42)
    (refused,) = m.command('wheel', 0, foreign, 0.1)
    assert isinstance(refused, Refuse) and refused.name == 'wheel'
    assert refused.reason.startswith(f'wheel command on {WHEEL} refused: foreign run id 7, '
                                     'expected 42')
    assert m.command('wheel', 0, ours, 0.1) == []
    turntable = Cmd('t0', 42)
    assert m.command('turntable', 0, turntable, 0.1) == [
        Advance(0, {'wheel': ours, 'turntable': turntable})]


def test_resend_cadence_without_progress():
    m, graph = started(0.0, resend_after=0.5)
    times = [0.1 * i for i in range(1, 23)]
    resends = [t for t in times if m.tick(t, graph) == [Resend(0)]]
    # first after > 0.5 s idle, then every > 0.5 s
    assert resends == pytest.approx([0.6, 1.2, 1.8])
    assert answer(m, 2.25) == [Advance(0, {'wheel': 'w', 'turntable': 't'})]
    m.advanced(2.25)
    assert m.tick(2.3, graph) == [] and m.tick(2.7, graph) == []   # progress resets idle
    assert m.tick(2.8, graph) == [Resend(1)]


def test_stall_blames_the_participant_at_the_head_of_the_wait_chain():
    m, graph = started(0.0, stall_timeout=5.0)
    answer(m, 0.1)
    m.advanced(0.1)
    m.command('wheel', m.stamp_ns, 'w', 0.2)      # the longitudinal path answered
    # the compensator reports that it waits for the lateral command; lateral dies silently
    m.diagnostic(f'{NS}/friction_compensator', 'waiting', {'waiting_for': LATERAL})
    m.diagnostic(f'{NS}/commander', 'running', {})
    # hung, not dead: still in the graph (a dead node is named by its absence: liveness)
    assert m.tick(5.1, graph) == [Resend(1)]      # 5.0 s without progress: not yet
    (fin,) = m.tick(5.3, graph)
    assert fin.code == EXIT_STALLED and fin.report.status == 'stalled'
    msg = fin.report.message
    assert msg.startswith('lockstep stalled at t = 0.055 s (step 1): stalled participant(s): '
                          'lateral_controller; plant waits for ' + TURNTABLE)
    assert f'friction_compensator waits for {LATERAL}' in msg
    assert 'no progress for 5.2 s; gone from the graph: none' in msg
    assert fin.report.stalled == ('lateral_controller',)
    assert fin.report.waiting_for == (TURNTABLE,)
    assert fin.values['stalled'] == 'lateral_controller'
    assert fin.values['waiting_for'] == TURNTABLE


def test_a_topic_nobody_ever_published_is_named():
    m, graph = started(0.0)
    graph.pubs[TURNTABLE] = set()
    stalled, chain = m.blame([f'{NS}/nothing'], graph)
    assert stalled == [f'(no publisher of {NS}/nothing)'] and chain == []


def test_running_clears_a_reported_wait():
    m, graph = started(0.0)
    m.diagnostic(f'{NS}/friction_compensator', 'waiting', {'waiting_for': LATERAL})
    m.diagnostic(f'{NS}/friction_compensator', 'running', {})
    assert m.blame([TURNTABLE], graph) == (['friction_compensator'], [])


# ------------------------------------------------------------------ end of run
def test_run_ends_at_the_step_of_its_duration_with_a_complete_report():
    m, _ = started(0.0, duration=1.0)
    end = math.ceil(1.0 * 1e9 / PERIOD)
    assert m.config.end_step == end == 19
    now = 0.0
    for k in range(end):
        now += 0.01
        assert answer(m, now) == [Advance(k, {'wheel': 'w', 'turntable': 't'})]
        out = m.advanced(now)
        assert out[0] == Publish(k + 1)
    fin = out[-1]
    assert isinstance(fin, Finish) and fin.code == EXIT_OK and fin.stamp_ns == end * PERIOD
    r = fin.report
    assert (r.status, r.exit_code, r.steps, r.mode) == ('complete', EXIT_OK, 19, 'lockstep')
    assert r.sim_time == pytest.approx(19 * PERIOD * 1e-9)
    assert r.wall_time == pytest.approx(0.19)
    assert r.real_time_factor == pytest.approx(r.sim_time / 0.19)
    assert r.message == f'run complete: 19 steps, {19 * PERIOD * 1e-9:.3f} s'
    assert r.participants == PARTICIPANTS and r.verdicts == VERDICTS and r.jitter == {}
    assert fin.values == {'steps': '19', 'sim_time': '1.044', 'wall_time': '0.190',
                          'real_time_factor': f'{r.real_time_factor:.2f}', 'fall_time': 'none',
                          'overspeed_time': '0.000', 'wheel_saturation_time': '0.500'}
    assert RunReport.from_yaml(r.to_yaml()) == r
    assert m.advanced(now) == [] and m.interrupted(now) is None


def test_a_fall_ends_the_run_with_status_1():
    m, _ = started(0.0)
    answer(m, 0.1)
    out = m.advanced(0.1, fallen=True, fall_detail='roll 0.700 rad, pitch 0.010 rad')
    assert out[0] == Publish(1)
    fin = out[1]
    assert fin.code == EXIT_FAILED and fin.report.status == 'fell'
    assert fin.report.message == 'fall at t = 0.055 s (roll 0.700 rad, pitch 0.010 rad)'


def test_a_fall_does_not_end_the_run_without_end_on_fall():
    m, _ = started(0.0, end_on_fall=False)
    answer(m, 0.1)
    assert m.advanced(0.1, fallen=True) == [Publish(1)]


def test_unlimited_duration_never_ends():
    m, _ = started(0.0, duration=0.0)
    assert m.config.end_step is None
    for k in range(50):
        answer(m, 0.1)
        assert m.advanced(0.1) == [Publish(k + 1)]


def test_interrupted_report():
    m, _ = started(0.0)
    answer(m, 0.1)
    m.advanced(0.1)
    r = m.interrupted(3.0)
    assert r.status == 'interrupted' and r.exit_code is None and r.steps == 1
    assert r.wall_time == pytest.approx(3.0) and r.finished
    assert LockstepMaster(config(), 0.0).interrupted(1.0).message == \
        'interrupted before stepping started'


# ------------------------------------------------------------------ realtime
def test_realtime_handshake_resends_step_0_and_blames_a_silent_participant():
    """A graph that never answers step 0 is re-sent it and, after the stall timeout,
    named -- the wall clock never starts on a graph that cannot steer the robot."""
    m = LockstepMaster(config(mode='realtime'), 0.0, lambda: {})
    graph = FakeGraph().complete()
    assert m.tick(0.0, graph) == [Prime(0)]
    # resent every 50 ms (its duration is how far the stamps lag the nodes' clock)
    assert m.tick(0.03, graph) == [] and m.tick(0.06, graph) == [Resend(0)]
    assert m.tick(0.09, graph) == [] and m.tick(0.12, graph) == [Resend(0)]
    m.command('wheel', 0, 'w', 0.7)
    (fin,) = m.tick(5.5, graph)
    assert isinstance(fin, Finish) and fin.report.status == 'stalled'
    assert 'friction_compensator' in fin.report.stalled
    assert fin.report.waiting_for == (TURNTABLE,) and not m.started


def test_jitter_statistics_of_synthetic_ticks():
    p = PERIOD * 1e-9
    periods = [p] * 197 + [p + 1e-3, p + 2e-3, 2 * p]      # 200 periods
    ticks = [0.0]
    for d in periods:
        ticks.append(ticks[-1] + d)
    j = jitter_stats(ticks, p)
    assert j['p99_ms'] == pytest.approx(2.0, abs=1e-6)      # 99th percentile of 200
    assert j['max_ms'] == pytest.approx(p * 1e3, abs=1e-6)
    assert j['missed_periods'] == 1


def test_realtime_steps_on_ticks_and_reports_jitter():
    m = LockstepMaster(config(mode='realtime', duration=0.5), 100.0, lambda: {})
    graph = FakeGraph().complete()
    # handshake: step 0 goes out and the clock starts once its commands came back
    assert m.tick(100.0, graph) == [Prime(0)] and not m.started
    assert m.realtime_tick(100.01) == []                     # no clock yet
    assert m.command('wheel', 0, 'w', 100.02) == []
    assert m.command('turntable', 0, 't', 100.0) == [Start(0)] and m.started
    assert m.command('wheel', PERIOD, 'w', 100.0) == []      # after it: no gating
    p = PERIOD * 1e-9
    now, out = 100.0, []
    for k in range(m.config.end_step):
        now += p if k != 4 else 2 * p                        # one late tick
        assert m.realtime_tick(now) == [Advance(k, None)]
        out = m.advanced(now)
    fin = out[-1]
    assert isinstance(fin, Finish) and fin.report.status == 'complete'
    assert fin.report.jitter['missed_periods'] == 1
    assert fin.report.jitter['max_ms'] == pytest.approx(p * 1e3, abs=1e-6)
    assert fin.values['missed_periods'] == '1'
    assert 'period jitter p99' in fin.report.message and 'missed periods 1' in fin.report.message
    assert m.tick(now + 100, graph) == []                    # no stall watch in realtime


# ------------------------------------------------------------------ run parameters
def test_run_params_seed_range_is_int64_and_participants_a_list():
    base = dict(duration=1.0, end_on_fall=True, startup_timeout=30.0)
    r = RunParams.from_mapping({**base, 'seed': SEED_MAX, 'participants': ['a', 'b']}, 'run')
    assert r.seed == SEED_MAX and r.participants == ('a', 'b') and r.report_file == ''
    assert RunParams.from_mapping({**base, 'seed': 1}, 'run').participants == ()
    with pytest.raises(ParameterError, match=r'run\.seed'):
        RunParams.from_mapping({**base, 'seed': SEED_MAX + 1}, 'run')
    with pytest.raises(ParameterError, match=r'run\.participants.*list of strings'):
        RunParams.from_mapping({**base, 'seed': 1, 'participants': 'a,b'}, 'run')


def test_config_refuses_a_bad_mode_and_period():
    with pytest.raises(ValueError, match='mode'):
        config(mode='fast')
    with pytest.raises(ValueError, match='period_ns'):
        config(period_ns=0)


def test_stepping_report_while_running():
    m, _ = started(2.0)
    answer(m, 2.5)
    m.advanced(2.5)
    r = m.report('stepping', 3.0, 'lockstep started')
    assert (r.status, r.exit_code, r.steps, r.finished) == ('stepping', None, 1, False)
    assert r.wall_time == pytest.approx(1.0) and r.participants == PARTICIPANTS
    assert LockstepMaster(config(), 0.0).report('starting', 5.0).wall_time == 0.0


def test_the_machine_imports_neither_rclpy_nor_messages():
    import subprocess
    import sys
    code = ('import sys, unicycle_lockstep.lockstep_master; '
            'print(sorted({m.split(".")[0] for m in sys.modules} & {"rclpy", "rcl_interfaces", '
            '"diagnostic_msgs", "unicycle_msgs", "rosgraph_msgs", "sensor_msgs"}))')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == '[]'


# --------------------------------------------------------------------------- foreign input
def test_future_stamped_foreign_command_never_drives_its_step():
    """Six 1e6 N*m commands stamped 20 steps ahead: refused at once, and step 20 runs on
    the genuine commands."""
    m, _ = started(duration=10.0)
    for _ in range(6):
        (r,) = m.command('turntable', 20 * PERIOD, 'foreign 1e6', 0.05)
        assert isinstance(r, Refuse) and 'step 20 refused at step 0' in r.reason
    for k in range(20):
        out = answer(m, 0.1 + k)
        assert isinstance(out[-1], Advance)
        m.advanced(0.1 + k)
    m.command('wheel', m.stamp_ns, 'w', 30.0)
    assert m.command('turntable', m.stamp_ns, 't', 30.0) == [
        Advance(20, {'wheel': 'w', 'turntable': 't'})]


def test_off_grid_command_snaps_and_far_off_one_is_refused_never_stalls():
    m, _ = started()
    assert m.command('wheel', 1, 'w', 0.1) == []                  # 1 ns off: step 0
    (r,) = m.command('turntable', PERIOD // 2 - 7, 'x', 0.1)      # 27 ms off: refused
    assert isinstance(r, Refuse) and 'off the step grid' in r.reason
    assert m.command('turntable', 0, 't', 0.1) == [Advance(0, {'wheel': 'w', 'turntable': 't'})]


def test_second_graph_on_the_domain_refuses_start_naming_the_duplicates():
    m = LockstepMaster(config(), 0.0)

    class Twice(FakeGraph):
        def node_names(self):
            return [*self.nodes, 'plant', 'commander']

    graph = Twice().complete()
    (fin,) = m.tick(0.1, graph)
    assert isinstance(fin, Finish) and fin.code == EXIT_STALLED
    assert fin.report.status == 'startup_failed'
    assert 'another graph on this ROS domain' in fin.report.message
    assert 'commander, plant' in fin.report.message and 'ROS_DOMAIN_ID' in fin.report.message


def test_second_time_master_publishing_clock_refuses_start():
    m = LockstepMaster(config(), 0.0)
    graph = FakeGraph().complete()
    graph.pubs['/clock'] = {f'{NS}/plant', '/other/plant'}
    (fin,) = m.tick(0.1, graph)
    assert 'another time master' in fin.report.message and '/other/plant' in fin.report.message


GUARDED = {WHEEL: (f'{NS}/longitudinal_controller',),
           LATERAL: (f'{NS}/lateral_controller',),
           TURNTABLE: (f'{NS}/friction_compensator',),
           f'{NS}/setpoint': (f'{NS}/commander',)}
HINT = {f'{NS}/setpoint': f'to command the robot, publish to {NS}/setpoint_in'}


def intruder(name='intruder', gid='feed', durability='reliable'):
    return Endpoint(name, NS, gid, durability)


def test_a_foreign_publisher_present_at_start_up_refuses_the_start_naming_it():
    m = LockstepMaster(config(guarded=GUARDED), 0.0)
    graph = FakeGraph().complete()
    graph.extra[WHEEL] = [intruder()]
    (fin,) = m.tick(0.1, graph)
    assert fin.code == EXIT_STALLED and fin.report.status == 'startup_failed'
    assert not m.started
    assert (f'node intruder (namespace {NS}, GID feed) publishes {WHEEL}'
            in fin.report.message)
    assert fin.report.foreign == (f'node intruder (namespace {NS}, GID feed) on {WHEEL}',)


def test_a_duplicate_name_at_start_up_names_both_endpoints_as_untold_apart():
    """The intruder took the controller's name and started first: which endpoint is the
    graph's cannot be told, so both are named and the run does not start."""
    m = LockstepMaster(config(guarded=GUARDED), 0.0)
    graph = FakeGraph().complete()
    graph.extra[WHEEL] = [intruder('longitudinal_controller')]
    graph.nodes = [*graph.nodes, 'longitudinal_controller']       # the name twice
    graph.node_names = lambda: list(graph.nodes)
    (fin,) = m.tick(0.1, graph)
    assert fin.report.status == 'startup_failed'
    assert 'another graph on this ROS domain' in fin.report.message
    assert len(fin.report.foreign) == 2
    assert f'GID gid{NS}/longitudinal_controller' in fin.report.message
    assert 'GID feed' in fin.report.message


@pytest.mark.parametrize('name', ['intruder', 'longitudinal_controller'])
def test_a_publisher_joining_mid_run_stops_the_run_before_the_step(name):
    """Whatever its name (the controller's own included): a new GID on a command topic
    ends the run before the step it could drive is integrated."""
    m, graph = started(guarded=GUARDED, duration=10.0)
    answer(m, 0.1)
    m.advanced(0.1)
    assert m.check_publishers(0.15, graph) == []
    graph.extra[WHEEL] = [intruder(name, 'c0ffee')]
    m.command('wheel', m.stamp_ns, 'w', 0.2)
    (fin,) = m.check_publishers(0.2, graph)          # before Advance(1) is carried out
    assert fin.code == EXIT_STALLED and fin.report.status == 'foreign_publisher'
    assert fin.report.steps == 1 and '(step 1, not taken)' in fin.report.message
    assert fin.report.foreign == (f'node {name} (namespace {NS}, GID c0ffee) on {WHEEL}',)
    assert fin.values['foreign_publishers'] == (f'topic={WHEEL},node={name},namespace={NS},'
                                                'gid=c0ffee')
    assert m.check_publishers(0.3, graph) == [] and m.tick(0.6, graph) == []   # once


def test_a_replaced_endpoint_is_found_by_the_periodic_gid_check():
    """Same count (the controller's endpoint gone, a foreign one there): the per-step count
    test passes, the watchdog's GID check ends the run."""
    m, graph = started(guarded=GUARDED, duration=10.0)
    graph.pubs[WHEEL] = set()
    graph.extra[WHEEL] = [intruder(gid='beef')]
    assert m.check_publishers(0.1, graph) == []
    fins = [a for a in m.tick(0.3, graph) if isinstance(a, Finish)]
    assert fins and fins[0].report.status == 'foreign_publisher'


def test_a_default_qos_setpoint_publisher_is_told_about_setpoint_in_and_its_qos():
    m, graph = started(guarded=GUARDED, guard_hints=HINT, duration=10.0)
    sp = f'{NS}/setpoint'
    graph.extra[sp] = [Endpoint('_ros2cli_4242', '/', 'abcd', 'volatile')]
    (fin,) = [a for a in m.tick(0.3, graph) if isinstance(a, Finish)]
    msg = fin.report.message
    assert f'node _ros2cli_4242 (namespace /, GID abcd) publishes {sp}' in msg
    assert 'volatile durability' in msg and 'QoS-incompatible' in msg
    assert msg.endswith(f'to command the robot, publish to {NS}/setpoint_in')


def test_a_duplicate_node_name_without_publishers_does_not_stop_a_stepping_graph():
    m, graph = started(guarded=GUARDED, duration=10.0)

    class Twice(FakeGraph):
        def node_names(self):
            return [*self.nodes, 'recorder', 'commander']

    twice = Twice().complete()
    out = m.tick(0.3, twice)
    assert not [a for a in out if isinstance(a, Finish)]
    (warn,) = [a for a in out if isinstance(a, Refuse)]
    assert 'commander' in warn.reason and 'this run goes on' in warn.reason
    assert not [a for a in m.tick(0.6, twice) if isinstance(a, Refuse)]   # once


def test_lockstep_dead_recorder_is_named_by_its_silent_status():
    """Lockstep too: the recorder answers no step; its 0.2 s status, silent for
    ``dead_after``, ends the run naming it (it used to go unnoticed until the DDS lease)."""
    rec = f'{NS}/recorder'
    m, graph = started(alive_from=(rec,), dead_after=1.0, duration=100.0)
    fins, now = [], 0.0
    for i in range(1, 60):
        now = 0.05 * i
        answer(m, now)
        m.advanced(now)
        if i <= 4:
            m.alive(rec, now)
        fins = [a for a in m.tick(now, graph) if isinstance(a, Finish)]
        if fins:
            break
    (fin,) = fins
    assert fin.code == EXIT_STALLED and fin.report.stalled == ('recorder',)
    assert 1.0 < fin.report.silent_for['recorder'] <= 1.0 + 0.3
    assert fin.report.message.startswith('lockstep: participant(s) dead or hung')


def test_lockstep_participant_gone_from_the_graph_is_named_at_the_next_check():
    m, graph = started(duration=100.0)
    graph.kill('lateral_controller')
    (fin,) = [a for a in m.tick(0.3, graph) if isinstance(a, Finish)]
    assert fin.report.stalled == ('lateral_controller',)
    assert 'gone from the graph: lateral_controller' in fin.report.message


def prime(m, graph, now=0.0):
    m.set_origin(1_797_000_000_123_456_789)
    assert m.tick(now, graph) == [Prime(0)]
    s0 = m.stamp_ns
    m.command('wheel', s0, 'w', now + 0.01)
    assert m.command('turntable', s0, 't', now + 0.01) == [Start(0)]


def test_realtime_stamps_follow_ros_time_on_the_grid():
    m = LockstepMaster(config(mode='realtime'), 0.0)
    graph = FakeGraph().complete()
    prime(m, graph)
    assert m.origin_ns % PERIOD == 0 and 0 <= 1_797_000_000_123_456_789 - m.origin_ns < PERIOD
    assert m.stamp_of(3) - m.stamp_of(0) == 3 * PERIOD
    assert m.sim_time == 0.0


def test_realtime_dead_participant_is_named_within_the_dead_time():
    m = LockstepMaster(config(mode='realtime', dead_after=1.0), 0.0)
    graph = FakeGraph().complete()
    prime(m, graph)
    now = 0.0
    while now < 0.9:
        now += 0.05
        m.realtime_tick(now)
        m.command('wheel', m.stamp_ns, 'w', now)
        m.command('turntable', m.stamp_ns, 't', now)
        assert not [a for a in m.tick(now, graph) if isinstance(a, Finish)]
    graph.kill('commander')                   # the commander sends no command: graph view
    (fin,) = [a for a in m.tick(now + 0.3, graph) if isinstance(a, Finish)]
    assert fin.code == EXIT_STALLED and 'commander' in fin.report.stalled


def test_realtime_silent_command_input_blames_its_publisher():
    m = LockstepMaster(config(mode='realtime', dead_after=1.0), 0.0)
    graph = FakeGraph().complete()
    prime(m, graph)
    for i in range(1, 30):                    # the wheel command stops at once
        now = 0.05 * i
        m.command('turntable', m.stamp_ns, 't', now)
        fins = [a for a in m.tick(now, graph) if isinstance(a, Finish)]
        if fins:
            break
    (fin,) = fins
    assert now <= 1.0 + 0.3 and fin.code == EXIT_STALLED
    assert fin.report.stalled == ('longitudinal_controller',)
    assert WHEEL in fin.report.message


def test_realtime_silent_heartbeat_names_the_commander():
    """A SIGKILLed commander stays in the graph view until its DDS lease ends (20 s with
    Fast DDS); its silent ``setpoint`` names it within the dead time."""
    sp = f'{NS}/setpoint'
    m = LockstepMaster(config(mode='realtime', dead_after=1.0, heartbeats={'setpoint': sp}),
                       0.0)
    graph = FakeGraph().complete()
    graph.pubs[sp] = {f'{NS}/commander'}
    prime(m, graph)
    fins = []
    for i in range(1, 30):
        now = 0.05 * i
        m.command('wheel', m.stamp_ns, 'w', now)
        m.command('turntable', m.stamp_ns, 't', now)
        if i < 4:
            m.heard('setpoint', now)
        fins = [a for a in m.tick(now, graph) if isinstance(a, Finish)]
        if fins:
            break
    (fin,) = fins
    assert fin.report.stalled == ('commander',) and now <= 0.2 + 1.0 + 0.3


def test_realtime_silent_recorder_status_names_the_recorder_with_its_silence():
    """Liveness: the recorder publishes no step output and a SIGKILLed node stays in
    the graph view for the DDS lease (20 s); it re-publishes its ``/diagnostics`` status
    every 0.2 s, and its silence names it within ``dead_after`` + the check period, the
    report saying how long it had been silent (the detection delay's bound)."""
    rec = f'{NS}/recorder'
    m = LockstepMaster(config(mode='realtime', dead_after=1.0, alive_from=(rec,)), 0.0)
    graph = FakeGraph().complete()
    prime(m, graph)
    fins, last = [], 0.0
    for i in range(1, 60):
        now = 0.05 * i
        m.command('wheel', m.stamp_ns, 'w', now)
        m.command('turntable', m.stamp_ns, 't', now)
        m.alive(f'{NS}/plant', now)             # someone else's status keeps nobody alive
        if i <= 10 and i % 4 == 0:
            m.alive(rec, now)
            last = now
        fins = [a for a in m.tick(now, graph) if isinstance(a, Finish)]
        if fins:
            break
    (fin,) = fins
    assert fin.code == EXIT_STALLED and fin.report.stalled == ('recorder',)
    silent = fin.report.silent_for['recorder']
    assert silent == pytest.approx(now - last, abs=1e-3) and 1.0 < silent <= 1.0 + 0.3
    assert 'recorder (' in fin.report.message and fin.values['silent_for'].startswith('recorder=')
    assert RunReport.from_yaml(fin.report.to_yaml()).silent_for == fin.report.silent_for


def test_an_unnamed_foreign_endpoint_halts_at_once_and_ends_once_named():
    """DDS shows a new endpoint before the ROS graph names its node: no step from then
    on (``halted``), the end once the name is there -- or after ``NAME_WAIT`` unnamed."""
    from unicycle_lockstep.lockstep_master import NAME_WAIT
    m, graph = started(guarded=GUARDED, duration=10.0)
    graph.extra[WHEEL] = [intruder('_NODE_NAME_UNKNOWN_', 'c0ffee')]
    (halt,) = m.check_publishers(0.1, graph)               # said at once
    assert isinstance(halt, Refuse) and m.halted and not m.finished
    assert halt.reason.startswith('halted at t = 0.000 s (step 0, not taken): node '
                                  '_NODE_NAME_UNKNOWN_') and 'GID c0ffee' in halt.reason
    assert m.tick(0.12, graph) == []                       # still unnamed: wait
    graph.extra[WHEEL] = [intruder('rogue', 'c0ffee')]
    (fin,) = m.tick(0.14, graph)
    assert fin.report.foreign == (f'node rogue (namespace {NS}, GID c0ffee) on {WHEEL}',)
    m2, graph2 = started(guarded=GUARDED, duration=10.0)
    graph2.extra[WHEEL] = [intruder('_NODE_NAME_UNKNOWN_', 'c0ffee')]
    assert len(m2.check_publishers(0.1, graph2)) == 1
    graph2.extra[WHEEL] = []                               # gone before it was named
    assert m2.tick(0.1 + NAME_WAIT / 2, graph2) == []
    (fin,) = m2.tick(0.1 + NAME_WAIT + 0.01, graph2)
    assert fin.report.status == 'foreign_publisher' and 'GID c0ffee' in fin.report.message


def test_a_foreign_sample_delivered_before_the_graph_view_names_its_writer_is_refused():
    """DDS matches a writer before it delivers a sample, and names it in the graph view
    later: a command whose subscription has matched more publishers than the topology's
    is refused on delivery, the step is not taken, the run ends naming the writer once the
    graph view shows it -- or after ``NAME_WAIT`` with the count alone."""
    from unicycle_lockstep.lockstep_master import NAME_WAIT
    m, graph = started(guarded=GUARDED, duration=10.0)
    assert m.admit('wheel', 1, 0.05) == (True, [])         # the topology's one publisher
    take, (halt,) = m.admit('wheel', 2, 0.1)               # the graph view shows nothing
    assert not take and m.halted and not m.finished
    assert m.check_publishers(0.1, graph) == [] and m.halted    # nothing named yet
    assert isinstance(halt, Refuse) and halt.at_once and halt.reason.startswith(
        f'halted at t = 0.000 s (step 0, not taken): {WHEEL}: its subscription has matched '
        '2 publishers, the topology has 1')
    assert m.admit('wheel', 1, 0.11) == (False, [])        # halted: nothing is taken
    assert m.command('wheel', m.stamp_ns, 'w', 0.12) == []
    assert m.tick(0.13, graph) == []                       # not named: wait
    graph.extra[WHEEL] = [intruder('rogue', 'c0ffee')]
    (fin,) = m.tick(0.2, graph)
    assert fin.code == EXIT_STALLED and fin.report.steps == 0
    assert fin.report.foreign == (f'node rogue (namespace {NS}, GID c0ffee) on {WHEEL}',)
    m2, graph2 = started(guarded=GUARDED, duration=10.0)
    assert not m2.admit('wheel', 2, 0.1)[0]
    assert m2.tick(0.1 + NAME_WAIT / 2, graph2) == []
    (fin,) = m2.tick(0.1 + NAME_WAIT + 0.01, graph2)
    assert fin.report.status == 'foreign_publisher' and fin.code == EXIT_STALLED
    assert f'{WHEEL}: its subscription has matched 2 publishers' in fin.report.message


def test_admit_before_stepping_starts_takes_every_sample():
    m = LockstepMaster(config(guarded=GUARDED), 0.0, lambda: VERDICTS)
    assert m.admit('wheel', 3, 0.0) == (True, [])          # the guard is not armed yet
