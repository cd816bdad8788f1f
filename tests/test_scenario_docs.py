"""docs/scenarios.md and the JSON Schema files are what the one schema generates.

The page's tables and the JSON Schema come from `pp_pin.scenario.schema` (see
`pp_pin.scenario.docs`): docs and parser cannot drift, as long as the committed files are
the generated ones. Regenerate them with::

    pp-pin schema --markdown > docs/scenarios.md
    pp-pin schema > pp_pin/scenarios/schema/scenario.json
    pp-pin schema --campaign > pp_pin/scenarios/schema/campaign.json

What the page says is checked against the parser too, generically: each documented
default (a value, "no limit", "none", "zeros") against what a scenario without the key
yields, each "required" key by removing it, and each documented range ("> 0", "≥ 0",
"in [0, 1)", ...) with values just outside and its closed ends, on the bundled scenarios
and tests/scenario_variants.py. A key documented as sampled-only (its meaning ends in
"(`sampled`)") is checked where ``simulation.mode = "sampled"``.
"""

from __future__ import annotations

import copy
import functools
import math
import numbers
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from scenario_variants import VARIANTS, variant

from pp_pin._resources import scenario_dir
from pp_pin.exceptions import ScenarioError
from pp_pin.scenario import list_scenarios, parse_scenario
from pp_pin.scenario.docs import json_schema_text, markdown
from pp_pin.scenario.schema import ScenarioFile
from pp_pin.sweep.sweep import CampaignFile

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

REPO = Path(__file__).parents[1]
DOC = REPO / "docs" / "scenarios.md"
SCHEMAS = scenario_dir() / "schema"
COLUMNS = ["key", "type", "unit", "default", "valid", "meaning"]
UNIT = re.compile(r"^(—|(ref\.|err\.)|.*\[[^\]]+\].*)$")  # "—", "ref.", "err." or "[unit]"


def doc_rows() -> dict[str, dict[str, str]]:
    """The key tables of the doc: key -> {column: cell}."""
    rows = {}
    header = None
    for line in DOC.read_text().splitlines():
        if not line.startswith("|"):
            header = None
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[0] == "key":
            assert cells == COLUMNS, line
            header = cells
        elif header and not set(cells[0]) <= set("-"):
            assert len(cells) == len(COLUMNS), line
            key = cells[0].strip("`")
            assert key not in rows, f"{key} documented twice"
            rows[key] = dict(zip(COLUMNS, cells))
    return rows


def placeholders() -> dict[str, list[str]]:
    """The doc's placeholder table: ``<name>`` -> the concrete tables it stands for."""
    table = {}
    for line in DOC.read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("| `<") and len(cells) == 2:
            table[cells[0].strip("`")] = re.findall(r"`([^`]+)`", cells[1])
    return table


def normalise(path: str, key: str, documented: set[str]) -> str:
    """A key read by the parser, written as in the doc."""
    name = re.sub(r"\[\d+\]", "", f"{path}.{key}" if path else key)
    substitutions = [(p, t) for p, tables in placeholders().items() for t in tables]
    substitutions.sort(key=lambda s: -len(s[1]))  # the longest concrete table first
    changed = True
    while changed and name not in documented:
        changed = False
        for placeholder, concrete in substitutions:
            if name.startswith(concrete + "."):
                name = placeholder + name[len(concrete) :]
                changed = True
                break
    table = name.rpartition(".")[0]
    wildcard = [k for k in documented if k.rpartition(".")[0] == table and k.endswith(">")]
    if name not in documented and wildcard:
        return wildcard[0]
    return name


def test_the_committed_page_is_the_generated_one():
    assert DOC.read_text() == markdown(), "regenerate: pp-pin schema --markdown > docs/scenarios.md"


