"""Every script in examples/ runs, on its short horizon (--quick), and checks its own result."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).parents[1] / "examples").glob("*.py"))
# what each prints when it worked (each also asserts its own result and exits non-zero)
EXPECTED = {
    "dask_sweep": "4 runs in",
    "own_arm": "inside the envelopes True",
    "own_loop": "(inside the envelopes: True)",
    "replay_log": "largest |u - u_logged| =",
    "result_to_pandas": "101 samples; wrote",
    "tilted_plane": "inside the envelopes True",
}


def test_every_example_is_run_here():
    assert {p.stem for p in EXAMPLES} == set(EXPECTED)


def test_the_readme_links_every_example():
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    missing = [p.name for p in EXAMPLES if f"(examples/{p.name})" not in readme]
    assert not missing, missing


@pytest.mark.slow
@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_the_example_runs(path, tmp_path):
    done = subprocess.run(
        [sys.executable, str(path), "--quick"],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert EXPECTED[path.stem] in done.stdout, done.stdout
