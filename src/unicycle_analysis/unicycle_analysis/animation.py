"""An animation of a run from its true state: the robot seen from behind and from above.

:func:`render_animation` draws, frame by frame, the plant's ``truth`` of a run (contact
point x, y; heading psi; frame roll phi and pitch theta; wheel and turntable angles) as the
three bodies, with the robot's shape and frames of the robot view
(:func:`unicycle_viz.geometry.robot_geometry` from the bag's ``robot.*``,
:func:`unicycle_viz.frames.robot_transforms`: what ``/tf`` carries): the wheel (its rim,
and a spoke at the wheel angle), the frame (axle to turntable, leaning with roll and
pitch) and the turntable (its rim, and a mark at the turntable angle).

* **behind**: the robot seen from behind, in its own heading frame (lateral, up): roll
  shows as the lean, the turntable's mark as it spins;
* **above**: the floor from above (world x, y): the path so far, the robot's footprint
  and its heading, the heading setpoint as an arrow.

The title carries the simulated time and the run's verdict.  Signs are REP 103's
(``unicycle_model.conventions``): roll > 0 is right side down, pitch > 0 leaning forward.

Formats: ``.gif`` (Pillow, one 64-colour palette); ``.mp4`` (H.264 by the ffmpeg
program: a clear error when it is missing).  Frames are drawn on matplotlib's Agg canvas.
No ROS dependency.
"""

from __future__ import annotations

import io
import math
import shutil
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from unicycle_bag.run_series import RunSeries
from unicycle_model.signals import TruthState
from unicycle_viz.frames import (
    BASE_FOOTPRINT,
    BASE_LINK,
    TURNTABLE_LINK,
    WHEEL_LINK,
    robot_transforms,
)
from unicycle_viz.geometry import RobotGeometry, robot_geometry

from .verdict import Verdict

__all__ = ['AnimationError', 'WRITERS', 'render_animation', 'body_points',
           'frame_indices', 'frames_of', 'geometry_of', 'verdict_text']

#: the output formats, by file suffix
WRITERS = ('.gif', '.mp4')


class AnimationError(ValueError):
    """The animation cannot be written (unknown format, missing writer), with the fix."""


def geometry_of(run: RunSeries) -> tuple[RobotGeometry, str]:
    """The robot's dimensions in the run's bag (its embedded ``robot.yaml``), else those of
    the current ``config/``; and where they came from."""
    import tempfile

    from unicycle_model.config import ConfigError, load_robot_params
    from unicycle_scenario.bag_format import FILE_KEY_PREFIX
    from unicycle_scenario.locate import default_params_files

    for key, text in run.metadata.items():
        if key.startswith(FILE_KEY_PREFIX) and Path(key).name == 'robot.yaml':
            with tempfile.TemporaryDirectory(prefix='unicycle-robot-') as tmp:
                copy = Path(tmp) / 'robot.yaml'
                copy.write_text(text, encoding='utf-8')
                try:
                    return robot_geometry(load_robot_params([copy])), 'the bag'
                except (ConfigError, ValueError):
                    break
    return robot_geometry(load_robot_params(default_params_files())), 'config/'


def verdict_text(verdict: Verdict | None) -> str:
    """``PASS``, ``FAIL: <first reason>`` or ``''`` (no criteria): the animation's caption."""
    if verdict is None:
        return ''
    return 'PASS' if verdict.passed else f'FAIL: {verdict.reasons[0]}'


def _matrix(q: tuple[float, float, float, float]) -> np.ndarray:
    """Rotation matrix of the unit quaternion ``(w, x, y, z)``."""
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


_CIRCLE = np.linspace(0.0, 2.0 * math.pi, 37)


