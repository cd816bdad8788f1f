"""The one place that imports meshcat: lazily, quietly, with an error naming the extra."""

from __future__ import annotations

import warnings


def import_meshcat():
    """Import and return the ``meshcat`` package.

    meshcat 0.3.2 imports ``zmq.eventloop.ioloop``, which pyzmq ≥ 17 deprecates with a
    warning at import; it is harmless and silenced here only.

    Raises:
        ImportError: meshcat is not installed; names the extra that installs it.
    """
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings(
                "ignore", "zmq.eventloop.ioloop is deprecated", DeprecationWarning
            )
            import meshcat
            import meshcat.animation
            import meshcat.geometry
            import meshcat.servers.zmqserver
    except ImportError as exc:
        raise ImportError("pp_pin.visualization needs meshcat: pip install 'pp-pin[viz]'") from exc
    return meshcat
