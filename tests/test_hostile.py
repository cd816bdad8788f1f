"""Hostile input through ``pp-pin``: each case one mistake, its exit code and exact message.

URDF defects (graph, meshes, limits, XML safety, encodings), corrupt or inconsistent result
directories, output directories that are not pp-pin's, and out-of-range arguments. The
cases run ``pp_pin.cli.main`` in this process (the URDF pre-check keeps Pinocchio from
crashing on any of them); stderr's last line is compared verbatim, with ``{tmp}`` standing
for the case's temporary folder and ``{paper_urdf}`` for the bundled paper arm.
"""

from __future__ import annotations

import io
import json
import math
import os
import re
import shutil
import stat
import subprocess
import sys
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from pp_pin import _urdf_graph
from pp_pin._manifest import MANIFEST
from pp_pin._output_dir import OutputDirectory
from pp_pin._resources import urdf_dir
from pp_pin._text import read_toml
from pp_pin.cli import main
from pp_pin.exceptions import PPPinError
from pp_pin.simulation import Simulator
from pp_pin.simulation.sampled import SampledSimulator
from pp_pin.simulation.verdict import STATUSES

PAPER_URDF = urdf_dir() / "paper_arm.urdf"
CASES: dict[str, tuple[Callable[[Path], list[str]], int, str]] = {}


def case(code: int, message: str):
    """Register a hostile case: its builder returns the arguments of ``pp-pin``."""

    def register(build: Callable[[Path], list[str]]):
        assert build.__name__ not in CASES
        CASES[build.__name__] = (build, code, message)
        return build

    return register


def cli(capsys, args: list[str]) -> tuple[int, str]:
    """Exit code and stderr of ``pp-pin ARGS`` run in this process."""
    try:
        code = main(args)
    except SystemExit as exit:  # argparse
        code = exit.code
    return code, capsys.readouterr().err


# --- URDF --------------------------------------------------------------------------------------


def urdf(tmp: Path, old: str, new: str, data: bytes | None = None) -> Path:
    """The paper arm's URDF with ``old`` replaced by ``new`` (or the bytes ``data``)."""
    text = PAPER_URDF.read_text()
    assert old in text
    path = tmp / "arm.urdf"
    path.write_bytes(data if data is not None else text.replace(old, new, 1).encode())
    return path


def run_urdf(tmp: Path, path: Path, *more: str) -> list[str]:
    return [
        "run",
        "paper",
        "--set",
        f"robot.urdf={json.dumps(str(path))}",
        *more,
        "--out",
        str(tmp / "out"),
    ]


def edited(old: str, new: str) -> Callable[[Path], list[str]]:
    return lambda tmp: run_urdf(tmp, urdf(tmp, old, new))


ROBOT = "pp-pin: error: robot: {tmp}/arm.urdf: "
LIMIT = (
    '<limit effort="1000.0" velocity="10.0" lower="-3.141592653589793" upper="3.141592653589793" />'
)
LINKS = "'base', 'fingertip', 'forearm', 'turret', 'upper_arm'"
LOOP_JOINT = (
    '<joint name="loop" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
    '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
)


@case(
    2,
    ROBOT + '<origin xyz="0.0 0.0 1e300">: an offset beyond 1000 m is no arm\'s (valid: |x|, |y|, '
    "|z| <= 1000)",
)
def urdf_link_offset_of_1e300_m(tmp):
    return edited('<origin xyz="0.0 0.0 0.4"', '<origin xyz="0.0 0.0 1e300"')(tmp)


@case(
    2,
    ROBOT + "UTF-16 text; Pinocchio's URDF parser (urdfdom) reads UTF-8 only: save the file as "
    "UTF-8",
)
def urdf_saved_as_utf16(tmp):
    return run_urdf(tmp, urdf(tmp, "<robot", "<robot", PAPER_URDF.read_text().encode("utf-16")))


@case(
    2,
    "pp-pin: error: robot.urdf: URDF file '{tmp}/arm.urdf' is a directory: give a .urdf file",
)
def urdf_path_is_a_directory(tmp):
    (tmp / "arm.urdf").mkdir()
    return run_urdf(tmp, tmp / "arm.urdf")


@case(
    2,
    ROBOT + "the joints 'turret_joint' -> 'shoulder_joint' -> 'elbow_joint' -> "
    "'fingertip_joint' form a loop (link 'base' is its own ancestor); a URDF is a tree",
)
def urdf_last_joint_child_is_the_root(tmp):
    return edited('<child link="fingertip" />', '<child link="base" />')(tmp)


@case(
    2,
    ROBOT + "link 'upper_arm' is the child of two joints, 'shoulder_joint' and 'loop'; "
    "in a URDF each link has at most one parent joint (a tree)",
)
def urdf_joint_back_to_an_ancestor(tmp):
    return edited("</robot>", LOOP_JOINT.format(parent="fingertip", child="upper_arm"))(tmp)


@case(
    2,
    ROBOT + "the joints 'loop' -> 'loop2' form a loop (link 'x' is its own ancestor); "
    "a URDF is a tree",
)
def urdf_loop_detached_from_the_tree(tmp):
    loop = LOOP_JOINT.format(parent="x", child="y").replace("</robot>", "")
    back = LOOP_JOINT.format(parent="y", child="x").replace('name="loop"', 'name="loop2"')
    return edited("</robot>", '<link name="x"/><link name="y"/>' + loop + back)(tmp)


@case(2, ROBOT + "joint 'turret_joint' connects link 'base' to itself")
def urdf_joint_from_a_link_to_itself(tmp):
    return edited('<child link="turret" />', '<child link="base" />')(tmp)


@case(
    2,
    ROBOT + "2 root links ('base', 'spare'); a URDF is one tree with one root link: "
    "connect the others by joints",
)
def urdf_two_root_links(tmp):
    return edited("</robot>", '<link name="spare"/></robot>')(tmp)


@case(2, ROBOT + "link name 'turret' is used twice")
def urdf_duplicate_link_name(tmp):
    return edited('<link name="fingertip">', '<link name="turret">')(tmp)


@case(2, ROBOT + "joint name 'turret_joint' is used twice")
def urdf_duplicate_joint_name(tmp):
    return edited('<joint name="elbow_joint"', '<joint name="turret_joint"')(tmp)


@case(
    2, ROBOT + "joint 'elbow_joint': child link 'fore_arm' is not defined; the links are " + LINKS
)
def urdf_child_link_misspelled(tmp):
    return edited('<child link="forearm" />', '<child link="fore_arm" />')(tmp)


@case(2, ROBOT + "joint 'turret_joint' has no <parent link=\"...\">")
def urdf_joint_without_parent(tmp):
    return edited('<parent link="base" />', "")(tmp)


@case(
    2,
    ROBOT + "joint 'turret_joint' has type 'revolut'; valid: revolute, continuous, "
    "prismatic, fixed, floating, planar",
)
def urdf_unknown_joint_type(tmp):
    return edited('type="revolute"', 'type="revolut"')(tmp)


@case(
    2,
    ROBOT + "joint 'turret_joint' has type None; valid: revolute, continuous, "
    "prismatic, fixed, floating, planar",
)
def urdf_joint_without_type(tmp):
    return edited(' type="revolute"', "")(tmp)


@case(2, ROBOT + "<link> number 2 has no name")
def urdf_link_without_name(tmp):
    return edited('<link name="turret">', "<link>")(tmp)


