"""A URDF's XML and kinematic tree, checked before Pinocchio parses the file.

Pinocchio trusts the tree: a joint whose child is one of its ancestors crashes
``pin.buildModelFromUrdf`` (a segmentation fault), a joint from a link to itself or a
chain whose last child is the root link give a model with silently missing joints. The
file is read here first, bounded in size, with no DTD (hence no entity expansion and no
external entity), and its links and joints must form one tree.
"""

from __future__ import annotations

import contextlib
import os
import re
import sys
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from xml.etree import ElementTree
from xml.parsers import expat

from .exceptions import RobotModelError

MAX_URDF_BYTES = 64 * 2**20
"""The largest URDF file read [bytes] (arms' URDFs are well under 1 MiB)."""
MAX_LINKS = 1000
"""The most links (and joints) a URDF may have."""
JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
"""The joint types of the URDF specification."""
_LISTED = 12  # names listed in a message, at most


def _names(names: Iterable[str]) -> str:
    names = sorted(names)
    shown = ", ".join(repr(n) for n in names[:_LISTED])
    return shown + (f", ... ({len(names)} in all)" if len(names) > _LISTED else "")


def _refuse_dtd(*_args) -> None:
    raise RobotModelError("it declares a DTD (<!DOCTYPE> or <!ENTITY>)")


def read_urdf(path: Path) -> ElementTree.Element:
    """The ``<robot>`` element of the URDF at ``path``, read safely.

    Raises:
        RobotModelError: The file is larger than `MAX_URDF_BYTES`, declares a DTD (entities
            are never expanded: no entity bomb, no external entity), is not well-formed XML
            in its declared encoding, or its root is not ``<robot>``.
    """
    try:
        size = path.stat().st_size
        if size > MAX_URDF_BYTES:
            raise RobotModelError(
                f"{path}: {size} bytes; a URDF may have at most {MAX_URDF_BYTES} bytes"
            )
        data = path.read_bytes()
    except OSError as exc:
        raise RobotModelError(f"{path}: cannot be read ({exc.strerror})") from None
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):  # UTF-16 byte-order marks
        raise RobotModelError(
            f"{path}: UTF-16 text; Pinocchio's URDF parser (urdfdom) reads UTF-8 only: save "
            "the file as UTF-8"
        )
    declared = re.match(rb"(\xef\xbb\xbf)?<\?xml[^>]*encoding=", data)
    if not declared:
        try:
            data.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise RobotModelError(
                f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start}) and no other "
                "encoding declared"
            ) from None
    # a first pass with handlers that stop at any DTD, before anything is expanded
    scanner = expat.ParserCreate()
    scanner.StartDoctypeDeclHandler = _refuse_dtd
    scanner.EntityDeclHandler = _refuse_dtd
    try:
        scanner.Parse(data, True)
    except RobotModelError as exc:
        raise RobotModelError(f"{path}: not accepted: {exc}; a URDF needs none") from None
    except (expat.ExpatError, ValueError, LookupError) as exc:  # LookupError: unknown encoding
        raise RobotModelError(f"{path}: not valid XML ({exc})") from None
    try:
        root = ElementTree.fromstring(data)
    except (ElementTree.ParseError, ValueError, LookupError) as exc:  # pragma: no cover
        raise RobotModelError(f"{path}: not valid XML ({exc})") from None
    if root.tag != "robot":
        raise RobotModelError(f"{path}: root element is <{root.tag}>, expected <robot>")
    return root


def check_tree(root: ElementTree.Element, path: Path) -> None:
    """Raise `RobotModelError` unless the links and joints of ``root`` form one tree.

    Checked: at least one link and at most `MAX_LINKS`; every link and joint has a name,
    no name twice; every joint has a known type and a parent and a child link that exist;
    no joint connects a link to itself; no link is the child of two joints; exactly one
    root link; no loop (a joint whose child is one of its ancestors).
    """
    links = root.findall("link")  # direct children: <transmission> holds <joint> too
    joints = root.findall("joint")
    if not links:
        raise RobotModelError(f"{path}: the URDF defines no <link>")
    for kind, elements in (("link", links), ("joint", joints)):
        if len(elements) > MAX_LINKS:
            raise RobotModelError(
                f"{path}: {len(elements)} <{kind}> elements; at most {MAX_LINKS} are supported"
            )
    link_names = _unique_names(links, "link", path)
    _unique_names(joints, "joint", path)
    parent_of: dict[str, tuple[str, str]] = {}  # child link -> (joint, parent link)
    for joint in joints:
        name = joint.get("name")
        kind = joint.get("type")
        if kind not in JOINT_TYPES:
            raise RobotModelError(
                f"{path}: joint {name!r} has type {kind!r}; valid: {', '.join(JOINT_TYPES)}"
            )
        parent, child = (_joint_link(joint, role, link_names, path) for role in ("parent", "child"))
        if parent == child:
            raise RobotModelError(f"{path}: joint {name!r} connects link {parent!r} to itself")
        if child in parent_of:
            raise RobotModelError(
                f"{path}: link {child!r} is the child of two joints, {parent_of[child][0]!r} "
                f"and {name!r}; in a URDF each link has at most one parent joint (a tree)"
            )
        parent_of[child] = (name, parent)
    roots = [link for link in link_names if link not in parent_of]
    if len(roots) > 1:
        raise RobotModelError(
            f"{path}: {len(roots)} root links ({_names(roots)}); a URDF is one tree with one "
            "root link: connect the others by joints"
        )
    reached = set(roots)
    for link in link_names:  # every link must lead up to the root
        chain: list[str] = []
        while link not in reached:
            if link in chain:
                loop = chain[chain.index(link) :]
                joints_on_loop = " -> ".join(repr(parent_of[c][0]) for c in reversed(loop))
                raise RobotModelError(
                    f"{path}: the joints {joints_on_loop} form a loop (link {link!r} is its "
                    "own ancestor); a URDF is a tree"
                )
            chain.append(link)
            link = parent_of[link][1]
        reached.update(chain)


