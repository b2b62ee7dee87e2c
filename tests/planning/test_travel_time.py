"""The time objective (issue 16): closed forms, Zermelo's shear flow, errors, path.json."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from uuvkit.errors import InfeasibleError, ParameterError
from uuvkit.planning import PlanResult, plan
from uuvkit.planning.travel import TravelModel
from uuvkit.scene import load_scene
from uuvkit.scene.current.field import CurrentField

SPEED = 0.5


def write_scene(folder: Path, *, current: str, start=(0.0, 0.0, -5.0), goal=(60.0, 0.0, -5.0),
                lower=(-5.0, -30.0, -10.0), upper=(65.0, 30.0, 0.0)) -> Path:
    path = folder / "scene.toml"
    path.write_text(f'''name = "currents"
start = {list(start)}
goal = {list(goal)}
[bounds]
min = {list(lower)}
max = {list(upper)}
[current]
{current}
''')
    return path


def write_shear(folder: Path, rate: float) -> Path:
    """u = rate * y (m/s) on a local-metre grid (trilinear interpolation of a linear field is
    exact), depth-uniform."""
    import xarray as xr

    x, y, depth = np.linspace(-10, 70, 3), np.linspace(-40, 40, 3), np.array([0.0, 50.0])
    uo = np.broadcast_to(rate * y[None, :, None], (2, 3, 3)).copy()
    attrs = {"units": "m s-1"}
    xr.Dataset({"uo": (("depth", "y", "x"), uo, attrs),
                "vo": (("depth", "y", "x"), np.zeros_like(uo), attrs)},
               coords={"depth": ("depth", depth, {"units": "m", "positive": "down"}),
                       "y": ("y", y, {"units": "m"}), "x": ("x", x, {"units": "m"})}
               ).to_netcdf(folder / "shear.nc", engine="netcdf4")
    return write_scene(folder, current='file = "shear.nc"')


@pytest.mark.parametrize(("current", "ground"), [
    ((0.2, 0.0, 0.0), 0.7),  # along: V + c
    ((-0.2, 0.0, 0.0), 0.3),  # against: V - c
    ((0.0, 0.3, 0.0), 0.4),  # across: sqrt(V^2 - c^2)
    ((0.1, 0.0, 0.4), 0.4),  # both: c.t + sqrt(V^2 - c_perp^2) = 0.1 + 0.3
])
def test_uniform_current_on_a_straight_path_gives_the_exact_time(current, ground) -> None:
    model = TravelModel(speed=SPEED, current=CurrentField.constant(current))
    line = np.linspace([0.0, 0.0, -5.0], [60.0, 0.0, -5.0], 7)
    assert float(model.chords(line).travel_time()[0]) == pytest.approx(60.0 / ground, rel=1e-12)


def test_planned_path_in_a_uniform_current_is_the_straight_line_and_its_time(tmp_path) -> None:
    """Reachable ground velocities form a disk shifted by c (convex): the straight line is the
    fastest path, with time L / (c.t + sqrt(V^2 - |c_perp|^2))."""
    scene = load_scene(write_scene(tmp_path, current="velocity = [0.2, 0.3, 0.0]"))
    result = plan(scene, mode="robust", objective="time", speed=SPEED)
    expected = 60.0 / (0.2 + np.sqrt(SPEED**2 - 0.3**2))
    assert result.travel_time_s == pytest.approx(expected, rel=1e-4)
    assert result.cost == result.travel_time_s and result.objective == "time"
    assert result.length == pytest.approx(60.0, rel=1e-4)
    assert result.collision_free
    # the shortest path is the same straight line here, so its time is the closed form too
    assert result.shortest_path_travel_time_s == pytest.approx(expected, rel=1e-4)


@pytest.fixture(scope="module")
def zermelo(tmp_path_factory) -> tuple[PlanResult, float, float]:
    folder = tmp_path_factory.mktemp("shear")
    rate = 0.02
    scene = write_shear(folder, rate)
    return plan(scene, mode="robust", objective="time", speed=SPEED, vehicle="BlueROV2"), rate, 60.0


def test_linear_shear_flow_matches_zermelos_optimal_route(zermelo) -> None:
    r"""Zermelo's problem in the shear flow u = a y, v = 0 (Bryson & Ho 1975, sec. 2.7).

    With heading theta through the water, x' = V cos(theta) + a y, y' = V sin(theta). The
    Hamiltonian H = 1 + l_x (V cos + a y) + l_y V sin has l_x constant, l_y' = -a l_x and
    optimality tan(theta) = l_y / l_x, so (tan theta)' = -a: tau = tan(theta) = tau0 - a t.
    Then dy/dtau = -(V / a) sin / cos^3 ... integrates to y = (V/a)(sec0 - sec), with
    sec = sqrt(1 + tau^2), and from (0, 0) to (X, 0) symmetry gives tau_f = -tau0, so

        T* = 2 tau0 / a,    X = (1/a) int_{-tau0}^{tau0} V (1/sec + sec0 - sec) dtau
                              = (V / a) (asinh(tau0) + tau0 sqrt(1 + tau0^2)),

    the route bulging into the helping flow up to y_max = (V / a)(sqrt(1 + tau0^2) - 1).
    """
    result, rate, distance = zermelo
    tau0 = brentq(lambda t: SPEED / rate * (np.arcsinh(t) + t * np.sqrt(1 + t * t))
                  - distance, 0.0, 10.0)
    optimum = 2.0 * tau0 / rate
    assert result.travel_time_s == pytest.approx(optimum, rel=2e-3)
    assert result.travel_time_s >= optimum * (1.0 - 1e-6)  # no path beats the optimum
    y_max = SPEED / rate * (np.sqrt(1.0 + tau0**2) - 1.0)
    assert float(np.max(result.samples[:, 1])) == pytest.approx(y_max, rel=0.02)
    # the shortest path is the straight line in zero mean current: X / V
    assert result.shortest_path_travel_time_s == pytest.approx(distance / SPEED, rel=1e-4)
    # energy: BlueROV2 surge damping (4.03 V + 18.18 V^2) V, times the time
    power = (4.03 * SPEED + 18.18 * SPEED**2) * SPEED
    assert result.energy_J == pytest.approx(power * result.travel_time_s, rel=1e-12)


def test_a_time_path_round_trips_through_path_json(zermelo) -> None:
    result = zermelo[0]
    doc = json.loads(json.dumps(result.to_json()))
    back = PlanResult.from_json(doc)
    for name in ("objective", "speed_through_water_m_s", "travel_time_s", "energy_J",
                 "shortest_path_travel_time_s", "cost", "length"):
        assert getattr(back, name) == getattr(result, name), name
    profile = back.travel.ground_speed_profile
    assert len(profile.arc_length_m) == len(profile.ground_speed_m_s) > 100
    # the time along the profile is the travel time (the guidance follows it)
    s, v = profile.arc_length_m, profile.ground_speed_m_s
    edges = np.concatenate([[0.0], 0.5 * (s[1:] + s[:-1]), [result.length]])
    assert float(np.sum(np.diff(edges) / v)) == pytest.approx(result.travel_time_s, rel=1e-3)
    assert back.to_json() == doc


def test_a_current_faster_than_the_vehicle_everywhere_is_one_line_error(tmp_path) -> None:
    scene = load_scene(write_scene(tmp_path, current="velocity = [-0.8, 0.0, 0.0]",
                                   goal=(20.0, 0.0, -5.0), upper=(25.0, 30.0, 0.0)))
    with pytest.raises(InfeasibleError) as info:
        plan(scene, mode="robust", objective="time", speed=SPEED)
    text = str(info.value)
    assert "no feasible path at V = 0.5 m/s: the current exceeds it in 100% of the box" in text
    assert info.value.field == "speed" and "\n" not in text


def test_time_without_a_current_is_length_over_v_and_says_so() -> None:
    result = plan("open-water", mode="robust", objective="time", speed=0.25)
    assert result.travel_time_s == pytest.approx(result.length / 0.25, rel=1e-9)
    assert "no current" in result.message


@pytest.mark.parametrize(("kwargs", "field", "problem"), [
    ({"mode": "robust", "objective": "time", "speed": 0.0}, "speed", "must be > 0 m/s"),
    ({"mode": "robust", "objective": "time", "speed": -1.0}, "speed", "must be > 0 m/s"),
    ({"mode": "robust", "objective": "time"}, "speed", "needs the speed"),
    ({"mode": "paper", "objective": "time", "speed": 0.5}, "objective", "paper mode"),
    ({"mode": "robust", "objective": "fast", "speed": 0.5}, "objective", "must be one of"),
])
def test_bad_objective_settings_name_the_field(kwargs, field, problem) -> None:
    with pytest.raises(ParameterError) as info:
        plan("open-water", **kwargs)
    assert info.value.field == field and problem in str(info.value)


def test_cli_rejects_a_zero_speed_in_one_line(capsys, tmp_path) -> None:
    from uuvkit.cli.main import main

    code = main(["plan", "open-water", "--mode", "robust", "--objective", "time", "--speed", "0",
                 "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("uuvkit: --speed: must be > 0 m/s")


def test_tracking_the_planned_profile_keeps_v_through_the_water(zermelo) -> None:
    """The reference follows the plan's ground-speed profile, so in the field the tracked
    vehicle moves at V relative to the water while its ground speed varies."""
    from uuvkit.frames import rotation_matrix
    from uuvkit.simulation.tracking import track_path

    result = zermelo[0]
    scene = result.scene
    run = track_path(result, "it2", vehicle="BlueROV2", current=scene.current)
    states, t = run.states, run.t
    moving = (t > 10.0) & (t < result.travel_time_s - 5.0)
    world = np.einsum("nij,nj->ni", np.array([rotation_matrix(*x[3:6]) for x in states[moving]]),
                      states[moving, 6:9])
    through = np.linalg.norm(world - scene.current.velocity(states[moving, :3]), axis=1)
    ground = np.linalg.norm(world, axis=1)
    np.testing.assert_allclose(through, SPEED, atol=0.01)
    assert float(np.ptp(ground)) > 0.1  # while the ground speed varies along the route


def write_rising_current(folder: Path, rate: float) -> Path:
    """A spatially uniform eastward current u = rate * t on a file with dates (linear in time:
    interpolated exactly between its two times)."""
    import xarray as xr

    x, y = np.array([-10.0, 200.0]), np.array([-50.0, 50.0])
    times = np.array(["2026-03-20T06:00", "2026-03-20T07:00"], dtype="datetime64[ns]")
    uo = np.stack([np.zeros((2, 2)), np.full((2, 2), rate * 3600.0)])
    attrs = {"units": "m s-1"}
    xr.Dataset({"uo": (("time", "y", "x"), uo, attrs),
                "vo": (("time", "y", "x"), np.zeros_like(uo), attrs)},
               coords={"time": ("time", times), "y": ("y", y, {"units": "m"}),
                       "x": ("x", x, {"units": "m"})}
               ).to_netcdf(folder / "rising.nc", engine="netcdf4")
    return write_scene(folder, current='file = "rising.nc"', goal=(100.0, 0.0, -5.0),
                       upper=(150.0, 30.0, 0.0))


def test_a_time_varying_current_is_met_at_the_vehicles_time(tmp_path) -> None:
    """u = a t along a straight path of length L: ds/dt = V + a (t0 + tau), so
    L = (V + a t0) T + a T^2 / 2 and T = (-(V + a t0) + sqrt((V + a t0)^2 + 2 a L)) / a."""
    from uuvkit.planning.travel import start_seconds

    rate, length = 1e-4, 100.0
    scene = load_scene(write_rising_current(tmp_path, rate))
    line = np.linspace(scene.start, scene.goal, 20_001)  # 5 mm chords: midpoint error ~1e-9
    for start in (0.0, "2026-03-20T06:30"):
        t0 = start_seconds(scene.current, start)
        model = TravelModel(speed=SPEED, current=scene.current, start_time=t0)
        head = SPEED + rate * t0
        expected = (-head + np.sqrt(head**2 + 2.0 * rate * length)) / rate
        assert float(model.chords(line).travel_time()[0]) == pytest.approx(expected, rel=1e-7)
    assert t0 == 1800.0
    with pytest.raises(ParameterError, match="scene has no current"):
        start_seconds(None, "2026-03-20T06:30")


def blob_grid() -> dict[str, np.ndarray]:
    """A head current u = -0.8 exp(-r^2 / 10^2) m/s around (30, 0) (faster than V within
    r = 10 sqrt(ln 1.6) = 6.9 m), on a 1 m grid, depth-uniform."""
    x, y = np.arange(-10.0, 71.0), np.arange(-40.0, 41.0)
    gx, gy = np.meshgrid(x, y)
    u = -0.8 * np.exp(-((gx - 30.0) ** 2 + gy**2) / 100.0)
    return {"x": x, "y": y, "u": np.broadcast_to(u, (1, 2, *u.shape)).copy()}


def test_the_penalty_is_graded_so_the_search_feels_its_way_out() -> None:
    grid = blob_grid()
    field = CurrentField.from_grid(east=grid["u"], north=np.zeros_like(grid["u"]), time=[0.0],
                                   depth=[0.0, 50.0], v=grid["y"], u=grid["x"])
    model = TravelModel(speed=SPEED, current=field)
    offsets = np.array([0.0, 2.0, 4.0, 6.0, 8.0, 12.0])
    lines = np.stack([np.linspace([0.0, dy, -5.0], [60.0, dy, -5.0], 601) for dy in offsets])
    chords = model.chords(lines)
    cost = chords.cost()
    feasible = chords.feasible
    assert list(feasible) == [False, False, False, False, True, True]
    assert np.all(np.diff(cost[~feasible]) < 0.0)  # less cost the farther out of the blob
    assert np.all(np.isinf(chords.travel_time()[~feasible]))
    assert np.all(np.isfinite(chords.travel_time()[feasible]))


def test_a_plan_goes_around_a_head_current_it_cannot_stem(tmp_path) -> None:
    import xarray as xr

    grid = blob_grid()
    attrs = {"units": "m s-1"}
    xr.Dataset({"uo": (("depth", "y", "x"), grid["u"][0], attrs),
                "vo": (("depth", "y", "x"), np.zeros_like(grid["u"][0]), attrs)},
               coords={"depth": ("depth", [0.0, 50.0], {"units": "m"}),
                       "y": ("y", grid["y"], {"units": "m"}), "x": ("x", grid["x"], {"units": "m"})}
               ).to_netcdf(tmp_path / "blob.nc", engine="netcdf4")
    scene = load_scene(write_scene(tmp_path, current='file = "blob.nc"'))
    result = plan(scene, mode="robust", objective="time", speed=SPEED)
    assert result.travel_time_s is not None and result.collision_free
    assert result.travel.feasible and result.travel.infeasible_length_m == 0.0
    # it keeps out of the blob's infeasible core (|u| >= V within 6.9 m of (30, 0))
    gap = np.hypot(result.samples[:, 0] - 30.0, result.samples[:, 1])
    assert float(np.min(gap)) > 10.0 * np.sqrt(np.log(1.6))
    # and the shortest path (straight through the blob) cannot be held
    assert result.shortest_path_travel_time_s is None