@case(2, ROBOT + "the URDF defines no <link>")
def urdf_without_links(tmp):
    return lambda_run(tmp, b'<?xml version="1.0"?>\n<robot name="empty"/>\n')


def lambda_run(tmp: Path, data: bytes) -> list[str]:
    return run_urdf(tmp, urdf(tmp, "", "", data))


@case(
    2, ROBOT + "link 'fingertip' <visual> mesh 'package://tips/ball.stl': no such file under {tmp}"
)
def urdf_mesh_not_in_any_package_folder(tmp):
    return edited('<sphere radius="0.05" />', '<mesh filename="package://tips/ball.stl" />')(tmp)


@case(2, ROBOT + "link 'fingertip' <collision> mesh 'file:///nowhere/ball.stl': no such file")
def urdf_collision_mesh_absolute_missing(tmp):
    mesh = '<mesh filename="file:///nowhere/ball.stl"/>'
    collision = f"<collision><geometry>{mesh}</geometry></collision>"
    return edited('<link name="fingertip">', '<link name="fingertip">' + collision)(tmp)


@case(
    2,
    ROBOT + "link 'fingertip' <visual> mesh 'http://127.0.0.1/ball.stl': the scheme "
    "http:// is not supported (package://, file:// or a path)",
)
def urdf_mesh_with_a_web_address(tmp):
    return edited('<sphere radius="0.05" />', '<mesh filename="http://127.0.0.1/ball.stl" />')(tmp)


@case(
    2,
    ROBOT + "joint 'turret_joint' <limit>: lower 3.14159 > upper -3.14159: the limits are inverted",
)
def urdf_inverted_limits(tmp):
    swapped = LIMIT.replace(
        'lower="-3.141592653589793" upper="3.141592653589793"',
        'lower="3.141592653589793" upper="-3.141592653589793"',
    )
    return edited(LIMIT, swapped)(tmp)


@case(2, ROBOT + "joint 'turret_joint' <limit upper>: expected a finite number, got 'nan'")
def urdf_nan_limit(tmp):
    return edited(LIMIT, LIMIT.replace('upper="3.141592653589793"', 'upper="nan"'))(tmp)


@case(2, ROBOT + "joint 'turret_joint' <limit effort> is -5; it must be >= 0")
def urdf_negative_effort_limit(tmp):
    return edited(LIMIT, LIMIT.replace('effort="1000.0"', 'effort="-5"'))(tmp)


@case(
    2,
    "pp-pin: error: robot: {paper_urdf}: tip frame 'base' is on the fixed base: no joint "
    "moves it; choose a frame on the arm, e.g. 'fingertip'",
)
def tip_frame_on_the_fixed_base(tmp):
    return ["run", "paper", "--set", 'robot.tip_frame="base"', "--out", str(tmp / "out")]


@case(
    2,
    ROBOT + "the model has no moving joint; pp_pin controls arms with at least one "
    "revolute or prismatic joint",
)
def urdf_arm_with_only_fixed_joints(tmp):
    text = PAPER_URDF.read_text().replace('type="revolute"', 'type="fixed"')
    return lambda_run(tmp, text.encode())


@case(
    2,
    "pp-pin: error: robot: {paper_urdf}: the model has no moving joint once turret_joint, "
    "shoulder_joint, elbow_joint are locked; pp_pin controls arms with at least one revolute "
    "or prismatic joint",
)
def every_joint_locked(tmp):
    locked = "{turret_joint = 0.0, shoulder_joint = 0.0, elbow_joint = 0.0}"
    return ["run", "paper", "--set", f"robot.locked_joints={locked}", "--out", str(tmp / "out")]


BILLION_LAUGHS = b"""<?xml version="1.0"?>
<!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;"><!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">]>
<robot name="&d;"><link name="base"/></robot>
"""
DTD = "not accepted: it declares a DTD (<!DOCTYPE> or <!ENTITY>); a URDF needs none"


@case(2, ROBOT + DTD)
def urdf_entity_bomb(tmp):
    return lambda_run(tmp, BILLION_LAUGHS)


@case(2, ROBOT + DTD)
def urdf_external_entity(tmp):
    xxe = '<!DOCTYPE robot [<!ENTITY secret SYSTEM "file:///etc/passwd">]>\n<robot name="&secret;"'
    return edited('<robot name="paper_arm"', xxe)(tmp)


@case(2, ROBOT + DTD)
def urdf_external_dtd(tmp):
    return edited("<robot ", '<!DOCTYPE robot SYSTEM "http://127.0.0.1:1/urdf.dtd">\n<robot ')(tmp)


@case(
    2,
    ROBOT + "not UTF-8 text (invalid continuation byte at byte 92) and no other encoding declared",
)
def urdf_latin1_bytes_without_declaration(tmp):
    text = PAPER_URDF.read_text().replace('<link name="turret">', '<link name="tourelle\u00e9">')
    return lambda_run(tmp, text.replace('"turret"', '"tourelle\u00e9"').encode("latin-1"))


@case(2, ROBOT + "not valid XML (unknown encoding: klingon)")
def urdf_unknown_encoding(tmp):
    return edited('<?xml version="1.0"?>', '<?xml version="1.0" encoding="klingon"?>')(tmp)


@case(2, ROBOT + "not valid XML (no element found: line 24, column 0)")
def urdf_truncated(tmp):
    return lambda_run(tmp, "\n".join(PAPER_URDF.read_text().splitlines()[:23]).encode() + b"\n")


@case(2, ROBOT + "2949 bytes; a URDF may have at most 1000 bytes")
def urdf_too_large(tmp):
    return edited("</robot>", "</robot>")(tmp)


@case(
    2,
    "pp-pin: error: robot: Pinocchio cannot build a model from {tmp}/arm.urdf: urdfdom: "
    "Geometry tag contains no child element.",
)
def urdf_empty_geometry(tmp):
    return edited('<sphere radius="0.05" />', "")(tmp)


CASES_PATCH = {"urdf_too_large": (_urdf_graph, "MAX_URDF_BYTES", 1000)}  # set during the case


# --- result directories ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def paper_result(tmp_path_factory):
    """A short result of ``pp-pin run paper`` (no figures)."""
    out = tmp_path_factory.mktemp("hostile") / "paper"
    assert main(["run", "paper", "--out", str(out), "--horizon", "0.05", "--no-figures"]) == 0
    return out


RESULT: Path | None = None  # set by the test from the fixture


def result_with(tmp: Path, **files: bytes) -> Path:
    """A copy of the paper result with ``files`` replaced, written as pp-pin writes them."""
    copy = tmp / "result"
    shutil.copytree(RESULT, copy)
    with OutputDirectory(copy).transaction(replaces=set(files)) as staging:
        for name, data in files.items():
            (staging / name).write_bytes(data)
    return copy


def npz(**arrays) -> bytes:
    """An .npz archive of the paper result's arrays with ``arrays`` replaced."""
    with np.load(RESULT / "result.npz") as data:
        merged = {k: data[k] for k in data.files}
    merged.update(arrays)
    buffer = io.BytesIO()
    np.savez(buffer, **{k: v for k, v in merged.items() if v is not None})
    return buffer.getvalue()


def plot(tmp: Path, **files: bytes) -> list[str]:
    return ["plot", str(result_with(tmp, **files))]


