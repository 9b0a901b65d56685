"""Fig 3.10 on the plant (in-process): the neural network tracks its eq 3.12 teacher, yet
with the thesis's pruned inputs (fig 3.9: yaw rate and wheel speed) it regulates roll worse
than MRAC with dither; our pre-trained default, which also sees Gamma_gs, does not.

Numbers measured: ``docs/results/chapter3.md#neural-network-fig-38310``; the reasons:
``docs/thesis.md#chapter-3-friction-and-its-compensation`` (Neural network).
"""

import dataclasses
import math

import numpy as np
import pytest

from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import resolve_scenario
from unicycle_sim import inprocess as ip


class _Recording(ip._Compensator):
    """The compensator adapter, keeping the law's estimates of every step."""

    log: list[list[float]] = []

    def __init__(self, params, scenario):
        super().__init__(params, scenario)
        _Recording.log = []

    def step(self, values):
        out = super().step(values)
        _Recording.log.append(self.core.estimates())
        return out


def _run(monkeypatch, friction: dict) -> tuple[float, np.ndarray]:
    """Roll RMS [rad] after 5 s of the default scenario, and the law's estimates."""
    monkeypatch.setitem(ip.ADAPTERS, 'friction_compensator', _Recording)
    base = resolve_scenario('default')
    scenario = dataclasses.replace(base, node_params={**base.node_params,
                                                      'friction_compensator': friction})
    run = ip.run_inprocess(default_params_files(), scenario)
    assert not run.fell
    t = np.array(run.stamps_ns) * 1e-9
    roll = np.array([s.roll for s in run.truth])
    return float(np.sqrt(np.mean(roll[t > 5.0] ** 2))), np.array(_Recording.log)


@pytest.fixture(scope='module')
def runs():
    mp = pytest.MonkeyPatch()
    try:
        return {name: _run(mp, p) for name, p in {
            'mrac_dither': {'friction.method': 'mrac_yaw', 'friction.mrac.dither': True},
            'nn': {'friction.method': 'nn'},
            'nn_fig3_9': {'friction.method': 'nn',
                          'friction.nn_weights_file': 'friction_nn_weights_fig3_9.yaml'},
        }.items()}
    finally:
        mp.undo()


def _tracking(estimates: np.ndarray) -> tuple[float, float]:
    """RMS of the NN error F_hat - F and of the teacher F over the second half [N*m]."""
    half = estimates[len(estimates) // 2:]
    return (float(np.sqrt(np.nanmean(half[:, 1] ** 2))),
            float(np.sqrt(np.nanmean(half[:, 0] ** 2))))


def test_fig_3_10_the_network_tracks_its_teacher(runs):
    err, teacher = _tracking(runs['nn'][1])
    assert teacher > 0.5                           # there is friction to learn (N*m)
    assert err < 0.5 * teacher
    assert runs['nn'][1][-1, 3] == len(runs['nn'][1]) - 1      # trained every sample


def test_fig_3_10_fig_3_9_inputs_regulate_roll_worse_than_mrac_with_dither(runs):
    roll_nn, roll_mrac = runs['nn_fig3_9'][0], runs['mrac_dither'][0]
    assert roll_nn > 2.0 * roll_mrac, (math.degrees(roll_nn), math.degrees(roll_mrac))
    err, teacher = _tracking(runs['nn_fig3_9'][1])
    assert err < teacher                           # it learns, but only part of F


def test_with_gamma_gs_as_input_the_network_holds_roll_like_mrac(runs):
    roll_nn, roll_mrac = runs['nn'][0], runs['mrac_dither'][0]
    assert roll_nn < 0.5 * runs['nn_fig3_9'][0]
    assert roll_nn < 1.5 * roll_mrac, (math.degrees(roll_nn), math.degrees(roll_mrac))
