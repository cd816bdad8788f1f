"""Draw a `Replay` with meshcat: robot, plane, paths, force arrow and the animation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ._meshcat import import_meshcat
from .recording import RecordingWindow
from .replay import Replay, frame_indices

ROBOT = "robot"
PLANE = "plane"
DESIRED_PATH = "desired_path"
TIP_TRACE = "tip_trace"
FORCE = "force"
PLANE_COLOR = 0x4A90D9  # [0xRRGGBB]
DESIRED_COLOR = 0x2CA02C
TRACE_COLOR = 0xD62728
FORCE_COLOR = 0xFFB000
PLANE_THICKNESS = 0.005  # [m]
ARROW_RADIUS = 0.004  # [m]
ARROW_LENGTH = 0.15  # length of the arrow at the largest recorded force [m]
DESIRED_POINT_SIZE = 0.025  # [m] the desired path is drawn as points: lines are 1 px in WebGL
DESIRED_LIFT = 0.004  # [m] the desired path is drawn this far out of the surface, over the trace
DESIRED_POINTS = 600  # at most this many points of the desired path


def record_scene(replay: Replay, fps: float = 30.0) -> RecordingWindow:
    """Record the whole scene, animation included, as meshcat commands.

    The animation runs in simulated time: frame k shows the sample nearest to k / fps.
    Tracks whose value never changes are not animated (their pose is set once): meshcat
    0.3.2's animation export is reported to zero such tracks.

    Args:
        replay: What to draw.
        fps: Animation frames per simulated second (fewer frames, smaller file).
    """
    meshcat = import_meshcat()
    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    indices = frame_indices(replay.t, fps)
    tracks: Tracks = {}
    robot_points = _draw_robot(vis, replay, indices, tracks)
    if replay.plane is not None:
        _draw_plane(vis, replay)
        _draw_force(vis, replay, indices, tracks)
    _draw_paths(vis, replay)
    vis.set_animation(animation(vis, tracks, fps), play=True, repetitions=1)
    # meshcat's grid lies at z = 0, far from most arms' task: a band at the horizon
    vis["/Grid"].set_property("visible", False)
    _frame_camera(vis, np.concatenate([robot_points, replay.p, replay.p_d]))
    return window


def _draw_paths(vis, replay: Replay) -> None:
    """The tip's trace (a line) and the desired path as points, lifted out of the surface.

    The path lies in the plane and the trace on it: drawn as lines, the trace hides the
    path. Points of `DESIRED_POINT_SIZE` [m], `DESIRED_LIFT` [m] out of the surface, stay
    visible beside and over the trace.
    """
    g = import_meshcat().geometry
    trace = g.PointsGeometry(np.ascontiguousarray(replay.p.T, dtype=np.float32))
    vis[TIP_TRACE].set_object(g.Line(trace, g.LineBasicMaterial(color=TRACE_COLOR)))
    step = max(1, len(replay.p_d) // DESIRED_POINTS)
    desired = replay.p_d[::step]
    if replay.plane is not None:
        desired = desired - replay.plane.normal * DESIRED_LIFT  # the normal points inward
    rgb = np.array([(DESIRED_COLOR >> 16) & 255, (DESIRED_COLOR >> 8) & 255, DESIRED_COLOR & 255])
    colours = np.tile(rgb[:, None] / 255.0, (1, desired.shape[0])).astype(np.float32)
    points = g.PointsGeometry(np.ascontiguousarray(desired.T, dtype=np.float32), color=colours)
    material = g.PointsMaterial(size=DESIRED_POINT_SIZE, color=DESIRED_COLOR)
    vis[DESIRED_PATH].set_object(g.Points(points, material))


def _frame_camera(vis, points: np.ndarray) -> None:
    """Centre the scene on ``points`` (arm, paths) and look at it from the front right.

    meshcat 0.3 orbits the world origin and has no command to move that target: the
    scene (``/meshcat``) and the world axes are shifted so that the middle of the points'
    bounding box is at the origin instead. The camera stands 1.2 × the box's diagonal
    away [m], so that arm, plane and paths are in view.
    """
    low, high = points.min(axis=0), points.max(axis=0)
    shift = np.eye(4)
    shift[:3, 3] = -(low + high) / 2
    vis.set_transform(shift)  # /meshcat
    vis["/Axes"].set_transform(shift)
    direction = np.array([1.0, -0.8, 0.6]) / np.linalg.norm([1.0, -0.8, 0.6])
    x, y, z = 1.2 * max(float(np.linalg.norm(high - low)), 0.3) * direction
    vis["/Cameras/default/rotated/<object>"].set_property("position", [x, z, -y])


Tracks = dict  # node path -> {property: [value per frame]}


def animation(vis, tracks: Tracks, fps: float):
    """A meshcat animation of the tracks that change; constant tracks are left out.

    Args:
        vis: The visualizer the node paths are relative to.
        tracks: Node path → {``"position"`` | ``"quaternion"`` | ``"scale"``: one value per
            frame}.
        fps: Frames per second of the animation.
    """
    meshcat = import_meshcat()
    anim = meshcat.animation.Animation(default_framerate=fps)
    for node, properties in tracks.items():
        for prop, values in properties.items():
            array = np.asarray(values, dtype=float)
            if np.all(array == array[0]):
                continue
            jstype = "quaternion" if prop == "quaternion" else "vector3"
            for frame, value in enumerate(array.tolist()):
                with anim.at_frame(vis, frame) as at:
                    at[node].set_property(prop, jstype, value)
    return anim


def _pose_track(poses: list[np.ndarray]) -> dict[str, list]:
    js = import_meshcat().animation
    return {
        "position": [js.js_position(T) for T in poses],
        "quaternion": [js.js_quaternion(T) for T in poses],
    }


def _draw_robot(vis, replay: Replay, indices: np.ndarray, tracks: Tracks) -> float:
    """Draw the arm's geometry at the first frame and add its tracks.

    Returns:
        The positions of its geometry objects over the frames [m], one row each.
    """
    from pinocchio.visualize import MeshcatVisualizer

    viz = MeshcatVisualizer(replay.model, None, replay.geometry)
    viz.initViewer(viewer=vis)
    viz.loadViewerModel(rootNodeName=ROBOT)
    data, geom_data = replay.model.createData(), replay.geometry.createData()
    objects = replay.geometry.geometryObjects
    poses: list[list[np.ndarray]] = [[] for _ in objects]
    for i in indices:
        pin.forwardKinematics(replay.model, data, replay.q[i])
        pin.updateGeometryPlacements(replay.model, data, replay.geometry, geom_data)
        for k in range(len(objects)):
            poses[k].append(geom_data.oMg[k].homogeneous)
    for obj, frames in zip(objects, poses):
        node = viz.getViewerNodeName(obj, pin.GeometryType.VISUAL)
        first = frames[0].copy()
        first[:3, :3] = first[:3, :3] * np.asarray(obj.meshScale)[None, :]  # as pinocchio does
        vis[node].set_transform(first)
        tracks[node] = _pose_track(frames)
    return np.array([T[:3, 3] for frames in poses for T in frames] or [[0.0, 0.0, 0.0]])


def _draw_plane(vis, replay: Replay) -> None:
    """A square patch of the plane under the paths, its top face on the plane."""
    g = import_meshcat().geometry
    plane = replay.plane
    points = np.concatenate([replay.p_d, replay.p])
    centre = points.mean(axis=0)
    centre = centre - plane.normal * plane.signed_distance(centre)
    side = max(0.3, 3.0 * float(np.max(np.abs((points - centre) @ plane.basis))))
    vis[PLANE].set_object(
        g.Box([side, side, PLANE_THICKNESS]), g.MeshLambertMaterial(color=PLANE_COLOR)
    )
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([plane.basis, -plane.normal])
    pose[:3, 3] = centre + plane.normal * (PLANE_THICKNESS / 2)
    vis[PLANE].set_transform(pose)


def _draw_force(vis, replay: Replay, indices: np.ndarray, tracks: Tracks) -> None:
    """An arrow from the tip along −n (the force on the tip), ARROW_LENGTH at the peak force."""
    peak = float(np.max(replay.f))
    if not peak > 0:
        return
    g = import_meshcat().geometry
    n = replay.plane.normal
    rotation = np.column_stack(
        [replay.plane.basis[:, 0], -n, np.cross(replay.plane.basis[:, 0], -n)]
    )
    material = g.MeshLambertMaterial(color=FORCE_COLOR)
    head = 4 * ARROW_RADIUS
    cone = g.Cylinder(head, radiusTop=0.0, radiusBottom=2.5 * ARROW_RADIUS)
    # the cylinders are centred on their y axis: shift them to start at their node
    for node, geometry, offset in (
        (vis[FORCE]["shaft"]["cylinder"], g.Cylinder(1.0, ARROW_RADIUS), 0.5),
        (vis[FORCE]["head"]["cone"], cone, head / 2),
    ):
        node.set_object(geometry, material)
        shift = np.eye(4)
        shift[1, 3] = offset
        node.set_transform(shift)
    lengths = ARROW_LENGTH * np.clip(replay.f[indices], 0.0, None) / peak
    lengths = np.maximum(lengths, 1e-4)  # a zero scale makes three.js matrices singular
    base, tips = [], []
    for i, length in zip(indices, lengths):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = rotation, replay.p[i]
        base.append(T)
        T = T.copy()
        T[:3, 3] = replay.p[i] - n * length
        tips.append(T)
    vis[FORCE]["shaft"].set_transform(base[0] @ np.diag([1.0, lengths[0], 1.0, 1.0]))
    vis[FORCE]["head"].set_transform(tips[0])
    tracks[f"{FORCE}/shaft"] = {**_pose_track(base), "scale": [[1.0, s, 1.0] for s in lengths]}
    tracks[f"{FORCE}/head"] = _pose_track(tips)
