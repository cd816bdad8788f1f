"""The meshcat server process, listening on 127.0.0.1 only; run by `MeshcatServer`.

meshcat 0.3.2's ``ZMQWebSocketBridge(host=...)`` uses ``host`` for the ZeroMQ socket and
the printed URL only: its HTTP/websocket server calls tornado's ``app.listen(port)``,
which binds every interface. `LocalBridge` passes the address to ``listen``, and answers
only requests whose Host (and a websocket's Origin) is a loopback name: a page of another
site that points its name at 127.0.0.1 (DNS rebinding) sends its own name there.
"""

from __future__ import annotations

import functools
from urllib.parse import urlsplit

from .._pool import exit_with_parent
from ._meshcat import import_meshcat

HOST = "127.0.0.1"
LOOPBACK_NAMES = frozenset({"127.0.0.1", "localhost", "::1"})
"""The host names a request to the server may carry (in Host and Origin)."""


def is_loopback(netloc: str | None) -> bool:
    """Whether a Host header's or an Origin's host part names this machine's loopback."""
    if not netloc:
        return False
    host = urlsplit(netloc if "//" in netloc else f"//{netloc}").hostname
    return host in LOOPBACK_NAMES


def _bridge_class():
    import tornado.web

    zmqserver = import_meshcat().servers.zmqserver

    class LoopbackOnly:
        """A request handler that refuses a request whose Host is not a loopback name."""

        def prepare(self):
            if not is_loopback(self.request.host):
                raise tornado.web.HTTPError(403, "not a loopback host")

    class Files(LoopbackOnly, zmqserver.StaticFileHandlerNoCache):
        pass

    class Socket(LoopbackOnly, zmqserver.WebSocketHandler):
        def check_origin(self, origin: str) -> bool:
            return is_loopback(origin)

    class LocalBridge(zmqserver.ZMQWebSocketBridge):
        """meshcat's bridge, served on ``host`` only, to loopback names only."""

        def make_app(self):
            app = tornado.web.Application(
                [
                    (
                        r"/static/(.*)",
                        Files,
                        {"path": zmqserver.VIEWER_ROOT, "default_filename": zmqserver.VIEWER_HTML},
                    ),
                    (r"/", Socket, {"bridge": self}),
                ]
            )
            app.listen = functools.partial(app.listen, address=self.host)
            return app

    return LocalBridge


def main() -> None:
    """Start the bridge, print its two URLs (meshcat's format), serve until terminated."""
    exit_with_parent(code=0)
    bridge = _bridge_class()(host=HOST)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    main()