def arrays() -> dict[str, np.ndarray]:
    with np.load(RESULT / "result.npz") as data:
        return {k: data[k] for k in data.files}


NPZ = "pp-pin: error: {tmp}/result/result.npz: "


@case(2, NPZ + "not a readable .npz archive (truncated or corrupt: File is not a zip file)")
def result_npz_truncated(tmp):
    return plot(tmp, **{"result.npz": (RESULT / "result.npz").read_bytes()[:5000]})


@case(2, NPZ + "a single .npy array, not an .npz archive of the result's arrays")
def result_npz_is_a_bare_npy(tmp):
    buffer = io.BytesIO()
    np.save(buffer, arrays()["t"])
    return plot(tmp, **{"result.npz": buffer.getvalue()})


@case(
    2,
    NPZ + "array 't': its header claims shape (1000000000000,) (8000000000000 bytes) but "
    "it holds 8 bytes",
)
def result_header_claims_1e12_elements(tmp):
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive, archive.open("t.npy", "w") as member:
        header = {"descr": "<f8", "fortran_order": False, "shape": (10**12,)}
        np.lib.format.write_array_header_1_0(member, header)
        member.write(b"\0" * 8)
    return plot(tmp, **{"result.npz": buffer.getvalue()})


@case(2, NPZ + "array 't' holds NaN or infinite values")
def result_nan_in_the_times(tmp):
    t = arrays()["t"].copy()
    t[3] = np.nan
    return plot(tmp, **{"result.npz": npz(t=t)})


@case(2, NPZ + "array 'q' holds NaN or infinite values")
def result_all_nan_joint_positions(tmp):
    return plot(tmp, **{"result.npz": npz(q=np.full_like(arrays()["q"], np.nan))})


@case(2, NPZ + "array 't' has shape (0,); expected at least one time")
def result_empty_arrays(tmp):
    empty = {k: v[:0] for k, v in arrays().items()}
    return plot(tmp, **{"result.npz": npz(**empty)})


@case(2, NPZ + "array 'q' has 50 rows but 't' has 51")
def result_arrays_of_unequal_lengths(tmp):
    return plot(tmp, **{"result.npz": npz(q=arrays()["q"][:-1])})


@case(2, NPZ + "array 't' is not increasing")
def result_times_not_increasing(tmp):
    return plot(tmp, **{"result.npz": npz(t=arrays()["t"][::-1].copy())})


@case(2, NPZ + "array 'meta' has dtype object; expected numbers")
def result_pickled_object_array(tmp):
    return plot(tmp, **{"result.npz": npz(meta=np.array([{"a": 1}], dtype=object))})


@case(2, NPZ + "array 'label' has dtype <U5; expected numbers")
def result_text_array(tmp):
    return plot(tmp, **{"result.npz": npz(label=np.array(["paper"] * 21))})


@case(2, NPZ + "array 'f' is a scalar; expected one row per time")
def result_scalar_force(tmp):
    return plot(tmp, **{"result.npz": npz(f=np.array(3.0))})


@case(2, NPZ + "array 'p' has shape (51, 2); expected (n, 3)")
def result_planar_tip_positions(tmp):
    return plot(tmp, **{"result.npz": npz(p=arrays()["p"][:, :2].copy())})


@case(2, NPZ + "member 'notes.txt' is not an array (.npy)")
def result_archive_with_a_text_member(tmp):
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        archive.writestr("notes.txt", "hello")
    return plot(tmp, **{"result.npz": buffer.getvalue()})


@case(2, NPZ + "has no array 'q'")
def result_without_joint_positions(tmp):
    return plot(tmp, **{"result.npz": npz(q=None)})


METRICS = "pp-pin: error: {tmp}/result/metrics.json: "


@case(2, METRICS + "not valid JSON (Expecting ',' delimiter: line 3 column 1 (char 25))")
def metrics_truncated(tmp):
    return plot(tmp, **{"metrics.json": b'{\n  "status": "finished"\n'})


@case(2, METRICS + "holds a JSON list, expected an object")
def metrics_is_a_list(tmp):
    return plot(tmp, **{"metrics.json": b'["finished"]'})


@case(2, METRICS + "not UTF-8 text (invalid start byte at byte 14)")
def metrics_not_utf8(tmp):
    return plot(tmp, **{"metrics.json": b'{"scenario": "\xff"}'})


@case(2, METRICS + "nested too deeply to be metrics")
def metrics_nested_too_deeply(tmp):
    return plot(tmp, **{"metrics.json": b"[" * 100_000 + b"]" * 100_000})


@case(2, METRICS + "\"first_violation\" is 'x at 0.1 s', expected null or {{t, signal, xi}}")
def metrics_violation_as_text(tmp):
    metrics = json.loads((RESULT / "metrics.json").read_text())
    text = json.dumps({**metrics, "first_violation": "x at 0.1 s"})
    return plot(tmp, **{"metrics.json": text.encode()})


@case(
    2,
    "pp-pin: error: {tmp}/result has no manifest.json: it is incomplete (the command "
    "writing it was stopped) or was not written by this pp-pin version; write it again",
)
def result_without_manifest(tmp):
    copy = result_with(tmp)
    (copy / MANIFEST).unlink()
    return ["plot", str(copy)]


@case(
    2,
    "pp-pin: error: {tmp}/result is incomplete: the pp-pin command writing it was stopped "
    "(manifest.json is marked incomplete); write it again",
)
def result_marked_incomplete(tmp):
    copy = result_with(tmp)
    manifest = json.loads((copy / MANIFEST).read_text())
    (copy / MANIFEST).write_text(json.dumps({**manifest, "complete": False}))
    return ["plot", str(copy)]


@case(
    2,
    "pp-pin: error: {tmp}/result/metrics.json is not the file pp-pin wrote there (its "
    "size or SHA-256 differs from manifest.json): it was changed, or comes from another run",
)
def result_mixed_with_another_runs_metrics(tmp):
    copy = result_with(tmp)
    metrics = json.loads((copy / "metrics.json").read_text())
    (copy / "metrics.json").write_text(json.dumps({**metrics, "t_end": 4.0}))
    return ["plot", str(copy)]


@case(
    2,
    "pp-pin: error: {tmp}/result/scenario.toml is missing, although manifest.json lists "
    "it: the directory was changed after pp-pin wrote it",
)
def result_with_a_listed_file_deleted(tmp):
    copy = result_with(tmp)
    (copy / "scenario.toml").unlink()
    return ["export-html", str(copy), "-o", str(tmp / "replay.html")]


@case(
    2,
    'pp-pin: error: {tmp}/result/manifest.json is not a pp-pin manifest (its "files" or '
    '"complete" entry is malformed)',
)
def result_manifest_lists_a_path_outside(tmp):
    copy = result_with(tmp)
    manifest = json.loads((copy / MANIFEST).read_text())
    manifest["files"]["../../etc/passwd"] = {"bytes": 1, "sha256": "0"}
    (copy / MANIFEST).write_text(json.dumps(manifest))
    return ["plot", str(copy)]


@case(
    2,
    'pp-pin: error: {tmp}/result/manifest.json is not a pp-pin manifest (no "format": '
    '"pp_pin output directory")',
)
def result_foreign_manifest(tmp):
    copy = tmp / "result"
    copy.mkdir()
    (copy / MANIFEST).write_text('{"name": "my-package"}')
    return ["plot", str(copy)]


