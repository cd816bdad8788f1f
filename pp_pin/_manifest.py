"""The manifest of a directory pp_pin wrote: what it lists, and the readers' check of it.

A manifest (``manifest.json``, written last) names the directory's format version, its
kind (`KINDS`), whether it is complete, and the size and SHA-256 of every file pp_pin wrote
there (a folder it wrote: that folder's kind). `pp_pin._output_dir` writes directories by
this; readers accept one only through `check_complete`.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Collection, Iterable
from pathlib import Path

from .exceptions import ResultDirectoryError

STAGING = ".pp_pin-staging-"
"""The prefix of the hidden folder a command stages its output in, inside the directory."""

MANIFEST = "manifest.json"
"""The file that lists what pp_pin wrote in a directory; written last."""
MAX_MANIFEST_BYTES = 4 * 2**20
MAX_MANIFEST_FILES = 100_000
FORMAT = "pp_pin output directory"
VERSION = 1
KINDS = {
    "run": "`pp-pin run` result",
    "figures": "`pp-pin plot` figures",
    "compare": "`pp-pin compare` table",
    "sweep": "`pp-pin sweep` table",
    "tune": "`pp-pin tune` output",
}
"""The kinds of directory pp_pin writes, as a message names them."""


def digest(path: Path) -> dict:
    """Size [bytes] and SHA-256 of a file; a folder pp_pin wrote: its manifest's kind."""
    if path.is_dir() and not path.is_symlink():
        manifest, _ = parse_manifest(path)
        return {"folder": None if manifest is None else manifest.get("kind")}
    sha = hashlib.sha256()
    with path.open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            sha.update(block)
    return {"bytes": path.stat().st_size, "sha256": sha.hexdigest()}


def fsync_directory(path: Path) -> None:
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


def parse_manifest(directory: Path) -> tuple[dict | None, str]:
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
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        return None, f'no "format": "{FORMAT}"'
    if data.get("version") != VERSION:
        return None, (
            f"format version {str(data.get('version'))[:20]!r}; this pp-pin reads version {VERSION}"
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


def exists(path: Path) -> bool:
    return path.exists() or path.is_symlink()


def changed(path: Path, entry: object) -> bool:
    """A file pp_pin listed that is no longer what it wrote (a placeholder entry: not)."""
    if not isinstance(entry, dict):
        return False
    if "folder" in entry:
        return not path.is_dir()
    return not path.is_file() or digest(path) != {
        "bytes": entry.get("bytes"),
        "sha256": entry.get("sha256"),
    }


def belongs_to(path: Path) -> Path | None:
    """The pp-pin output directory whose manifest lists ``path`` (or that it is the manifest of)."""
    folder = path.parent
    manifest, _ = parse_manifest(folder)
    if manifest is not None and (path.name in manifest["files"] or path.name == MANIFEST):
        return folder
    if folder.name.startswith(STAGING):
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
    manifest, why = parse_manifest(directory)
    if manifest is None and why:
        raise ResultDirectoryError(f"{directory / MANIFEST} is not a pp-pin manifest ({why})")
    if manifest is None:
        if any(exists(directory / name) for name in required):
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
        if not isinstance(entry, dict) or (not folder and changed(path, entry)):
            raise ResultDirectoryError(
                f"{path} is not the file pp-pin wrote there (its size or SHA-256 differs from "
                f"{MANIFEST}): it was changed, or comes from another run"
            )
    return manifest
