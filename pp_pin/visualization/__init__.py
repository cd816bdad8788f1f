"""Replays of result directories in the browser with meshcat: live and as one HTML file.

Importing pp_pin does not import this package; it needs the ``viz`` extra (meshcat).
"""

from ._meshcat import import_meshcat

import_meshcat()  # first: without meshcat, an ImportError that names the extra

from .offline import static_html  # noqa: E402
from .recording import Command, RecordingWindow  # noqa: E402
from .replay import GEOMETRIES, SCENARIO_FILE, Replay, frame_indices, load_replay  # noqa: E402
from .scene import record_scene  # noqa: E402
from .server import MeshcatServer  # noqa: E402

__all__ = [
    "GEOMETRIES",
    "SCENARIO_FILE",
    "Command",
    "MeshcatServer",
    "RecordingWindow",
    "Replay",
    "frame_indices",
    "load_replay",
    "record_scene",
    "static_html",
]