# --- output directories ------------------------------------------------------------------------


@case(
    2, "pp-pin: error: {tmp}/notes.txt is a file, not a directory: give a directory for the output"
)
def run_out_names_a_file(tmp):
    (tmp / "notes.txt").write_text("mine")
    return ["run", "paper", "--out", str(tmp / "notes.txt")]


@case(2, "pp-pin: error: cannot create {tmp}/notes.txt/out: {tmp}/notes.txt is a file")
def run_out_inside_a_file(tmp):
    (tmp / "notes.txt").write_text("mine")
    return ["run", "paper", "--out", str(tmp / "notes.txt" / "out")]


@case(
    2,
    "pp-pin: error: {tmp}/mine/scenario.toml exists and was not written by pp-pin; choose "
    "another directory, or pass --force to overwrite it",
)
def run_out_holds_the_users_scenario(tmp):
    (tmp / "mine").mkdir()
    (tmp / "mine" / "scenario.toml").write_text("# my own scenario\n")
    return ["run", "paper", "--out", str(tmp / "mine")]


@case(
    2,
    "pp-pin: error: {tmp}/figs/fig5_errors.png exists and was not written by pp-pin; "
    "choose another directory, or pass --force to overwrite it",
)
def plot_out_holds_the_users_figure(tmp):
    (tmp / "figs").mkdir()
    (tmp / "figs" / "fig5_errors.png").write_bytes(b"my figure")
    return ["plot", str(result_with(tmp)), "--out", str(tmp / "figs")]


@case(
    2,
    "pp-pin: error: {tmp}/result/metrics.json is a folder that pp-pin did not write; choose "
    "another directory, or pass --force to overwrite it",
)
def run_out_with_a_folder_named_like_a_result_file(tmp):
    copy = result_with(tmp)
    (copy / "metrics.json").unlink()
    (copy / "metrics.json").mkdir()
    return ["run", "paper", "--out", str(copy)]


@case(2, "pp-pin: error: {tmp} is a directory; give a file name")
def export_html_to_a_directory(tmp):
    return ["export-html", str(result_with(tmp)), "-o", str(tmp)]


@case(
    2,
    "pp-pin: error: {tmp}/out/runs.csv exists and was not written by pp-pin; choose "
    "another directory, or pass --force to overwrite it",
)
def sweep_out_holds_the_users_table(tmp):
    (tmp / "out").mkdir()
    (tmp / "out" / "runs.csv").write_text("mine\n")
    return ["sweep", "paper", "--set", "contact.friction.mu=0,1", "--out", str(tmp / "out")]


@case(
    2,
    "pp-pin: error: {tmp}/out/report.md exists and was not written by pp-pin; choose another "
    "directory, or pass --force to overwrite it",
)
def tune_out_holds_the_users_report(tmp):
    (tmp / "out").mkdir()
    (tmp / "out" / "report.md").write_text("my notes\n")
    return ["tune", "tests/scenarios/z1_line.toml", "--out", str(tmp / "out")]


@case(
    2,
    "pp-pin: error: {tmp}/out/trials is a folder that pp-pin did not write; choose "
    "another directory, or pass --force to overwrite it",
)
def tune_out_holds_a_folder_the_tuner_replaces(tmp):
    (tmp / "out" / "trials").mkdir(parents=True)
    return ["tune", "tests/scenarios/z1_line.toml", "--out", str(tmp / "out")]


# --- command-line arguments --------------------------------------------------------------------

SWEEP = ["sweep", "paper", "--set", "contact.friction.mu=0,1"]


def args(*argv: str) -> Callable[[Path], list[str]]:
    return lambda tmp: [a.replace("{tmp}", str(tmp)) for a in argv]


for name, argv, message in [
    (
        "seed_negative",
        [*SWEEP, "--random", "2", "--seed", "-1"],
        "pp-pin sweep: error: argument --seed: expected an integer from 0 to 9223372036854775807, "
        "got -1",
    ),
    (
        "out_empty",
        ["run", "paper", "--out", ""],
        "pp-pin run: error: argument --out: expected a file or directory name, got ''",
    ),
    (
        "scheduler_not_an_address",
        [*SWEEP, "--out", "{tmp}/out", "--scheduler", "not a host:::"],
        "pp-pin: error: --scheduler 'not a host:::' is not a scheduler address: give "
        "tcp://HOST:PORT (e.g. tcp://127.0.0.1:8786, an IPv6 host in brackets) or 'local'",
    ),
    (
        "workers_zero",
        [*SWEEP, "--workers", "0"],
        "pp-pin sweep: error: argument --workers: expected an integer from 1 to 256, got 0",
    ),
    (
        "random_zero_samples",
        [*SWEEP[:3], "contact.friction.mu=0:1", "--random", "0"],
        "pp-pin sweep: error: argument --random: expected an integer from 1 to 100000, got 0",
    ),
    (
        "advise_negative_iterations",
        ["advise", "paper", "--iterations", "-3"],
        "pp-pin advise: error: argument --iterations: expected an integer from 0 to 50, got -3",
    ),
    (
        "advise_overshoot_above_one",
        ["advise", "paper", "--overshoots", "2"],
        "pp-pin advise: error: argument --overshoots: in '2': expected a finite number >= 0 and "
        "<= 1, got 2",
    ),
    (
        "advise_zero_period",
        ["advise", "paper", "--periods", "0,1"],
        "pp-pin advise: error: argument --periods: expected control periods > 0 in seconds (e.g. "
        "1e-3 or 1ms), got '0'",
    ),
    (
        "advise_period_twice",
        ["advise", "paper", "--periods", "1,1"],
        "pp-pin advise: error: argument --periods: a value is given twice in '1,1'",
    ),
    (
        "fps_infinite",
        ["export-html", "{tmp}", "-o", "x.html", "--fps", "inf"],
        "pp-pin export-html: error: argument --fps: expected a finite number > 0 and <= 1000, "
        "got inf",
    ),
    (
        "fps_nan",
        ["view", "{tmp}", "--fps", "nan"],
        "pp-pin view: error: argument --fps: expected a finite number > 0 and <= 1000, got nan",
    ),
    (
        "fps_huge",
        ["view", "{tmp}", "--fps", "1e300"],
        "pp-pin view: error: argument --fps: expected a finite number > 0 and <= 1000, got 1e300",
    ),
    (
        "view_duration_infinite",
        ["view", "{tmp}", "--duration", "inf"],
        "pp-pin view: error: argument --duration: expected a duration > 0 s and <= 1e+07 s, "
        "in seconds or with a unit (e.g. 1e-3, 1ms, 500us, 2s), got 'inf'",
    ),
    (
        "horizon_nan",
        ["run", "paper", "--out", "{tmp}/out", "--horizon", "nan"],
        "pp-pin run: error: argument --horizon: expected a duration > 0 s, "
        "in seconds or with a unit (e.g. 1e-3, 1ms, 500us, 2s), got 'nan'",
    ),
    (
        "rtol_above_one",
        ["run", "paper", "--out", "{tmp}/out", "--rtol", "2"],
        "pp-pin run: error: argument --rtol: expected a finite number > 0 and <= 1, got 2",
    ),
    (
        "stiffness_scale_negative",
        ["compare", "paper", "--out", "{tmp}", "--stiffness-scale=-2"],
        "pp-pin compare: error: argument --stiffness-scale: expected a finite number > 0, got -2",
    ),
]:
    CASES[name] = (args(*argv), 2, message)


