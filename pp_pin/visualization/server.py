"""A meshcat server owned by pp_pin: bound to 127.0.0.1, stopped when the block ends."""

from __future__ import annotations

import os
import selectors
import signal
import subprocess
import sys
import tempfile
import time

from .._signals import deferred
from ..exceptions import VisualizationError
from ._meshcat import import_meshcat
from .recording import Command, send_commands


class MeshcatServer:
    """Context manager: start meshcat's server in its own process group; stop it on exit.

    Example:
        >>> with MeshcatServer() as server:
        ...     server.send(commands)
        ...     print(server.web_url)

    Attributes:
        zmq_url: The ZeroMQ address the server takes commands on (``tcp://127.0.0.1:...``).
        web_url: The page to open in a browser (``http://127.0.0.1:.../static/``).
    """

    def __init__(self, start_timeout: float = 30.0):
        """Prepare a server.

        Args:
            start_timeout: How long to wait for the server to print its URLs [s].
        """
        self.start_timeout = start_timeout
        self.zmq_url: str | None = None
        self.web_url: str | None = None
        self._process: subprocess.Popen | None = None
        self._socket = None

    @property
    def pid(self) -> int | None:
        """The server's process id while it runs (None before start and after stop)."""
        return None if self._process is None else self._process.pid

    def __enter__(self) -> MeshcatServer:
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    def start(self) -> None:
        """Start the server process and connect to it.

        Raises:
            VisualizationError: The server exited or printed nothing within the timeout.
        """
        import_meshcat()
        import zmq

        self._stderr = tempfile.TemporaryFile()
        self._process = subprocess.Popen(
            [sys.executable, "-u", "-m", "pp_pin.visualization._bridge"],
            stdout=subprocess.PIPE,
            stderr=self._stderr,
            stdin=subprocess.DEVNULL,
            start_new_session=True,  # its own group: a Ctrl-C of ours reaches it via stop()
        )
        try:
            urls = self._read_urls()
            self.zmq_url, self.web_url = urls["zmq_url"], urls["web_url"]
            self._socket = zmq.Context.instance().socket(zmq.REQ)
            self._socket.setsockopt(zmq.LINGER, 0)
            self._socket.connect(self.zmq_url)
        except BaseException:
            self.stop()
            raise

    def _read_urls(self) -> dict[str, str]:
        # raw reads: a buffered readline() could hold the second line while select() waits
        fd = self._process.stdout.fileno()
        text = b""
        deadline = time.monotonic() + self.start_timeout
        with selectors.DefaultSelector() as selector:
            selector.register(fd, selectors.EVENT_READ)
            while text.count(b"\n") < 2:
                remaining = deadline - time.monotonic()
                if remaining <= 0 or not selector.select(remaining):
                    raise VisualizationError(
                        f"the meshcat server printed no URL within {self.start_timeout:g} s"
                    )
                chunk = os.read(fd, 4096)
                if not chunk:
                    self._process.wait()
                    self._stderr.seek(0)
                    raise VisualizationError(
                        f"the meshcat server exited with code {self._process.returncode}: "
                        f"{self._stderr.read().decode().strip()}"
                    )
                text += chunk
        lines = dict(line.partition("=")[::2] for line in text.decode().splitlines())
        return {key: lines[key] for key in ("zmq_url", "web_url")}

    def send(self, commands: list[Command]) -> None:
        """Send recorded drawing commands to the server (browsers that connect later get them)."""
        if self._socket is None:
            raise VisualizationError("the meshcat server is not running")
        send_commands(self._socket, commands)

    def stop(self) -> None:
        """Terminate the server's process group and wait for it; safe to call twice.

        Ctrl-C, SIGTERM and SIGHUP are held back meanwhile: a second one does not leave the
        server running.
        """
        with deferred():
            self._stop()

    def _stop(self) -> None:
        if self._socket is not None:
            self._socket.close(linger=0)
            self._socket = None
        process, self._process = self._process, None
        if process is not None:
            for sig, wait in ((signal.SIGTERM, 5.0), (signal.SIGKILL, None)):
                try:
                    os.killpg(process.pid, sig)
                except ProcessLookupError:
                    break
                try:
                    process.wait(wait)
                    break
                except subprocess.TimeoutExpired:
                    continue
            process.wait()
            process.stdout.close()
        if getattr(self, "_stderr", None) is not None:
            self._stderr.close()
            self._stderr = None
