"""Line-of-sight (LOS) guidance along straight legs: how an autopilot flies a waypoint mission.

A mission is waypoints ``w_0 .. w_(m-1)`` (m, world frame) and a commanded ground speed per leg
``V_k`` (m/s, leg k from w_k to w_(k+1)). At every control step the guidance turns the vehicle's
measured position p into one reference row (:meth:`uuvkit.guidance.Reference.stacked` layout)
for the pose controllers:

* **Leg switching** (the circle of acceptance, Fossen 2011, *Handbook of Marine Craft
  Hydrodynamics and Motion Control*, sec. 10.3.2, eq. 10.60): the active leg k advances when
  p comes within the acceptance radius R of w_(k+1), or when its along-track coordinate
  passes the leg's end (so that a vehicle pushed off the circle does not loop back for it).
* **Along-track target.** A target point moves along the polyline of legs at the commanded
  speed of the leg it is on, but never more than the lookahead distance Delta (measured along
  the legs) ahead of the vehicle's projection on its active leg (path following: a vehicle
  that cannot keep up in a head current is not chased by a runaway reference). Its position
  and its velocity ``V_k`` along its leg are the reference position and velocity: continuous
  through the waypoints (the position controllers are never handed a step), at rest at the
  goal.
* **Heading: lookahead-based LOS steering** (Fossen 2011, eq. 10.73-10.75): the desired yaw
  is the heading from p to the point Delta ahead of p's projection on the leg,
  ``chi_d = alpha_k + atan(-e / Delta)`` with the leg's heading alpha_k and the cross-track
  error e. Roll and pitch are held at 0; where the leg is (nearly) vertical the last heading
  is kept. The position controllers close the cross-track error as well (the vehicles sway).

The mission is complete when p comes within R of the last waypoint.

The step is written in scalar style over small arrays so that numba compiles this very source
(:mod:`uuvkit.simulation.kernels`, tested against it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.errors import ParameterError

#: Default lookahead distance Delta, m (Fossen: 1.5-2.5 vehicle lengths; a BlueROV2 is 0.46 m
#: long, so 2 m steers gently back onto a leg within a few metres).
DEFAULT_LOOKAHEAD = 2.0
#: Default radius of the circle of acceptance R, m (ArduSub's WPNAV_RADIUS default is 2 m).
DEFAULT_ACCEPTANCE = 2.0
#: Layout of the guidance memory carried from step to step (a small float array): the active
#: leg and the arc length at its start, the target's leg, its arc length at that leg's start
#: and its distance along it, the last desired yaw, and the done flag.
MEMORY_LEG, MEMORY_LEG_ARC, MEMORY_TARGET_LEG, MEMORY_TARGET_ARC, MEMORY_TARGET = 0, 1, 2, 3, 4
MEMORY_YAW, MEMORY_DONE = 5, 6
MEMORY_SIZE = 7
#: Below this horizontal share of the lookahead vector the heading is held (vertical legs).
_VERTICAL = 0.05


def new_memory(initial_yaw: float) -> np.ndarray:
    """The guidance memory at the start: leg 0, target at its start, ``initial_yaw`` (rad)."""
    memory = np.zeros(MEMORY_SIZE)
    memory[MEMORY_YAW] = initial_yaw
    return memory


def _leg_length(route: np.ndarray, leg: int) -> float:
    dx = route[leg + 1, 0] - route[leg, 0]
    dy = route[leg + 1, 1] - route[leg, 1]
    dz = route[leg + 1, 2] - route[leg, 2]
    return math.sqrt(dx * dx + dy * dy + dz * dz)


def _switch_legs(position: np.ndarray, route: np.ndarray, acceptance: float,
                 memory: np.ndarray) -> float:
    """Advance the active leg by the circle of acceptance (eq. 10.60) or past its end; return
    the vehicle's along-track coordinate on it (m) and set the done flag at the last waypoint."""
    m = route.shape[0]
    leg = int(memory[MEMORY_LEG])
    while True:
        length = _leg_length(route, leg)
        along = 0.0
        if length > 0.0:
            for c in range(3):
                along += (position[c] - route[leg, c]) * (route[leg + 1, c] - route[leg, c])
            along /= length
        to_end = 0.0
        for c in range(3):
            to_end += (position[c] - route[leg + 1, c]) ** 2
        to_end = math.sqrt(to_end)
        if leg < m - 2 and (to_end <= acceptance or along >= length):
            memory[MEMORY_LEG_ARC] += length
            leg += 1
            memory[MEMORY_LEG] = leg
            continue
        if leg == m - 2 and to_end <= acceptance:
            memory[MEMORY_DONE] = 1.0
        return along


