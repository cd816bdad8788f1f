"""Reading a result directory back, validated: bounded sizes, one line naming what is wrong.

`SimulationResult.load` reads ``result.npz`` and ``metrics.json`` through these functions
only after `pp_pin._output_dir.check_complete` has found the directory complete and
unchanged. They still check everything they read: the archive's members and their headers
before any array is allocated (a header claiming 10¹² elements is refused, not allocated),
the dtypes (numbers only, never pickled objects), the metrics (a JSON object), and the
arrays against each other (one length per time grid, finite times, states and references).
"""

from __future__ import annotations

import json
import math
import zipfile
import zlib
from pathlib import Path

import numpy as np

from ..exceptions import ResultDirectoryError
from .verdict import STATUSES

MAX_ARRAY_BYTES = 4 * 2**30
"""The most bytes the arrays of one result may take in memory."""
MAX_ARRAYS = 1000
MAX_METRICS_BYTES = 64 * 2**20
_NPY_MAGIC = b"\x93NUMPY"
# arrays sharing a time grid: the output grid "t", the accepted steps, the thinned steps
_GRIDS = (("step_", "step_t"), ("consistent_", "consistent_t"), ("", "t"))
_FINITE = ("t", "q", "dq", "p", "f", "p_d", "f_d", "step_t", "consistent_t")
_COLUMNS = {"p": 3, "p_d": 3}  # name -> columns of a two-dimensional array
_PER_ERROR = ("e", "rho", "xi", "lower", "upper")  # one column per name in metrics["errors"]


def _fail(path: Path, why: str) -> ResultDirectoryError:
    return ResultDirectoryError(f"{path}: {why}")


def _read_member(archive: zipfile.ZipFile, info: zipfile.ZipInfo, path: Path) -> np.ndarray:
    """One ``.npy`` member, its header checked against its size before it is read."""
    name = info.filename[: -len(".npy")]
    with archive.open(info) as handle:
        try:
            version = np.lib.format.read_magic(handle)
            if version == (1, 0):
                shape, fortran, dtype = np.lib.format.read_array_header_1_0(handle)
            elif version == (2, 0):
                shape, fortran, dtype = np.lib.format.read_array_header_2_0(handle)
            else:
                raise _fail(path, f"array {name!r} has .npy format {version}, expected 1.0 or 2.0")
        except ValueError as exc:
            raise _fail(path, f"array {name!r} has no valid .npy header ({exc})") from None
        if dtype.hasobject or dtype.kind not in "biuf" or dtype.fields is not None:
            raise _fail(path, f"array {name!r} has dtype {dtype}; expected numbers")
        nbytes = math.prod(shape) * dtype.itemsize
        if nbytes != info.file_size - handle.tell():
            raise _fail(
                path,
                f"array {name!r}: its header claims shape {shape} ({nbytes} bytes) but it "
                f"holds {info.file_size - handle.tell()} bytes",
            )
        buffer = bytearray(nbytes)
        if handle.readinto(buffer) != nbytes:  # pragma: no cover - the CRC check fails first
            raise _fail(path, f"array {name!r} is truncated")
    array = np.frombuffer(buffer, dtype=dtype)
    return array.reshape(shape, order="F" if fortran else "C")


def read_arrays(path: Path) -> dict[str, np.ndarray]:
    """The arrays of a ``result.npz``, each checked before it is allocated.

    Raises:
        ResultDirectoryError: The file is not a zip archive of ``.npy`` members (a bare
            ``.npy``, truncated, corrupt), has more than `MAX_ARRAYS` members or more than
            `MAX_ARRAY_BYTES` of data, a header that disagrees with its member's size, or
            a dtype that is not a number.
    """
    with path.open("rb") as handle:
        head = handle.read(len(_NPY_MAGIC))
    if head == _NPY_MAGIC:
        raise _fail(path, "a single .npy array, not an .npz archive of the result's arrays")
    try:
        with zipfile.ZipFile(path) as archive:
            infos = archive.infolist()
            if len(infos) > MAX_ARRAYS:
                raise _fail(path, f"{len(infos)} members; a result has at most {MAX_ARRAYS}")
            total = sum(info.file_size for info in infos)
            if total > MAX_ARRAY_BYTES:
                raise _fail(path, f"{total} bytes of arrays; at most {MAX_ARRAY_BYTES} are read")
            arrays = {}
            for info in infos:
                if not info.filename.endswith(".npy") or "/" in info.filename:
                    raise _fail(path, f"member {info.filename!r} is not an array (.npy)")
                arrays[info.filename[: -len(".npy")]] = _read_member(archive, info, path)
    except ResultDirectoryError:
        raise
    except (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError) as exc:
        raise _fail(path, f"not a readable .npz archive (truncated or corrupt: {exc})") from None
    except NotImplementedError as exc:  # an unknown compression method
        raise _fail(path, f"not a readable .npz archive ({exc})") from None
    return arrays