@case(2, "pp-pin: error: --controllers: expected at least one of ppc, pd_pi, impedance, got ','")
def compare_no_controller(tmp):
    return ["compare", "paper", "--controllers", ",", "--out", str(tmp / "out")]


@case(2, "pp-pin: error: --controllers: 'ppc' is given twice")
def compare_the_same_controller_twice(tmp):
    return ["compare", "paper", "--controllers", "ppc,ppc", "--out", str(tmp / "out")]


@case(2, "pp-pin: error: --controllers: 'pid' is not one of ppc, pd_pi, impedance")
def compare_unknown_controller(tmp):
    return ["compare", "paper", "--controllers", "ppc,pid", "--out", str(tmp / "out")]


@case(
    2,
    "pp-pin: error: --set contact.friction.mu=0:1:100000000000: 100000000000 grid points; "
    "a sweep has at most 100000 runs",
)
def sweep_range_of_1e11_points(tmp):
    return ["sweep", "paper", "--set", "contact.friction.mu=0:1:100000000000", "--out", str(tmp)]


@case(
    2, "pp-pin: error: --set: the grid has 1000 x 1000 = 1000000 runs; a sweep has at most 100000"
)
def sweep_grid_product_too_large(tmp):
    return [
        "sweep",
        "paper",
        "--set",
        "contact.friction.mu=0:1:1000",
        "--set",
        "plant.payload=0:1:1000",
        "--out",
        str(tmp),
    ]


@case(
    2,
    "pp-pin: error: --table ../runs.csv: give a file name (no folder); the table is "
    "written in the output directory",
)
def sweep_table_outside_its_directory(tmp):
    return [*SWEEP, "--table", "../runs.csv", "--out", str(tmp / "out")]


@case(
    2, "pp-pin: error: {tmp}/c.toml: not UTF-8 text (byte 0xff on line 1); save the file as UTF-8"
)
def campaign_not_utf8(tmp):
    (tmp / "c.toml").write_bytes(b'scenario = "\xff"\n')
    return ["campaign", str(tmp / "c.toml"), "--out", str(tmp / "out")]


@case(2, "pp-pin: error: c.toml: seed: must be in [0, 9.22337e+18), got -1")
def campaign_negative_seed(tmp):
    (tmp / "c.toml").write_text('scenario = "paper"\nsamples = 2\nseed = -1\n[set]\n'
                                '"contact.friction.mu" = "0:1"\n')  # fmt: skip
    return ["campaign", str(tmp / "c.toml"), "--out", str(tmp / "out")]


@case(2, "pp-pin: error: c.toml: samples: must be in [1, 100000], got 100000000000")
def campaign_with_1e11_samples(tmp):
    (tmp / "c.toml").write_text('scenario = "paper"\nsamples = 100000000000\n[set]\n'
                                '"contact.friction.mu" = "0:1"\n')  # fmt: skip
    return ["campaign", str(tmp / "c.toml"), "--out", str(tmp / "out")]


@case(2, "pp-pin: error: {tmp}/c.toml: not valid TOML (nested too deeply)")
def campaign_nested_too_deeply(tmp):
    (tmp / "c.toml").write_text("samples = " + "[" * 5000 + "]" * 5000 + "\n")
    return ["campaign", str(tmp / "c.toml"), "--out", str(tmp / "out")]


# --- scenario values: sizes, sensors, references, plant (each refused before any work) ------


def with_set(scenario: str, *settings: str) -> Callable[[Path], list[str]]:
    def build(tmp: Path) -> list[str]:
        sets = [part for setting in settings for part in ("--set", setting)]
        return ["run", scenario, "--out", str(tmp / "out"), *sets]

    return build