@pytest.mark.parametrize(
    ("name", "model"), [("scenario", ScenarioFile), ("campaign", CampaignFile)]
)
def test_the_committed_json_schemas_are_the_generated_ones(name, model):
    assert (SCHEMAS / f"{name}.json").read_text() == json_schema_text(model), (
        f"regenerate: pp-pin schema{' --campaign' if name == 'campaign' else ''} > "
        f"pp_pin/scenarios/schema/{name}.json"
    )


def schema_keys(model=ScenarioFile, prefix="") -> set[str]:
    """Every dotted key of the schema, placeholders written as in the doc."""
    from pp_pin.scenario.docs import PLACEHOLDERS, _tables
    from pp_pin.scenario.errors import _Node

    keys = set()
    for name, info in model.model_fields.items():
        key = f"{prefix}.{name}" if prefix else name
        keys.add(key)
        for placeholder, paths in PLACEHOLDERS.items():
            if key in paths:
                key = placeholder
        for _, table in _tables(_Node(info.annotation, tuple(info.metadata))):
            keys |= schema_keys(table, key)
    return keys


def test_every_row_is_a_key_of_the_schema_and_every_key_has_a_row():
    rows = set(doc_rows())
    # origin is a key of the path only: documented as task.position.origin
    keys = schema_keys() - {"<trajectory>.origin"}
    keys |= {"robot.locked_joints.<joint>", "task.position.origin"}
    assert rows - keys == set(), "rows that are no key"
    assert keys - rows == set(), "keys without a row"


def test_the_doc_has_rows_with_every_column_filled():
    rows = doc_rows()
    assert len(rows) > 50
    for key, row in rows.items():
        assert all(row[c] for c in ("type", "unit", "default", "meaning")), key
        assert UNIT.match(row["unit"]), f"{key}: unit {row['unit']!r} is not —, ref., err. or [..]"


def test_the_doc_is_linked_from_the_readme():
    readme = (REPO / "README.md").read_text()
    assert "(docs/scenarios.md)" in readme


@pytest.mark.parametrize("name", list_scenarios())
def test_bundled_scenarios_carry_unit_comments(name):
    rows = doc_rows()
    documented = set(rows)
    lines = (scenario_dir() / f"{name}.toml").read_text().splitlines()
    table, missing = "", []
    for i, line in enumerate(lines):
        header = re.match(r"^\[([\w.]+)\]", line)
        if header:
            table = header.group(1)
            continue
        assignment = re.match(r"^(\w+)\s*=", line)
        if not assignment:
            continue
        key = normalise(table, assignment.group(1), documented)
        unit = rows[key]["unit"]
        if unit == "—":
            continue
        comment = line.partition("#")[2] or (lines[i - 1] if lines[i - 1].startswith("#") else "")
        if "[" not in comment:
            missing.append(f"line {i + 1}: {line.strip()} (unit {unit})")
    assert not missing, f"{name}.toml: values without a [unit] comment:\n" + "\n".join(missing)


# --- the default column, checked against what the parser does without the key ---------------

# defaults that are not a value but a rule; each is checked where the rule is implemented
RULE_DEFAULTS = {
    "robot.joint_damping": "the URDF's damping: tests/test_robot.py",
    "contact.plane.point": "exactly one of point, initial_force: scenarios_malformed/",
    "contact.plane.initial_force": "exactly one of point, initial_force: scenarios_malformed/",
    "contact.plane.tangent": "the plane's default basis: tests/test_contact.py",
    "simulation.physics_dt": "the step-size advice, T_s / n: tests/test_sampled.py",
    "actuators.rate_limit": "the drive profile's: tests/test_drive_profiles.py",
    "actuators.rate_action": "the drive profile's: tests/test_drive_profiles.py",
    "actuators.acceleration_limit": "the drive profile's: tests/test_drive_profiles.py",
    "actuators.jerk_limit": "the drive profile's: tests/test_drive_profiles.py",
}
INFINITE = ("no limit", "no filter")