def read_metrics(path: Path) -> dict:
    """The metrics of a ``metrics.json``: a JSON object, at most `MAX_METRICS_BYTES`.

    Raises:
        ResultDirectoryError: Too large, not UTF-8, not JSON, nested too deeply, or not an
            object.
    """
    if path.stat().st_size > MAX_METRICS_BYTES:
        raise _fail(path, f"larger than {MAX_METRICS_BYTES} bytes")
    try:
        metrics = json.loads(path.read_bytes().decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise _fail(path, f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except json.JSONDecodeError as exc:
        raise _fail(path, f"not valid JSON ({exc})") from None
    except RecursionError:
        raise _fail(path, "nested too deeply to be metrics") from None
    if not isinstance(metrics, dict):
        raise _fail(path, f"holds a JSON {type(metrics).__name__}, expected an object")
    status = metrics.get("status")
    if status is not None and status not in STATUSES:
        raise _fail(
            path, f'"status" is {str(status)[:40]!r}, none of the statuses: {", ".join(STATUSES)}'
        )
    if "t_end" in metrics and not (_is_number(metrics["t_end"]) and metrics["t_end"] >= 0):
        raise _fail(path, f'"t_end" is {metrics["t_end"]!r}, expected a time >= 0 [s]')
    errors = metrics.get("errors", [])
    if not isinstance(errors, list) or not all(isinstance(e, str) for e in errors):
        raise _fail(path, f'"errors" is {errors!r}, expected a list of names')
    violation = metrics.get("first_violation")
    if violation is not None and not (
        isinstance(violation, dict)
        and isinstance(violation.get("signal"), str)
        and all(_is_number(violation.get(k)) for k in ("t", "xi"))
    ):
        raise _fail(path, f'"first_violation" is {violation!r}, expected null or {{t, signal, xi}}')
    return metrics


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def check_arrays(arrays: dict[str, np.ndarray], errors: list[str], path: Path) -> None:
    """Raise `ResultDirectoryError` unless the arrays make one consistent result.

    Checked: ``t``, ``q``, ``p`` and ``f`` are present; ``t`` is one-dimensional, not empty,
    finite and increasing; every array shares the length of its time grid (``t``,
    ``step_t`` or ``consistent_t``, by its name), or is empty if it is not a time, state or
    reference (nothing recorded); times, states and references are finite;
    ``p`` and ``p_d`` have 3 columns, ``dq`` those of ``q``, the enveloped errors one per
    name in the metrics' ``errors``.
    """
    for name in ("t", "q", "p", "f"):
        if name not in arrays:
            raise _fail(path, f"has no array {name!r}")
    t = arrays["t"]
    if t.ndim != 1 or t.size == 0:
        raise _fail(path, f"array 't' has shape {t.shape}; expected at least one time")
    for name, array in arrays.items():
        if array.ndim == 0:
            raise _fail(path, f"array {name!r} is a scalar; expected one row per time")
        grid = next(key for prefix, key in _GRIDS if name.startswith(prefix))
        # an optional array may be empty (step_xi without a task): nothing was recorded
        empty = len(array) == 0 and name not in _FINITE
        if grid in arrays and len(array) != len(arrays[grid]) and not empty:
            raise _fail(
                path, f"array {name!r} has {len(array)} rows but {grid!r} has {len(arrays[grid])}"
            )
        if name in _FINITE and array.dtype.kind != "f":
            raise _fail(path, f"array {name!r} has dtype {array.dtype}; expected floats")
        if name in _FINITE and not np.all(np.isfinite(array)):
            raise _fail(path, f"array {name!r} holds NaN or infinite values")
    if np.any(np.diff(t) <= 0):
        raise _fail(path, "array 't' is not increasing")
    q, f = arrays["q"], arrays["f"]
    if q.ndim != 2 or q.shape[1] == 0:
        raise _fail(path, f"array 'q' has shape {q.shape}; expected (n, joints)")
    if f.ndim != 1:
        raise _fail(path, f"array 'f' has shape {f.shape}; expected (n,)")
    for name, count in {**_COLUMNS, "dq": q.shape[1]}.items():
        array = arrays.get(name)
        if array is not None and (array.ndim != 2 or array.shape[1] != count):
            raise _fail(path, f"array {name!r} has shape {array.shape}; expected (n, {count})")
    for name in _PER_ERROR:
        array = arrays.get(name)
        if array is not None and (array.ndim != 2 or array.shape[1] != len(errors)):
            raise _fail(
                path,
                f"array {name!r} has shape {array.shape}, but the metrics name "
                f"{len(errors)} enveloped errors {errors}",
            )