E = "pp-pin: error: "
SIZES = {
    "horizon_of_1e300_s": (
        ("paper", "simulation.horizon=1e300"),
        "simulation: horizon = 1e+300 s: at most 100000 s is simulated",
    ),
    "output_step_of_1e_12_s": (
        ("paper", "simulation.output_dt=1e-12"),
        "simulation: output_dt = 1e-12 s: horizon / output_dt = 4e+12 output samples; at most "
        "5e+06 are recorded (valid: output_dt >= 8e-07 s for this horizon)",
    ),
    "max_step_of_1e_300_s": (
        ("paper", "simulation.max_step=1e-300"),
        "simulation.max_step = 1e-300 s: horizon / max_step = 4e+300 steps; at most 1e+07 "
        "(valid: max_step >= 4e-07 s for this horizon, or no max_step)",
    ),
    "control_period_of_1e_300_s": (
        ("paper_sampled", "simulation.control_period=1e-300"),
        "simulation.control_period = 1e-300 s: horizon / control_period = 4e+300 control "
        "samples; at most 5e+06 are recorded (valid: control_period >= 8e-07 s for this horizon)",
    ),
    "physics_step_of_1e_300_s": (
        ("paper_sampled", "simulation.physics_dt=1e-300"),
        "simulation.physics_dt = 1e-300 s: horizon / physics_dt = 4e+300 physics steps; at most "
        "1e+07 (valid: physics_dt >= 4e-07 s for this horizon)",
    ),
    "control_period_longer_than_the_horizon": (
        ("paper_sampled", "simulation.control_period=5.0"),
        "simulation.control_period = 5 s is not shorter than simulation.horizon = 4 s: the "
        "controller would run once, at t = 0 (valid: control_period < horizon)",
    ),
    "a_long_horizon_at_the_default_output_step": (
        ("paper", "simulation.horizon=99999.0"),
        "simulation: output_dt = 0.001 s: horizon / output_dt = 1e+08 output samples; at most "
        "5e+06 are recorded (valid: output_dt >= 0.02 s for this horizon)",
    ),
    "latency_of_1e12_samples": (
        ("paper_sampled", "sensors.force.latency=1000000000000"),
        "sensors.force.latency: must be in [0, 5e+06], got 1000000000000",
    ),
    "latency_as_long_as_the_run": (
        ("paper_sampled", "sensors.force.latency=4000"),
        "sensors.force.latency = 4000 samples (4 s) is not shorter than the run's 4000 control "
        "samples (4 s): the controller would only ever see the settled initial reading f(0) + "
        "bias (valid: latency < 4000)",
    ),
    "force_filter_of_1e_300_hz": (
        ("paper_sampled", "sensors.force.cutoff_frequency=1e-300"),
        "sensors.force.cutoff_frequency = 1e-300 Hz: the low-pass's time constant 1.59e+299 s "
        "is 3.98e+298 x the horizon, so within the run the reading follows 2.5e-297 % of any "
        "change of the force: the controller would see a frozen reading (valid: "
        "cutoff_frequency >= 0.0004 Hz, or none)",
    ),
    "dropouts_of_99_99999_percent": (
        ("paper_sampled", "sensors.force.dropout_probability=0.9999999"),
        "sensors.force.dropout_probability = 0.9999999: of the run's 4000 force samples about "
        "0.0004 would arrive after the first: the controller would only ever see f(0) (valid: "
        "dropout_probability < 0.99975)",
    ),
    "force_noise_of_1e6_n": (
        ("paper_sampled", "sensors.force.noise_std=1e6"),
        "sensors.force.noise_std = 1e+06 N: the force reading's noise after the low-pass is "
        "1e+06 N, as much as the envelope's band (1 + M) rho0 = 4 N at t = 0: the measured error "
        "would leave its envelope from the start (valid: sensors.force.noise_std < 4 N, and "
        "below 1 N to hold the final band)",
    ),
    "encoder_resolution_of_1e300_rad": (
        ("paper_sampled", "sensors.encoders.resolution=1e300"),
        "sensors.encoders.resolution = 1e+300 rad: the tip error it makes at q0 is up to "
        "6.47e+299 m, as much as the envelope's band (1 + M) rho0 = 0.283 m at t = 0: the "
        "measured error would leave its envelope from the start (valid: "
        "sensors.encoders.resolution < 0.437 rad, and below 0.00464 rad to hold the final band)",
    ),
    "encoder_noise_of_1_rad": (
        ("paper_sampled", "sensors.encoders.noise_std=1.0"),
        "sensors.encoders.noise_std = 1 rad: the tip error it makes at q0 is up to 1.29 m, as "
        "much as the envelope's band (1 + M) rho0 = 0.283 m at t = 0: the measured error would "
        "leave its envelope from the start (valid: sensors.encoders.noise_std < 0.219 rad, and "
        "below 0.00232 rad to hold the final band)",
    ),
    "mass_scale_of_1e300": (
        ("paper", "plant.mass_scale=1e300"),
        "plant: mass_scale must be a number from 0.001 to 1000 (a factor on every link's mass "
        "and inertia), got 1e+300",
    ),
    "mass_scale_of_1e_300": (
        ("paper", "plant.mass_scale=1e-300"),
        "plant: mass_scale must be a number from 0.001 to 1000 (a factor on every link's mass "
        "and inertia), got 1e-300",
    ),
    "payload_of_1e300_kg": (
        ("paper", "plant.payload=1e300"),
        "plant: payload = 1e+300 kg is more than 1000 times the arm's mass (1.1 kg): valid: 0 "
        "to 1100 kg",
    ),
    "desired_force_negative": (
        ("paper", "task.force.offset=-1.0"),
        "task.force: f_d must be > 0 (the tip pushes on the plane; a plane cannot pull), but "
        "f_d(0 s) = -3 N",
    ),
    "desired_force_zero_at_the_start": (
        ("paper", "task.force.offset=2.0"),
        "task.force: f_d must be > 0 (the tip pushes on the plane; a plane cannot pull), but "
        "f_d(0 s) = 0 N",
    ),
    "nan_in_the_position_reference": (
        ("paper", "task.position.centre=[nan, 0.8, 0.0]"),
        "task.position.centre: expected a list of numbers, got [nan, 0.8, 0.0]",
    ),
    "infinite_circle_radius": (
        ("paper", "task.position.radius=inf"),
        "task.position.radius: expected a finite number, got inf",
    ),
    "integer_beyond_a_float": (
        ("paper", "task.force.offset=" + "9" * 400),
        "task.force.offset: expected a finite number, got 999999… (an integer of 400 digits)",
    ),
    "line_of_1e_300_s": (
        ("ur5_line", "task.position.duration=1e-300"),
        "task.position.duration = 1e-300 s is shorter than the output step 0.001 s: at that "
        "resolution the reference is a step, which a controller that needs its first two "
        "derivatives cannot follow (valid: at least 0.001 s, or a shorter output step)",
    ),
    "circle_ramp_of_1_us": (
        ("paper", "task.position.ramp_time=1e-6"),
        "task.position.ramp_time = 1e-06 s is shorter than the output step 0.001 s: at that "
        "resolution the reference is a step, which a controller that needs its first two "
        "derivatives cannot follow (valid: at least 0.001 s, or a shorter output step)",
    ),
    "circle_faster_than_the_control_loop": (
        ("paper_sampled", "task.position.frequency=5000.0"),
        "task.position.frequency = 5000 rad/s: its period 0.00126 s is less than two control "
        "periods (0.001 s): the controller would see the reference aliased (valid: frequency "
        "<= 3141.59 rad/s, or a shorter control period)",
    ),
    "circle_at_1e300_rad_per_s": (
        ("paper", "task.position.frequency=1e300"),
        "task.position.frequency = 1e+300 rad/s: its period 6.28e-300 s is less than two output "
        "steps (0.001 s): the controller would see the reference aliased (valid: frequency <= "
        "3141.59 rad/s, or a shorter output step)",
    ),
    "force_range_below_the_initial_desired_force": (
        ("paper_sampled", "sensors.force.range=1e-9"),
        "sensors.force.range = 1e-09 N is below the desired force at t = 0, 1 N: the reading "
        "could never reach f_d (valid: range > 5 N, the peak of f_d)",
    ),
    "horizon_not_a_whole_number_of_periods": (
        ("paper_sampled", "simulation.horizon=0.0105"),
        "simulation.horizon = 0.0105 s is not a whole number of control periods (0.001 s): use "
        "e.g. 0.01 s",
    ),
    "friction_velocity_of_1e300": (
        ("paper", "robot.friction_velocity=1e300"),
        "robot.friction_velocity: must be in (0, 10], got 1e+300",
    ),
    "friction_scale_of_1e300": (
        ("paper", "plant.friction_scale=1e300"),
        "plant.friction_scale: must be in [0, 1000], got 1e+300",
    ),
    "tip_offset_of_1e300_m": (
        ("paper", "robot.tip_offset=[0.0, 0.0, 1e300]"),
        "robot.tip_offset[2]: must be in [-10, 10], got 1e+300",
    ),
    "tip_radius_of_1e300_m": (
        ("paper", "contact.tip_radius=1e300"),
        "contact.tip_radius: must be in [0, 1], got 1e+300",
    ),
    "hertz_exponent_of_1e300": (
        ("paper", "contact.normal_force.exponent=1e300"),
        "contact.normal_force.exponent: must be in [1, 10], got 1e+300",
    ),
    "friction_coefficient_of_1e300": (
        ("paper", "contact.friction.mu=1e300"),
        "contact.friction.mu: must be in [0, 10], got 1e+300",
    ),
    "slip_velocity_of_1e_300": (
        ("paper", "contact.friction.slip_velocity=1e-300"),
        "contact.friction.slip_velocity: must be in [1e-09, 10], got 1e-300",
    ),
    "force_envelope_rho0_of_1e300": (
        ("paper", "task.envelope.force.rho0=1e300"),
        "task.envelope.force.rho0: must be in (0, 1e+06], got 1e+300",
    ),
    "envelope_decay_of_1e300": (
        ("paper", "task.envelope.position.decay=1e300"),
        "task.envelope.position.decay: must be in (0, 1e+06], got 1e+300",
    ),
    "payload_offset_of_1e300_m": (
        ("paper", "plant.payload_offset=[1e300, 0.0, 0.0]"),
        "plant.payload_offset[0]: must be in [-10, 10], got 1e+300",
    ),
    "rtol_below_machine_precision": (
        ("paper", "simulation.rtol=1e-300"),
        "simulation.rtol: must be in [1e-13, 1], got 1e-300",
    ),
    "startup_window_of_1e300_s": (
        ("paper", "simulation.startup_window=1e300"),
        "simulation.startup_window: must be in [0, 100000], got 1e+300",
    ),
    "jacobian_damping_of_1e300": (
        ("paper", "controller.jacobian_damping=1e300"),
        "controller.jacobian_damping: must be in [0, 10], got 1e+300",
    ),
    "pd_pi_integrator_of_1e_300_s": (
        ("paper", 'controller={type="pd_pi", integral_period=1e-300}'),
        "controller.integral_period = 1e-300 s: horizon / integral_period = 4e+300 integrator "
        "samples; at most 5e+06 (valid: integral_period >= 8e-07 s for this horizon)",
    ),
    "latency_of_80_digits": (
        ("paper_sampled", "sensors.force.latency=" + "1" * 80),
        "sensors.force.latency: must be in [0, 5e+06], got 111111… (an integer of 80 digits)",
    ),
    "seed_of_5000_digits": (
        ("paper_sampled", "sensors.encoders.seed=" + "7" * 5000),
        "sensors.encoders.seed: an integer of 5000 digits; at most 4300 are read",
    ),
    "seed_of_2_to_the_64": (
        ("paper_sampled", f"sensors.force.seed={2**64}"),
        "sensors.force.seed: must be in [0, 9.22337e+18), got 18446744073709551616",
    ),
    "effort_limits_one_short": (
        ("paper_sampled", "actuators.effort_limit=[1.0, 2.0]"),
        "actuators.effort_limit: expected 3 numbers (one per joint) for paper_arm (joints "
        "turret_joint, shoulder_joint, elbow_joint), got 2",
    ),
    "contact_stiffness_of_1e300": (
        ("paper", "contact.normal_force.stiffness=1e300"),
        "contact.plane: initial_force = 3 N needs a penetration chi(0) = 2.08e-200 m, which a "
        "plane at 1.13 m from the origin cannot hold in floating point (tip_radius 0.05 m; "
        "placed: 0 m): soften contact.normal_force, raise initial_force or use a real "
        "tip_radius",
    ),
}
for _name, ((_scenario, *_settings), _message) in SIZES.items():
    CASES[_name] = (with_set(_scenario, *_settings), 2, E + _message)


