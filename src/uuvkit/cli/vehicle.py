"""`uuvkit vehicle show|simulate`: the vehicle model on its own (open loop)."""

from __future__ import annotations

from pathlib import Path

import click

from uuvkit.cli.options import force_option, load_vehicle_model, out_option

_VEHICLE = click.option("--vehicle", "vehicle_ref", default="mUUV-WJ-1", show_default=True,
                        help="A vehicle preset name or a vehicle TOML file.")


@click.group("vehicle")
def vehicle() -> None:
    """Show a vehicle or simulate it open loop."""


@vehicle.command("show")
@_VEHICLE
def show(vehicle_ref: str) -> None:
    """Print the vehicle's parameters as TOML, with units."""
    import tomli_w

    model = load_vehicle_model(vehicle_ref)
    click.echo(tomli_w.dumps(model.params.to_mapping()), nl=False)


@vehicle.command("simulate")
@_VEHICLE
@click.option("--surge", type=float, default=0.0,
              help="Surge command T_HU[0] of eq. 37 (each x jet gets it).")
@click.option("--sway", type=float, default=0.0, help="Sway command (N).")
@click.option("--heave", type=float, default=0.0, help="Heave command (N).")
@click.option("--roll", "roll_cmd", type=float, default=0.0, help="Roll command (N m).")
@click.option("--pitch", "pitch_cmd", type=float, default=0.0, help="Pitch command (N m).")
@click.option("--yaw", "yaw_cmd", type=float, default=0.0, help="Yaw command (N m).")
@click.option("--duration", type=float, default=30.0, show_default=True, help="Seconds.")
@click.option("--dt", type=float, default=0.01, show_default=True, help="RK4 step (s).")
@out_option("results/vehicle")
@force_option()
def simulate(vehicle_ref: str, surge: float, sway: float, heave: float, roll_cmd: float,
             pitch_cmd: float, yaw_cmd: float, duration: float, dt: float, out: Path,
             force: bool) -> None:
    """Hold constant channel commands (allocated to the jets) and integrate the 6-DOF model."""
    import numpy as np

    from uuvkit.io import atomic_write_json, check_output_dir, prepare_output_dir
    from uuvkit.report.figures import open_loop_figure
    from uuvkit.vehicle import simulate_open_loop
    from uuvkit.vehicle.integrate import time_grid

    model = load_vehicle_model(vehicle_ref)
    time_grid(duration, dt)  # refuses a bad or absurd --duration / --dt before any work
    check_output_dir(out, "vehicle", force=force)
    command = np.array([surge, sway, heave, roll_cmd, pitch_cmd, yaw_cmd])
    thrusts = model.allocate(command)
    state0 = np.zeros(12)
    state0[2] = -10.0
    run = simulate_open_loop(model, state0, thrusts, duration=duration, dt=dt)
    final = run.states[-1]
    summary = {
        "vehicle": model.params.name if hasattr(model.params, "name") else vehicle_ref,
        "command": command.tolist(),
        "thrusts_N": thrusts.tolist(),
        "duration_s": duration,
        "dt_s": dt,
        "final_position_m": final[:3].tolist(),
        "final_attitude_rad": final[3:6].tolist(),
        "final_body_velocity_m_s": final[6:9].tolist(),
        "final_body_rate_rad_s": final[9:12].tolist(),
    }
    prepare_output_dir(out, "vehicle", force)
    atomic_write_json(out / "open_loop.json", summary)
    open_loop_figure(run, out / "open_loop.png")
    click.echo(f"thrusts [F_XR, F_XL, F_Y, F_ZR, F_ZFR, F_ZFL] = {np.round(thrusts, 4)} N")
    click.echo(f"after {duration:g} s: position {np.round(final[:3], 3)} m, "
               f"body velocity {np.round(final[6:9], 4)} m/s")
    click.echo(f"written: {out / 'open_loop.json'}, {out / 'open_loop.png'}")
