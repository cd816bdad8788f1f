"""pp_pin._output_dir and pp_pin._signals: staged writes, the manifest, signals held back."""

from __future__ import annotations

import json
import os
import signal

import pytest

from pp_pin._manifest import MANIFEST, check_complete
from pp_pin._output_dir import OutputDirectory
from pp_pin._signals import Terminated, deferred, terminate_as_exception
from pp_pin.exceptions import ResultDirectoryError


def write(directory, files: dict[str, str], force: bool = False) -> None:
    output = OutputDirectory(directory, force)
    output.check(files)
    with output.transaction() as staging:
        for name, text in files.items():
            (staging / name).write_text(text)


def listing(directory) -> dict[str, str]:
    return {p.name: p.read_text() for p in sorted(directory.iterdir()) if p.name != MANIFEST}


def manifest(directory) -> dict:
    return json.loads((directory / MANIFEST).read_text())


def test_a_complete_directory_lists_each_file_with_its_size_and_hash(tmp_path):
    out = tmp_path / "a" / "b"
    write(out, {"x.txt": "one", "y.txt": "two"})
    assert listing(out) == {"x.txt": "one", "y.txt": "two"}
    entry = manifest(out)
    assert entry["complete"] is True and entry["kind"] == "run"
    assert entry["files"]["x.txt"]["bytes"] == 3 and len(entry["files"]["x.txt"]["sha256"]) == 64
    assert check_complete(out, ["x.txt"], "hint")["files"] == entry["files"]
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "x.txt", "y.txt"]  # no leftovers


@pytest.mark.parametrize("stop", [RuntimeError("boom"), KeyboardInterrupt(), Terminated(15)])
def test_a_failure_before_the_commit_leaves_no_trace(tmp_path, stop):
    out = tmp_path / "new" / "out"
    with pytest.raises(type(stop)):
        with OutputDirectory(out).transaction() as staging:
            (staging / "x.txt").write_text("half")
            raise stop
    assert list(tmp_path.iterdir()) == []  # the folders it created are gone again
    write(out, {"x.txt": "old"})
    with pytest.raises(type(stop)):
        with OutputDirectory(out).transaction() as staging:
            (staging / "x.txt").write_text("new")
            raise stop
    assert listing(out) == {"x.txt": "old"} and manifest(out)["complete"] is True


def test_stale_files_are_removed_and_the_users_files_kept(tmp_path):
    write(tmp_path, {"fig1.png": "1", "fig2.png": "2", "data": "d"})
    (tmp_path / "notes.md").write_text("mine")
    write(tmp_path, {"fig1.png": "1b", "data": "d2"})
    assert listing(tmp_path) == {"data": "d2", "fig1.png": "1b", "notes.md": "mine"}
    assert sorted(manifest(tmp_path)["files"]) == ["data", "fig1.png"]


def test_replaces_limits_what_is_replaced(tmp_path):
    write(tmp_path, {"result": "r", "fig1.png": "1", "fig2.png": "2"})
    output = OutputDirectory(tmp_path, kind="figures")
    with output.transaction(replaces={"fig1.png", "fig2.png"}) as staging:
        (staging / "fig1.png").write_text("new")
    assert listing(tmp_path) == {"fig1.png": "new", "result": "r"}
    # figures added to a run keep it a run: readers of runs still read it
    assert check_complete(tmp_path, ["result", "fig1.png"], "hint")["kind"] == "run"


def test_a_file_pp_pin_did_not_write_is_never_overwritten_without_force(tmp_path):
    (tmp_path / "scenario.toml").write_text("mine")
    with pytest.raises(ResultDirectoryError) as info:
        OutputDirectory(tmp_path).check(["scenario.toml"])
    assert str(info.value) == (
        f"{tmp_path / 'scenario.toml'} exists and was not written by pp-pin; choose another "
        "directory, or pass --force to overwrite it"
    )
    with pytest.raises(ResultDirectoryError):  # also refused at the commit, before any change
        with OutputDirectory(tmp_path).transaction() as staging:
            (staging / "scenario.toml").write_text("ours")
    assert listing(tmp_path) == {"scenario.toml": "mine"} and not (tmp_path / MANIFEST).exists()
    write(tmp_path, {"scenario.toml": "ours"}, force=True)
    assert listing(tmp_path) == {"scenario.toml": "ours"}


def test_a_folder_staged_with_the_files_is_listed_and_replaced_whole(tmp_path):
    output = OutputDirectory(tmp_path, kind="sweep")
    with output.claimed(["rows.jsonl", "runs"]), output.transaction() as staging:
        (staging / "rows.jsonl").write_text('{"run": 0}\n')
        with OutputDirectory(staging / "runs" / "0000").transaction() as run:
            (run / "result").write_text("r0")
    files = check_complete(tmp_path, ["rows.jsonl"], "hint", kinds=("sweep",))["files"]
    assert files["runs"] == {"folder": None} and "sha256" in files["rows.jsonl"]
    with output.claimed(["rows.jsonl"]), output.transaction() as staging:
        (staging / "rows.jsonl").write_text("")
    assert not (tmp_path / "runs").exists()  # the earlier sweep's kept runs went with it


