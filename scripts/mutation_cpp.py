"""Mutation testing of the compiled core (src/native): one build job, one test process.

    .venv/bin/python scripts/mutation_cpp.py                        # 130 mutants, seed 24
    .venv/bin/python scripts/mutation_cpp.py --files 'limits*.cpp' --sample 0   # all of one file
    .venv/bin/python scripts/mutation_cpp.py --mutant limits.cpp:56:8:sign  # named ones
    .venv/bin/python scripts/mutation_cpp.py --mutant ID --tests tests/test_verdict.py  # others

A mutant is one edit of a C++ line (an arithmetic or comparison operator swapped, a unary minus
or std::abs dropped, a constant changed, a statement dropped, a branch condition negated),
taken round robin over the files after a seeded shuffle of each file's. It is written
into a copy of src/native (mutation/cpp/src), never into the sources. The translation units
that include the edited file are compiled with the kept build directory's own commands
(build/<wheel tag>, left by `pip install -e .`; read, never written) and linked with its other
objects into a copy of the tree (mutation/cpp/tree), where the fast tests mapped to the file
run without site (-S: the editable install's import hook would serve the checkout's pp_pin).
The copy is restored after each mutant. Report: mutation/cpp/report.{json,md}.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import os
import random
import re
import shlex
import shutil
import signal
import subprocess
import sys
import sysconfig
import time
from pathlib import Path
from typing import NamedTuple

ROOT = Path(__file__).resolve().parents[1]
NATIVE = ROOT / "src" / "native"
COPIED = ("pp_pin", "tests", "docs", "urdf", "src", "README.md", "pyproject.toml")
# source glob -> the fast tests that exercise it; the globs are the file set and
# survive a file split into several with the same stem
TESTS = {
    "prescribed_performance*.cpp": [
        "test_controller.py",
        "test_redundancy.py",
        "test_orientation.py",  # the only tests with orientation rows in A
        "test_model_free.py",
    ],
    "envelope*.hpp": ["test_performance.py", "test_controller.py"],
    "contact*.cpp": ["test_contact.py"],
    "dynamics*.cpp": [
        "test_dynamics.py",
        "test_contact.py",
        "test_simulator.py",
        "test_actuators.py",
        "test_model_free.py",
    ],
    "plant*.[ch]pp": ["test_dynamics.py", "test_contact.py", "test_simulator.py"],
    "task*.cpp": ["test_orientation.py", "test_controller.py"],
    "monitor*.cpp": ["test_simulator.py", "test_contact_loss.py", "test_verdict.py"],
    # test_scenario: the only test of the recorded references p_d, f_d
    "recorder*.cpp": [
        "test_simulator.py",
        "test_contact_loss.py",
        "test_sampled.py",
        "test_scenario.py",
    ],
    "radau*.cpp": ["test_radau.py", "test_simulator.py"],
    # the closed loop's right-hand side, the continuous and the sampled loop, their result
    "closed_loop*.cpp": ["test_simulator.py", "test_sampled.py", "test_contact_loss.py"],
    "continuous_loop*.cpp": ["test_simulator.py", "test_contact_loss.py", "test_radau.py"],
    "sampled_loop*.cpp": ["test_sampled.py", "test_contact_loss.py", "test_actuators.py"],
    "run_result*.cpp": ["test_simulator.py", "test_sampled.py"],
    "sensors*.cpp": ["test_sensors.py", "test_sampled.py"],
    "limits*.cpp": ["test_actuators.py", "test_verdict.py", "test_sampled.py"],
}
SWAP = {"+": ["-"], "-": ["+"], "*": ["/"], "/": ["*"], "+=": ["-="], "-=": ["+="], "*=": ["/="],
        "/=": ["*="], "<": ["<=", ">"], "<=": ["<"], ">": [">=", "<"], ">=": [">"], "==": ["!="],
        "!=": ["=="], "&&": ["||"], "||": ["&&"]}  # fmt: skip
# binary operators are spaced in this code; `a<b` is a template, `a * b` a product
BINARY = re.compile(r"(?<= )(\+=|-=|\*=|/=|<=|>=|==|!=|&&|\|\||[-+*/<>])(?= )")
NUMBER = re.compile(r"(?<![\w.])(\d+\.\d*(?:e[-+]?\d+)?|\d+e[-+]?\d+|\d+)(?![\w.])")
UNARY = re.compile(r"(?:(?<=[-(\[{=,?:!<>+*/&|] )|(?<=[(\[{!])|(?<=return ))-(?=[\w(])")
ABS = re.compile(r"std::f?abs(?=\()")
BRANCH = re.compile(r"\b(?:if|while) \(")
KEYWORD = r"(?:return|const|static|auto|throw|using|namespace|case|else|for|if|while|do)\b"
STATEMENT = re.compile(
    rf"(?!{KEYWORD})(\+\+|--)?\*?[A-Za-z_][\w.:\[\]>-]*(\(|\[| \S?= |\+\+|;).*;$"
)


class Mutant(NamedTuple):
    """One edit: `old` at (line, col) of `file` becomes `new`."""

    file: str
    line: int
    col: int
    kind: str
    old: str
    new: str

    @property
    def id(self) -> str:
        """file:line:col:kind, and the new operator where two comparisons share a place."""
        suffix = f":{self.new}" if self.kind == "compare" else ""
        return f"{self.file}:{self.line}:{self.col}:{self.kind}{suffix}"


def mask(line: str) -> str:
    """The line with string and character literals blanked and its // comment cut."""
    literal = r'"(\\.|[^"\\])*"|\'(\\.|[^\'\\])*\''
    return re.sub(literal, lambda m: '"' + "x" * (len(m[0]) - 2) + '"', line).split("//")[0]


