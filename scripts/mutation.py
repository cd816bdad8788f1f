"""Mutation testing of the core modules with cosmic-ray: one command, two workers, ≈ 30 min.

    .venv/bin/python scripts/mutation.py                      # the seeded sample, 2 workers
    .venv/bin/python scripts/mutation.py --only actuators sensors --per-module 0   # all mutants
    .venv/bin/python scripts/mutation.py --report             # print the last run's results

cosmic-ray (the `dev` extra) writes each mutant into the module's file on disk and runs a
fast test subset of that module in a fresh process. It mutates Python: the compiled core
(src/native: the control law, ρ and T, the contact laws, the plant, the loops) is out of its
reach, and the modules below are the Python around it (argument checks, the settings and
draws handed to the compiled objects, the verdict, the result's metrics). Two `cosmic-ray
http-worker` processes each work in their own copy of the tree (the files git knows, as
they are now, and the installed `pp_pin._native`) under ``mutation/``; this tree is never
mutated. Operators are the one-token changes a slip of the keyboard makes (+/−, */÷,
** → *, comparison boundaries and directions, ==/!=, is/is not, in/not in, and/or, not,
True/False, ±1 on numbers, break/continue, a loop that does not run, a removed unary
minus); ``--per-module N`` runs a seeded sample of N of them per module (0: all).
Results: ``mutation/<group>.sqlite`` (cosmic-ray sessions: ``cr-report``, ``cr-html``),
``mutation/summary.json`` and ``mutation/survivors.md`` (every surviving mutant's diff).
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

from cosmic_ray.work_db import WorkDB, use_db
from cosmic_ray.work_item import TestOutcome, WorkerOutcome, WorkResult

from pp_pin._compiled import native

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "mutation"
# -S: without site, so that an editable install's import hook (a .pth file) does not serve
# this checkout's pp_pin instead of the mutated copy (worker_env puts the packages on the path)
PYTEST = "python -S -m pytest -x -q -p no:cacheprovider -m 'not slow'"
# group -> (modules, the fast tests that exercise them, timeout [s])
GROUPS = {
    "controller": (
        ["pp_pin/control/prescribed_performance.py"],
        ["tests/test_controller.py", "tests/test_redundancy.py", "tests/test_orientation.py"],
        300,
    ),
    "verdict": (
        ["pp_pin/simulation/verdict.py"],
        ["tests/test_verdict.py", "tests/test_contact_loss.py", "tests/test_simulator.py"],
        240,
    ),
    "performance functions": (
        ["pp_pin/performance/functions.py", "pp_pin/performance/envelope_set.py"],
        ["tests/test_performance.py"],
        120,
    ),
    "contact laws": (
        [
            "pp_pin/contact/power_law.py",
            "pp_pin/contact/hunt_crossley.py",
            "pp_pin/contact/coulomb_friction.py",
            "pp_pin/contact/viscous_friction.py",
            "pp_pin/contact/contact_model.py",
        ],
        ["tests/test_contact.py"],
        120,
    ),
    "dynamics": (["pp_pin/dynamics.py"], ["tests/test_contact.py", "tests/test_simulator.py"], 180),
    "orientation": (["pp_pin/orientation.py"], ["tests/test_orientation.py"], 300),
    "monitor": (
        ["pp_pin/simulation/monitor.py"],
        ["tests/test_simulator.py", "tests/test_contact_loss.py"],
        180,
    ),
    "simulator": (
        ["pp_pin/simulation/simulator.py"],
        ["tests/test_simulator.py", "tests/test_contact_loss.py"],
        180,
    ),
    "sampled loop": (
        ["pp_pin/simulation/sampled.py"],
        ["tests/test_sampled.py", "tests/test_contact_loss.py"],
        240,
    ),
    "sensors": (
        [
            "pp_pin/sensors/force_sensor.py",
            "pp_pin/sensors/joint_encoders.py",
            "pp_pin/sensors/_checks.py",
        ],
        ["tests/test_sensors.py", "tests/test_scenario_docs.py", "tests/test_sampled.py"],
        120,
    ),
    "actuators": (
        ["pp_pin/actuators.py"],
        ["tests/test_actuators.py", "tests/test_scenario_docs.py"],
        120,
    ),
    "scenario defaults": (
        [
            *(
                str(p.relative_to(ROOT))
                for p in sorted((ROOT / "pp_pin/scenario/schema").glob("*.py"))
            ),
            "pp_pin/simulation/options.py",
        ],
        [
            "tests/test_scenario_docs.py",
            "tests/test_scenario.py",
            "tests/test_scenario_overrides.py",
            "tests/test_simulator.py",
            "tests/test_sampled.py",
        ],
        120,
    ),
}
# groups whose numbers are their content: only the number, string and boolean mutants
DEFAULTS_ONLY = {"scenario defaults"}
KEEP = re.compile(
    r"core/("
    r"ReplaceBinaryOperator_(Add_Sub|Sub_Add|Mul_Div|Div_Mul|Pow_Mul)"
    r"|ReplaceComparisonOperator_(Lt_LtE|LtE_Lt|Gt_GtE|GtE_Gt|Lt_Gt|Gt_Lt|LtE_GtE|GtE_LtE"
    r"|Eq_NotEq|NotEq_Eq|Is_IsNot|IsNot_Is|In_NotIn|NotIn_In)"
    r"|ReplaceAndWithOr|ReplaceOrWithAnd|AddNot|ReplaceTrueWithFalse|ReplaceFalseWithTrue"
    r"|NumberReplacer|ReplaceBreakWithContinue|ReplaceContinueWithBreak|ZeroIterationForLoop"
    r"|ReplaceUnaryOperator_USub_UAdd"
    r")$"
)
KEEP_DEFAULTS = re.compile(r"core/(NumberReplacer|ReplaceTrueWithFalse|ReplaceFalseWithTrue)$")
PORTS = (18761, 18762)
COSMIC_RAY = str(Path(sys.executable).parent / "cosmic-ray")
# cosmic-ray's http worker, bound to the loopback interface only
WORKER = """
import sys
from aiohttp import web
from cosmic_ray.distribution.http import handle_mutate_and_test
app = web.Application()
app.add_routes([web.post("/", handle_mutate_and_test)])
web.run_app(app, host="127.0.0.1", port=int(sys.argv[1]))
"""
WARM_UP = """
from pp_pin.scenario import build, load_scenario
for name in ("paper", "panda_tilted_circle"):
    s = load_scenario(name)
    setup = build(s)
    f0 = setup.dynamics.contact_state(s.q0, s.dq0).normal_force
    setup.controller.reset(s.q0, s.dq0, f0, 1.0)