def default_clauses(cell: str) -> list[tuple[str, list[str]]]:
    """A default cell as (value, contexts) clauses: "`1e-3` (`coulomb` only)" gives
    [("`1e-3`", ["coulomb"])]; "required (`ppc`); `110` (`impedance`)" gives two clauses."""
    clauses, depth, start = [], 0, 0
    for i, char in enumerate(cell + ";"):
        depth += {"(": 1, ")": -1}.get(char, 0)
        if char == ";" and depth == 0:
            clauses.append(cell[start:i].strip())
            start = i + 1
    parsed = []
    for clause in clauses:
        match = re.fullmatch(r"(.*?)\s*\(([^()]*)\)", clause)
        head, context = (match.group(1), match.group(2)) if match else (clause, "")
        names = re.findall(r'`(?:\w+ = )?"?(\w+)"?`', context.split(";")[0])
        parsed.append((head, names))
    return parsed


def clauses(row: dict[str, str]) -> list[tuple[str, list[str]]]:
    """The default clauses of a row; a sampled-only key (its meaning ends in "(`sampled`)")
    has the context ``sampled`` where its default names none."""
    sampled = ["sampled"] if row["meaning"].endswith("(`sampled`)") else []
    return [(head, names or sampled) for head, names in default_clauses(row["default"])]


def default_value(head: str):
    """("value", v, relative tolerance), ("required", ...), or ("rule", ...)."""
    literal = re.fullmatch(r"(.*≈\s*)?`([^`]+)`", head)
    if literal:
        value = tomllib.loads(f"v = {literal.group(2)}")["v"]
        tolerance = 0.0
        if literal.group(1):  # "2π/2¹⁸ ≈ `2.4e-5`": to the digits shown
            digits = len(re.sub(r"[^0-9]", "", literal.group(2).split("e")[0]).lstrip("0"))
            tolerance = 0.5 * 10.0 ** (1 - digits)
        return "value", value, tolerance
    if head == "required":
        return "required", None, 0.0
    if head in INFINITE:
        return "value", math.inf, 0.0
    if head == "zeros":
        return "zeros", None, 0.0
    if head.startswith("none"):
        return "value", None, 0.0
    return "rule", None, 0.0


def differences(a, b, tolerance: float, path: str = "") -> list[tuple[str, object, object]]:
    """Where two parsed scenarios differ, leaf by leaf (numbers to a relative tolerance)."""
    if a is None or b is None:
        return [] if a is b else [(path, a, b)]
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        same = x.shape == y.shape and np.allclose(x, y, rtol=tolerance, atol=0)
        return [] if same else [(path, a, b)]
    if isinstance(a, numbers.Real) and isinstance(b, numbers.Real):
        same = type(a) is type(b) or not isinstance(a, bool) and not isinstance(b, bool)
        same = same and (a == b or math.isclose(a, b, rel_tol=tolerance))
        return [] if same else [(path, a, b)]
    if type(a) is not type(b):
        return [(path, a, b)]
    if isinstance(a, (list, tuple)):
        if len(a) != len(b):
            return [(path, a, b)]
        return [
            d
            for i, (x, y) in enumerate(zip(a, b))
            for d in differences(x, y, tolerance, f"{path}[{i}]")
        ]
    if isinstance(a, dict):
        if a.keys() != b.keys():
            return [(path, a, b)]
        return [d for k in a for d in differences(a[k], b[k], tolerance, f"{path}.{k}")]
    if hasattr(a, "__dict__"):
        # a Scenario's ``source`` is the TOML as written: a default spelt out differs there
        fields = {k: v for k, v in vars(a).items() if k != "source"}
        others = {k: v for k, v in vars(b).items() if k != "source"}
        return differences(fields, others, tolerance, f"{path}<{type(a).__name__}>")
    return [] if a == b else [(path, a, b)]


@functools.cache
def bases() -> list[tuple[str, dict]]:
    """Scenario data that reach every table: the bundled scenarios and VARIANTS."""
    named = [
        (n, tomllib.loads((scenario_dir() / f"{n}.toml").read_text())) for n in list_scenarios()
    ]
    return named + [(f"variant {i}", v) for i, v in enumerate(VARIANTS + DEFAULT_VARIANTS)]