def _advance_target(route: np.ndarray, speeds: np.ndarray, limit: float, sample_time: float,
                    memory: np.ndarray) -> None:
    """Move the target along the polyline at its leg's speed, to at most arc length ``limit``,
    never backwards, stopping at the goal."""
    m = route.shape[0]
    leg = int(memory[MEMORY_TARGET_LEG])
    here = memory[MEMORY_TARGET_ARC] + memory[MEMORY_TARGET]
    step = min(speeds[leg] * sample_time, limit - here)
    if step <= 0.0:
        return
    target = memory[MEMORY_TARGET] + step
    length = _leg_length(route, leg)
    while target > length and leg < m - 2:
        target -= length
        memory[MEMORY_TARGET_ARC] += length
        leg += 1
        length = _leg_length(route, leg)
    memory[MEMORY_TARGET_LEG] = leg
    memory[MEMORY_TARGET] = min(target, length)


def los_row(position: np.ndarray, route: np.ndarray, speeds: np.ndarray, lookahead: float,
            acceptance: float, sample_time: float, memory: np.ndarray,
            row: np.ndarray) -> bool:
    """One guidance step (module docstring): write the reference ``row`` (12,) in place.

    Parameters
    ----------
    position
        ``(>= 3,)`` the measured position [x, y, z] (the rest is not read), m.
    route
        ``(m, 3)`` waypoints, m (m >= 2).
    speeds
        ``(m - 1,)`` commanded ground speed of each leg, m/s (> 0).
    lookahead, acceptance
        Delta and R, m (> 0).
    sample_time
        The control step, s.
    memory
        ``(MEMORY_SIZE,)`` the guidance's state (the layout above), updated in place.
    row
        ``(12,)`` out: [position, attitude, velocity, attitude rate] of the reference.

    Returns
    -------
    True once the vehicle is within R of the last waypoint (the mission is complete).
    """
    m = route.shape[0]
    along = _switch_legs(position, route, acceptance, memory)
    leg = int(memory[MEMORY_LEG])
    length = _leg_length(route, leg)
    # the target never runs more than Delta ahead of the vehicle's projection (path following)
    _advance_target(route, speeds, memory[MEMORY_LEG_ARC] + along + lookahead, sample_time,
                    memory)
    tleg = int(memory[MEMORY_TARGET_LEG])
    tlength = _leg_length(route, tleg)
    target = memory[MEMORY_TARGET]
    at_goal = tleg == m - 2 and target >= tlength
    for c in range(3):
        u = (route[tleg + 1, c] - route[tleg, c]) / tlength if tlength > 0.0 else 0.0
        row[c] = route[tleg, c] + target * u
        row[6 + c] = 0.0 if at_goal else speeds[tleg] * u
    # eq. 10.73-10.75: the heading towards the point Delta ahead of the projection
    ahead = max(along, 0.0) + lookahead
    if leg == m - 2:
        ahead = min(ahead, length)
    scale = ahead / length if length > 0.0 else 0.0
    hx = route[leg, 0] + scale * (route[leg + 1, 0] - route[leg, 0]) - position[0]
    hy = route[leg, 1] + scale * (route[leg + 1, 1] - route[leg, 1]) - position[1]
    hz = route[leg, 2] + scale * (route[leg + 1, 2] - route[leg, 2]) - position[2]
    horizontal = math.sqrt(hx * hx + hy * hy)
    yaw = memory[MEMORY_YAW]
    if horizontal > _VERTICAL * math.sqrt(horizontal * horizontal + hz * hz) \
            and horizontal > 1e-9:
        heading = math.atan2(hy, hx)
        # continuous: the heading's branch nearest the last desired yaw
        yaw = yaw + ((heading - yaw + math.pi) % (2.0 * math.pi) - math.pi)
    memory[MEMORY_YAW] = yaw
    row[3] = 0.0
    row[4] = 0.0
    row[5] = yaw
    row[9] = 0.0
    row[10] = 0.0
    row[11] = 0.0
    return memory[MEMORY_DONE] > 0.0


