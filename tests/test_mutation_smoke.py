"""A handful of fixed mutants, each killed by the fast tests: scripts/mutation.py's habit in
well under a minute. Every mutant is written into a copy of the tree in a temporary folder,
never into the sources, and its tests run there in a fresh process, with the installed
compiled core (`pp_pin._native`) copied next to it. The mutants change Python lines that the
compiled loops depend on (the verdict, the settings handed to the compiled sensors and
drives, a documented default); a mutant of src/native would need a rebuild per mutant."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from pp_pin._compiled import native

REPO = Path(__file__).resolve().parents[1]
COPIED = ("pp_pin", "tests", "docs", "urdf", "README.md", "pyproject.toml")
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
        "return Drive(self.effort(urdf_effort), rate * period)",
        "return Drive(self.effort(urdf_effort), rate)",
        ["tests/test_actuators.py"],
    ),
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Each mutant's pytest run in its own copy of the tree, all started at once."""
    started = {}
    for name, (module, original, mutant, tests) in MUTANTS.items():
        tree = tmp_path_factory.mktemp("mutant")
        for entry in COPIED:
            source, target = REPO / entry, tree / entry
            if source.is_dir():
                shutil.copytree(source, target, ignore=shutil.ignore_patterns("*.pyc"))
            else:
                shutil.copy2(source, target)
        shutil.copy2(native.__file__, tree / "pp_pin")  # the installed compiled core
        path = tree / module
        text = path.read_text()
        assert text.count(original) == 1, f"{name}: {module} changed, update MUTANTS"
        path.write_text(text.replace(original, mutant))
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