@case(2, "pp-pin: error: advise: 100 --periods x 100 --overshoots x 2 (2 + --iterations 50) = "
      "1040000 runs; at most 100000 (fewer periods, overshoots or iterations)")  # fmt: skip
def advise_table_of_a_million_runs(tmp):
    periods = ",".join(f"{1e-4 * (1 + i / 100):g}" for i in range(100))
    overshoots = ",".join(f"{i / 100:g}" for i in range(100))
    return ["advise", "paper_sampled", "--periods", periods, "--overshoots", overshoots,
            "--iterations", "50"]  # fmt: skip


@case(2, "pp-pin: error: {tmp}/big.toml: not valid TOML (an integer of 6000 digits; at most "
      "4300 are read)")  # fmt: skip
def scenario_with_an_integer_of_6000_digits(tmp):
    text = (Path(__file__).parents[1] / "pp_pin/scenarios/paper.toml").read_text()
    (tmp / "big.toml").write_text(text.replace("stiffness = 5000.0", "stiffness = " + "5" * 6000))
    return ["run", str(tmp / "big.toml"), "--out", str(tmp / "out")]


@case(2, "pp-pin: error: simulation.horizon: expected a number, got the TOML date-time "
      "1979-05-27T07:32:00+00:00")  # fmt: skip
def scenario_with_a_date_for_the_horizon(tmp):
    text = (Path(__file__).parents[1] / "pp_pin/scenarios/paper.toml").read_text()
    (tmp / "date.toml").write_text(
        re.sub(r"(?m)^horizon = \S+", "horizon = 1979-05-27T07:32:00Z", text)
    )
    return ["run", str(tmp / "date.toml"), "--out", str(tmp / "out")]


@case(2, "pp-pin: error: {tmp}/bom.toml: not valid TOML (Invalid statement (at line 1, column 1))")
def scenario_with_two_byte_order_marks(tmp):  # one is dropped, the second is not TOML
    text = (Path(__file__).parents[1] / "pp_pin/scenarios/paper.toml").read_bytes()
    (tmp / "bom.toml").write_bytes(b"\xef\xbb\xbf" * 2 + text)
    return ["run", str(tmp / "bom.toml"), "--out", str(tmp / "out")]


@case(2, "pp-pin: error: {tmp}/latin1.toml: not UTF-8 text (byte 0xfc on line 1); save the file "
      "as UTF-8")  # fmt: skip
def scenario_in_latin_1(tmp):  # a Latin-1 u-umlaut
    (tmp / "latin1.toml").write_bytes(b'description = "f\xfcr den Arm"\n')
    return ["run", str(tmp / "latin1.toml"), "--out", str(tmp / "out")]


@case(2, "pp-pin: error: {tmp}/file is a file, not a directory: give a directory for the output")
def out_names_a_file(tmp):
    (tmp / "file").write_text("mine")
    return ["run", "paper", "--out", str(tmp / "file")]


# --- the tests ---------------------------------------------------------------------------------


def reached_the_simulation(*_args, **_kwargs):
    raise AssertionError("a hostile case reached the simulation")


def test_there_are_at_least_40_different_hostile_cases():
    assert len(CASES) >= 40
    messages = [message for _, _, message in CASES.values()]
    assert len(set(messages)) >= 40


@pytest.mark.parametrize("name", sorted(CASES))
def test_hostile_case(name, tmp_path, capsys, paper_result, monkeypatch):
    global RESULT
    RESULT = paper_result
    build, code, message = CASES[name]
    argv = build(tmp_path)
    if name in CASES_PATCH:
        monkeypatch.setattr(*CASES_PATCH[name])
    for simulator in (Simulator, SampledSimulator):  # every case is refused before the run
        monkeypatch.setattr(simulator, "run", reached_the_simulation)
    before = sorted(p.name for p in tmp_path.iterdir())
    exit_code, stderr = cli(capsys, argv)
    expected = message.format(tmp=tmp_path, paper_urdf=PAPER_URDF)
    assert stderr.splitlines()[-1] == expected, stderr
    assert exit_code == code
    assert "Traceback" not in stderr
    # refused before any work: nothing new in the case's folder
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_force_overwrites_a_file_pp_pin_did_not_write(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "scenario.toml").write_text("# my own scenario\n")
    (out / "notes.md").write_text("kept")
    argv = ["run", "paper", "--out", str(out), "--horizon", "0.05", "--no-figures", "--force"]
    assert cli(capsys, argv)[0] == 0
    written = read_toml(out / "scenario.toml", PPPinError)  # the scenario as run: replaced
    assert written["simulation"]["horizon"] == 0.05 and written["robot"]["urdf"] == "paper_arm"
    assert (out / "notes.md").read_text() == "kept"  # not pp-pin's, not in its way: untouched
    assert sorted(json.loads((out / MANIFEST).read_text())["files"]) == [
        "metrics.json",
        "result.npz",
        "scenario.toml",
    ]


def test_an_output_file_that_is_a_device_is_written_to_not_replaced(paper_result, capsys):
    code, stderr = cli(capsys, ["export-html", str(paper_result), "-o", os.devnull])
    assert code == 0, stderr
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)


