"""Locations of the data files that ship with pp_pin (URDFs, bundled scenarios)."""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def urdf_dir() -> Path:
    """The folder of bundled URDFs: inside the wheel, or ``urdf/`` of a source checkout."""
    installed = _PACKAGE / "urdf"
    return installed if installed.is_dir() else _PACKAGE.parent / "urdf"


def scenario_dir() -> Path:
    """The folder of bundled scenario files."""
    return _PACKAGE / "scenarios"