def edits(text: str, code: str) -> list[tuple[int, str, str, str]]:
    """(col, kind, old, new) of every mutant of one line (`code`: the line masked)."""
    found = [(m.start(), "arithmetic" if m[0][0] in "+-*/" else "compare", m[0], new)
             for m in BINARY.finditer(code) for new in SWAP[m[0]]]  # fmt: skip
    found += [(m.start(), "sign", m[0], "") for m in (*UNARY.finditer(code), *ABS.finditer(code))]
    for m in NUMBER.finditer(code):
        new = str(int(m[0]) + 1) if m[0].isdigit() else repr(2 * float(m[0]) or 1.0)
        found.append((m.start(), "constant", m[0], new))
    for m in BRANCH.finditer(code):
        depth, start = 0, m.end() - 1
        for end in range(start, len(code)):
            depth += {"(": 1, ")": -1}.get(code[end], 0)
            if depth == 0:  # the condition closes on this line
                found.append(
                    (start, "branch", text[start : end + 1], f"(!{text[start : end + 1]})")
                )
                break
    return found


def generate(path: Path) -> list[Mutant]:
    """Every mutant of one source file, in the order of its lines."""
    found, previous = [], ";"
    for number, text in enumerate(path.read_text().splitlines(), 1):
        code = mask(text)
        if code.lstrip().startswith("#"):
            continue
        found += [Mutant(_relative(path), number, *edit) for edit in edits(text, code)]
        stripped = code.strip()
        # a whole statement on one line, after the end of another (; { } ) or a label)
        if previous in ";{}):" and STATEMENT.fullmatch(stripped):
            col = code.index(stripped)
            found.append(
                Mutant(_relative(path), number, col, "statement", text[col:][: len(stripped)], "{}")
            )
        previous = stripped[-1:] or previous
    return found


def apply(text: str, m: Mutant) -> str:
    lines = text.split("\n")
    line = lines[m.line - 1]
    assert line[m.col : m.col + len(m.old)] == m.old, m
    lines[m.line - 1] = line[: m.col] + m.new + line[m.col + len(m.old) :]
    return "\n".join(lines)