def body_points(geo: RobotGeometry, heading: float, roll: float, pitch: float,
                wheel_angle: float, turntable_angle: float) -> dict[str, np.ndarray]:
    """The drawn points of the three bodies, relative to the contact point, in the world
    frame (x, y, z) [m], placed by the robot's frames as ``/tf`` carries them
    (:func:`unicycle_viz.frames.robot_transforms`); each value is an ``(n, 3)`` array.

    ``wheel`` (rim, in ``wheel_link``'s x-z plane), ``spoke`` (axle to rim along
    ``wheel_link``'s z), ``frame`` (``base_link``'s origin, the axle, to
    ``turntable_link``'s), ``turntable`` (rim, in ``turntable_link``'s x-y plane), ``mark``
    (its centre to the rim along its x).
    """
    truth = TruthState(roll=roll, pitch=pitch, heading=heading, wheel_angle=wheel_angle,
                       turntable_angle=turntable_angle)
    pose = {f.child: f for f in robot_transforms(truth, geo)}

    def chain(*children: str) -> tuple[np.ndarray, np.ndarray]:
        rot, origin = np.eye(3), np.zeros(3)     # odom's orientation, at the contact point
        for child in children:
            f = pose[child]
            if child != BASE_FOOTPRINT:
                origin = origin + rot @ np.asarray(f.translation)
            rot = rot @ _matrix(f.rotation)
        return rot, origin

    r, rt = geo.wheel_radius, geo.turntable_radius
    w_rot, axle = chain(BASE_FOOTPRINT, BASE_LINK, WHEEL_LINK)
    t_rot, top = chain(BASE_FOOTPRINT, BASE_LINK, TURNTABLE_LINK)
    zeros = np.zeros_like(_CIRCLE)
    rim = np.stack([r * np.cos(_CIRCLE), zeros, r * np.sin(_CIRCLE)], 1)
    disc = np.stack([rt * np.cos(_CIRCLE), rt * np.sin(_CIRCLE), zeros], 1)
    return {'wheel': axle + rim @ w_rot.T,
            'spoke': np.stack([axle, axle + w_rot @ np.array([0.0, 0.0, r])]),
            'frame': np.stack([axle, top]),
            'turntable': top + disc @ t_rot.T,
            'mark': np.stack([top, top + t_rot @ np.array([rt, 0.0, 0.0])])}


def _top(geo: RobotGeometry) -> float:
    """Height of the turntable above the ground, upright [m]."""
    return geo.wheel_radius + geo.turntable_height


def frame_indices(t: np.ndarray, fps: float, speed: float) -> np.ndarray:
    """The samples shown: one per 1/fps s of playback, i.e. every ``speed / fps`` s of
    simulated time (the last sample included)."""
    if len(t) == 0:
        return np.zeros(0, dtype=int)
    times = np.arange(t[0], t[-1], speed / fps)
    idx = np.searchsorted(t, times).clip(0, len(t) - 1)
    return np.unique(np.append(idx, len(t) - 1))


def _check_format(path: Path) -> None:
    suffix = path.suffix.lower()
    if suffix not in WRITERS:
        raise AnimationError(f'{path}: unknown animation format {suffix or "(none)"!r}; '
                             f'expected one of {", ".join(WRITERS)}')
    if suffix == '.mp4' and shutil.which('ffmpeg') is None:
        raise AnimationError(f'{path}: writing MP4 needs ffmpeg, which is not installed '
                             '(Debian: apt-get install ffmpeg); or write a .gif')