DEFAULT_VARIANTS = [
    variant(**{"plant": {}}),
    variant(**{"plant": {"engine": "mujoco", "mujoco": {}}}),
    variant(**{"task.force": {"type": "line", "start": 3.0, "end": 4.0, "duration": 1.0}}),
]  # fmt: skip


def sites(key: str, contexts: list[str], most: int = 4):
    """(base name, base data, the table holding ``key``, its leaf name) for the first
    ``most`` bases in which the key's table exists and matches the contexts (a value such
    as "coulomb" or "sampled" among the table's strings)."""
    table, _, leaf = key.rpartition(".")
    concrete = placeholders().get(table.partition(".")[0], [table])
    rest = table.partition(".")[2] if table.startswith("<") else ""
    found = []
    for name, data in bases():
        for path in concrete:
            node = data
            for part in filter(None, f"{path}.{rest}".strip(".").split(".")):
                node = node.get(part) if isinstance(node, dict) else None
            for site in node if isinstance(node, list) else [node]:
                strings = {v for v in site.values() if isinstance(v, str)} if site else set()
                if isinstance(site, dict) and (not contexts or set(contexts) & strings):
                    found.append((f"{name}: {path}", data, site, leaf))
    return found[:most]


def parse_with(data: dict, site: dict, leaf: str, value) -> object:
    """Parse ``data`` with ``site[leaf]`` set to ``value`` (removed for ``_ABSENT``)."""
    saved = dict(site)
    try:
        site.pop(leaf, None)
        if value is not _ABSENT:
            site[leaf] = value
        return parse_scenario(copy.deepcopy(data))
    finally:
        site.clear()
        site.update(saved)


_ABSENT = object()


def test_the_default_column_parses():
    kinds = {}
    for key, row in doc_rows().items():
        for head, _ in default_clauses(row["default"]):
            kinds.setdefault(default_value(head)[0], []).append(key)
    assert len(kinds["value"]) > 50 and len(kinds["required"]) > 30
    rules = {k for k in kinds["rule"] if "table" not in doc_rows()[k]["type"]}
    assert rules <= set(RULE_DEFAULTS) <= set(doc_rows()), "neither a value nor required"
    assert default_clauses("`1e-3` (`coulomb` only)") == [("`1e-3`", ["coulomb"])]
    assert default_value("2π/2¹⁸ ≈ `2.4e-5`") == ("value", 2.4e-5, 0.05)


def test_every_documented_default_is_what_the_parser_uses():
    """For every key and context: the scenario parsed without the key equals the one parsed
    with the documented default written out (or, for a default no TOML value can write,
    such as "no limit", it differs from one with the key set only where it has that value)."""
    checked, unreached, wrong = [], [], []
    for key, row in doc_rows().items():
        if "table" in row["type"] or key.endswith(">") or key in RULE_DEFAULTS:
            continue
        for head, contexts in clauses(row):
            kind, value, tolerance = default_value(head)
            if kind == "required":
                continue
            for context in contexts or [None]:
                reached = 0
                for where, data, site, leaf in sites(key, [context] if context else []):
                    try:
                        absent = parse_with(data, site, leaf, _ABSENT)
                    except ScenarioError:  # the key is needed here (simulation.mode, sampled)
                        continue
                    reached += 1
                    if kind == "zeros":
                        value = [0.0] * len(data["robot"]["q0"])
                    if value is None or value == math.inf:  # no TOML literal: set it to 1
                        try:
                            other = parse_with(data, site, leaf, 1.0 if value else [0.1, 0.2, 0.3])
                        except ScenarioError as exc:
                            if "only for a sampled loop" in str(exc):
                                continue  # documented as sampled-only: this site is not one
                            raise
                        diff = differences(absent, other, 0.0)
                        if not diff or any(d[1] != value for d in diff):
                            wrong.append(f"{where}.{leaf}: documented {head}, parser: {diff}")
                    else:
                        given = parse_with(data, site, leaf, value)
                        diff = differences(absent, given, tolerance)
                        if diff:
                            wrong.append(f"{where}.{leaf}: documented {head}, parser: {diff}")
                    checked.append(key)
                if not reached:
                    unreached.append(f"{key} ({context})")
    assert not unreached, f"no scenario reaches these keys' tables: {unreached}"
    assert not wrong, "\n".join(wrong)
    assert len(set(checked)) > 50


