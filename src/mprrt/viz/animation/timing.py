"""When the robot is where: the path's timeline, and the pose shown in each frame.

Examples
--------
>>> import mprrt
>>> world = mprrt.load_map("maze_small")
>>> problem = mprrt.Problem(world, mprrt.builtin_set("TURTLE3"), world.start, world.goal)
>>> path = mprrt.plan(problem, seed=0).path
>>> poses = path_frame_poses(path, fps=25, speed=2.0)
>>> bool(np.allclose(poses[0], path.start)), bool(np.allclose(poses[-1], path.end))
(True, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...planning.result import Path
from ...se2 import wrap_angle
from .checks import check_path, integer, positive

__all__ = ["FramePlan", "Timeline", "frame_plan", "path_frame_poses", "timeline"]


@dataclass(frozen=True)
class Timeline:
    """The path's dense poses with the time the robot reaches each one."""

    xy: np.ndarray  # (M, 2)
    yaw: np.ndarray  # (M,) unwrapped
    times: np.ndarray  # (M,) strictly increasing, from 0

    @property
    def duration(self) -> float:
        return float(self.times[-1])


def timeline(path: Path, speed: float, turn_speed: float) -> Timeline:
    """The time the robot reaches each of ``path.poses()`` driving at ``speed`` and ``turn_speed``."""
    dense = np.asarray(path.poses(), dtype=np.float64)
    steps = np.diff(dense, axis=0)
    dyaw = wrap_angle(steps[:, 2])
    dxy = np.hypot(steps[:, 0], steps[:, 1])
    # Translation at `speed`, rotation at `turn_speed`; an arc takes the slower of the two.
    dt = np.maximum(dxy / speed, np.abs(dyaw) / turn_speed)
    yaw = dense[0, 2] + np.concatenate([[0.0], np.cumsum(dyaw)])
    times = np.concatenate([[0.0], np.cumsum(dt)])
    keep = np.concatenate([[True], dt > 0.0])  # drop repeated poses: times strictly increase
    return Timeline(dense[keep, :2], yaw[keep], times[keep])


@dataclass(frozen=True)
class FramePlan:
    """What each frame of a path animation shows."""

    poses: np.ndarray  # (N, 3), yaw wrapped
    times: np.ndarray  # (N,) path time shown in each frame, s
    xy: np.ndarray  # (M, 2) the path's dense positions (repeats dropped)
    trail: np.ndarray  # (N,) number of those reached by each frame
    speedup: float  # path seconds per playback second (about 1 unless max_frames forced more)


def frame_plan(path: Path, fps: float, speed: float, turn_speed: float, max_frames: int) -> FramePlan:
    """Sample the timeline at ``fps`` (at most ``max_frames`` frames, evenly in time)."""
    tl = timeline(path, speed, turn_speed)
    duration = tl.duration
    if duration <= 0.0:
        n = 1
    else:
        n = min(max_frames, max(2, math.ceil(duration * fps - 1e-9) + 1))
    t = np.linspace(0.0, duration, n)
    poses = np.column_stack(
        [
            np.interp(t, tl.times, tl.xy[:, 0]),
            np.interp(t, tl.times, tl.xy[:, 1]),
            np.interp(t, tl.times, tl.yaw),
        ]
    )
    poses[:, 2] = wrap_angle(poses[:, 2])
    poses[0] = path.start
    poses[-1] = path.end
    trail = np.searchsorted(tl.times, t, side="right")
    trail[-1] = len(tl.times)
    speedup = duration * fps / (n - 1) if n > 1 else 1.0
    return FramePlan(poses, t, tl.xy, trail, float(speedup))


def path_frame_poses(
    path: Path,
    fps: float = 25,
    speed: float = 2.0,
    turn_speed: float = math.radians(180),
    max_frames: int = 600,
) -> np.ndarray:
    """The robot's pose in each frame of :func:`~mprrt.viz.animate_path`, shape (N, 3).

    The robot drives ``path.poses()`` at a steady pace: between consecutive poses it takes
    ``distance / speed`` seconds, or ``|heading change| / turn_speed`` if that is longer (an
    in-place turn takes ``|turn| / turn_speed``; an arc whose heading changes faster than
    ``turn_speed`` allows is slowed down). Frames sample that motion at ``fps``, evenly from the
    start (frame 0 is ``path.start``) to the end (the last frame is exactly ``path.end``), so
    the playback runs at real time to within one frame. If that takes more than
    ``max_frames`` frames, the playback is sped up uniformly: ``max_frames`` frames, evenly
    spaced in time over the whole motion. Positions and the (unwrapped) heading are
    interpolated linearly between the dense poses; headings are returned wrapped to
    ``[-pi, pi)``.

    Parameters
    ----------
    path : Path
    fps : float
        Frames per second, > 0.
    speed : float
        Translation speed, map units per second, > 0.
    turn_speed : float
        Rotation speed, radians per second, > 0 (180 degrees a second by default).
    max_frames : int
        Largest number of frames, >= 2.

    Returns
    -------
    numpy.ndarray, shape (N, 3)
        One pose per frame; a path that does not move gives one frame.

    Raises
    ------
    InvalidInputError
        If ``path`` is not a :class:`~mprrt.Path`, or a number is out of range.
    """
    path = check_path(path)
    fps = positive(fps, "fps")
    speed = positive(speed, "speed")
    turn_speed = positive(turn_speed, "turn_speed")
    max_frames = integer(max_frames, "max_frames", 2)
    return frame_plan(path, fps, speed, turn_speed, max_frames).poses
