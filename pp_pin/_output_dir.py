"""Directories pp_pin writes: staged, renamed into place, complete once their manifest says so.

Every command that writes a directory (``run``, ``plot``, ``compare``, ``sweep``,
``campaign``, ``tune``, and `SimulationResult.save`) follows one protocol:

1. Before any work, `OutputDirectory` refuses a path that is a file or cannot be created;
   `OutputDirectory.claimed` takes the directory's lock for the whole command (a second
   writer is refused, naming the directory), refuses a directory another kind of command
   wrote (its manifest's ``kind``: a run, a tune, a sweep …) and any file it would replace
   that pp_pin did not write (one the manifest does not list) or that was changed since
   (its SHA-256 differs from the manifest's), unless ``force``, which says what it replaces.
2. The files (and folders: a sweep's kept runs, a tune's verification run, a comparison's
   runs) are written into a hidden staging folder inside the directory
   (`OutputDirectory.transaction`). An exception, Ctrl-C or SIGTERM before the commit
   removes it: the directory is left as it was, and a directory the transaction created is
   removed again.
3. The commit, with SIGINT, SIGTERM and SIGHUP held back until it ends (milliseconds): the
   manifest is rewritten marked incomplete, the files pp_pin wrote there before that the
   new content replaces are removed (e.g. the figures of an earlier run), the staged files
   are renamed into place, and the manifest is written last, marked complete, with the
   size and SHA-256 of every file.

Readers (`pp_pin._manifest.check_complete`) accept a directory only when its manifest is
of this format's version and of the kind they read, is complete, and every file it lists
is there, unchanged: an interrupted write (only SIGKILL or a power cut can interrupt the commit) or
a file of another run is refused, not read.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import logging
import os
import shutil
import tempfile
from collections.abc import Collection, Iterable, Iterator
from importlib.metadata import version
from pathlib import Path

from ._manifest import (
    FORMAT,
    KINDS,
    MANIFEST,
    STAGING,
    VERSION,
    changed,
    digest,
    exists,
    fsync_directory,
    parse_manifest,
    write_atomically,
)
from ._signals import deferred, raise_if_stopped
from .exceptions import ResultDirectoryError

_FORCE_HINT = "choose another directory, or pass --force to overwrite it"
ADDS_TO = {"figures": ("run",)}
"""Kinds that may write into a directory of another kind, which keeps its kind."""

_log = logging.getLogger(__name__)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class OutputDirectory:
    """A directory pp_pin writes, following the protocol of this module.

    Args:
        path: The directory (created when a claim or the first transaction starts).
        force: Overwrite files of the same name that pp_pin did not write, that were
            changed since, or that another kind of command wrote.
        kind: What writes it (one of `KINDS`), recorded in the manifest.

    Raises:
        ResultDirectoryError: ``path`` is a file, or cannot be created or written.
    """

    def __init__(self, path: str | Path, force: bool = False, kind: str = "run"):
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
        self.path, self.force, self.kind = Path(path), force, kind
        self._lock: int | None = None  # the directory's descriptor while it is claimed
        self.committed = False  # a transaction committed in it
        self._said: set[str] = set()  # --force's warnings, each said once
        if self.path.is_dir():
            writable = self.path
        elif exists(self.path):
            raise ResultDirectoryError(
                f"{self.path} is a file, not a directory: give a directory for the output"
            )
        else:
            writable = self.path.parent
            while not writable.exists() and writable != writable.parent:
                writable = writable.parent
            if not writable.is_dir():
                raise ResultDirectoryError(f"cannot create {self.path}: {writable} is a file")
        if not os.access(writable, os.W_OK | os.X_OK):
            raise ResultDirectoryError(f"cannot write in {writable}: permission denied")

    def check(self, names: Iterable[str], owned: set[str] | None = None) -> None:
        """Refuse, before any work, to write where pp_pin must not (unless ``force``).

        Raises:
            ResultDirectoryError: The directory holds what another kind of command wrote;
                one of ``names`` (or the manifest) exists there and the manifest does not
                list it, or it was changed after pp_pin wrote it; a name pp_pin writes as
                a file is a folder there.
        """
        manifest, why = parse_manifest(self.path)
        if why and not self.force:
            raise ResultDirectoryError(
                f"{self.path / MANIFEST} is not a pp-pin manifest ({why}); {_FORCE_HINT}"
            )
        listed = {} if manifest is None else manifest["files"]
        owned = ({*listed, MANIFEST} if manifest is not None else set()) if owned is None else owned
        if manifest is not None and not self._may_write_into(manifest):
            found = manifest["kind"]
            if not self.force:
                raise ResultDirectoryError(
                    f"{self.path} holds a {KINDS[found]} (its {MANIFEST} says kind "
                    f"{found!r}); this command writes a {KINDS[self.kind]}: {_FORCE_HINT} "
                    f"(which removes {_listing(listed)})"
                )
            self._warn(f"--force: replacing the {KINDS[found]} in {self.path} ({_listing(listed)})")
        for name in (*names, MANIFEST):
            target = self.path / name
            entry = listed.get(name)
            folder = isinstance(entry, dict) and "folder" in entry
            if not exists(target):
                continue
            if self.force:
                if name not in owned:
                    self._warn(f"--force: replacing {target}, which pp-pin did not write")
                continue
            if target.is_dir() and not target.is_symlink() and not folder:
                raise ResultDirectoryError(
                    f"{target} is a folder that pp-pin did not write; {_FORCE_HINT}"
                )
            if name not in owned:
                raise ResultDirectoryError(
                    f"{target} exists and was not written by pp-pin; {_FORCE_HINT}"
                )
            if changed(target, entry):
                raise ResultDirectoryError(
                    f"{target} was changed after pp-pin wrote it (its size or SHA-256 differs "
                    f"from {MANIFEST}); pp-pin would replace it: {_FORCE_HINT}"
                )

    def _warn(self, text: str) -> None:
        if text not in self._said:
            self._said.add(text)
            _log.warning(text)

    def _may_write_into(self, manifest: dict) -> bool:
        found = manifest["kind"]
        return found == self.kind or found in ADDS_TO.get(self.kind, ())

    @contextlib.contextmanager
    def claimed(self, names: Collection[str] = ()) -> Iterator[OutputDirectory]:
        """Hold the directory for a whole command: its lock, and ``names`` checked (`check`).

        A directory the claim creates is removed again unless a transaction committed in
        it. A second claim of the same directory, by this process or another, is refused.

        Raises:
            ResultDirectoryError: Another pp-pin command holds the directory, or `check`
                refuses it.
        """
        created = self._create()
        committed = False
        fd = os.open(self.path, os.O_RDONLY | getattr(os, "O_CLOEXEC", 0))
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise ResultDirectoryError(
                    f"{self.path} is being written by another pp-pin command{self._writer()}; "
                    "wait until it ends, or choose another directory"
                ) from None
            self._lock = fd
            self.check(names)
            yield self
            committed = self.committed
        finally:
            self._lock = None
            os.close(fd)
            if created is not None and not committed:
                shutil.rmtree(self.path, ignore_errors=True)
                self._remove_created(created)

    def _writer(self) -> str:
        """`` (process N)`` for a live staging folder's process, or ""."""
        for folder in self.path.glob(f"{STAGING}*"):
            pid = folder.name[len(STAGING) :].partition("-")[0]
            if pid.isdigit() and _alive(int(pid)):
                return f" (process {pid})"
        return ""

    def _create(self) -> Path | None:
        """Create the directory; the topmost folder created, or None if it existed."""
        if self.path.is_dir():
            return None
        top = self.path
        while not top.parent.exists():
            top = top.parent
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ResultDirectoryError(f"cannot create {self.path}: {exc.strerror}") from None
        return top

    def _remove_created(self, top: Path) -> None:
        """Remove the empty folders from the directory up to ``top`` (what `_create` made)."""
        folder = self.path
        while True:
            try:
                folder.rmdir()
            except FileNotFoundError:
                pass  # removed with what was in it
            except OSError:
                return
            if folder == top:
                return
            folder = folder.parent

    def _remove_abandoned_staging(self) -> None:
        """Remove staging folders of processes that no longer run (killed by SIGKILL)."""
        for folder in self.path.glob(f"{STAGING}*"):
            pid = folder.name[len(STAGING) :].partition("-")[0]
            if pid.isdigit() and not _alive(int(pid)):
                shutil.rmtree(folder, ignore_errors=True)

    @contextlib.contextmanager
    def _locked(self) -> Iterator[None]:
        """An exclusive lock on the directory: two commits into it do not interleave.

        Held already while the directory is `claimed`; waited for otherwise.
        """
        if self._lock is not None:
            yield
            return
        fd = os.open(self.path, os.O_RDONLY | getattr(os, "O_CLOEXEC", 0))
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            yield
        finally:
            os.close(fd)

    def _write_manifest(self, files: dict, complete: bool, kind: str | None = None) -> None:
        manifest = {
            "format": FORMAT,
            "version": VERSION,
            "kind": kind or self.kind,
            "complete": complete,
            "pp_pin": version("pp-pin"),
            "files": dict(sorted(files.items())),
        }
        write_atomically(self.path / MANIFEST, (json.dumps(manifest, indent=1) + "\n").encode())

    @contextlib.contextmanager
    def transaction(self, replaces: Collection[str] | None = None) -> Iterator[Path]:
        """Yield a staging folder; on success, commit its files and folders into the directory.

        Args:
            replaces: The names of earlier pp_pin files that the new content replaces
                (removed unless written again); None for all of them.

        Raises:
            ResultDirectoryError: At the commit, a staged name that exists in the
                directory and was not written by pp_pin, or was changed since (unless
                ``force``); nothing is changed then.
        """
        created = self._create()
        self._remove_abandoned_staging()
        staging = Path(tempfile.mkdtemp(prefix=f"{STAGING}{os.getpid()}-", dir=self.path))
        committed = False
        try:
            yield staging
            raise_if_stopped()  # a stop some code swallowed meanwhile: nothing is committed
            with deferred():
                self._commit(staging, replaces)
                committed = True
                self.committed = True
        finally:
            shutil.rmtree(staging, ignore_errors=True)
            if created is not None and not committed:
                self._remove_created(created)

    def _commit(self, staging: Path, replaces: Collection[str] | None) -> None:
        staged = sorted(p.name for p in staging.iterdir())
        entries = {name: digest(staging / name) for name in staged}
        with self._locked():
            manifest, _ = parse_manifest(self.path)
            old = {} if manifest is None else manifest["files"]
            kind = self.kind
            if manifest is not None and manifest["kind"] in ADDS_TO.get(self.kind, ()):
                kind = manifest["kind"]  # figures added to a run: still a run
            replaced = [n for n in old if replaces is None or n in replaces or n in entries]
            self.check([*staged, *replaced], set() if manifest is None else {*old, MANIFEST})
            kept = {name: entry for name, entry in old.items() if name not in replaced}
            self._write_manifest({**old, **dict.fromkeys(entries)}, complete=False, kind=kind)
            for name in {*replaced, *staged}:  # a staged name on disk: forced past `check`
                _remove(self.path / name)
            for name in staged:
                os.replace(staging / name, self.path / name)
            self._write_manifest({**kept, **entries}, complete=True, kind=kind)
            fsync_directory(self.path)


def _listing(files: dict) -> str:
    """The names of a manifest's files, for a message: ``a, b and 3 more``."""
    names = sorted(files)
    if not names:
        return "nothing"
    shown = ", ".join(names[:6])
    return shown if len(names) <= 6 else f"{shown} and {len(names) - 6} more"


def _remove(target: Path) -> None:
    """Remove a file or a folder pp_pin wrote (a folder with everything in it)."""
    if target.is_dir() and not target.is_symlink():
        shutil.rmtree(target)
    else:
        target.unlink(missing_ok=True)
