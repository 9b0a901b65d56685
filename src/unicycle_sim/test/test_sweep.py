"""The plant sweep of fig 4.14: one short run."""

from unicycle_sim.sweep import sweep


def test_a_sweep_row_follows_the_sinusoid_on_the_nonlinear_plant():
    (row,) = sweep(['feedback_lti'], [0.4], fidelity='nonlinear', duration=8.0)
    assert row['law'] == 'feedback_lti' and not row['fell']
    # the speed loop tracks a slow sinusoid over most of its swing (0.6 .. 4.6 rad/s)
    assert row['speed_min'] < 1.5 and row['speed_max'] > 3.8
    assert row['max_roll_deg'] < 6.0
