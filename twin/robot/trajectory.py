"""Time-parameterised joint trajectories with ruckig, under the Panda's limits times a speed scale.

Two kinds, each starting and ending at rest unless asked otherwise (the robot stops at every
waypoint where it acts; a joint-space transit may flow into the line after it, and a line into
the transit after it, without stopping: see :mod:`twin.robot.blending`):

* :func:`joint_move`: a point-to-point move in joint space, time-optimal and synchronised over
  the seven joints (ruckig, velocity, acceleration and jerk limits per joint), from and to a
  given velocity and acceleration (default: rest).
* :func:`path_move`: a move along a geometric joint path (IK samples of a Cartesian line),
  parameterised by the TCP's arc length ``s``. A cubic spline ``q(s)`` runs through the samples;
  ruckig plans ``s(t)`` in one degree of freedom, piece by piece along the path, with limits of
  ``s`` derived from the joint limits through the path's derivatives (velocity ``|dq/ds| ds/dt``,
  and likewise for acceleration and jerk with their curvature terms) and the Cartesian speed
  limit; the sampled joint trajectory is checked and slowed down until it keeps every limit.
  It may enter and leave the path at a given path speed (default: at rest).

Trajectories are sampled at the physics timestep; :func:`limit_ratios` measures how much of each
limit a sampled trajectory uses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import ruckig
from scipy.interpolate import CubicSpline

from twin import config
from twin.core import motion_config


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits of the arm, and the TCP speed limit.

    Attributes:
        velocity: rad/s, shape (7,).
        acceleration: rad/s^2, shape (7,).
        jerk: rad/s^3, shape (7,).
        cartesian_speed: m/s, largest TCP speed along a Cartesian path.
    """

    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    cartesian_speed: float

    @classmethod
    def panda(cls, speed: float = 1.0, margin: float = motion_config.LIMIT_MARGIN) -> "JointLimits":
        """Return the Panda's limits (SPEC) scaled by a speed factor.

        The speed factor scales velocity, acceleration and jerk alike (like the real robot's
        speed scale); ``margin`` keeps trajectories slightly inside the scaled limits.

        Args:
            speed: Speed scale in (0, 1]; the real robot ran at :data:`twin.config.SPEED_SCALE`.
            margin: Fraction of each scaled limit the planner may use.

        Raises:
            ValueError: If the speed is not in (0, 1].
        """
        if not 0.0 < speed <= 1.0:
            raise ValueError(f"speed scale must be in (0, 1], got {speed}")
        f = speed * margin
        return cls(
            velocity=np.asarray(config.JOINT_VELOCITY_LIMITS) * f,
            acceleration=np.asarray(config.JOINT_ACCELERATION_LIMITS) * f,
            jerk=np.asarray(config.JOINT_JERK_LIMITS) * f,
            cartesian_speed=config.CARTESIAN_VELOCITY_LIMIT * f,
        )


@dataclass
class Trajectory:
    """A joint trajectory sampled every ``dt`` seconds (usually from rest to rest).

    Attributes:
        dt: Sampling period (s).
        q: Positions, shape (N, 7); ``q[0]`` at t = 0, ``q[-1]`` at the end.
        qd: Velocities, shape (N, 7).
        qdd: Accelerations, shape (N, 7).
    """

    dt: float
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray

    @property
    def duration(self) -> float:
        """Duration in seconds."""
        return (len(self.q) - 1) * self.dt

    @classmethod
    def hold(cls, q: np.ndarray, duration: float, dt: float) -> "Trajectory":
        """Return a trajectory that stays at rest at ``q`` for a duration."""
        n = max(int(round(duration / dt)), 0) + 1
        q = np.repeat(np.asarray(q, dtype=float)[None], n, axis=0)
        return cls(dt, q, np.zeros_like(q), np.zeros_like(q))


def _floats(values: np.ndarray | None, dofs: int) -> list[float]:
    return [0.0] * dofs if values is None else [float(v) for v in values]


def _input(dofs: int, start: np.ndarray, goal: np.ndarray, v0: np.ndarray | None = None,
           a0: np.ndarray | None = None, v1: np.ndarray | None = None,
           a1: np.ndarray | None = None) -> ruckig.InputParameter:
    inp = ruckig.InputParameter(dofs)
    inp.current_position = list(map(float, start))
    inp.current_velocity = _floats(v0, dofs)
    inp.current_acceleration = _floats(a0, dofs)
    inp.target_position = list(map(float, goal))
    inp.target_velocity = _floats(v1, dofs)
    inp.target_acceleration = _floats(a1, dofs)
    return inp