def _relative(path: Path) -> str:
    """A source's name as the mutants and the build know it: its path below src/native."""
    return str(path.resolve()).split("/src/native/", 1)[1]


def kept_build() -> Path:
    """build/<wheel tag> of the last `pip install -e .`, checked to be newer than src/native."""
    name = "_native" + sysconfig.get_config_var("EXT_SUFFIX")
    builds = sorted(ROOT.glob(f"build/*/{name}"), key=lambda p: p.stat().st_mtime)
    if not builds:
        raise SystemExit(f"no {ROOT / 'build'}/<tag>/{name}: run pip install -e . first")
    newest = builds[-1].stat().st_mtime
    stale = [_relative(p) for p in NATIVE.rglob("*") if p.is_file() and p.stat().st_mtime > newest]
    if stale:
        raise SystemExit(f"src/native changed since the last build ({stale}): pip install -e .")
    return builds[-1].parent


class Builder:
    """Compiles a mutated copy of src/native's translation units against a kept build."""

    def __init__(self, build: Path, scratch: Path):
        self.build, self.scratch = build, scratch
        self.so = "_native" + sysconfig.get_config_var("EXT_SUFFIX")
        self.compile = {
            _relative(Path(e["file"])): (e["output"], shlex.split(self._here(e["command"])))
            for e in json.loads(self._ninja("compdb"))
            if "/src/native/" in str(Path(self.build, e["file"]).resolve())
        }
        self.link = self._here(self._ninja("commands", self.so).strip().splitlines()[-1])
        self.includers: dict[str, set[str]] = {}  # file -> the sources whose objects include it
        source = None
        for line in self._ninja("deps", *(o for o, _ in self.compile.values())).splitlines():
            if not line.startswith(" "):
                source = next(
                    (s for s, (o, _) in self.compile.items() if line.startswith(o + ":")), None
                )
            elif source and "/src/native/" in line:
                name = line.strip().split("/src/native/", 1)[1]
                self.includers.setdefault(name, set()).add(source)
        shutil.rmtree(scratch, ignore_errors=True)
        shutil.copytree(NATIVE, scratch / "src")

    def _ninja(self, *args: str) -> str:
        command = ["ninja", "-C", str(self.build), "-t", *args]
        return subprocess.run(command, capture_output=True, text=True, check=True).stdout

    @staticmethod
    def _here(command: str) -> str:
        """The command with pip's isolated build environment replaced by this one.

        A build made in isolation names its headers and libraries there (removed after the
        install); this environment has the same packages (pin, cmeel-eigen).
        """
        isolated = r"(/[^/\s,:;]+)*?/pip-build-env-[^/\s]+/\w+/lib/python[\d.]+/site-packages"
        return re.sub(isolated, sysconfig.get_paths()["purelib"], command)

    def __call__(self, files: list[str], target: Path) -> tuple[bool, float, str]:
        """Rebuilds the objects that include `files` from the scratch copy; links into `target`."""
        start, objects = time.monotonic(), {}
        sources = sorted(set().union(*(self.includers.get(f, set()) for f in files)))
        if not sources:  # linking the build's own objects would test the unmutated core
            return False, 0.0, f"no translation unit of the build includes {files}"
        for source in sources:
            output, command = self.compile[source]
            obj = self.scratch / "obj" / (source + ".o")
            obj.parent.mkdir(parents=True, exist_ok=True)
            # no ccache (a mutant is compiled once), no depfile (the build's, not ours)
            args = [a for a in command if a not in ("-MD", "/usr/bin/ccache", "ccache")]
            for flag in ("-MT", "-MF"):
                del args[args.index(flag) : args.index(flag) + 2]
            args[args.index("-o") + 1] = str(obj)
            args[args.index("-c") + 1] = str(self.scratch / "src" / source)
            done = subprocess.run(args, cwd=self.build, capture_output=True, text=True)
            if done.returncode:
                return False, time.monotonic() - start, done.stderr[-2000:]
            objects[output] = str(obj)
        link = self.link.replace(f"-o {self.so}", f"-o {target / self.so}")
        for output, obj in objects.items():
            link = link.replace(f" {output} ", f" {obj} ")
        done = subprocess.run(["bash", "-c", link], cwd=self.build, capture_output=True, text=True)
        return done.returncode == 0, time.monotonic() - start, done.stderr[-2000:]


