"""The public API: an explicit, sorted ``__all__`` and documented modules."""

from __future__ import annotations

import importlib
import pkgutil
import sys
from pathlib import Path

import pytest

import pp_pin

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

REPO = Path(__file__).resolve().parent.parent


def public_modules() -> list[str]:
    """Every module of pp_pin whose dotted name has no ``_private`` part."""
    names = ["pp_pin"]
    for info in pkgutil.walk_packages(pp_pin.__path__, prefix="pp_pin."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return sorted(names)


def test_all_is_sorted():
    assert pp_pin.__all__ == sorted(pp_pin.__all__)


def test_all_has_no_duplicates():
    duplicates = sorted({n for n in pp_pin.__all__ if pp_pin.__all__.count(n) > 1})
    assert duplicates == []


def test_every_name_in_all_resolves():
    missing = [name for name in pp_pin.__all__ if not hasattr(pp_pin, name)]
    assert missing == []


def test_version_matches_pyproject():
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    assert pp_pin.__version__ == project["version"]


def test_the_walk_finds_the_modules():
    modules = public_modules()
    assert {"pp_pin", "pp_pin.robot", "pp_pin.cli", "pp_pin.scenario"} <= set(modules)
    assert "pp_pin._urdf_check" not in modules


@pytest.mark.parametrize("name", public_modules())
def test_public_module_has_a_docstring(name):
    module = importlib.import_module(name)
    assert module.__doc__ and module.__doc__.strip(), f"{name} has no module docstring"
