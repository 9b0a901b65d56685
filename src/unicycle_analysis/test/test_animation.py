"""The run animation: the bodies drawn where the true state puts them, and the files."""

from __future__ import annotations

import math

import numpy as np
import pytest

from unicycle_analysis import animation as A
from unicycle_analysis.animation import AnimationError, body_points, render_animation
from unicycle_model.config import load_robot_params
from unicycle_viz.geometry import robot_geometry

from synthetic_runs import REPO, make_run  # noqa: E402 - conftest.py loads it by path

GEO = robot_geometry(load_robot_params([REPO / 'config' / 'robot.yaml']))
R, TOP = GEO.wheel_radius, GEO.wheel_radius + GEO.turntable_height


def test_upright_robot_stands_on_its_contact_point():
    pts = body_points(GEO, heading=0.0, roll=0.0, pitch=0.0, wheel_angle=0.0,
                      turntable_angle=0.0)
    assert np.allclose(pts['frame'], [[0, 0, R], [0, 0, TOP]])
    assert np.allclose(pts['wheel'][:, 1], 0.0)                    # wheel plane: x-z
    assert pts['wheel'][:, 2].min() == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(pts['turntable'][:, 2], TOP)


def test_roll_leans_right_pitch_leans_forward_heading_turns_left():
    # REP 103: roll > 0 right side down (towards -y), pitch > 0 leaning forward (+x)
    top = body_points(GEO, 0.0, 0.2, 0.0, 0.0, 0.0)['frame'][1]
    assert top[1] < 0 and top[2] == pytest.approx(TOP * math.cos(0.2))
    top = body_points(GEO, 0.0, 0.0, 0.2, 0.0, 0.0)['frame'][1]
    assert top[0] > 0 and abs(top[1]) < 1e-12
    # the wheel's rim stays the circle about the axle, touching the floor, whatever the pitch
    pts = body_points(GEO, 0.0, 0.0, 0.2, 0.3, 0.0)
    assert np.allclose(np.linalg.norm(pts['wheel'] - pts['frame'][0], axis=1), R)
    assert np.allclose(pts['wheel'][:, 1], 0.0) and pts['wheel'][:, 2].min() > -1e-12
    # heading +90 deg: the wheel's plane is the world's y-z plane
    wheel = body_points(GEO, math.pi / 2, 0.0, 0.0, 0.0, 0.0)['wheel']
    assert np.allclose(wheel[:, 0], 0.0, atol=1e-12)
    assert np.ptp(wheel[:, 1]) == pytest.approx(2 * R)


def test_marks_follow_the_joint_angles():
    # wheel_link turns about +y: its z axis goes to +x at a quarter turn
    spoke = body_points(GEO, 0.0, 0.0, 0.0, math.pi / 2, 0.0)['spoke']
    assert np.allclose(spoke[1], [R, 0.0, R])
    mark = body_points(GEO, 0.0, 0.0, 0.0, 0.0, math.pi / 2)['mark']
    assert np.allclose(mark[1] - mark[0], [0.0, GEO.turntable_radius, 0.0])


def test_frame_indices_cover_the_run_at_the_asked_rate():
    t = np.arange(729) * 0.054945055
    idx = A.frame_indices(t, fps=5.0, speed=2.0)
    assert idx[0] == 0 and idx[-1] == 728
    assert len(idx) == pytest.approx(t[-1] / 0.4 + 1, abs=1.5)     # one per 0.4 s simulated
    assert np.all(np.diff(idx) > 0)


def test_gif_has_the_frames_and_they_move(tmp_path):
    run = make_run(n=110, roll=lambda t: 0.05 * math.sin(2.0 * t),
                   heading=lambda t: 0.2 * t)
    path = render_animation(run, GEO, tmp_path / 'run.gif', verdict='PASS', title='synthetic',
                            fps=5.0, speed=1.0, dpi=40)
    frames = A.frames_of(path)
    assert len(frames) == len(A.frame_indices(run.t, 5.0, 1.0))
    assert frames[0].shape[2] == 3 and frames[0].std() > 5           # not a blank image
    assert not np.array_equal(frames[0], frames[len(frames) // 2])


def test_mp4_without_ffmpeg_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setattr(A.shutil, 'which', lambda name: None)
    with pytest.raises(AnimationError, match='needs ffmpeg.*apt-get install ffmpeg'):
        render_animation(make_run(n=20), GEO, tmp_path / 'run.mp4')
    assert not (tmp_path / 'run.mp4').exists()


def test_mp4_with_ffmpeg(tmp_path):
    if A.shutil.which('ffmpeg') is None:
        pytest.fail('ffmpeg not installed (Debian: apt-get install ffmpeg; '
                    'tools/install-test-tools.sh, which make test runs, installs it)')
    path = render_animation(make_run(n=40), GEO, tmp_path / 'run.mp4', fps=5.0, speed=1.0,
                            dpi=40)
    assert path.read_bytes()[4:8] == b'ftyp'                         # an MP4 container


def test_unknown_format_and_bad_rates_are_refused(tmp_path):
    with pytest.raises(AnimationError, match=r"unknown animation format '\.avi'"):
        render_animation(make_run(n=20), GEO, tmp_path / 'run.avi')
    with pytest.raises(AnimationError, match='fps = 0'):
        render_animation(make_run(n=20), GEO, tmp_path / 'run.gif', fps=0.0)
