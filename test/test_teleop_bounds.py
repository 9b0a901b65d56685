"""config/teleop.yaml's wheel-speed slew limits are half of chapter 4's circle-criterion
sector on Omegadot/Omega (eq 4.116-4.120), as computed from the lateral model -- so the
operator cannot command a speed change faster than the bound the scheduled design has."""

from __future__ import annotations

from pathlib import Path

import pytest

from unicycle_control.design_cli import KZ_4_105
from unicycle_control.feedback_lti import LateralLTIModel
from unicycle_control.lti_analysis import rate_sector
from unicycle_model.config import load_paramset, load_robot_params
from unicycle_teleop.teleop_params import TeleopParams

CONFIG = Path(__file__).resolve().parents[1] / 'config'
SAFETY = 0.5


def test_slew_limits_are_half_the_eq_4_120_sector():
    robot = load_robot_params([CONFIG / 'robot.yaml'])
    disk = rate_sector(LateralLTIModel.from_robot(robot), KZ_4_105)
    # eq 4.120 printed -5.67 .. 3.85 is mirrored (design_cli); ours from the model:
    assert disk.lower == pytest.approx(-4.09, abs=0.01)
    assert disk.upper == pytest.approx(5.18, abs=0.01)
    shaping = load_paramset([CONFIG / 'teleop.yaml'], '/unicycle/commander', TeleopParams,
                            'teleop').shaping
    assert shaping.speed_rate_up == pytest.approx(SAFETY * disk.upper, abs=0.05)
    assert shaping.speed_rate_down == pytest.approx(-SAFETY * disk.lower, abs=0.05)
    assert shaping.speed_rate_up < disk.upper and shaping.speed_rate_down < -disk.lower
