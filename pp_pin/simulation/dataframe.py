"""A result's output grid as a pandas DataFrame, one column per named signal.

Column names: a one-dimensional array keeps its name (``f``, ``f_d``, ``penetration``,
...); a two-dimensional one has one column per component, ``NAME[COMPONENT]``:

- the tip's position and its reference, ``p[x]``, ``p[y]``, ``p[z]``, ``p_d[x]``, ...;
- each enveloped error's ``e``, ``rho``, ``xi``, ``lower`` and ``upper`` by the error's
  name (``metrics["errors"]``): ``e[x]``, ``xi[f]``, ``upper[rx]``, ...;
- the per-joint arrays (``q``, ``dq``, ``u``, ``u_command``, ``u_drive``, ``u_raw``,
  ``q_measured``, ...) by joint: ``q[shoulder_pan_joint]`` when the joint names are
  given, ``q[0]``, ``q[1]``, ... otherwise.

The index is the time ``t`` [s]. The per-step arrays (``step_*``, ``consistent_*``) are
on other time grids and are left out.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd

    from .result import SimulationResult

_PER_ERROR = ("e", "rho", "xi", "lower", "upper")
_AXES = {"p": ("x", "y", "z"), "p_d": ("x", "y", "z")}


def to_dataframe(
    result: SimulationResult, joint_names: Sequence[str] | None = None
) -> pd.DataFrame:
    """The output grid of ``result`` as a DataFrame indexed by t [s] (see the module docstring).

    Args:
        result: A simulation result.
        joint_names: The joints' names, in the order of θ, for the per-joint columns
            (default: their indices).

    Raises:
        ImportError: pandas is not installed (it is the ``examples`` extra).
        ValueError: ``joint_names`` does not have one name per joint.
    """
    try:
        import pandas as pd
    except ImportError:
        raise ImportError(
            "SimulationResult.to_dataframe needs pandas: pip install 'pp-pin[examples]' "
            "(or pip install pandas)"
        ) from None
    a = result.arrays
    joints = a["q"].shape[1]
    if joint_names is None:
        joint_names = [str(j) for j in range(joints)]
    elif len(joint_names) != joints:
        raise ValueError(
            f"joint_names must have {joints} names, one per joint, got {len(joint_names)}"
        )
    errors = list(result.metrics.get("errors", []))
    columns = {}
    for name, values in a.items():
        if name == "t" or name.startswith(("step_", "consistent_")) or len(values) != len(a["t"]):
            continue
        if values.ndim == 1:
            columns[name] = values
            continue
        if name in _PER_ERROR:
            parts = errors
        elif name in _AXES:
            parts = _AXES[name]
        elif values.shape[1] == joints:
            parts = joint_names
        else:
            parts = [str(i) for i in range(values.shape[1])]
        for i, part in enumerate(parts):
            columns[f"{name}[{part}]"] = values[:, i]
    return pd.DataFrame(columns, index=pd.Index(a["t"], name="t"))