def cross_track(positions: np.ndarray, route: np.ndarray, legs: np.ndarray) -> np.ndarray:
    """``(N,)`` distance of each position ``(N, 3)`` from the line of its active leg, m (the
    cross-track error; ``legs`` ``(N,)`` the active leg of each sample)."""
    a = route[legs]
    d = route[legs + 1] - a
    length = np.linalg.norm(d, axis=1, keepdims=True)
    u = np.divide(d, length, out=np.zeros_like(d), where=length > 0)
    rel = positions - a
    along = np.sum(rel * u, axis=1, keepdims=True)
    return np.asarray(np.linalg.norm(rel - along * u, axis=1))


@dataclass(frozen=True, kw_only=True)
class WaypointGuidance:
    """Straight legs flown by LOS guidance (module docstring): what the closed loop needs.

    Attributes
    ----------
    points
        ``(m, 3)`` waypoints in the world (scene) frame, m; the vehicle starts at the first.
    ground_speeds
        ``(m - 1,)`` commanded ground speed of each leg, m/s (> 0).
    lookahead
        Delta, m (> 0).
    acceptance
        Radius R of the circle of acceptance, m (> 0).
    """

    points: FloatArray
    ground_speeds: FloatArray
    lookahead: float = DEFAULT_LOOKAHEAD
    acceptance: float = DEFAULT_ACCEPTANCE

    def __post_init__(self) -> None:
        points = np.ascontiguousarray(self.points, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < 2 \
                or not np.all(np.isfinite(points)):
            raise ParameterError("must be at least two finite [x, y, z]", field="points")
        speeds = np.ascontiguousarray(self.ground_speeds, dtype=np.float64)
        if speeds.shape != (points.shape[0] - 1,) or not np.all(np.isfinite(speeds)) \
                or np.any(speeds <= 0.0):
            raise ParameterError(f"must be {points.shape[0] - 1} finite speeds > 0 m/s (one a "
                                 "leg)", field="ground_speeds")
        for name in ("lookahead", "acceptance"):
            validation.real(getattr(self, name), name, ParameterError, low=0.0, low_open=True)
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "ground_speeds", speeds)

    @property
    def leg_lengths(self) -> FloatArray:
        """``(m - 1,)`` leg lengths, m."""
        return np.asarray(np.linalg.norm(np.diff(self.points, axis=0), axis=1))

    @property
    def nominal_time(self) -> float:
        """Sum of leg length / commanded ground speed, s: the mission's time as commanded."""
        return float(np.sum(self.leg_lengths / self.ground_speeds))

    def initial_yaw(self) -> float:
        """Heading of the first leg with a horizontal extent, rad (0 when none has)."""
        for a, b in zip(self.points[:-1], self.points[1:], strict=True):
            if math.hypot(b[0] - a[0], b[1] - a[1]) > 1e-9:
                return math.atan2(b[1] - a[1], b[0] - a[0])
        return 0.0

    def packed(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(route, speeds, [lookahead, acceptance], memory)``: the closed loop's arguments."""
        return (self.points, self.ground_speeds,
                np.array([self.lookahead, self.acceptance], dtype=np.float64),
                new_memory(self.initial_yaw()))