def test_an_abandoned_staging_folder_is_removed(tmp_path):
    dead = tmp_path / ".pp_pin-staging-999999999-abc"
    dead.mkdir()
    (dead / "result.npz").write_text("half")
    write(tmp_path, {"x": "1"})
    assert not dead.exists()


def test_a_signal_during_a_deferred_section_arrives_when_it_ends():
    reached = False
    with pytest.raises(Terminated) as info, terminate_as_exception():
        with deferred():
            os.kill(os.getpid(), signal.SIGTERM)
            reached = True
    assert reached and info.value.signum == signal.SIGTERM
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def swallow_a_signal(signum: int) -> None:
    """As code that catches every exception and goes on (a module's start-up code) does."""
    try:
        os.kill(os.getpid(), signum)
        for _ in range(1000):  # the handler runs here and raises
            pass
    except BaseException:
        pass


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_stop_that_was_swallowed_is_not_committed(tmp_path, signum):
    output = OutputDirectory(tmp_path / "out")
    with pytest.raises((Terminated, KeyboardInterrupt)), terminate_as_exception():
        with output.claimed(["result.npz"]), output.transaction() as staging:
            (staging / "result.npz").write_text("data")
            swallow_a_signal(signum)
    assert not (tmp_path / "out").exists()


def test_a_stop_being_handled_lets_its_handler_commit(tmp_path):
    """As a sweep does: it writes the rows that finished, then raises the stop again."""
    from pp_pin._signals import handled

    output = OutputDirectory(tmp_path / "out")
    with pytest.raises(Terminated), terminate_as_exception():
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            for _ in range(1000):
                pass
        except Terminated as stop:
            handled(stop)
            with output.claimed(["rows.csv"]), output.transaction() as staging:
                (staging / "rows.csv").write_text("run\n")
            raise
    assert (tmp_path / "out" / "rows.csv").read_text() == "run\n"


def test_a_stop_raised_where_python_cannot_raise_it_prints_nothing(capsys):
    """A stop in a weakref callback (the import machinery's) goes to sys.unraisablehook."""
    import weakref

    from pp_pin._signals import raise_if_stopped

    class Object:
        pass

    with pytest.raises(Terminated), terminate_as_exception():
        thing = Object()
        ref = weakref.ref(thing, lambda _: swallowed())  # noqa: F841 - kept: it calls back

        def swallowed():
            os.kill(os.getpid(), signal.SIGTERM)
            for _ in range(1000):
                pass

        del thing  # the callback runs, the handler raises inside it
        assert capsys.readouterr().err == ""
        raise_if_stopped()


def test_ctrl_c_during_a_deferred_section_arrives_when_it_ends():
    reached = False
    with pytest.raises(KeyboardInterrupt):
        with deferred():
            os.kill(os.getpid(), signal.SIGINT)
            reached = True
    assert reached


@pytest.mark.parametrize("change", ["one byte", "appended"])
def test_a_file_changed_after_the_write_fails_the_manifests_checksum(tmp_path, change):
    """check_complete compares each listed file's size and SHA-256 with the manifest: a file
    edited in place (same size, so only the hash can tell) or grown is refused, by name."""
    write(tmp_path, {"x.txt": "one", "y.txt": "two"})
    (tmp_path / "y.txt").write_text("twO" if change == "one byte" else "two and more")
    with pytest.raises(ResultDirectoryError) as info:
        check_complete(tmp_path, ["x.txt"], "hint")
    assert str(info.value) == (
        f"{tmp_path / 'y.txt'} is not the file pp-pin wrote there (its size or SHA-256 differs "
        f"from {MANIFEST}): it was changed, or comes from another run"
    )
    (tmp_path / "y.txt").write_text("two")  # as written: complete again
    assert sorted(check_complete(tmp_path, ["x.txt"], "hint")["files"]) == ["x.txt", "y.txt"]


def test_a_signal_the_process_ignores_stays_ignored():
    """As under ``nohup`` (SIGHUP) or in a shell's background job (SIGINT)."""
    from pp_pin._signals import exit_at_once

    before = signal.signal(signal.SIGHUP, signal.SIG_IGN)
    try:
        for block in (terminate_as_exception, exit_at_once, deferred):
            with block():
                assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN, block.__name__
                assert signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL, block.__name__
    finally:
        signal.signal(signal.SIGHUP, before)
