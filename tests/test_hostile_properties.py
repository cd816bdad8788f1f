"""Property-based hostile input (hypothesis): mutated URDFs and mutated result files.

Every outcome is either a loaded robot (a result) or a `PPPinError` whose one-line message
names the file, never another exception and never a crash. URDFs are loaded in a separate
process, so that a crash in Pinocchio would fail the test with its input instead of
killing the test run. The settings are derandomized (the same examples on every run) and
bounded (no deadline, a modest number of examples).
"""

from __future__ import annotations

import hashlib
import io
import json
import multiprocessing
import shutil
import traceback
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from urdf_mutations import TIP, mutated_urdfs

from pp_pin._output_dir import OutputDirectory
from pp_pin.cli import main
from pp_pin.exceptions import PPPinError
from pp_pin.simulation import SimulationResult

SETTINGS = settings(
    max_examples=150,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def load(path: str) -> tuple:
    """In the worker process: ("loaded", nq, nv), ("refused", message) or ("other", trace)."""
    import logging

    from pp_pin import load_robot

    logging.disable(logging.WARNING)  # mimic warnings: not what is tested
    try:
        robot = load_robot(path, TIP)
    except PPPinError as exc:
        return ("refused", str(exc))
    except Exception:
        return ("other", traceback.format_exc())
    return ("loaded", robot.nq, robot.nv)


class Worker:
    """One spawned process that loads URDFs; a new one after a crash."""

    def __init__(self):
        self.pool: ProcessPoolExecutor | None = None

    def __call__(self, path: str) -> tuple:
        if self.pool is None:
            self.pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"))
        try:
            return self.pool.submit(load, path).result()
        except BrokenProcessPool:
            self.close()
            return ("crashed",)

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown()
            self.pool = None


@pytest.fixture(scope="module")
def worker():
    worker = Worker()
    yield worker
    worker.close()


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("mutated")


@SETTINGS
@given(data=mutated_urdfs())
def test_a_mutated_urdf_loads_or_is_refused_with_a_message(worker, folder, data):
    path = folder / f"{hashlib.sha256(data).hexdigest()[:16]}.urdf"
    path.write_bytes(data)
    outcome = worker(str(path))
    assert outcome[0] in ("loaded", "refused"), outcome
    if outcome[0] == "refused":
        message = outcome[1]
        assert str(path) in message and "\n" not in message, message
    else:
        assert outcome[1] == outcome[2] >= 1


# --- result files ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def paper_result(tmp_path_factory):
    out = tmp_path_factory.mktemp("property") / "paper"
    assert main(["run", "paper", "--out", str(out), "--horizon", "0.05", "--no-figures"]) == 0
    return out


@st.composite
def corrupted(draw, data: bytes) -> bytes:
    """``data`` with bytes flipped, inserted or cut."""
    kind = draw(st.sampled_from(["flip", "insert", "cut", "truncate"]))
    at = draw(st.integers(0, len(data) - 1))
    if kind == "flip":
        return data[:at] + bytes([data[at] ^ draw(st.integers(1, 255))]) + data[at + 1 :]
    if kind == "insert":
        return data[:at] + draw(st.binary(min_size=1, max_size=16)) + data[at:]
    if kind == "cut":
        return data[:at] + data[at + draw(st.integers(1, 64)) :]
    return data[:at]


def npz_bytes(result: SimulationResult, **changes) -> bytes:
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **{**result.arrays, **changes})
    return buffer.getvalue()


@SETTINGS
@given(data=st.data())
def test_a_corrupted_result_loads_or_is_refused_with_a_message(paper_result, folder, data):
    original = SimulationResult.load(paper_result)
    name = data.draw(st.sampled_from(["result.npz", "metrics.json"]))
    source = (paper_result / name).read_bytes()
    if name == "result.npz" and data.draw(st.booleans()):
        # a value changed inside an array (valid archive), or a whole array dropped
        key = data.draw(st.sampled_from(sorted(original.arrays)))
        value = data.draw(st.sampled_from([np.nan, np.inf, -1e308, 0.0]))
        changed = original.arrays[key].astype(float).copy()
        if changed.size:
            changed.flat[data.draw(st.integers(0, changed.size - 1))] = value
        source = npz_bytes(original, **{key: changed})
    else:
        source = data.draw(corrupted(source))
    copy = folder / f"result-{hashlib.sha256(source).hexdigest()[:16]}"
    shutil.rmtree(copy, ignore_errors=True)
    shutil.copytree(paper_result, copy)
    with OutputDirectory(copy).transaction(replaces={name}) as staging:  # a consistent manifest
        (staging / name).write_bytes(source)
    try:
        result = SimulationResult.load(copy)
    except PPPinError as exc:  # names the file (the arrays may disagree with the metrics)
        assert f"{copy}/" in str(exc) and "\n" not in str(exc), str(exc)
        return
    assert np.all(np.isfinite(result["t"])) and np.all(np.diff(result["t"]) > 0)
    assert all(len(a) == len(result["t"]) for k, a in result.arrays.items() if k in ("q", "p"))
    assert isinstance(result.metrics, dict)
    json.dumps(result.metrics)
