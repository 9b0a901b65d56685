"""A chapter-3 figure scenario through the node graph gives the in-process run's numbers.

The fig 3.15/3.16 scenario (steady 4 rad/s, a sideways push from the scenario's
disturbances) with the compensator of :data:`GRAPH_VARIANT` run over DDS in lockstep: the
true trajectory equals the in-process run bit for bit, and so do the figure's figures of
merit computed from the bag (roll RMS, push recovery, the friction estimate published on
``friction/state``) -- the verdicts of ``test_friction_figures.py``, judged in process,
are the graph's verdicts.
"""

import math

import numpy as np
import pytest

from unicycle_analysis.friction_metrics import friction_metrics, recovery_time
from unicycle_bag.bag_reader import load_run
from unicycle_bringup.graph_runner import run_graph
from unicycle_experiments.friction_eval import VARIANTS, available_variants, run_case, with_variant
from unicycle_experiments.friction_figures import PUSH_T, RECOVERED_BAND
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import resolve_scenario

from graph_helpers import bag_truth, graph_env

pytestmark = pytest.mark.graph
DOMAIN = 88
#: The most capable registered compensator (the MRAC with dither once it exists).
GRAPH_VARIANT = next(v for v in ('mrac_dither', 'mrac_coulomb', 'baseline')
                     if v in {x.label for x in available_variants()})


def test_fig3_15_scenario_in_the_graph_equals_in_process(tmp_path):
    scenario = with_variant(resolve_scenario('fig3_15_16_friction_models'),
                            VARIANTS[GRAPH_VARIANT])
    result = run_graph(default_params_files(), tmp_path, graph_node_params(scenario, tmp_path),
                       env=graph_env(DOMAIN), timeout=300)
    assert result.plant_exit == 0, (result.message, result.logs)
    case = run_case(scenario, VARIANTS[GRAPH_VARIANT])
    graph = bag_truth(result.bag_dir)
    tr = case.series.truth
    inproc = np.column_stack([tr[k] for k in ('roll', 'pitch', 'heading', 'roll_rate',
                                              'yaw_rate', 'wheel_speed', 'turntable_speed',
                                              'x', 'y')])
    assert graph.shape[0] == case.series.steps > 600
    assert np.array_equal(graph[:, 1:], inproc)
    series = load_run(result.bag_dir)
    crit = scenario.criteria
    unsettled = scenario.timeline.unsettled_intervals(crit.settling_time, scenario.duration)
    fm = friction_metrics(series, crit.settling_time, unsettled)
    assert fm == case.metrics
    assert np.array_equal(series.friction['friction_estimate'],
                          case.series.friction['friction_estimate'])
    rec = recovery_time(series.t, series.truth['roll'], PUSH_T, RECOVERED_BAND)
    assert rec == recovery_time(case.series.t, case.series.truth['roll'], PUSH_T,
                                RECOVERED_BAND)
    assert math.isfinite(rec)                                   # it recovers from the push