def test_every_required_key_is_required():
    """Removing a key documented as required is an error that names it."""
    checked = 0
    for key, row in doc_rows().items():
        if key.endswith(">"):
            continue
        for head, contexts in clauses(row):
            if default_value(head)[0] != "required":
                continue
            for context in contexts or [None]:
                reached = list(sites(key, [context] if context else []))
                assert reached, f"no scenario reaches {key} ({context})"
                for _, data, site, leaf in reached:
                    if leaf not in site:
                        continue
                    with pytest.raises(ScenarioError, match=re.escape(leaf)):
                        parse_with(data, site, leaf, _ABSENT)
                    checked += 1
    assert checked > 30


def valid_range(cell: str, whole: bool) -> tuple[list, list] | None:
    """(values the parser must refuse, values it must accept) for a "valid" cell that starts
    with a range: "> 0", "≥ 0", "≥ 1", "in [0, 1)", "in (0, 0.5)"; None for other cells."""
    step = 1 if whole else 1e-9
    bound = re.match(r"^(>|≥) (\d+)(?![\d.])", cell)
    if bound:
        low = int(bound.group(2))
        if bound.group(1) == ">":
            return [low, low - 1], []
        return [low - step if low else -step], [low if whole else float(low)]
    interval = re.match(r"^in ([\[(])([\d.]+), ([\d.]+)([\])])", cell)
    if interval:
        low, high = float(interval.group(2)), float(interval.group(3))
        refused = [low - step, high + step]
        accepted = [(low + high) / 2]
        (accepted if interval.group(1) == "[" else refused).append(low)
        (accepted if interval.group(4) == "]" else refused).append(high)
        return refused, accepted
    return None


def test_every_documented_range_is_what_the_parser_checks():
    """A value just outside a documented range is an error naming the key; its closed ends
    are accepted (checked at every scenario whose table holds the key's context)."""
    checked, wrong = set(), []
    for key, row in doc_rows().items():
        ranges = valid_range(row["valid"], "whole" in row["type"])
        if ranges is None or key.endswith(">") or row["type"].startswith("list"):
            continue
        refused, accepted = ranges
        contexts = sorted({n for _, names in clauses(row) for n in names})
        for context in contexts or [None]:
            for where, data, site, leaf in sites(key, [context] if context else []):
                try:
                    parse_with(data, site, leaf, _ABSENT if leaf not in site else site[leaf])
                except ScenarioError:
                    continue  # the key cannot stand here as it is
                for value in refused:
                    try:
                        parse_with(data, site, leaf, value)
                        wrong.append(f"{where}.{leaf} = {value!r} accepted (valid: {row['valid']})")
                    except ScenarioError as exc:
                        if leaf not in str(exc):
                            wrong.append(f"{where}.{leaf} = {value!r}: {exc}")
                for value in accepted:
                    try:
                        parse_with(data, site, leaf, value)
                    except ScenarioError as exc:
                        wrong.append(f"{where}.{leaf} = {value!r} refused: {exc}")
                checked.add(key)
    assert not wrong, "\n".join(wrong)
    assert len(checked) > 40


def test_the_range_column_parses():
    assert valid_range("> 0; a list has one per joint", False) == ([0, -1], [])
    assert valid_range("≥ 0", True) == ([-1], [0])
    assert valid_range("in (0, 0.5)", False) == ([-1e-9, 0.5 + 1e-9, 0.0, 0.5], [0.25])
    assert valid_range("> `rho_inf`", False) is None