"""


def slug(group: str) -> str:
    return group.replace(" ", "_")


def copy_tree(destination: Path) -> None:
    """The files git knows (tracked and untracked, not ignored), as they are now."""
    listed = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    if destination.exists():
        shutil.rmtree(destination)
    for name in listed:
        source = ROOT / name
        if source.is_file() and not name.startswith("mutation/"):
            target = destination / name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target)
    shutil.copy2(native.__file__, destination / "pp_pin")  # the installed compiled core


def worker_env(tree: Path) -> dict:
    paths = [str(tree)] + [p for p in sys.path if p and Path(p).resolve() != ROOT]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(paths), PYTHONDONTWRITEBYTECODE="1")
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    return env


def start_workers(trees: list[Path]) -> list[subprocess.Popen]:
    warm = [
        subprocess.Popen([sys.executable, "-S", "-c", WARM_UP], cwd=tree, env=worker_env(tree))
        for tree in trees
    ]
    if any(w.wait() for w in warm):
        raise RuntimeError("the unmutated tree does not run: see the output above")
    workers = []
    for tree, port in zip(trees, PORTS):
        log = (OUT / f"worker-{port}.log").open("w")
        workers.append(
            subprocess.Popen(
                [sys.executable, "-S", "-c", WORKER, str(port)],
                cwd=tree,
                env=worker_env(tree),
                stdout=log,
                stderr=subprocess.STDOUT,
            )
        )
    for port in PORTS[: len(trees)]:
        deadline = time.monotonic() + 60
        while socket.socket().connect_ex(("127.0.0.1", port)) != 0:
            if time.monotonic() > deadline:
                raise RuntimeError(f"cosmic-ray http-worker on port {port} did not start")
            time.sleep(0.5)
    return workers


def config(group: str, workers: int) -> Path:
    modules, tests, timeout = GROUPS[group]
    urls = ", ".join(f'"http://127.0.0.1:{p}"' for p in PORTS[:workers])
    path = OUT / f"{slug(group)}.toml"
    path.write_text(
        "[cosmic-ray]\n"
        f"module-path = {json.dumps(modules)}\n"
        f"timeout = {timeout}.0\n"
        "excluded-modules = []\n"
        f'test-command = "{PYTEST} {" ".join(tests)}"\n\n'
        "[cosmic-ray.distributor]\n"
        'name = "http"\n\n'
        "[cosmic-ray.distributor.http]\n"
        f"worker-urls = [{urls}]\n"
    )
    return path


def select(db_path: Path, group: str, per_module: int, seed: int) -> tuple[int, int]:
    """Skip every mutant but the kept operators' seeded sample; (generated, selected)."""
    keep = KEEP_DEFAULTS if group in DEFAULTS_ONLY else KEEP
    with use_db(str(db_path), WorkDB.Mode.open) as db:
        items = list(db.pending_work_items)
        by_module: dict[str, list] = {}
        for item in items:
            mutation = item.mutations[0]
            if keep.match(mutation.operator_name):
                by_module.setdefault(str(mutation.module_path), []).append(item)
        chosen = set()
        rng = random.Random(seed)
        for module in sorted(by_module):
            candidates = sorted(
                by_module[module],
                key=lambda i: (i.mutations[0].operator_name, i.mutations[0].occurrence),
            )
            if 0 < per_module < len(candidates):
                candidates = rng.sample(candidates, per_module)
            chosen.update(i.job_id for i in candidates)
        skipped = [i.job_id for i in items if i.job_id not in chosen]
        db.set_multiple_results(skipped, WorkResult(worker_outcome=WorkerOutcome.SKIPPED))
    return len(items), len(chosen)


