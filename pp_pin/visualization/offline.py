"""A self-contained HTML file that replays a recorded meshcat scene with no server."""

from __future__ import annotations

import base64
import gzip
import struct
from pathlib import Path

from ._meshcat import import_meshcat
from .recording import Command

# meshcat's static_html() embeds every command as a separate fetch() of a data: URL; those
# resolve in any order (an animation may arrive before its object) and as uncompressed
# base64. Here the commands are one gzip stream, decoded and applied in order.
_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>body {{ margin: 0; }} #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style></head>
<body>
<div id="meshcat-pane"></div>
<script>{viewer_js}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(async function () {{
  const packed = Uint8Array.from(atob("{commands}"), (c) => c.charCodeAt(0));
  const stream = new Blob([packed]).stream().pipeThrough(new DecompressionStream("gzip"));
  const bytes = new Uint8Array(await new Response(stream).arrayBuffer());
  const view = new DataView(bytes.buffer);
  for (let offset = 0; offset < bytes.length; ) {{
    const length = view.getUint32(offset);
    viewer.handle_command_bytearray(bytes.slice(offset + 4, offset + 4 + length));
    offset += 4 + length;
  }}
  window.ppPinReady = true;
}})();
</script>
</body>
</html>
"""


def viewer_javascript() -> str:
    """Meshcat's bundled viewer (three.js included), as shipped with the meshcat package."""
    meshcat = import_meshcat()
    return (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text()


def static_html(commands: list[Command], title: str = "pp_pin replay") -> str:
    """One HTML page holding the viewer and the scene; opens offline in any WebGL browser.

    Args:
        commands: Recorded drawing commands (see `pp_pin.visualization.recording`).
        title: The page title.

    Returns:
        The HTML text (no external resources). ``window.ppPinReady`` becomes true once
        every command is applied.
    """
    stream = b"".join(struct.pack(">I", len(c.data)) + c.data for c in commands)
    packed = base64.b64encode(gzip.compress(stream, compresslevel=9, mtime=0)).decode()
    viewer_js = viewer_javascript().replace("</script", "<\\/script")
    return _PAGE.format(title=title, viewer_js=viewer_js, commands=packed)
