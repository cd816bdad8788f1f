"""A tilted plane and an orientation task: the Panda on a plane tilted about world y.

It keeps its tool as at q0 while it draws a circle on the plane and presses on it.

The plane's normal and the circle's first axis follow the tilt; the circle starts at the
tip (``origin = "initial_tip"``). The orientation rows hold the tool axis (components x
and y of e_o = log3(R_dᵀ R)); rotation about it is free. The bundled scenario
``panda_tilted_circle`` is the 15° case with the tool normal to the plane.

    python examples/tilted_plane.py [--tilt DEGREES] [--quick]
"""

from __future__ import annotations

import argparse
import math

from pp_pin.scenario import build, load_scenario


def main(tilt: float, horizon: float) -> None:
    a = math.radians(tilt)
    normal = [math.sin(a), 0.0, -math.cos(a)]  # into the surface
    u = [math.cos(a), 0.0, math.sin(a)]  # the plane's first tangent axis
    scenario = load_scenario(
        "panda_tilted_circle",
        {
            "contact.plane.normal": normal,
            "task.position.u": u,
            "task.position.centre": [0.05 * c for c in u],  # the circle starts at the tip
            "simulation.horizon": horizon,
        },
    )
    setup = build(scenario)
    print(f"plane normal {[round(float(n), 4) for n in setup.plane.normal]}, task rows "
          f"{setup.task.error_names}")  # fmt: skip
    result = setup.simulator.run(scenario.q0, scenario.dq0)
    m = result.metrics
    print(f"{tilt:g}° plane, {horizon:g} s: status {m['status']}, inside the envelopes "
          f"{m['inside_envelope']}, min force {m['min_normal_force']:.3f} N")  # fmt: skip
    assert m["status"] == "finished" and m["inside_envelope"], m["message"]


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tilt", type=float, default=15.0, help="tilt [deg] (default 15)")
    parser.add_argument("--quick", action="store_true", help="0.1 s instead of 4 s")
    args = parser.parse_args()
    main(args.tilt, 0.1 if args.quick else 4.0)