def _calculate(inp: ruckig.InputParameter) -> ruckig.Trajectory:
    otg = ruckig.Ruckig(inp.degrees_of_freedom)
    traj = ruckig.Trajectory(inp.degrees_of_freedom)
    result = otg.calculate(inp, traj)
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise RuntimeError(f"ruckig could not plan the move: {result}")
    return traj


def _sample(traj: ruckig.Trajectory, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = int(np.ceil(traj.duration / dt - 1e-9)) + 1
    times = np.minimum(np.arange(n) * dt, traj.duration)
    states = [traj.at_time(float(t)) for t in times]
    pos = np.array([s[0] for s in states])
    vel = np.array([s[1] for s in states])
    acc = np.array([s[2] for s in states])
    return pos, vel, acc


def joint_move(q0: np.ndarray, q1: np.ndarray, limits: JointLimits, dt: float, *,
               v0: np.ndarray | None = None, a0: np.ndarray | None = None,
               v1: np.ndarray | None = None, a1: np.ndarray | None = None,
               bounds: tuple[np.ndarray, np.ndarray] | None = None) -> Trajectory:
    """Return the time-optimal, synchronised move between two configurations.

    Args:
        q0: Start joint angles, shape (7,).
        q1: Goal joint angles, shape (7,).
        limits: Joint limits.
        dt: Sampling period (s).
        v0, a0: Joint velocities and accelerations at the start (default: rest).
        v1, a1: Joint velocities and accelerations at the goal (default: rest).
        bounds: (lower, upper) joint angles the move must stay within; a move from or to a
            moving state can overshoot its ends (a rest-to-rest move cannot).

    Raises:
        RuntimeError: If ruckig finds no move, or the move leaves ``bounds``.
    """
    q0 = np.asarray(q0, dtype=float)
    q1 = np.asarray(q1, dtype=float)
    moving = any(x is not None and np.any(x) for x in (v0, a0, v1, a1))
    if not moving and np.allclose(q0, q1, atol=1e-9):
        return Trajectory.hold(q1, 0.0, dt)
    inp = _input(len(q0), q0, q1, v0, a0, v1, a1)
    inp.max_velocity = list(limits.velocity)
    inp.max_acceleration = list(limits.acceleration)
    inp.max_jerk = list(limits.jerk)
    q, qd, qdd = _sample(_calculate(inp), dt)
    if bounds is not None and (np.any(q < bounds[0]) or np.any(q > bounds[1])):
        raise RuntimeError("the joint move leaves the joint range")
    q[-1] = q1
    qd[-1] = 0.0 if v1 is None else v1
    qdd[-1] = 0.0 if a1 is None else a1
    return Trajectory(dt, q, qd, qdd)


@dataclass(frozen=True)
class JointPath:
    """A geometric joint path: configurations at increasing arc lengths of the TCP.

    Attributes:
        s: Arc lengths (m), shape (M,), strictly increasing from 0.
        q: Joint angles, shape (M, 7).
    """

    s: np.ndarray
    q: np.ndarray

    @property
    def length(self) -> float:
        """The TCP's path length (m)."""
        return float(self.s[-1])

    def spline(self) -> CubicSpline:
        """Return the cubic spline q(s) through the samples (natural ends)."""
        return CubicSpline(self.s, self.q, axis=0, bc_type="natural")


#: Number of pieces a path is cut into for its timing: each piece gets the limits of its own
#: stretch of the path, so a sharply curved stretch does not slow down the whole line.
PATH_PIECES = 8


def _derivative_maxima(spline: CubicSpline, s: np.ndarray) -> tuple[np.ndarray, ...]:
    return tuple(np.abs(spline(s, k)).max(axis=0) + 1e-9 for k in (1, 2, 3))


def _piece_limits(d1: np.ndarray, d2: np.ndarray, d3: np.ndarray, limits: JointLimits,
                  speed_fraction: float | None) -> tuple[float, float, float]:
    """Return (velocity, acceleration, jerk) limits of the path parameter on a stretch.

    With d1, d2, d3 the largest magnitudes over the stretch of each joint's first, second and
    third derivative by the arc length, a joint's velocity is ``d1 v``, its acceleration
    ``d1 a + d2 v^2`` and its jerk ``d1 j + 3 d2 v a + d3 v^3``. The path speed is the smallest
    of the joints' velocity limits through d1, the curvature bounds ``sqrt(a_max / d2)`` and
    ``cbrt(j_max / d3)`` times ``speed_fraction``, and the Cartesian limit; the path
    acceleration and jerk get what the curvature terms leave of the joints' limits. With
    ``speed_fraction`` None the curvature terms are left out.
    """
    if speed_fraction is None:  # first-order limits only
        return (min(limits.cartesian_speed, float(np.min(limits.velocity / d1))),
                float(np.min(limits.acceleration / d1)), float(np.min(limits.jerk / d1)))
    v = min(limits.cartesian_speed, float(np.min(limits.velocity / d1)),
            speed_fraction * float(np.min(np.sqrt(limits.acceleration / d2))),
            speed_fraction * float(np.min(np.cbrt(limits.jerk / d3))))
    a = float(np.min((limits.acceleration - d2 * v ** 2) / d1))
    j = float(np.min((limits.jerk - d3 * v ** 3 - 3.0 * d2 * v * a) / d1))
    return v, max(a, 1e-6), max(j, 1e-6)


def _junction_speeds(bounds: np.ndarray, lims: list[tuple[float, float, float]],
                     start_speed: float = 0.0, end_speed: float = 0.0) -> np.ndarray:
    """Return path speeds at the pieces' junctions, reachable piece by piece.

    Raises:
        RuntimeError: If the path cannot be entered or left at the given end speeds.
    """
    n = len(lims)
    w = np.zeros(n + 1)
    w[0], w[n] = start_speed, end_speed
    for k in range(1, n):
        w[k] = min(lims[k - 1][0], lims[k][0])
    lengths = np.diff(bounds)
    for k in range(1, n + 1):  # forward: reachable from the previous junction
        w[k] = min(w[k], np.sqrt(w[k - 1] ** 2 + lims[k - 1][1] * lengths[k - 1]))
    for k in range(n - 1, -1, -1):  # backward: can still brake to the next junction
        w[k] = min(w[k], np.sqrt(w[k + 1] ** 2 + lims[k][1] * lengths[k]))
    if w[0] < start_speed - 1e-12 or w[n] < end_speed - 1e-12:
        raise RuntimeError("the path cannot be entered or left at that speed")
    return w


def _timed_pieces(spline: CubicSpline, length: float, limits: JointLimits,
                  speed_fraction: float | None, pieces: int, start_speed: float = 0.0,
                  end_speed: float = 0.0) -> list[tuple[float, ruckig.Trajectory]]:
    bounds = np.linspace(0.0, length, pieces + 1)
    lims = []
    for k in range(pieces):
        stretch = np.linspace(bounds[k], bounds[k + 1], 40)
        lims.append(_piece_limits(*_derivative_maxima(spline, stretch), limits, speed_fraction))
    w = _junction_speeds(bounds, lims, start_speed, end_speed)
    for _ in range(6):
        timed = []
        ok = True
        for k in range(pieces):
            inp = ruckig.InputParameter(1)
            inp.current_position, inp.target_position = [bounds[k]], [bounds[k + 1]]
            inp.current_velocity, inp.target_velocity = [w[k]], [w[k + 1]]
            inp.current_acceleration, inp.target_acceleration = [0.0], [0.0]
            v, a, j = lims[k]
            inp.max_velocity = [max(v, w[k], w[k + 1])]
            inp.max_acceleration, inp.max_jerk = [a], [j]
            traj = _calculate(inp)
            lo, hi = traj.position_extrema[0].min, traj.position_extrema[0].max
            if lo < bounds[k] - 1e-7 or hi > bounds[k + 1] + 1e-7:
                ok = False  # overshoots its stretch: enter and leave it slower
                break
            timed.append((bounds[k], traj))
        if ok:
            return timed
        w[1:-1] *= 0.6
    raise RuntimeError("no timing of the path pieces without overshoot")


def path_move(path: JointPath, limits: JointLimits, dt: float,
              max_shrinks: int = 8, pieces: int = PATH_PIECES, *, start_speed: float = 0.0,
              end_speed: float = 0.0) -> Trajectory:
    """Return a trajectory along a joint path within the joint limits (rest to rest by default).

    Two timings are tried and the faster kept: the whole path as one stretch, and the path cut
    into ``pieces`` stretches, each timed by ruckig with the limits of its own stretch, from and
    to junction speeds that a forward and a backward pass make reachable (faster where the path
    is sharply curved in joint space only here and there).

    Args:
        path: The geometric path (at least two samples).
        limits: Joint limits (and the TCP speed limit along the path).
        dt: Sampling period (s).
        max_shrinks: How often the path speed may be lowered when the sampled trajectory still
            exceeds a limit.
        pieces: Number of stretches of the second timing.
        start_speed: Path speed (m/s of the TCP) at the start: the trajectory starts with the
            joint velocities ``q'(0) start_speed`` and accelerations ``q''(0) start_speed^2``
            (the path acceleration is 0 there), as :func:`path_state` gives them.
        end_speed: Path speed at the end (likewise).

    Raises:
        RuntimeError: If no trajectory within the limits is found (or the path cannot be
            entered or left at the given speeds).
    """
    if len(path.s) < 2 or path.length <= 0.0:
        if start_speed or end_speed:
            raise RuntimeError("a path without length cannot be entered or left moving")
        return Trajectory.hold(path.q[-1], 0.0, dt)
    best: Trajectory | None = None
    error: RuntimeError | None = None
    for n, fraction in ((1, None), (1, 0.8), (pieces, 0.8)):
        try:
            traj = _path_move(path, limits, dt, max_shrinks, n, fraction, start_speed, end_speed)
        except RuntimeError as exc:
            error = exc
            continue
        if best is None or traj.duration < best.duration:
            best = traj
    if best is None:
        raise error or RuntimeError("no trajectory along the path")
    return best


def _path_move(path: JointPath, limits: JointLimits, dt: float, max_shrinks: int, pieces: int,
               fraction: float | None, start_speed: float = 0.0,
               end_speed: float = 0.0) -> Trajectory:
    """Time a path cut into ``pieces`` stretches (see :func:`path_move`).

    With ``fraction`` None the curvature terms are left out of the limits and all three limits
    of ``s`` shrink together until the sampled trajectory keeps the joint limits (fast on nearly
    straight joint paths); otherwise they are part of the limits from the start.

    Raises:
        RuntimeError: If no trajectory within the limits is found.
    """
    spline = path.spline()
    worst = float("inf")
    scale = 1.0
    for _ in range(max_shrinks + 1):
        if fraction is None:
            scaled = JointLimits(limits.velocity * scale, limits.acceleration * scale,
                                 limits.jerk * scale, limits.cartesian_speed * scale)
            timed = _timed_pieces(spline, path.length, scaled, None, pieces, start_speed,
                                  end_speed)
        else:
            timed = _timed_pieces(spline, path.length, limits, fraction, pieces, start_speed,
                                  end_speed)
        durations = np.array([t.duration for _, t in timed])
        starts = np.concatenate([[0.0], np.cumsum(durations)])
        total = float(starts[-1])
        n = int(np.ceil(total / dt - 1e-9)) + 1
        times = np.minimum(np.arange(n) * dt, total)
        index = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, len(timed) - 1)
        states = [timed[k][1].at_time(float(t - starts[k])) for k, t in zip(index, times)]
        s = np.clip(np.array([st[0][0] for st in states]), 0.0, path.length)
        sd = np.array([st[1][0] for st in states])
        sdd = np.array([st[2][0] for st in states])
        q = spline(s)
        d1, d2 = spline(s, 1), spline(s, 2)
        qd = d1 * sd[:, None]
        qdd = d2 * (sd ** 2)[:, None] + d1 * sdd[:, None]
        q[0], qd[0], qdd[0] = path_state(spline, 0.0, start_speed, path.q[0])
        q[-1], qd[-1], qdd[-1] = path_state(spline, path.length, end_speed, path.q[-1])
        traj = Trajectory(dt, q, qd, qdd)
        worst = max(limit_ratios(traj, limits).values())
        if worst <= 1.0:
            return traj
        if fraction is None:
            scale *= 0.98 / worst
        else:
            fraction *= 0.9
    raise RuntimeError(f"no trajectory along the path within the limits (uses {worst:.2f} of them)")


