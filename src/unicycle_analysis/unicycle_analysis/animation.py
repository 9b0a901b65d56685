"""An animation of a run from its true state: the robot seen from behind and from above.

:func:`render_animation` draws, frame by frame, the plant's ``truth`` of a run (contact
point x, y; heading psi; frame roll phi and pitch theta; wheel and turntable angles) as the
three bodies: the wheel (a circle of radius ``robot.wheel.radius`` in the wheel plane,
with a spoke at the wheel angle), the frame (axle to turntable, leaning with roll and
pitch) and the turntable (a disc at ``robot.turntable.com_height``, radius sqrt(2 I_z /
m) of a uniform disc of the turntable's mass and spin inertia, with a mark at its angle).

* **behind**: the robot seen from behind, in its own heading frame (lateral, up): roll
  shows as the lean, the turntable's mark as it spins;
* **above**: the floor from above (world x, y): the path so far, the robot's footprint
  and its heading, the heading setpoint as an arrow.

The title carries the simulated time and the run's verdict.  Rotations are REP 103 ZYX,
R = Rz(psi) Ry(theta) Rx(phi) (``unicycle_model.conventions``): roll > 0 is right side
down, pitch > 0 leaning forward.  The wheel stays upright in pitch (it rolls), the frame
and turntable pitch with theta.

Formats: ``.gif`` (Pillow, a 64-colour palette per frame); ``.mp4`` (H.264 by the ffmpeg
program: a clear error when it is missing).  Frames are drawn on matplotlib's Agg canvas.
No ROS dependency.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from unicycle_bag.run_series import RunSeries
from unicycle_model.params import RobotParams

from .verdict import Verdict

__all__ = ['RobotGeometry', 'AnimationError', 'WRITERS', 'render_animation', 'body_points',
           'frame_indices', 'frames_of', 'geometry_of', 'verdict_text']

#: the output formats, by file suffix
WRITERS = ('.gif', '.mp4')


class AnimationError(ValueError):
    """The animation cannot be written (unknown format, missing writer), with the fix."""


@dataclass(frozen=True)
class RobotGeometry:
    """What the drawing needs of the robot [m].

    :param wheel_radius: rolling radius r_w
    :param frame_top: height of the turntable (its centre of mass) above the ground
    :param turntable_radius: radius of the turntable disc
    """

    wheel_radius: float
    frame_top: float
    turntable_radius: float

    @classmethod
    def from_params(cls, robot: RobotParams) -> RobotGeometry:
        """From the robot's parameters: the turntable as a uniform disc of its mass and spin
        inertia, I_z = m R^2 / 2."""
        tt = robot.turntable
        return cls(robot.wheel.radius, tt.com_height, math.sqrt(2.0 * tt.inertia_z / tt.mass))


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
                    return RobotGeometry.from_params(load_robot_params([copy])), 'the bag'
                except ConfigError:
                    break
    return RobotGeometry.from_params(load_robot_params(default_params_files())), 'config/'


def verdict_text(verdict: Verdict | None) -> str:
    """``PASS``, ``FAIL: <first reason>`` or ``''`` (no criteria): the animation's caption."""
    if verdict is None:
        return ''
    return 'PASS' if verdict.passed else f'FAIL: {verdict.reasons[0]}'


def _rotation(psi: float, theta: float, phi: float) -> np.ndarray:
    """R = Rz(psi) Ry(theta) Rx(phi) (REP 103 ZYX)."""
    cz, sz = math.cos(psi), math.sin(psi)
    cy, sy = math.cos(theta), math.sin(theta)
    cx, sx = math.cos(phi), math.sin(phi)
    rz = np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]])
    return rz @ ry @ rx


_CIRCLE = np.linspace(0.0, 2.0 * math.pi, 37)


def body_points(geo: RobotGeometry, heading: float, roll: float, pitch: float,
                wheel_angle: float, turntable_angle: float) -> dict[str, np.ndarray]:
    """The drawn points of the three bodies, relative to the contact point, in the world
    frame (x, y, z) [m]; each value is an ``(n, 3)`` array.

    ``wheel`` (rim), ``spoke`` (axle to rim at the wheel angle), ``frame`` (axle to
    turntable centre), ``turntable`` (rim), ``mark`` (turntable centre to rim at its angle).
    """
    r = geo.wheel_radius
    wheel_rot = _rotation(heading, 0.0, roll)           # the wheel rolls: no pitch
    body_rot = _rotation(heading, pitch, roll)
    axle = wheel_rot @ np.array([0.0, 0.0, r])
    rim = np.stack([r * np.sin(_CIRCLE), np.zeros_like(_CIRCLE), r + r * np.cos(_CIRCLE)], 1)
    spoke = np.array([[0.0, 0.0, r], [r * math.sin(wheel_angle), 0.0, r + r * math.cos(wheel_angle)]])
    top = axle + body_rot @ np.array([0.0, 0.0, geo.frame_top - r])
    rt = geo.turntable_radius
    disc = np.stack([rt * np.cos(_CIRCLE), rt * np.sin(_CIRCLE), np.zeros_like(_CIRCLE)], 1)
    mark = np.array([[0.0, 0.0, 0.0], [rt * math.cos(turntable_angle),
                                       rt * math.sin(turntable_angle), 0.0]])
    return {'wheel': rim @ wheel_rot.T, 'spoke': spoke @ wheel_rot.T,
            'frame': np.stack([axle, top]), 'turntable': top + disc @ body_rot.T,
            'mark': top + mark @ body_rot.T}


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
    """Pillow: one adaptive 64-colour palette per frame, looping."""
    from PIL import Image

    images = [Image.fromarray(f[..., :3]).quantize(colors=64, method=Image.Quantize.MEDIANCUT)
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
    FigureCanvasAgg(fig)
    behind, above = fig.subplots(1, 2, gridspec_kw={'width_ratios': [1, 1.3]})
    reach = 1.15 * geometry.frame_top + geometry.turntable_radius
    behind.set(xlim=(-reach, reach), ylim=(-0.05, 1.1 * (geometry.frame_top + geometry.turntable_radius)),
               aspect='equal', xlabel='right of the heading [m]', ylabel='up [m]',
               title='from behind')
    behind.axhline(0.0, color='0.4', linewidth=1.0)
    window = 2.0 * geometry.frame_top          # half-width of the view that follows the robot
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
    canvas = fig.canvas
    for n, k in enumerate(idx):
        draw(int(k))
        canvas.draw()
        frames.append(np.array(canvas.buffer_rgba()))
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
