"""Longitudinal model: pendulum pair and rolling mode implied by eq 2.3."""

from __future__ import annotations

import numpy as np
import pytest

from unicycle_model.longitudinal import longitudinal_model


def test_matrices_shapes_and_symmetry(robot):
    m = longitudinal_model(robot)
    assert m.mass.shape == m.damping.shape == m.stiffness.shape == (2, 2)
    assert m.input.shape == (2, 1)
    np.testing.assert_allclose(m.mass, m.mass.T)
    assert np.all(np.linalg.eigvalsh(m.mass) > 0)


def test_poles_match_eq_2_3(robot):
    """eq 2.3 (continuous equivalent): +3.53, -3.70 pendulum pair, slow rolling mode."""
    a, b = longitudinal_model(robot).state_space()
    assert a.shape == (3, 3) and b.shape == (3, 1)
    eig = np.sort(np.linalg.eigvals(a).real)
    assert eig[0] == pytest.approx(-3.70, abs=0.02)
    assert eig[2] == pytest.approx(3.53, abs=0.02)
    assert -0.2 <= eig[1] <= -0.1


def test_no_rotor_inertia_gives_faster_pendulum(robot):
    """docs/thesis.md: without the reflected rotor the pitch pole would be about 5.5 rad/s."""
    no_rotor = robot.replace(drive=robot.drive.replace(pitch_rotor_inertia=0.0,
                                                       wheel_joint_damping=0.0))
    eig = np.linalg.eigvals(longitudinal_model(no_rotor).state_space()[0]).real
    assert max(eig) == pytest.approx(5.5, abs=0.3)


def test_mass_matrix_entries(robot):
    """M11 = (m_tot) r^2 + I_w + 72^2 I_rotor; M12 = k2 (same sum(m h) r + I2w as eq 4.100)."""
    m = longitudinal_model(robot).mass
    w, dr = robot.wheel, robot.drive
    m_tot = w.mass + robot.frame.mass + robot.turntable.mass
    expected = (m_tot * w.radius ** 2 + w.spin_inertia
                + dr.pitch_gear_ratio ** 2 * dr.pitch_rotor_inertia)
    assert m[0, 0] == pytest.approx(expected, rel=1e-12)
    assert m[0, 1] == pytest.approx(10.944, rel=5e-4)
