"""Path tracking: a planned spline followed at constant speed by a closed loop (Table 7)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np

from uuvkit import validation
from uuvkit.arrays import FloatArray
from uuvkit.errors import ParameterError
from uuvkit.guidance import path_reference
from uuvkit.guidance.path import DEFAULT_SAMPLE_TIME
from uuvkit.simulation.closed_loop import (
    ClosedLoopResult,
    ControllerParams,
    SimulationOptions,
    simulate,
)
from uuvkit.simulation.weights import CostWeights

if TYPE_CHECKING:
    from uuvkit.planning.result import PlanResult
    from uuvkit.scene.current.field import CurrentField
    from uuvkit.vehicle import VehicleModel


#: Time the reference holds at the goal after the curve ends, s (the vehicle settles there).
DEFAULT_HOLD = 5.0


def track_path(
    knots: FloatArray | PlanResult,
    controller: ControllerParams | str,
    *,
    vehicle: VehicleModel | str | None = None,
    speed: float | None = None,
    sample_time: float = DEFAULT_SAMPLE_TIME,
    hold: float = DEFAULT_HOLD,
    weights: CostWeights | None = None,
    options: SimulationOptions | None = None,
    current: CurrentField | Literal["scene"] | None = "scene",
    start_time: float | None = None,
    ground_speed: tuple[FloatArray, FloatArray] | None = None,
    model: VehicleModel | str | None = None,
) -> ClosedLoopResult:
    """Follow the spline through ``knots`` with ``controller`` (eq. 68-70 reference).

    The vehicle starts at rest at the path's start, heading along the path (yaw_d(0)).

    Parameters
    ----------
    knots
        (n + 2, 3) points the spline passes through, m, or a plan (its ``knots``).
    controller
        Controller parameters (PID, T1 or IT2), or ``"pid"``, ``"t1"``, ``"it2"`` for the
        ones shipped for the vehicle (:func:`uuvkit.simulation.tuning.shipped_params`).
    vehicle
        The vehicle: a model, a preset name or a vehicle TOML file (the same keyword as
        :func:`uuvkit.plan`). Default: the plan's vehicle (its ``vehicle`` record, when that is
        a preset), else mUUV-WJ-1.
    speed, sample_time, hold
        Cruise speed (m/s; default the vehicle's ``cruise_speed``), controller sample time (s)
        and time held at the goal (s). On an axis without authority the reference holds still
        (:func:`uuvkit.simulation.tuning.reference_for`).
    weights, options
        J's weights (eq. 48) and how the loop is run.
    current, start_time
        The water's velocity field, evaluated at the vehicle's position at every control
        step, and the field time (s) of the path's start. ``"scene"`` (the default): the
        current of a plan's scene (still water for bare knots or a scene without one), from
        the plan's start time; None: still water. ``start_time`` None: the plan's start
        time (0 for bare knots).
    ground_speed
        ``(arc length (k,) m, V_g (k,) m/s)``: follow this ground-speed profile instead of
        ``speed`` (:func:`uuvkit.guidance.path.path_reference`). A plan made with a speed
        through the water carries one (:func:`uuvkit.guidance.path.planned_ground_speed`),
        used when neither ``speed`` nor ``ground_speed`` is given.
    model
        Deprecated name of ``vehicle`` (a :class:`DeprecationWarning`).

    Returns
    -------
    ClosedLoopResult
        The run: time, states, thrusts, J, and ``success`` / ``message`` (did it reach the goal).

    Raises
    ------
    SimulationDiverged
        When the closed loop leaves the vehicle's envelope.
    """
    from uuvkit.planning.spline import SplinePath
    from uuvkit.simulation.tuning import reference_for, shipped_params

    vehicle = validation.renamed_keyword(vehicle, model, "track_path", error=ParameterError)
    vehicle_model = _plan_vehicle(knots, vehicle)
    params: ControllerParams
    if isinstance(controller, str):
        params = shipped_params(controller, vehicle_model)
    else:
        params = controller
    from uuvkit.guidance.path import planned_ground_speed

    points = getattr(knots, "knots", knots)
    if isinstance(current, str):
        if current != "scene":
            raise ParameterError(f"must be a CurrentField, 'scene' or None, got {current!r}",
                                 field="current")
        current = _scene_current(knots)
    if start_time is None:
        travel = getattr(knots, "travel", None)
        start_time = 0.0 if travel is None else float(travel.start_time_s)
    if ground_speed is None and speed is None:
        ground_speed = planned_ground_speed(knots)
    reference = path_reference(SplinePath(np.asarray(points, dtype=float)),
                               speed=vehicle_model.params.cruise_speed if speed is None else speed,
                               sample_time=sample_time, hold=hold, ground_speed=ground_speed)
    return simulate(vehicle_model, params, reference_for(reference, vehicle_model),
                    weights=weights, options=options, current_field=current,
                    start_time=start_time)


def _plan_vehicle(plan: object, vehicle: VehicleModel | str | None) -> VehicleModel:
    """``vehicle`` resolved; None: the plan's recorded vehicle when it is a preset (issue 22),
    else the default vehicle."""
    from uuvkit.vehicle import recorded_preset, resolve_vehicle

    if vehicle is None:
        record = getattr(plan, "vehicle", None)
        vehicle = recorded_preset(None if record is None else record.name)
    return resolve_vehicle(vehicle)


def _scene_current(plan: object) -> CurrentField | None:
    """The current of a plan's live scene (None for bare knots or a scene without one): the
    plan keeps its :class:`~uuvkit.scene.Scene`, so no seabed or mesh file is read again."""
    scene = getattr(plan, "scene", None)
    return None if scene is None else scene.current
