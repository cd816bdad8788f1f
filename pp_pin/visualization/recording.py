"""A meshcat window that records the drawing commands instead of sending them."""

from __future__ import annotations

from typing import NamedTuple

import umsgpack


class Command(NamedTuple):
    """One meshcat command as the server receives it (three ZeroMQ frames).

    Attributes:
        type: ``set_object``, ``set_transform``, ``set_property``, ``set_animation`` or
            ``delete``.
        path: The scene-tree path, ``/meshcat/...``.
        data: The msgpack-encoded command.
    """

    type: str
    path: str
    data: bytes


class RecordingWindow:
    """Stands in for meshcat's ``ViewerWindow``: ``Visualizer(window=RecordingWindow())``.

    The same recording is sent to a live server (`send_commands`) and embedded in the
    offline HTML (`pp_pin.visualization.offline.static_html`), so both show one scene.

    Attributes:
        commands: The commands in the order they were issued.
    """

    def __init__(self) -> None:
        self.commands: list[Command] = []

    def send(self, command) -> None:
        """Record a meshcat command object (anything with ``lower()``)."""
        lowered = command.lower()
        self.commands.append(Command(lowered["type"], lowered["path"], umsgpack.packb(lowered)))

    def get_image(self):
        """Refused: there is no browser behind a recording (meshcat would block forever)."""
        raise RuntimeError("a RecordingWindow has no browser to capture an image from")


def send_commands(zmq_socket, commands: list[Command]) -> None:
    """Send recorded commands to a meshcat server over its ZeroMQ REQ socket.

    Raises:
        RuntimeError: The server answered a command with an error.
    """
    for command in commands:
        zmq_socket.send_multipart([command.type.encode(), command.path.encode(), command.data])
        reply = zmq_socket.recv()
        if reply != b"ok":
            raise RuntimeError(f"meshcat server refused {command.type} {command.path}: {reply!r}")
