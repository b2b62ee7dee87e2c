"""``uuvkit fly`` speed (issue 22): a 1 km mission flown by the closed loop with LOS guidance.

A 1 km mission of four legs (an open box scene, a uniform 0.2 m/s cross current) flown by the
BlueROV2 with the IT2FLC at 100 Hz at 0.5 m/s over the ground: about 2000 s of simulated time.
The figure is simulated time / wall time of :func:`uuvkit.simulation.flight.fly_route` (the
closed loop and the assessment: clearance of the whole track, cross-track error, legs), after
one warm-up run that loads the compiled kernel. Target: >= 500x real time.
"""

from __future__ import annotations

import numpy as np

from benchmarks.harness import Row, best_time


def _mission():
    from uuvkit.guidance.los import WaypointGuidance
    from uuvkit.scene import Scene
    from uuvkit.scene.current.field import CurrentField

    points = np.array([[0.0, 0.0, -10.0], [300.0, 0.0, -10.0], [300.0, 200.0, -12.0],
                       [0.0, 200.0, -12.0], [0.0, 0.0, -10.0]])  # 1000 m of legs
    scene = Scene(name="bench box", start=tuple(points[0]), goal=(0.0, 1.0, -10.0),
                  bounds_min=(-50, -50, -40), bounds_max=(350, 250, 0),
                  current=CurrentField.constant((0.0, 0.2, 0.0)))
    return WaypointGuidance(points=points, ground_speeds=np.full(4, 0.5)), scene


def run() -> list[Row]:
    from uuvkit.simulation.flight import fly_route

    guidance, scene = _mission()
    result = fly_route(guidance, scene=scene, vehicle="BlueROV2", controller="it2")
    wall = best_time(lambda: fly_route(guidance, scene=scene, vehicle="BlueROV2",
                                       controller="it2"), repeat=3)
    simulated = float(result.run.t[-1])
    factor = simulated / wall
    return [Row(section="fly", name=f"uuvkit fly, 1 km mission ({simulated:.0f} s simulated, "
                                    "BlueROV2, IT2FLC, 100 Hz, LOS)",
                value=factor, unit="x real time", target=">= 500x real time",
                met=factor >= 500.0)]


if __name__ == "__main__":
    for row in run():
        print(row)