def copy_tree(destination: Path) -> None:
    shutil.rmtree(destination, ignore_errors=True)
    for entry in COPIED:
        source, target = ROOT / entry, destination / entry
        if source.is_dir():
            shutil.copytree(source, target, ignore=shutil.ignore_patterns("*.pyc", "*.so"))
        else:
            shutil.copy2(source, target)


def pytest(
    tree: Path, tests: list[str], timeout: float, first=True
) -> tuple[int | None, float, str]:
    """Runs pytest in `tree` on its own pp_pin: exit code (None: timed out), seconds, output."""
    paths = [str(tree)] + [p for p in sys.path if p and Path(p).resolve() != ROOT]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(paths), PYTHONDONTWRITEBYTECODE="1")
    command = [
        sys.executable,
        "-S",
        "-m",
        "pytest",
        "-q",
        "-p",
        "no:cacheprovider",
        "-m",
        "not slow",
    ]
    command += tests + (["-x"] if first else [])
    start = time.monotonic()
    run = subprocess.Popen(
        command, cwd=tree, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        start_new_session=True,
    )  # fmt: skip
    try:
        output = run.communicate(timeout=timeout)[0]
    except subprocess.TimeoutExpired:
        os.killpg(run.pid, signal.SIGKILL)  # the test process and anything it started
        return None, time.monotonic() - start, run.communicate()[0]
    return run.returncode, time.monotonic() - start, output


def tests_of(name: str, chosen: list[str] | None = None) -> list[str]:
    return chosen or next(
        ["tests/" + t for t in v] for g, v in TESTS.items() if fnmatch.fnmatch(name, g)
    )


