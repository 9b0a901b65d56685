"""A campaign whose graph re-runs would go to a ROS domain another run holds is refused
before any run starts: status 2, a clear message naming the domain and the holder, no
traceback, no results file (as the runner refuses such a domain)."""

from __future__ import annotations

import os
import subprocess
import sys

from unicycle_experiments import campaign_cli

#: this test's ROS domain (shifted by ``UNICYCLE_TEST_DOMAIN_OFFSET``)
DOMAIN = 57 + int(os.environ.get('UNICYCLE_TEST_DOMAIN_OFFSET', '0'))

CAMPAIGN = """
name: domain
base: straight
seed: 1
runs: 2
factors:
  - {name: speed, target: initial.wheel_speed, uniform: [2.0, 3.0]}
"""


def test_graph_re_runs_on_a_domain_another_run_holds_are_refused_before_any_run(tmp_path,
                                                                               capsys):
    path = tmp_path / 'domain.yaml'
    path.write_text(CAMPAIGN, encoding='utf-8')
    out = tmp_path / 'out'
    holder = subprocess.Popen(
        [sys.executable, '-c', 'import sys, time\n'
         'from unicycle_bringup.graph_runner import DomainLock\n'
         'DomainLock(int(sys.argv[1])); print("held", flush=True); time.sleep(120)',
         str(DOMAIN)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == 'held'
        code = campaign_cli.main([str(path), '--out', str(out), '--workers', '1', '--limit',
                                  '1', '--no-plots', '--graph-check', '1', '--domain-id',
                                  str(DOMAIN)])
    finally:
        holder.kill()
        holder.wait()
    err = capsys.readouterr().err
    assert code == 2, err
    assert f'campaign: ROS_DOMAIN_ID of the graph re-runs: ROS_DOMAIN_ID {DOMAIN} is in use ' \
           f'by another run on this host (runner PID {holder.pid})' in err, err
    assert not (out / campaign_cli.RESULTS).exists()


def test_a_graph_re_run_domain_out_of_range_is_refused(tmp_path, capsys):
    path = tmp_path / 'domain.yaml'
    path.write_text(CAMPAIGN, encoding='utf-8')
    code = campaign_cli.main([str(path), '--out', str(tmp_path / 'out'), '--graph-check', '1',
                              '--domain-id', '300'])
    assert code == 2
    assert '--domain-id = 300 is out of range [0, 232]' in capsys.readouterr().err
