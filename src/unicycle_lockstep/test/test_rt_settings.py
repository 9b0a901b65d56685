"""Process real-time settings: refusals are warnings, GC out of the period."""

import gc
import os

import pytest

from unicycle_lockstep import rt_settings
from unicycle_lockstep.graph_params import GraphParams
from unicycle_lockstep.rt_settings import SlackCollector, after_startup, apply_rt, parse_cpu_list
from unicycle_model.paramset import ParameterError

GRAPH = dict(mode='realtime', resend_after=0.5, stall_timeout=5.0, command_timeout_periods=3,
             command_grace_periods=10, command_loss='hold', dead_after=1.0,
             executor='events')


def test_cpu_lists():
    assert parse_cpu_list('') == frozenset() and parse_cpu_list(' ') == frozenset()
    assert parse_cpu_list('1') == {1}
    assert parse_cpu_list('0,2-3') == {0, 2, 3}
    for bad in ('a', '3-1', '-1', '1,,2', '1-'):
        with pytest.raises(ValueError, match=r'graph.cpu_affinity = .*expected a CPU list'):
            parse_cpu_list(bad)


def test_graph_params_validate_the_settings():
    g = GraphParams.from_mapping(GRAPH)
    assert g.rt_priority == 0 and g.cpu_affinity == ''          # off by default
    assert GraphParams.from_mapping({**GRAPH, 'rt_priority': 50, 'cpu_affinity': '1'})
    with pytest.raises(ParameterError, match='cpu_affinity'):
        GraphParams.from_mapping({**GRAPH, 'cpu_affinity': 'one'})
    with pytest.raises(ParameterError, match='rt_priority'):
        GraphParams.from_mapping({**GRAPH, 'rt_priority': 100})


def test_refused_settings_are_warnings_not_errors():
    def refuse(*_a):
        raise PermissionError(1, 'Operation not permitted')
    w = apply_rt(50, {1}, set_scheduler=refuse, set_affinity=refuse, threads=lambda: [0])
    assert len(w) == 2
    assert w[0].startswith('graph.rt_priority = 50: SCHED_FIFO refused')
    assert 'Operation not permitted' in w[0] and 'CAP_SYS_NICE' in w[0]
    assert w[1].startswith("graph.cpu_affinity = '1': refused")


def test_a_cpu_that_does_not_exist_is_refused_by_the_kernel():
    before = os.sched_getaffinity(0)
    w = apply_rt(0, {4000}, threads=lambda: [0])                 # the real call
    assert len(w) == 1 and "graph.cpu_affinity = '4000': refused" in w[0], w
    assert os.sched_getaffinity(0) == before


def test_settings_go_to_every_thread_and_off_means_untouched():
    calls = []
    w = apply_rt(7, {0, 1}, set_scheduler=lambda *a: calls.append(('fifo', a[0], a[1])),
                 set_affinity=lambda *a: calls.append(('cpus', *a)), threads=lambda: [11, 12])
    assert w == []
    assert calls == [('fifo', 11, os.SCHED_FIFO), ('fifo', 12, os.SCHED_FIFO),
                     ('cpus', 11, [0, 1]), ('cpus', 12, [0, 1])]
    calls.clear()
    assert apply_rt(0, set(), set_scheduler=lambda *a: calls.append(a),
                    set_affinity=lambda *a: calls.append(a)) == [] and calls == []
    assert os.getpid() in rt_settings.thread_ids()


class _Logger:
    def __init__(self):
        self.warnings, self.infos = [], []

    def warning(self, text):
        self.warnings.append(text)

    def info(self, text):
        self.infos.append(text)


class _Node:
    def __init__(self, **graph):
        self.graph = GraphParams.from_mapping({**GRAPH, **graph})
        self.logger = _Logger()
        self.diagnosed = []

    def get_logger(self):
        return self.logger

    def diagnose(self, level, message, stamp_ns, force=False, **values):
        self.diagnosed.append((level, message, values))


def test_after_startup_freezes_and_reports_a_refusal(monkeypatch):
    def refuse(*_a):
        raise PermissionError(1, 'Operation not permitted')
    monkeypatch.setattr(os, 'sched_setscheduler', refuse)
    node = _Node(rt_priority=30)
    try:
        w = after_startup(node)
        assert gc.get_freeze_count() > 0
    finally:
        gc.unfreeze()
    assert len(w) == 1 and node.logger.warnings == w
    (level, message, values), = node.diagnosed
    assert message == 'real-time settings refused' and 'rt_priority = 30' in values['detail']
    quiet = _Node()
    try:
        assert after_startup(quiet) == [] and quiet.diagnosed == [] and not quiet.logger.infos
    finally:
        gc.unfreeze()


def test_slack_collector_keeps_collections_between_ticks(monkeypatch):
    gens = []
    monkeypatch.setattr(gc, 'collect', lambda generation=2: gens.append(generation))
    was = gc.isenabled()
    c = SlackCollector(full_every=3)
    try:
        c.start()
        assert not gc.isenabled()                    # no automatic collection inside a tick
        for _ in range(7):
            c.slack()
        assert gens == [0, 0, 2, 0, 0, 2, 0]
        st = c.stats()
        assert st['gc_count'] == 7 and 0 <= st['gc_mean_ms'] <= st['gc_max_ms']
    finally:
        c.stop()
        gc.unfreeze()
    assert gc.isenabled() == was
    c.slack()
    assert len(gens) == 7                            # stopped: no more
    with pytest.raises(ValueError, match='full_every'):
        SlackCollector(0)


def test_the_refusal_level_is_diagnostic_status_warn():
    from diagnostic_msgs.msg import DiagnosticStatus

    from unicycle_lockstep.rt_settings import WARN_LEVEL
    assert bytes([WARN_LEVEL]) == DiagnosticStatus.WARN