def _write_gif(path: Path, frames: list[np.ndarray], fps: float) -> None:
    """Pillow: one 64-colour palette for every frame (taken from a few frames together), so
    that a frame is stored as its difference from the one before; looping."""
    from PIL import Image

    sample = np.concatenate([f[..., :3] for f in frames[:: max(1, len(frames) // 8)]])
    palette = Image.fromarray(sample).quantize(colors=64, method=Image.Quantize.MEDIANCUT)
    images = [Image.fromarray(f[..., :3]).quantize(palette=palette, dither=Image.Dither.NONE)
              for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], loop=0, optimize=True,
                   duration=round(1000.0 / fps))


def _write_mp4(path: Path, frames: list[np.ndarray], fps: float) -> None:
    """ffmpeg from raw RGBA frames on its stdin: H.264, yuv420p (plays everywhere)."""
    import subprocess

    h, w = frames[0].shape[:2]
    cmd = ['ffmpeg', '-y', '-loglevel', 'error', '-f', 'rawvideo', '-pix_fmt', 'rgba',
           '-s', f'{w}x{h}', '-r', f'{fps:g}', '-i', '-', '-vf', 'pad=ceil(iw/2)*2:ceil(ih/2)*2',
           '-pix_fmt', 'yuv420p', '-vcodec', 'libx264', str(path)]
    done = subprocess.run(cmd, input=b''.join(f.tobytes() for f in frames),
                          capture_output=True, check=False)
    if done.returncode != 0:
        raise AnimationError(f'{path}: ffmpeg failed (exit {done.returncode}): '
                             f'{done.stderr.decode(errors="replace").strip()[-300:]}')


def render_animation(run: RunSeries, geometry: RobotGeometry, path: str | Path,
                     verdict: str = '', title: str = '', fps: float = 10.0,
                     speed: float = 2.0, dpi: int = 80,
                     size: tuple[float, float] = (8.0, 3.4)) -> Path:
    """Write the animation of ``run`` to ``path`` (``.gif`` or ``.mp4``).

    :param run: the run (its ``truth``)
    :param geometry: the robot's dimensions
    :param verdict: shown in the title, e.g. ``PASS`` or ``FAIL: max |roll| ...``
    :param title: the scenario's name
    :param fps: frames per second of playback
    :param speed: simulated seconds per second of playback
    :param dpi: resolution (with ``size`` [inch]: the pixel size)
    :param size: figure size [inch]
    :returns: ``path``
    :raises AnimationError: for an unknown format or a missing writer
    """
    path = Path(path)
    if not (fps > 0 and speed > 0):
        raise AnimationError(f'fps = {fps}, speed = {speed}: both must be > 0')
    _check_format(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tr = run.truth
    idx = frame_indices(run.t, fps, speed)
    x, y = tr['x'], tr['y']
    fig = Figure(figsize=size, dpi=dpi, layout='constrained')
    canvas = FigureCanvasAgg(fig)
    behind, above = fig.subplots(1, 2, gridspec_kw={'width_ratios': [1, 1.3]})
    reach = 1.15 * _top(geometry) + geometry.turntable_radius
    height = 1.1 * (_top(geometry) + geometry.turntable_radius)
    behind.set(xlim=(-reach, reach), ylim=(-0.05, height),
               aspect='equal', xlabel='right of the heading [m]', ylabel='up [m]',
               title='from behind')
    behind.axhline(0.0, color='0.4', linewidth=1.0)
    window = 2.0 * _top(geometry)          # half-width of the view that follows the robot
    above.set(aspect='equal', xlabel='x [m]', ylabel='y [m]', title='from above')
    above.grid(True, linewidth=0.3)
    lines = {k: behind.plot([], [], color=c, linewidth=w)[0] for k, c, w in
             (('wheel', 'k', 2.0), ('spoke', 'k', 1.0), ('frame', 'C0', 3.0),
              ('turntable', 'C1', 2.0), ('mark', 'C3', 1.5))}
    trail, = above.plot([], [], color='0.5', linewidth=1.0)
    foot = {k: above.plot([], [], color=c, linewidth=w)[0] for k, c, w in
            (('wheel', 'k', 2.0), ('turntable', 'C1', 1.5), ('mark', 'C3', 1.0))}
    arrow_len = 2.0 * geometry.turntable_radius
    heading_line, = above.plot([], [], color='C0', linewidth=1.5)
    setpoint_line, = above.plot([], [], '--', color='C2', linewidth=1.5)
    head = fig.suptitle('')
    name = f'{title} -- ' if title else ''
    fall = np.flatnonzero(tr['fallen'])

    def draw(k: int) -> None:
        psi = float(tr['heading'][k])
        pts = body_points(geometry, psi, float(tr['roll'][k]), float(tr['pitch'][k]),
                          float(tr['wheel_angle'][k]), float(tr['turntable_angle'][k]))
        # behind: the heading frame's lateral axis, pointing right (-y_heading), and up
        right = np.array([math.sin(psi), -math.cos(psi), 0.0])
        for key, line in lines.items():
            line.set_data(pts[key] @ right, pts[key][:, 2])
        trail.set_data(x[:k + 1], y[:k + 1])
        above.set(xlim=(x[k] - 1.3 * window, x[k] + 1.3 * window),
                  ylim=(y[k] - window, y[k] + window))
        for key, line in foot.items():
            line.set_data(x[k] + pts[key][:, 0], y[k] + pts[key][:, 1])
        heading_line.set_data([x[k], x[k] + arrow_len * math.cos(psi)],
                              [y[k], y[k] + arrow_len * math.sin(psi)])
        sp = float(run.setpoint_heading[k])
        if math.isfinite(sp):
            setpoint_line.set_data([x[k], x[k] + arrow_len * math.cos(sp)],
                                   [y[k], y[k] + arrow_len * math.sin(sp)])
        fell = ' -- FELL' if fall.size and k >= fall[0] else ''
        head.set_text(f'{name}t = {run.t[k]:5.2f} s{fell}' + (f'   {verdict}' if verdict else ''))

    frames = []
    width, height = canvas.get_width_height()
    for n, k in enumerate(idx):
        draw(int(k))
        raw = io.BytesIO()
        fig.savefig(raw, format='rgba', dpi=dpi)        # one Agg render, RGBA bytes
        frames.append(np.frombuffer(raw.getvalue(), np.uint8).reshape(height, width, 4))
        if n == 0:          # the layout of the first frame holds: no re-layout per frame
            fig.set_layout_engine('none')
    if path.suffix.lower() == '.gif':
        _write_gif(path, frames, fps)
    else:
        _write_mp4(path, frames, fps)
    return path


def frames_of(path: str | Path) -> Sequence[np.ndarray]:
    """The frames of a written GIF as RGB arrays (Pillow): what a viewer shows."""
    from PIL import Image, ImageSequence

    with Image.open(path) as im:
        return [np.asarray(f.convert('RGB')) for f in ImageSequence.Iterator(im)]
