"""A sweep on a dask cluster: friction and contact stiffness of the paper's run, in parallel.

``scheduler="local"`` starts a dask LocalCluster of ``workers`` processes on this machine;
give a scheduler's address (``"tcp://host:8786"``) to run on a real cluster whose workers
have pp_pin installed. The same sweep from the command line:

    pp-pin sweep paper --set contact.friction.mu=0,0.5,1 --scheduler local --out OUT

    python examples/dask_sweep.py [--quick] [--scheduler ADDRESS]
"""

from __future__ import annotations

import argparse
import tempfile

from pp_pin.sweep import Sweep, parse_parameter, run_sweep


def main(horizon: float, scheduler: str) -> None:
    sweep = Sweep(
        "paper",
        (
            parse_parameter("contact.friction.mu=0,1"),
            parse_parameter("contact.normal_force.stiffness=2500:10000:2:log"),
        ),
        fixed=(("simulation.horizon", horizon),),
        name="friction x stiffness",
    )
    out = tempfile.mkdtemp()
    outcome = run_sweep(sweep, out, workers=2, scheduler=scheduler)
    rows = outcome.rows
    for row in rows:
        mu, k = row["contact.friction.mu"], row["contact.normal_force.stiffness"]
        print(f"mu {mu:<4g} k {k:<8g} holds {row['holds']}  min f {row['min_normal_force']:.3f} N")
    print(f"{len(rows)} runs in {outcome.wall_time_s:.1f} s; table {outcome.table}")
    assert len(rows) == 4 and all(r["status"] != "error" for r in rows)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="0.05 s runs instead of 1 s")
    parser.add_argument("--scheduler", default="local", help="'local' or tcp://host:port")
    args = parser.parse_args()
    main(0.05 if args.quick else 1.0, args.scheduler)
