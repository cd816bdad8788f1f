"""Malformed scenario files: each one mistake, each with its exact error message.

Every ``tests/scenarios_malformed/NAME.toml`` is ``_valid.toml`` with one mistake; its
first line is ``# error: MESSAGE``, the exact text of the error (``{file}`` stands for the
file's path, ``{example_robot_data}`` for the list of example-robot-data robots), its
second line ``# mistake: WHAT``.
"""

from __future__ import annotations

import difflib
import subprocess
import sys
from pathlib import Path

import pytest
from example_robot_data.robots_loader import ROBOTS

from pp_pin.exceptions import PPPinError
from pp_pin.scenario import load_scenario, run_scenario

FOLDER = Path(__file__).parent / "scenarios_malformed"
VALID = FOLDER / "_valid.toml"
FILES = sorted(FOLDER.glob("[!_]*.toml"))
# run through `pp-pin run` as well: a parse error, invalid TOML, a robot error, an envelope
# found infeasible at the start of the run
CLI_FILES = ["unknown_key", "invalid_toml", "unknown_frame", "infeasible_position_envelope"]


def expected_message(path: Path) -> str:
    first, second = path.read_text().splitlines()[:2]
    assert first.startswith("# error: ") and second.startswith("# mistake: "), path
    message = first.removeprefix("# error: ")
    return message.replace("{file}", str(path)).replace(
        "{example_robot_data}", ", ".join(sorted(ROBOTS))
    )


def content(path: Path) -> list[str]:
    """The lines that make the scenario, without comments and the description."""
    return [
        line
        for line in path.read_text().splitlines()
        if not line.startswith(("#", "description ="))
    ]


def test_there_are_at_least_15_different_mistakes():
    assert len(FILES) >= 15
    messages = [expected_message(p) for p in FILES]
    assert len(set(messages)) == len(messages)
    mistakes = [p.read_text().splitlines()[1] for p in FILES]
    assert len(set(mistakes)) == len(mistakes)


def test_the_valid_base_runs():
    result = run_scenario(load_scenario(VALID))
    assert result.metrics["status"] == "finished", result.metrics["message"]
    assert result.metrics["inside_envelope"] is True


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_each_file_is_the_valid_base_with_one_small_change(path):
    changed = [
        line
        for line in difflib.unified_diff(content(VALID), content(path), lineterm="", n=0)
        if line[:1] in "+-" and not line.startswith(("+++", "---"))
    ]
    assert 0 < len(changed) <= 10 or path.stem == "ppc_without_task", changed


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_the_error_message_is_exact(path):
    with pytest.raises(PPPinError) as info:
        run_scenario(load_scenario(path))
    assert str(info.value) == expected_message(path)


@pytest.mark.parametrize("name", CLI_FILES)
def test_the_cli_prints_the_message_and_exits_with_2(name, tmp_path):
    path = FOLDER / f"{name}.toml"
    out = tmp_path / "out"
    done = subprocess.run(
        [sys.executable, "-m", "pp_pin.cli", "run", str(path), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr == f"pp-pin: error: {expected_message(path)}\n"
    assert not out.exists()
