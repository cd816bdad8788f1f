"""Conventions every ``pp-pin`` command shares: --version, durations with units, "did you
mean", what stdout holds, and a start that imports only what the command needs."""

from __future__ import annotations

import argparse
import subprocess
import sys

import pytest

from pp_pin.cli import main, parser
from pp_pin.cli._arguments import duration


def test_version(capsys):
    from pp_pin import __version__

    with pytest.raises(SystemExit) as exited:
        main(["--version"])
    assert exited.value.code == 0
    assert capsys.readouterr().out == f"pp-pin {__version__}\n"


@pytest.mark.parametrize(
    ("text", "seconds"),
    [("1ms", 1e-3), ("500us", 5e-4), ("500µs", 5e-4), ("2s", 2.0), ("2e-3", 2e-3), (" 3 ms", 3e-3)],
)
def test_durations_take_units(text, seconds):
    assert duration(0)(text) == pytest.approx(seconds)


@pytest.mark.parametrize("text", ["0", "-1ms", "1h", "soon", "inf", "nan", ""])
def test_bad_durations_say_what_is_valid(text):
    with pytest.raises(argparse.ArgumentTypeError, match="expected a duration > 0 s, in seconds"):
        duration(0)(text)


def test_every_duration_option_takes_units():
    top = parser()
    cases = {
        "run": ["run", "paper", "--out", "x", "--horizon", "500ms"],
        "tune": ["tune", "paper", "--out", "x", "--period", "1ms", "--horizon", "2s"],
        "advise": ["advise", "paper", "--periods", "1ms,500us", "--horizon", "1s"],
        "view": ["view", "x", "--duration", "30s"],
        "compare": ["compare", "paper", "--out", "x", "--horizon", "100ms"],
    }
    args = {name: top.parse_args(argv) for name, argv in cases.items()}
    assert args["run"].horizon == 0.5
    assert (args["tune"].period, args["tune"].horizon) == (1e-3, 2.0)
    assert args["advise"].periods == pytest.approx([1e-3, 5e-4])
    assert args["view"].duration == 30.0 and args["compare"].horizon == pytest.approx(0.1)


def test_an_unknown_command_gets_the_nearest(capsys):
    with pytest.raises(SystemExit) as exited:
        main(["rn", "paper"])
    assert exited.value.code == 2
    assert capsys.readouterr().err.rstrip().endswith("did you mean 'run'?")


def test_an_unknown_scenario_key_gets_the_nearest(capsys):
    assert main(["check", "paper", "--set", "contact.friction.muu=0.1"]) == 2
    err = capsys.readouterr().err
    assert "contact.friction.muu: unknown key (did you mean 'mu'? valid here:" in err


def test_run_says_its_stdout_is_json():
    help_text = parser()._subparsers._group_actions[0].choices["run"].format_help()
    assert "as JSON on stdout" in " ".join(help_text.split())


def test_the_command_line_imports_no_heavy_module():
    """``import pp_pin.cli`` (what ``pp-pin --help`` pays) loads no scipy, matplotlib,
    pinocchio, pandas, rich, simulation or tuner modules."""
    code = (
        "import sys, pp_pin.cli; pp_pin.cli.parser(); "
        "print('\\n'.join(m for m in sys.modules if m.split('.')[0] in "
        "('scipy', 'matplotlib', 'pinocchio', 'pandas', 'rich', 'numpy') "
        "or m.startswith(('pp_pin.tuning', 'pp_pin.simulation', 'pp_pin.scenario', "
        "'pp_pin._native'))))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == []


def test_a_run_without_figures_imports_no_scipy_matplotlib_or_rich(tmp_path):
    """``pp-pin run --no-figures`` in a pipe loads only what it runs: no scipy, matplotlib,
    rich (no progress bar off a terminal) or tuner module."""
    code = (
        "import sys, pp_pin.cli; "
        f"code = pp_pin.cli.main(['run', 'paper', '--horizon', '0.02', '--out', {str(tmp_path)!r}, "
        "'--no-figures']); "
        "print(*(f'loaded {m}' for m in sys.modules if m.split('.')[0] in "
        "('scipy', 'matplotlib', 'rich') or m.startswith('pp_pin.tuning')), file=sys.stderr); "
        "sys.exit(code)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode in (0, 1), done.stderr  # 1: a 0.02 s run is too short to settle
    assert (tmp_path / "result.npz").is_file()
    assert f"wrote {tmp_path}" in done.stderr
    assert "loaded " not in done.stderr


def test_the_package_face_still_resolves_every_name():
    import pp_pin

    for name in pp_pin.__all__:
        assert getattr(pp_pin, name) is not None
    assert pp_pin.robot.load_robot is pp_pin.load_robot  # submodules by attribute
    with pytest.raises(AttributeError, match="has no attribute 'nothing'"):
        pp_pin.nothing  # noqa: B018


def test_an_unknown_scenario_name_gets_the_nearest(capsys):
    assert main(["check", "paper_sampeld"]) == 2
    assert capsys.readouterr().err.rstrip().endswith("did you mean 'paper_sampled'?")
