"""The README's two commands agree with .ci/run, pyproject.toml and the command line."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from pp_pin.cli import parser
from pp_pin.scenario import list_scenarios

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

REPO = Path(__file__).resolve().parent.parent
README = REPO / "README.md"
CI = REPO / ".ci" / "run"
VENV_PYTHON = ".venv/bin/python"


def command_after(marker: str) -> str:
    """The one command line of the fenced bash block right after ``<!-- marker -->``."""
    text = README.read_text()
    found = re.search(rf"<!-- {re.escape(marker)} -->\n```bash\n(.*?)\n```", text, re.DOTALL)
    assert found, f"no ```bash block right after <!-- {marker} --> in {README}"
    lines = [line for line in found.group(1).splitlines() if line.strip()]
    assert len(lines) == 1, lines
    return lines[0]


def steps(command: str) -> list[list[str]]:
    """A ``a && b && c`` line split into its commands, each split into words."""
    return [shlex.split(part) for part in command.split("&&")]


def ci_lines() -> list[str]:
    return CI.read_text().splitlines()


@pytest.fixture(scope="module")
def main_steps() -> list[list[str]]:
    return steps(command_after("main-command"))


def test_ci_runs_the_readme_test_command_verbatim():
    assert command_after("test-command") in ci_lines()


def test_main_command_creates_a_python311_venv(main_steps):
    assert main_steps[0] == ["python3.11", "-m", "venv", ".venv"]


def test_main_command_installs_the_checkout_with_the_dev_extra(main_steps):
    installs = [s for s in main_steps if s[1:4] == ["-m", "pip", "install"]]
    assert len(installs) == 1, main_steps
    install = installs[0]
    assert install[0] == VENV_PYTHON
    targets = [w for w in install[4:] if not w.startswith("-")]
    assert len(targets) == 1, install
    target = re.fullmatch(r"(?P<path>[^\[\]]+)(\[(?P<extras>[^\]]*)\])?", targets[0])
    assert target, targets[0]
    assert target["path"] == "."
    extras = {e.strip() for e in (target["extras"] or "").split(",")}
    assert "dev" in extras
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    assert "dev" in project["optional-dependencies"]
    # after the venv is created, not before
    assert main_steps.index(install) > 0


def test_main_command_runs_a_bundled_scenario(main_steps):
    runs = [s for s in main_steps if Path(s[0]).name == "pp-pin"]
    assert len(runs) == 1, main_steps
    assert Path(runs[0][0]).parent == Path(".venv/bin")
    args = parser().parse_args(runs[0][1:])
    assert args.command == "run"
    assert args.scenario in list_scenarios()
    # the files the README says the command writes are where it writes them
    readme = (REPO / "README.md").read_text()
    assert f"writes `{args.out.as_posix()}/result.npz`" in readme


def test_ci_script_is_an_executable_bash_script():
    assert os.access(CI, os.X_OK)
    lines = ci_lines()
    assert lines[0] in ("#!/usr/bin/env bash", "#!/bin/bash")
    assert "set -euo pipefail" in lines


def test_ci_script_creates_a_fresh_python311_venv():
    commands = [
        shlex.split(line)
        for line in ci_lines()
        if line.strip() and not line.lstrip().startswith("#")
    ]
    venv = ["python3.11", "-m", "venv", ".venv"]
    assert venv in commands
    created = commands.index(venv)
    # fresh: the old one is removed first, and the project is installed into the new one
    assert ["rm", "-rf", ".venv"] in commands[:created]
    installs = [
        i
        for i, c in enumerate(commands)
        if c[:4] == [VENV_PYTHON, "-m", "pip", "install"] and "-e" in c
    ]
    assert installs and installs[0] > created
    test = shlex.split(command_after("test-command"))
    assert commands.index(test) > installs[0]


def test_python_example_runs(tmp_path, monkeypatch):
    """The README's Python example, on a 50 ms horizon so that it stays quick."""
    import dataclasses

    import pp_pin.scenario

    found = re.search(r"<!-- example -->\n```python\n(.*?)\n```", README.read_text(), re.DOTALL)
    assert found, "no ```python block after <!-- example -->"
    original = pp_pin.scenario.load_scenario

    def short(source):
        scenario = original(source)
        return dataclasses.replace(
            scenario, simulation=dataclasses.replace(scenario.simulation, horizon=0.05)
        )

    monkeypatch.setattr(pp_pin.scenario, "load_scenario", short)
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    exec(compile(found.group(1), "README example", "exec"), namespace)
    assert namespace["result"].metrics["status"] == "finished"
    assert (tmp_path / "out" / "paper" / "result.npz").is_file()


def test_using_it_calls_the_venvs_pp_pin():
    """The quick start does not put pp-pin on PATH: "Using it" activates the venv first or
    calls .venv/bin/pp-pin."""
    section = README.read_text().split("## Using it", 1)[1].split("\n## ", 1)[0]
    block = re.search(r"```bash\n(.*?)\n```", section, re.DOTALL).group(1)
    commands = [line.split("#")[0].strip() for line in block.splitlines() if line.strip()]
    activated = commands[0] == "source .venv/bin/activate"
    for command in commands[1:] if activated else commands:
        assert command.split()[0] == ("pp-pin" if activated else ".venv/bin/pp-pin"), command


def test_the_pages_quote_the_numbers_their_script_wrote():
    """scripts/readme_numbers.py --check: every marked number in the README and docs/ is
    the one the runs wrote."""
    done = subprocess.run(
        [sys.executable, str(REPO / "scripts" / "readme_numbers.py"), "--check"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stdout


def test_the_numbers_script_checks_every_page(tmp_path):
    """A number may sit on any page, more than once; a stale copy is named by its file."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "readme_numbers", REPO / "scripts" / "readme_numbers.py"
    )
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    assert README in script.pages() and REPO / "docs" / "paper.md" in script.pages()
    (tmp_path / "a.md").write_text("e <!--n:paper.e_x-->1<!--/n--> and <!--n:x.y-->2<!--/n-->")
    (tmp_path / "b.md").write_text("again <!--n:paper.e_x-->0<!--/n-->")
    script.REPO = tmp_path  # paths are shown relative to it
    pages = [tmp_path / "a.md", tmp_path / "b.md"]
    assert script.drift(pages, {"paper.e_x": "1", "x.y": "2"}) == [
        "paper.e_x: b.md has '0', the runs '1'"
    ]
    assert script.drift(pages, {"paper.e_x": "1", "x.y": "2", "z": "3"})[-1] == "z: quoted nowhere"
    assert script.drift(pages, {"paper.e_x": "1"})[-1] == (
        "x.y: quoted, not written by this script"
    )