def _unique_names(elements: list[ElementTree.Element], kind: str, path: Path) -> list[str]:
    names: list[str] = []
    seen: set[str] = set()
    for number, element in enumerate(elements, start=1):
        name = element.get("name")
        if not name:
            raise RobotModelError(f"{path}: <{kind}> number {number} has no name")
        if name in seen:
            raise RobotModelError(f"{path}: {kind} name {name!r} is used twice")
        seen.add(name)
        names.append(name)
    return names


def _joint_link(joint: ElementTree.Element, role: str, links: list[str], path: Path) -> str:
    element = joint.find(role)
    link = None if element is None else element.get("link")
    if not link:
        raise RobotModelError(f'{path}: joint {joint.get("name")!r} has no <{role} link="...">')
    if link not in links:
        raise RobotModelError(
            f"{path}: joint {joint.get('name')!r}: {role} link {link!r} is not defined; the "
            f"links are {_names(links)}"
        )
    return link


def resolve_mesh(filename: str, package_dirs: Iterable[str]) -> Path | None:
    """The file Pinocchio reads for a mesh ``filename``, or None if there is none.

    Pinocchio's rule (``retrieveResourcePath``): ``package://`` and ``model://`` paths, and
    relative paths, are looked up under each package folder in turn (then those of
    ``ROS_PACKAGE_PATH``); ``file://`` and absolute paths are taken as they are.
    """
    scheme, separator, rest = filename.partition("://")
    if separator and scheme == "file":
        candidates = [Path(rest)]
    elif separator and scheme in ("package", "model") or not Path(filename).is_absolute():
        relative = rest if separator else filename
        folders = [*package_dirs, *os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)]
        candidates = [Path(f) / relative for f in folders if f]
    elif separator:
        return None
    else:
        candidates = [Path(filename)]
    return next((c for c in candidates if c.is_file()), None)


def check_meshes(root: ElementTree.Element, path: Path, package_dirs: Iterable[str]) -> None:
    """Raise `RobotModelError` for a visual or collision mesh whose file does not exist."""
    package_dirs = list(package_dirs)
    for link in root.findall("link"):
        for kind in ("visual", "collision"):
            for mesh in link.findall(f"{kind}/geometry/mesh"):
                filename = mesh.get("filename") or ""
                if resolve_mesh(filename, package_dirs) is not None:
                    continue
                scheme, separator, _ = filename.partition("://")
                if separator and scheme not in ("file", "package", "model"):
                    why = f"the scheme {scheme}:// is not supported (package://, file:// or a path)"
                elif (separator and scheme == "file") or Path(filename).is_absolute():
                    why = "no such file"
                else:
                    why = f"no such file under {', '.join(package_dirs)}"
                raise RobotModelError(
                    f"{path}: link {link.get('name')!r} <{kind}> mesh {filename!r}: {why}"
                )


@contextlib.contextmanager
def _native_stderr(lines: list[str]) -> Iterator[None]:
    """Collect what native code writes on file descriptor 2 into ``lines``."""
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with tempfile.TemporaryFile() as capture:
            os.dup2(capture.fileno(), 2)
            try:
                yield
            finally:
                os.dup2(saved, 2)
                capture.seek(0)
                lines.extend(capture.read().decode(errors="replace").splitlines())
    finally:
        os.close(saved)


def build_model(path: Path):
    """``pin.buildModelFromUrdf(path)``, refused when urdfdom reports an error.

    urdfdom writes why it rejects an element on the C stderr; Pinocchio then raises only
    "does not contain a valid URDF model", or even builds a model without that element
    (an unparsable ``<visual>``). The first error line goes into the message.

    Raises:
        RobotModelError: Pinocchio cannot build the model, or urdfdom reported an error.
    """
    import pinocchio as pin

    lines: list[str] = []
    failure = None
    try:
        with _native_stderr(lines):
            model = pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as exc:
        failure = str(exc)
    errors = [re.sub(r"^Error:\s*", "", line).strip() for line in lines if "Error:" in line]
    if errors or failure is not None:
        why = f"urdfdom: {errors[0]}" if errors else failure
        raise RobotModelError(f"Pinocchio cannot build a model from {path}: {why}")
    if lines:  # warnings: not hidden
        print("\n".join(lines), file=sys.stderr)
    return model
