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

Readers (`check_complete`) accept a directory only when its manifest is of this format's
version and of the kind they read, is complete, and every file it lists is there,
unchanged: an interrupted write (only SIGKILL or a power cut can interrupt the commit) or
a file of another run is refused, not read.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import logging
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
KINDS = {
    "run": "`pp-pin run` result",
    "figures": "`pp-pin plot` figures",
    "compare": "`pp-pin compare` table",
    "sweep": "`pp-pin sweep` table",
    "tune": "`pp-pin tune` output",
}
"""The kinds of directory pp_pin writes, as a message names them."""
ADDS_TO = {"figures": ("run",)}
"""Kinds that may write into a directory of another kind, which keeps its kind."""

_log = logging.getLogger(__name__)


def _digest(path: Path) -> dict:
    """Size [bytes] and SHA-256 of a file; a folder pp_pin wrote: its manifest's kind."""
    if path.is_dir() and not path.is_symlink():
        manifest, _ = _parse_manifest(path)
        return {"folder": None if manifest is None else manifest.get("kind")}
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
    if data.get("version") != _VERSION:
        return None, (
            f"format version {str(data.get('version'))[:20]!r}; this pp-pin reads version "
            f"{_VERSION}"
        )
    if data.get("kind") not in KINDS:
        return None, f"kind {str(data.get('kind'))[:40]!r} is none of {', '.join(KINDS)}"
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
        """Refuse, before any work, to write where pp_pin must not (unless ``force``).

        Raises:
            ResultDirectoryError: The directory holds what another kind of command wrote;
                one of ``names`` (or the manifest) exists there and the manifest does not
                list it, or it was changed after pp_pin wrote it; a name pp_pin writes as
                a file is a folder there.
        """
        manifest, why = _parse_manifest(self.path)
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
            _log.warning(
                "--force: replacing the %s in %s (%s)", KINDS[found], self.path, _listing(listed)
            )
        for name in (*names, MANIFEST):
            target = self.path / name
            entry = listed.get(name)
            folder = isinstance(entry, dict) and "folder" in entry
            if not _exists(target):
                continue
            if self.force:
                if name not in owned:
                    _log.warning("--force: replacing %s, which pp-pin did not write", target)
                continue
            if target.is_dir() and not target.is_symlink() and not folder:
                raise ResultDirectoryError(
                    f"{target} is a folder that pp-pin did not write; {_FORCE_HINT}"
                )
            if name not in owned:
                raise ResultDirectoryError(
                    f"{target} exists and was not written by pp-pin; {_FORCE_HINT}"
                )
            if _changed(target, entry):
                raise ResultDirectoryError(
                    f"{target} was changed after pp-pin wrote it (its size or SHA-256 differs "
                    f"from {MANIFEST}); pp-pin would replace it: {_FORCE_HINT}"
                )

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
        for folder in self.path.glob(f"{_STAGING}*"):
            pid = folder.name[len(_STAGING) :].partition("-")[0]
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
        for folder in self.path.glob(f"{_STAGING}*"):
            pid = folder.name[len(_STAGING) :].partition("-")[0]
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
            "format": _FORMAT,
            "version": _VERSION,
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
        staging = Path(tempfile.mkdtemp(prefix=f"{_STAGING}{os.getpid()}-", dir=self.path))
        committed = False
        try:
            yield staging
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
        entries = {name: _digest(staging / name) for name in staged}
        with self._locked():
            manifest, _ = _parse_manifest(self.path)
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
            _fsync_directory(self.path)


def _listing(files: dict) -> str:
    """The names of a manifest's files, for a message: ``a, b and 3 more``."""
    names = sorted(files)
    if not names:
        return "nothing"
    shown = ", ".join(names[:6])
    return shown if len(names) <= 6 else f"{shown} and {len(names) - 6} more"


def _changed(path: Path, entry: object) -> bool:
    """A file pp_pin listed that is no longer what it wrote (a placeholder entry: not)."""
    if not isinstance(entry, dict):
        return False
    if "folder" in entry:
        return not path.is_dir()
    return not path.is_file() or _digest(path) != {
        "bytes": entry.get("bytes"),
        "sha256": entry.get("sha256"),
    }


def _remove(target: Path) -> None:
    """Remove a file or a folder pp_pin wrote (a folder with everything in it)."""
    if target.is_dir() and not target.is_symlink():
        shutil.rmtree(target)
    else:
        target.unlink(missing_ok=True)


def belongs_to(path: Path) -> Path | None:
    """The pp-pin output directory whose manifest lists ``path`` (or that it is the manifest of)."""
    folder = path.parent
    manifest, _ = _parse_manifest(folder)
    if manifest is not None and (path.name in manifest["files"] or path.name == MANIFEST):
        return folder
    if folder.name.startswith(_STAGING):
        return folder.parent
    return None


def check_complete(
    directory: Path, required: Iterable[str], hint: str, kinds: Collection[str] = ("run",)
) -> dict:
    """The manifest of a complete directory whose files are as pp_pin wrote them.

    Args:
        directory: The directory.
        required: Files it must hold.
        hint: How to write one, for the message (e.g. "write one with `pp-pin run`").
        kinds: The kinds of directory the reader reads (see `KINDS`).

    Raises:
        ResultDirectoryError: The directory has no manifest or a malformed one (another
            format version, an unknown kind), is of another kind, is marked incomplete,
            lacks a required file, or a listed file is missing or differs in size or
            SHA-256 from what was written.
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
    if manifest["kind"] not in kinds:
        raise ResultDirectoryError(
            f"{directory} holds a {KINDS[manifest['kind']]}, not a "
            f"{' or '.join(KINDS[k] for k in kinds)} ({hint})"
        )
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
        folder = isinstance(entry, dict) and "folder" in entry
        if not (path.is_dir() if folder else path.is_file()):
            raise ResultDirectoryError(
                f"{path} is missing, although {MANIFEST} lists it: the directory was changed "
                "after pp-pin wrote it"
            )
        if not isinstance(entry, dict) or (not folder and _changed(path, entry)):
            raise ResultDirectoryError(
                f"{path} is not the file pp-pin wrote there (its size or SHA-256 differs from "
                f"{MANIFEST}): it was changed, or comes from another run"
            )
    return manifest