def run_group(group: str, workers: int, per_module: int, seed: int) -> None:
    cfg, db = config(group, workers), OUT / f"{slug(group)}.sqlite"
    subprocess.run([COSMIC_RAY, "init", str(cfg), str(db), "--force"], cwd=ROOT, check=True)
    generated, selected = select(db, group, per_module, seed)
    print(f"{group}: {selected} of {generated} mutants", flush=True)
    start = time.monotonic()
    subprocess.run([COSMIC_RAY, "exec", str(cfg), str(db)], cwd=ROOT, check=True)
    (OUT / f"{slug(group)}.time").write_text(f"{time.monotonic() - start:.0f}\n")


def results(group: str) -> dict:
    db_path = OUT / f"{slug(group)}.sqlite"
    counts = {"killed": 0, "survived": 0, "incompetent": 0, "skipped": 0, "pending": 0}
    survivors = []
    with use_db(str(db_path), WorkDB.Mode.open) as db:
        done = {item.job_id: result for item, result in db.completed_work_items}
        for item in db.work_items:
            result = done.get(item.job_id)
            if result is None:
                counts["pending"] += 1
            elif result.worker_outcome == WorkerOutcome.SKIPPED:
                counts["skipped"] += 1
            elif result.worker_outcome != WorkerOutcome.NORMAL:
                counts["incompetent"] += 1
            elif result.test_outcome == TestOutcome.SURVIVED:
                counts["survived"] += 1
                mutation = item.mutations[0]
                survivors.append(
                    {
                        "module": str(mutation.module_path),
                        "line": mutation.start_pos[0],
                        "operator": mutation.operator_name,
                        "occurrence": mutation.occurrence,
                        "diff": result.diff,
                    }
                )
            elif result.test_outcome == TestOutcome.KILLED:
                counts["killed"] += 1
            else:
                counts["incompetent"] += 1
    seconds = OUT / f"{slug(group)}.time"
    counts["wall_s"] = int(seconds.read_text()) if seconds.exists() else None
    return {"counts": counts, "survivors": survivors}


def report(groups: list[str]) -> None:
    summary = {g: results(g) for g in groups if (OUT / f"{slug(g)}.sqlite").exists()}
    (OUT / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    lines = ["| group | mutants run | killed | survived | incompetent | score | wall [s] |"]
    lines.append("|---|---|---|---|---|---|---|")
    total = {"killed": 0, "survived": 0, "incompetent": 0, "wall_s": 0}
    for group, data in summary.items():
        c = data["counts"]
        run = c["killed"] + c["survived"]
        score = f"{100 * c['killed'] / run:.1f} %" if run else "—"
        lines.append(
            f"| {group} | {run} | {c['killed']} | {c['survived']} | {c['incompetent']} | "
            f"{score} | {c['wall_s']} |"
        )
        for key in total:
            total[key] += c[key] or 0
    run = total["killed"] + total["survived"]
    if run:
        lines.append(
            f"| all | {run} | {total['killed']} | {total['survived']} | {total['incompetent']} "
            f"| {100 * total['killed'] / run:.1f} % | {total['wall_s']} |"
        )
    print("\n".join(lines))
    text = ["# Surviving mutants\n"]
    for group, data in summary.items():
        for s in data["survivors"]:
            text.append(f"## {group}: {s['module']}:{s['line']} {s['operator']}\n")
            text.append(f"```diff\n{s['diff']}\n```\n")
    (OUT / "survivors.md").write_text("\n".join(text))
    print(f"survivors: {OUT / 'survivors.md'}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", choices=[slug(g) for g in GROUPS], metavar="GROUP")
    parser.add_argument("--per-module", type=int, default=10, help="mutants per module (0: all)")
    parser.add_argument("--seed", type=int, default=14)
    parser.add_argument("--workers", type=int, default=2, choices=(1, 2))
    parser.add_argument("--report", action="store_true", help="only print the last results")
    args = parser.parse_args()
    groups = [g for g in GROUPS if args.only is None or slug(g) in args.only]
    OUT.mkdir(exist_ok=True)
    if not args.report:
        trees = [OUT / f"tree-{i + 1}" for i in range(args.workers)]
        for tree in trees:
            copy_tree(tree)
        workers = start_workers(trees)
        try:
            for group in groups:
                run_group(group, args.workers, args.per_module, args.seed)
        finally:
            for worker in workers:
                worker.terminate()
                worker.wait(timeout=30)
    report(groups)


if __name__ == "__main__":
    main()