def test_a_closed_stdout_ends_quietly_as_sigpipe_would(tmp_path):
    done = subprocess.run(
        f"{sys.executable} -m pp_pin.cli list | head -c 1",
        shell=True, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.stderr == ""
    pipe = subprocess.run(
        [sys.executable, "-c", "import subprocess, sys; "
         "p = subprocess.Popen([sys.executable, '-m', 'pp_pin.cli', 'list'], "
         "stdout=subprocess.PIPE); p.stdout.close(); sys.exit(p.wait())"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert pipe.returncode == 141 and pipe.stderr == ""


@pytest.mark.parametrize(
    ("scenario", "setting", "message"),
    [
        ("paper", "controller.damping=1e200", "step_size_underflow: step size underflow at "
         "t = 0 s after 3 retries from t = 0, 0, 0 s: Required step size is less than spacing "
         "between numbers."),
        ("paper", "controller.alpha=1e300",
         "solver_failed: closed loop undefined at its start, t = 0 s"),
        ("paper_sampled", "controller.alpha=1e300",
         "diverged: the controller returned a non-finite torque at t = 0 s"),
    ],
    ids=["step-size-underflow-at-once", "non-finite-closed-loop", "sampled-non-finite-command"],
)  # fmt: skip
@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # numpy on a damping of 1e200
def test_a_run_that_ends_at_its_start_has_a_status_and_files(tmp_path, capsys, scenario,
                                                             setting, message):  # fmt: skip
    out = tmp_path / "out"
    argv = ["run", scenario, "--out", str(out), "--horizon", "0.05", "--set", setting]
    code, stderr = cli(capsys, argv)
    assert code == 1, stderr
    assert f"warning: {message}" in stderr.splitlines()  # the verdict's line
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["t_end"] == 0.0 and metrics["status"] != "finished"
    assert cli(capsys, ["plot", str(out)])[0] == 0  # a complete, readable result


@pytest.mark.parametrize(
    ("setting", "warning"),
    [
        ("sensors.force.cutoff_frequency=1.0",
         "sensors.force.cutoff_frequency = 1 Hz: the low-pass's time constant 0.159 s exceeds "
         "the horizon 0.05 s: within the run the controller sees at most 27 % of a change of "
         "the force"),
        ("sensors.force.dropout_probability=0.6",
         "sensors.force.dropout_probability = 0.6: 60 % of the force samples are missing "
         "(about 20.6 of 50 arrive); with dropout_policy = hold the controller sees the last "
         "delivered force, held 2.5 control periods on average"),
        ("sensors.force.range=1.001",  # above f_d(0) = 1 N: e(0) > 0 keeps case A feasible
         "sensors.force.range = 1.001 N is below the desired force's peak 1.0025 N: the "
         "controller sees at most 1.001 N while f_d asks for more"),
        ("sensors.force.noise_std=2.0",
         "sensors.force.noise_std = 2 N: the force reading's noise after the low-pass is 2 N, "
         "as much as the envelope's final band (1 + M) rho_inf = 1 N: the measured error will "
         "leave its envelope once it has shrunk (below 1 N it would not)"),
        ("sensors.force.latency=30",
         "sensors.force.latency = 30 samples (0.03 s) is at least half the run's 50 samples: for "
         "its first 0.03 s the controller sees the settled initial reading f(0) + bias"),
        ("simulation.startup_window=0.06",
         "simulation.startup_window = 0.06 s is past the horizon 0.05 s: the motor torque is "
         "never checked against the effort limits in this run"),
    ],
    ids=["slow-filter", "dropouts", "range", "noise-above-final-band", "long-latency",
         "startup-window-past-the-horizon"],
)  # fmt: skip
def test_a_degenerate_setting_runs_with_a_warning_saying_what_the_controller_sees(
    tmp_path, capsys, setting, warning
):
    out = tmp_path / "out"
    argv = ["run", "paper_sampled", "--out", str(out), "--horizon", "0.05", "--no-figures"]
    code, stderr = cli(capsys, [*argv, "--set", setting])
    assert f"warning: {warning}" in stderr.splitlines(), stderr
    assert code in (0, 1) and "Traceback" not in stderr  # a run with its verdict
    assert json.loads((out / "metrics.json").read_text())["status"]


@pytest.mark.parametrize(
    ("scenario", "setting"),
    [
        ("paper", "controller.zeta_f=1e300"),
        ("paper_sampled", "controller.zeta_f=1e300"),
        ("paper", "controller.zeta_r=1e300"),
        ("paper", "controller.beta=1e300"),
        ("paper_sampled", "controller.beta=1e300"),
        ("paper_sampled", "controller.damping=[1e300, 1.0, 1.0]"),
        ("paper_sampled", "controller.force_rate_floor=1e300"),
        ("paper", "task.envelope.force.scale=1e300"),
        ("paper", 'controller={type="pd_pi", position_stiffness=1e300}'),
        ("paper_sampled", 'controller={type="impedance", damping=1e300}'),
    ],
)  # fmt: skip
@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_an_absurd_gain_ends_the_run_with_a_defined_status(tmp_path, capsys, scenario, setting):
    """Gains have no upper bound (what is absurd depends on the arm): a run ends, with a status."""
    out = tmp_path / "out"
    argv = ["run", scenario, "--out", str(out), "--horizon", "0.05", "--no-figures"]
    code, stderr = cli(capsys, [*argv, "--set", setting])
    metrics = json.loads((out / "metrics.json").read_text())
    assert code == 1 and metrics["status"] in STATUSES and metrics["status"] != "finished"
    assert f"warning: {metrics['status']}: " in stderr and "Traceback" not in stderr
    assert math.isfinite(metrics["t_end"]) and metrics["t_end"] < 0.05


def test_a_continuous_run_ends_when_radau_has_taken_the_most_steps(tmp_path, capsys, monkeypatch):
    """`MAX_STEPS` bounds the accepted steps too (a loop stiffer than any preflight sees)."""
    monkeypatch.setattr("pp_pin.simulation.simulator.MAX_STEPS", 5)
    out = tmp_path / "out"
    argv = ["run", "paper", "--out", str(out), "--horizon", "0.05", "--no-figures"]
    code, stderr = cli(capsys, argv)
    metrics = json.loads((out / "metrics.json").read_text())
    assert code == 1 and metrics["status"] == "solver_failed" and metrics["n_steps"] == 5
    t = metrics["t_end"]
    assert (
        f"warning: solver_failed: Radau took 5 steps by t = {t:.6g} s, the most a run may "
        in stderr
    )


def test_a_scenario_with_a_byte_order_mark_is_read(tmp_path, capsys):
    text = (Path(__file__).parents[1] / "pp_pin/scenarios/paper.toml").read_bytes()
    (tmp_path / "bom.toml").write_bytes(b"\xef\xbb\xbf" + text)
    argv = ["run", str(tmp_path / "bom.toml"), "--out", str(tmp_path / "out"), "--no-figures"]
    assert cli(capsys, [*argv, "--horizon", "0.05"])[0] == 0


def test_a_urdf_velocity_limit_of_zero_is_read_as_none_with_a_warning(tmp_path, capsys):
    path = urdf(tmp_path, 'velocity="10.0"', 'velocity="0"')
    code, stderr = cli(capsys, [*run_urdf(tmp_path, path, "--horizon", "0.05"), "--no-figures"])
    assert code == 0, stderr
    assert (
        f"warning: {path}: joint 'turret_joint' <limit velocity=\"0\">: read as no velocity "
        "limit (the run does not check this joint's speed)"
    ) in stderr.splitlines()