def path_state(spline: CubicSpline, s: float, speed: float,
               q: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return joint (angles, velocities, accelerations) moving along a path at arc length ``s``.

    The path speed is ``speed`` and the path acceleration 0 (as where :func:`path_move` enters
    or leaves a path): velocities ``q'(s) speed``, accelerations ``q''(s) speed^2``.

    Args:
        spline: The path's spline (:meth:`JointPath.spline`).
        s: Arc length (m).
        speed: Path speed (m/s).
        q: The joint angles there, if known exactly (default: the spline's).
    """
    angles = np.asarray(spline(s), dtype=float) if q is None else np.asarray(q, dtype=float)
    return (angles.copy(), np.asarray(spline(s, 1)) * speed, np.asarray(spline(s, 2)) * speed ** 2)


def limit_ratios(traj: Trajectory, limits: JointLimits) -> dict[str, float]:
    """Return the largest fraction of each limit a sampled trajectory uses.

    Velocity and acceleration are the trajectory's own samples; jerk is the finite difference
    of the sampled accelerations.

    Returns:
        ``{"velocity": ..., "acceleration": ..., "jerk": ...}``; 1.0 means at the limit.
    """
    vel = float((np.abs(traj.qd) / limits.velocity).max()) if len(traj.q) else 0.0
    acc = float((np.abs(traj.qdd) / limits.acceleration).max()) if len(traj.q) else 0.0
    if len(traj.q) > 2:
        jerk_samples = np.diff(traj.qdd, axis=0) / traj.dt
        jerk = float((np.abs(jerk_samples) / limits.jerk).max())
    else:
        jerk = 0.0
    return {"velocity": vel, "acceleration": acc, "jerk": jerk}
