"""Directories pp_pin writes: staged, renamed into place, complete once their manifest says so.

Every command that writes a directory (``run``, ``plot``, ``compare``, ``sweep``, and
`SimulationResult.save`) follows one protocol:

1. Before any work, `OutputDirectory` refuses a path that is a file or cannot be created,
   and `OutputDirectory.check` any file it would replace that pp_pin did not write (one the
   directory's manifest does not list), unless ``force``.
2. The files are written into a hidden staging folder inside the directory
   (`OutputDirectory.transaction`). An exception, Ctrl-C or SIGTERM before the commit
   removes it: the directory is left as it was, and a directory the transaction created is
   removed again.
3. The commit, with SIGINT, SIGTERM and SIGHUP held back until it ends (milliseconds): the
   manifest is rewritten marked incomplete, the files pp_pin wrote there before that the
   new content replaces are removed (e.g. the figures of an earlier run), the staged files
   are renamed into place, and the manifest is written last, marked complete, with the
   size and SHA-256 of every file.

Readers (`check_complete`) accept a directory only when its manifest is complete and every
file it lists is there, unchanged: an interrupted write (only SIGKILL or a power cut can
interrupt the commit) or a file of another run is refused, not read.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Collection, Iterable, Iterator
from importlib.metadata import version
from pathlib import Path

from ._signals import deferred
from .exceptions import ResultDirectoryError

MANIFEST = "manifest.json"
"""The file that lists what pp_pin wrote in a directory; written last."""
MAX_MANIFEST_BYTES = 4 * 2**20
MAX_MANIFEST_FILES = 100_000
_FORMAT = "pp_pin output directory"
_VERSION = 1
_STAGING = ".pp_pin-staging-"
_FORCE_HINT = "choose another directory, or pass --force to overwrite it"


def _digest(path: Path) -> dict:
    """Size [bytes] and SHA-256 of a file."""
    sha = hashlib.sha256()
    with path.open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            sha.update(block)
    return {"bytes": path.stat().st_size, "sha256": sha.hexdigest()}


def _fsync_directory(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_atomically(path: Path, data: bytes) -> None:
    """Write ``data`` to a temporary file beside ``path``, flush it to disk, rename it."""
    temporary = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with temporary.open("wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)


def _is_plain_name(name: object) -> bool:
    return isinstance(name, str) and name not in ("", ".", "..") and Path(name).name == name


def _parse_manifest(directory: Path) -> tuple[dict | None, str]:
    """(The manifest, "") or (None, why it is not one); (None, "") when there is no file."""
    path = directory / MANIFEST
    if not path.is_file():
        return None, ""
    try:
        if path.stat().st_size > MAX_MANIFEST_BYTES:
            return None, f"larger than {MAX_MANIFEST_BYTES} bytes"
        data = json.loads(path.read_bytes())
    except (OSError, ValueError, RecursionError) as exc:
        return None, f"not readable JSON: {exc}"
    if not isinstance(data, dict) or data.get("format") != _FORMAT:
        return None, f'no "format": "{_FORMAT}"'
    files = data.get("files")
    if (
        not isinstance(files, dict)
        or len(files) > MAX_MANIFEST_FILES
        or not all(_is_plain_name(n) for n in files)
        or not isinstance(data.get("complete"), bool)
    ):
        return None, 'its "files" or "complete" entry is malformed'
    return data, ""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _exists(path: Path) -> bool:
    return path.exists() or path.is_symlink()


class OutputDirectory:
    """A directory pp_pin writes, following the protocol of this module.

    Args:
        path: The directory (created when the first transaction starts).
        force: Overwrite files of the same name that pp_pin did not write.
        kind: What writes it (``"run"``, ``"figures"``, ``"compare"``, ``"sweep"``),
            recorded in the manifest.

    Raises:
        ResultDirectoryError: ``path`` is a file, or cannot be created or written.
    """

    def __init__(self, path: str | Path, force: bool = False, kind: str = "run"):
        self.path, self.force, self.kind = Path(path), force, kind
        if self.path.is_dir():
            writable = self.path
        elif _exists(self.path):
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

    def owned(self) -> set[str]:
        """The names of the files pp_pin wrote in the directory (its manifest among them)."""
        manifest, _ = _parse_manifest(self.path)
        return set() if manifest is None else {*manifest["files"], MANIFEST}

    def check(self, names: Iterable[str], owned: set[str] | None = None) -> None:
        """Refuse, before any work, to replace files pp_pin did not write.

        Raises:
            ResultDirectoryError: One of ``names`` (or the manifest) exists in the directory
                as a directory, or as a file that the manifest does not list (unless
                ``force``).
        """
        owned = self.owned() if owned is None else owned
        for name in (*names, MANIFEST):
            target = self.path / name
            if target.is_dir() and not target.is_symlink():
                raise ResultDirectoryError(
                    f"{target} is a directory; pp-pin writes a file of that name: choose "
                    "another directory"
                )
            if _exists(target) and name not in owned and not self.force:
                raise ResultDirectoryError(
                    f"{target} exists and was not written by pp-pin; {_FORCE_HINT}"
                )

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
            except OSError:
                return
            if folder == top:
                return
            folder = folder.parent

    def _remove_abandoned_staging(self) -> None:
        """Remove staging folders of processes that no longer run (killed by SIGKILL)."""
        for folder in self.path.glob(f"{_STAGING}*"):
            pid = folder.name[len(_STAGING) :].partition("-")[0]
            if pid.isdigit() and not _alive(int(pid)):
                shutil.rmtree(folder, ignore_errors=True)

    @contextlib.contextmanager
    def _locked(self) -> Iterator[None]:
        """An exclusive lock on the directory: two commits into it do not interleave."""
        fd = os.open(self.path, os.O_RDONLY)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            yield
        finally:
            os.close(fd)

    def _write_manifest(self, files: dict, complete: bool) -> None:
        manifest = {
            "format": _FORMAT,
            "version": _VERSION,
            "kind": self.kind,
            "complete": complete,
            "pp_pin": version("pp-pin"),
            "files": dict(sorted(files.items())),
        }
        write_atomically(self.path / MANIFEST, (json.dumps(manifest, indent=1) + "\n").encode())

    def begin(self, names: Collection[str]) -> None:
        """Claim ``names`` for files written in place (e.g. a journal), before a transaction.

        The directory is marked incomplete until a `transaction` commits (with ``names`` in
        its ``adopt``).
        """
        self._create()
        with self._locked():
            owned = self.owned()
            self.check(names, owned)
            manifest, _ = _parse_manifest(self.path)
            files = {} if manifest is None else manifest["files"]
            self._write_manifest({**files, **dict.fromkeys(names)}, complete=False)

    @contextlib.contextmanager
    def transaction(
        self, replaces: Collection[str] | None = None, adopt: Collection[str] = ()
    ) -> Iterator[Path]:
        """Yield a staging folder; on success, commit its files into the directory.

        Args:
            replaces: The names of earlier pp_pin files that the new content replaces
                (removed unless written again); None for all of them.
            adopt: Files already written in place (see `begin`) that the manifest lists.

        Raises:
            ResultDirectoryError: At the commit, a staged name that exists in the
                directory and was not written by pp_pin (unless ``force``); nothing is
                changed then.
        """
        created = self._create()
        self._remove_abandoned_staging()
        staging = Path(tempfile.mkdtemp(prefix=f"{_STAGING}{os.getpid()}-", dir=self.path))
        committed = False
        try:
            yield staging
            with deferred():
                self._commit(staging, replaces, adopt)
                committed = True
        finally:
            shutil.rmtree(staging, ignore_errors=True)
            if created is not None and not committed:
                self._remove_created(created)

    def _commit(self, staging: Path, replaces: Collection[str] | None, adopt: Collection[str]):
        staged = sorted(p.name for p in staging.iterdir())
        entries = {name: _digest(staging / name) for name in staged}
        with self._locked():
            manifest, _ = _parse_manifest(self.path)
            old = {} if manifest is None else manifest["files"]
            self.check(staged, set() if manifest is None else {*old, MANIFEST})
            entries.update({name: _digest(self.path / name) for name in adopt})
            kept = {
                name: entry
                for name, entry in old.items()
                if replaces is not None and name not in replaces and name not in entries
            }
            stale = [name for name in old if name not in entries and name not in kept]
            self._write_manifest({**old, **dict.fromkeys(entries)}, complete=False)
            for name in stale:
                target = self.path / name
                if not target.is_dir() or target.is_symlink():
                    target.unlink(missing_ok=True)
            for name in staged:
                os.replace(staging / name, self.path / name)
            self._write_manifest({**kept, **entries}, complete=True)
            _fsync_directory(self.path)


def check_complete(directory: Path, required: Iterable[str], hint: str) -> dict:
    """The manifest of a complete directory whose files are as pp_pin wrote them.

    Args:
        directory: The directory.
        required: Files it must hold.
        hint: How to write one, for the message (e.g. "write one with `pp-pin run`").

    Raises:
        ResultDirectoryError: The directory has no manifest or a malformed one, is marked
            incomplete, lacks a required file, or a listed file is missing or differs in
            size or SHA-256 from what was written.
    """
    required = list(required)
    manifest, why = _parse_manifest(directory)
    if manifest is None and why:
        raise ResultDirectoryError(f"{directory / MANIFEST} is not a pp-pin manifest ({why})")
    if manifest is None:
        if any(_exists(directory / name) for name in required):
            raise ResultDirectoryError(
                f"{directory} has no {MANIFEST}: it is incomplete (the command writing it was "
                "stopped) or was not written by this pp-pin version; write it again"
            )
        raise ResultDirectoryError(f"{directory} holds no {required[0]} ({hint})")
    if not manifest["complete"]:
        raise ResultDirectoryError(
            f"{directory} is incomplete: the pp-pin command writing it was stopped "
            f"({MANIFEST} is marked incomplete); write it again"
        )
    for name in required:
        if name not in manifest["files"]:
            raise ResultDirectoryError(f"{directory} holds no {name} ({hint})")
    for name, entry in manifest["files"].items():
        path = directory / name
        if not path.is_file():
            raise ResultDirectoryError(
                f"{path} is missing, although {MANIFEST} lists it: the directory was changed "
                "after pp-pin wrote it"
            )
        if not isinstance(entry, dict) or _digest(path) != {
            "bytes": entry.get("bytes"),
            "sha256": entry.get("sha256"),
        }:
            raise ResultDirectoryError(
                f"{path} is not the file pp-pin wrote there (its size or SHA-256 differs from "
                f"{MANIFEST}): it was changed, or comes from another run"
            )
    return manifest
