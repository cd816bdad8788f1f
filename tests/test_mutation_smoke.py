"""A handful of fixed mutants, each killed by the fast tests: the habit of scripts/mutation.py
and scripts/mutation_cpp.py in about a minute. Every mutant is written into a copy of the tree
in a temporary folder, never into the sources, and its tests run there in a fresh process.
The Python mutants change lines that the compiled loops depend on (the verdict, the settings
handed to the compiled sensors and drives, a documented default) and run on the installed
compiled core (`pp_pin._native`) copied next to them. The C++ mutants are found by their text
anywhere in src/native (so that they survive code moving between files); the translation
unit that holds one is recompiled with the commands of the build folder that `pip install
-e .` left (build/<wheel tag>, read, never written) and linked with its other objects into
the copy, as scripts/mutation_cpp.py does."""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from pp_pin._compiled import native

REPO = Path(__file__).resolve().parents[1]
# (module, the source it changes, the mutant, the tests that must fail)
MUTANTS = {
    "contact loss never reported": (
        "pp_pin/simulation/verdict.py",
        "if contact_lost_at is not None:",
        "if contact_lost_at is None:",
        ["tests/test_contact_loss.py"],
    ),
    "the encoders never difference the positions": (
        "pp_pin/sensors/joint_encoders.py",
        'difference=self.velocity == "difference",',
        'difference=self.velocity != "difference",',
        ["tests/test_sampled.py", "-k", "encoder_readings"],
    ),
    "a default that is not the documented one": (
        "pp_pin/sensors/joint_encoders.py",
        "velocity_noise_std: float = 1e-3",
        "velocity_noise_std: float = 1e-2",
        ["tests/test_scenario_docs.py", "-k", "default"],
    ),
    "the rate limit not per control period": (
        "pp_pin/actuators.py",
        "return Drive(limits.effort, np.broadcast_to(clipped, limits.effort.shape) * period)",
        "return Drive(limits.effort, np.broadcast_to(clipped, limits.effort.shape))",
        ["tests/test_actuators.py"],
    ),
}


# (the code it changes, somewhere in src/native, the mutant, the tests that must fail)
CPP_MUTANTS = {
    "the control law's force feedforward of the wrong sign": (
        "+ A_f[j] * fd -",
        "- A_f[j] * fd -",
        ["tests/test_controller.py"],
    ),
    "Hunt-Crossley's damping pulls where it should push": (
        "return PowerLaw::force(chi, 0.0) * (1.0 + d_ * chi_dot);",
        "return PowerLaw::force(chi, 0.0) * (1.0 - d_ * chi_dot);",
        ["tests/test_contact.py"],
    ),
    "a negative torque never crosses the effort limit": (
        "if (above_effort(u[j], j)) return cross(",
        "if (u[j] > effort_[j]) return cross(",
        ["tests/test_verdict.py", "-k", "torque_is_checked"],
    ),
}


def _mutation_cpp():
    """scripts/mutation_cpp.py as a module: the smoke test builds and copies as it does."""
    spec = importlib.util.spec_from_file_location("mutation_cpp", REPO / "scripts/mutation_cpp.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


TOOL = _mutation_cpp()


def _mutate(path: Path, original: str, mutant: str, name: str) -> str:
    text = path.read_text()
    assert text.count(original) == 1, f"{name}: {path.name} changed, update the mutants"
    path.write_text(text.replace(original, mutant))
    return text


def _build_cpp_mutants(tmp_path_factory) -> dict[str, Path]:
    """A tree per C++ mutant, its core rebuilt from a mutated copy of src/native."""
    builder = TOOL.Builder(TOOL.kept_build(), tmp_path_factory.mktemp("scratch"))
    sources = builder.scratch / "src"
    trees = {}
    for name, (original, mutant, _) in CPP_MUTANTS.items():
        holders = [
            p for p in sorted(sources.rglob("*")) if p.is_file() and original in p.read_text()
        ]
        assert len(holders) == 1, f"{name}: {original!r} is in {holders}, update CPP_MUTANTS"
        text = _mutate(holders[0], original, mutant, name)
        tree = trees[name] = tmp_path_factory.mktemp("cpp-mutant")
        TOOL.copy_tree(tree)
        try:
            built, _, log = builder([str(holders[0].relative_to(sources))], tree / "pp_pin")
        finally:
            holders[0].write_text(text)
        assert built, f"{name}: the mutant does not build:\n{log}"
    return trees


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Each mutant's pytest run in its own copy of the tree, all started at once."""
    trees = _build_cpp_mutants(tmp_path_factory)
    cases = {name: tests for name, (_, _, tests) in CPP_MUTANTS.items()}
    for name, (module, original, mutant, tests) in MUTANTS.items():
        tree = trees[name] = tmp_path_factory.mktemp("mutant")
        TOOL.copy_tree(tree)
        shutil.copy2(native.__file__, tree / "pp_pin")  # the installed compiled core
        _mutate(tree / module, original, mutant, name)
        cases[name] = tests
    started = {}
    for name, tests in cases.items():
        tree = trees[name]
        # without site (-S): an editable install's import hook (a .pth file installs it)
        # would serve the checkout's pp_pin; the other installed packages stay on the path
        paths = [str(tree)] + [p for p in sys.path if p and Path(p).resolve() != REPO]
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(paths), PYTHONDONTWRITEBYTECODE="1")
        started[name] = subprocess.Popen(
            [sys.executable, "-S", "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests],
            cwd=tree,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
    return {name: (p.communicate(timeout=600)[0], p.returncode) for name, p in started.items()}


@pytest.mark.parametrize("name", list(MUTANTS))
def test_the_mutant_is_killed(runs, name):
    output, code = runs[name]
    # 1: tests ran and failed (not 2, 4 or 5: a broken copy or no test collected)
    assert code == 1 and " failed" in output.splitlines()[-1], output[-3000:]
    module, original = MUTANTS[name][:2]
    assert original in (REPO / module).read_text()  # the sources were never touched


@pytest.mark.parametrize("name", list(CPP_MUTANTS))
def test_the_cpp_mutant_is_rebuilt_and_killed(runs, name):
    output, code = runs[name]
    assert code == 1 and " failed" in output.splitlines()[-1], output[-3000:]
    original = CPP_MUTANTS[name][0]
    native_sources = [p.read_text() for p in (REPO / "src/native").rglob("*") if p.is_file()]
    assert sum(original in text for text in native_sources) == 1  # never touched