def outcome(built: bool, code: int | None) -> str:
    """A mutant that does not compile is not counted; a crash (code < 0) is a kill."""
    if not built:
        return "build_failed"
    if code is None:
        return "timeout"
    return {0: "survived", 1: "killed"}.get(code, "killed" if code < 0 else "error")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--files", nargs="+", default=list(TESTS), help="globs in src/native")
    parser.add_argument("--sample", type=int, default=130, help="mutants, spread evenly (0: all)")
    parser.add_argument("--seed", type=int, default=24)
    parser.add_argument("--mutant", nargs="+", help="run only these mutant ids")
    parser.add_argument("--tests", nargs="+", help="run these instead of the mapped tests")
    parser.add_argument("--out", type=Path, default=ROOT / "mutation" / "cpp")
    args = parser.parse_args()
    files = sorted({p for g in args.files for p in NATIVE.glob(g)})
    unmapped = [_relative(p) for p in files if not any(fnmatch.fnmatch(p.name, g) for g in TESTS)]
    if unmapped and not args.tests:
        raise SystemExit(f"no tests mapped to {unmapped}: add them to TESTS or give --tests")
    rng, pools = random.Random(args.seed), []
    for path in files:
        pool = generate(path)
        rng.shuffle(pool)
        pools.append(pool)
    if args.mutant:
        chosen = [m for pool in pools for m in pool if m.id in args.mutant]
    else:  # round robin over the files: small files are exhausted, the rest share evenly
        chosen = [pool[i] for i in range(max(map(len, pools))) for pool in pools if i < len(pool)]
        chosen = chosen[: args.sample or None]
    build, tree = kept_build(), args.out / "tree"
    builder = Builder(build, args.out)
    copy_tree(tree)
    # the unmutated core first: its time sets the timeout, a test it fails is left out
    shutil.copy2(build / builder.so, tree / "pp_pin")
    baseline, deselect = {}, {}
    for tests in sorted({tuple(tests_of(m.file, args.tests)) for m in chosen}):
        code, seconds, output = pytest(tree, list(tests), 600, first=False)
        failed = re.findall(r"^FAILED (\S+)", output, re.MULTILINE)
        if code not in (0, 1) or (code == 1 and not failed):
            raise SystemExit(f"the unmutated core's tests {tests} do not run:\n{output[-3000:]}")
        if failed:
            print(f"warning: the unmutated core fails {failed}: left out", flush=True)
        baseline[tests], deselect[tests] = seconds, [a for f in failed for a in ("--deselect", f)]
    results, started = [], time.monotonic()
    for n, m in enumerate(chosen, 1):
        source = args.out / "src" / m.file
        original = source.read_text()
        source.write_text(apply(original, m))
        try:
            built, rebuild, log = builder([m.file], tree / "pp_pin")
        finally:
            source.write_text(original)
        tests = tests_of(m.file, args.tests)
        code, seconds = None, 0.0
        if built:
            timeout = 3 * baseline[tuple(tests)] + 30
            code, seconds, _ = pytest(tree, tests + deselect[tuple(tests)], timeout)
        result = {**m._asdict(), "id": m.id, "outcome": outcome(built, code), "tests": tests}
        result.update(rebuild_s=round(rebuild, 1), test_s=round(seconds, 1))
        result.update(
            source=original.split("\n")[m.line - 1].strip(), build_log="" if built else log
        )
        results.append(result)
        print(f"[{n}/{len(chosen)}] {result['outcome']:12} {rebuild:5.1f} s {seconds:5.1f} s "
              f"{m.id}: {m.old!r} -> {m.new!r}", flush=True)  # fmt: skip
        report(args, results, time.monotonic() - started, sorted(set(sum(deselect.values(), []))))


def report(args: argparse.Namespace, results: list[dict], wall: float, deselected: list) -> None:
    """report.json (every mutant) and report.md (score per file, survivors), written atomically."""
    kinds = ("killed", "timeout", "survived", "build_failed", "error")
    rows = ["| file | run | " + " | ".join(kinds) + " | score | rebuild [s] |", "|---" * 9 + "|"]
    for name in sorted({r["file"] for r in results}) + [None]:
        mine = [r for r in results if name in (None, r["file"])]
        count = {k: sum(r["outcome"] == k for r in mine) for k in kinds}
        counted = count["killed"] + count["timeout"] + count["survived"]
        built = [r["rebuild_s"] for r in mine if r["outcome"] != "build_failed"]
        score = f"{100 * (counted - count['survived']) / counted:.1f} %" if counted else "-"
        rebuild = f"{sum(built) / len(built):.1f}" if built else "-"
        counts = " | ".join(str(count[k]) for k in kinds)
        rows.append(f"| {name or '**all**'} | {len(mine)} | {counts} | {score} | {rebuild} |")
    title = f"# C++ mutants: seed {args.seed}, {len(results)} run, wall {wall / 60:.1f} min\n"
    lines = [title, *rows, f"\nleft out (the unmutated core fails them): {deselected}\n"]
    lines += ["## Survivors\n"] + [
        f"- `{r['file']}:{r['line']}` {r['kind']} `{r['old']}` → `{r['new']}`: `{r['source']}`"
        for r in results
        if r["outcome"] == "survived"
    ]
    summary = {
        "seed": args.seed,
        "sample": args.sample,
        "wall_s": round(wall),
        "left_out": deselected,
    }
    for name, text in (
        ("report.json", json.dumps({**summary, "mutants": results}, indent=1)),
        ("report.md", "\n".join(lines) + "\n"),
    ):
        temporary = args.out / (name + ".tmp")
        temporary.write_text(text)
        temporary.replace(args.out / name)


if __name__ == "__main__":
    main()
