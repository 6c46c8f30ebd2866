"""The one YAML reader of every spec: duplicate keys, size, alias expansion, nesting, encoding,
NUL bytes and folders are refused with one located line; the shipped specs load exactly as
before; arbitrary bytes and arbitrary YAML trees either load or raise a SpecError (no simulator)."""

from __future__ import annotations

import contextlib
import json
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from skillchain.curricula.spec import load_curriculum_spec
from skillchain.errors import SpecError
from skillchain.graph.spec import load_task_spec
from skillchain.skills.spec import load_skill_spec
from skillchain.specio import spec_hash
from skillchain.yamlio import MAX_BYTES, MAX_DEPTH, MAX_NODES, read_yaml

ROOT = Path(__file__).resolve().parents[1]
LOADERS = {"skills": load_skill_spec, "tasks": load_task_spec, "curricula": load_curriculum_spec}


def _file(tmp_path: Path, text: str | bytes, name: str = "spec.yaml") -> Path:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


ADDED_SINCE = (
    ("scene", "controller_impl", "fast"),
    ("train", "n_envs", 1),
    ("subtasks", "requires", None),
    ("subtasks", "persistent", False),
    ("start", "chain_fraction", 1.0),
)
"""Fields (section, key) added after ``shipped_specs.json`` was recorded, with their defaults
(a section that is a list: the key of each of its items)."""
NESTED_ADDED_SINCE = (
    ("placement", "on", []),
    ("objects", "door_opening", 0.1),
    ("objects", "spout_reach", 0.16),
    ("particles", "source", None),
    ("particles", "rate", 10.0),
    ("particles", "open_above", 0.5),
    ("particles", "speed", 0.2),
    ("variants", "placement", None),
    ("objects", "sockets", None),
    ("objects", "pegs", []),
    ("connections", "max_yaw_deg", None),
)
"""Fields added since, in every mapping held under a key (``placement``), or in every item of a
list held under it (``objects``), at any depth."""
TOP_ADDED_SINCE = (("order_from", None), ("agreement", 0.8), ("stage_at", "subtask"), ("decisions", None))
"""Top-level fields added since (a backward curriculum's recorded play order and stages)."""


def _drop_added(mine: object, theirs: object) -> None:
    """Removes :data:`NESTED_ADDED_SINCE` fields at their defaults where ``theirs`` lacks them."""
    if isinstance(mine, list) and isinstance(theirs, list):
        for a, b in zip(mine, theirs, strict=False):
            _drop_added(a, b)
    if not (isinstance(mine, dict) and isinstance(theirs, dict)):
        return
    for holder, key, default in NESTED_ADDED_SINCE:
        inner, recorded = mine.get(holder), theirs.get(holder)
        # A holder is a mapping (placement) or a list of them (a scene's objects).
        pairs = (
            zip(inner, recorded, strict=False)
            if isinstance(inner, list) and isinstance(recorded, list)
            else [(inner, recorded)]
        )
        for item, was in pairs:
            at_default = isinstance(item, dict) and item.get(key, object()) == default
            if at_default and isinstance(was, dict) and key not in was:
                del item[key]  # type: ignore[union-attr]
    for k, v in mine.items():
        _drop_added(v, theirs.get(k))


def test_every_shipped_spec_loads_as_it_did_before_the_reader() -> None:
    # Recorded with the loaders of 7504f4d (PyYAML's compose + load), before this reader.
    recorded = json.loads((ROOT / "tests" / "data" / "shipped_specs.json").read_text())
    shipped = {f"{d}/{p.name}" for d in LOADERS for p in (ROOT / d).glob("*.yaml")}
    assert set(recorded) <= shipped  # files added since load on their own (their own tests)
    for name, want in recorded.items():
        folder, _ = name.split("/")
        model = LOADERS[folder](ROOT / name)
        dump = model.model_dump(mode="json")
        for section, key, default in ADDED_SINCE:  # fields added after the recording, at their defaults
            items = dump.get(section, {})
            recorded = want["dump"].get(section, {})
            pairs = zip(items, recorded, strict=True) if isinstance(items, list) else [(items, recorded)]
            for mine, theirs in pairs:
                if key not in theirs and mine.get(key, object()) == default:
                    del mine[key]
        _drop_added(dump, want["dump"])
        for key, default in TOP_ADDED_SINCE:
            if key not in want["dump"] and dump.get(key, object()) == default:
                del dump[key]
        assert dump == want["dump"], name
        assert spec_hash(model) == want["hash"], name


def test_libyaml_reads_every_shipped_file_as_the_pure_python_parser(monkeypatch: pytest.MonkeyPatch) -> None:
    import skillchain.yamlio as yamlio

    files = sorted(p for d in ("skills", "tasks", "curricula") for p in (ROOT / d).rglob("*.yaml"))
    fast = {p: read_yaml(p) for p in files}

    class PurePython(yaml.SafeLoader):
        yaml_implicit_resolvers = yamlio._Loader.yaml_implicit_resolvers

    monkeypatch.setattr(yamlio, "_Loader", PurePython)
    assert len(files) > 30
    for path in files:
        assert read_yaml(path) == fast[path], path  # the same data, and every key's line and column


def test_a_duplicate_key_names_both_lines(tmp_path: Path) -> None:
    path = _file(tmp_path, "name: kitchen\nscene: {}\nname: stool\n")
    with pytest.raises(SpecError, match=r"spec.yaml:3:1: duplicate key 'name' \(first at line 1\)"):
        read_yaml(path)


def test_on_stays_a_key_and_marks_point_at_keys(tmp_path: Path) -> None:
    data, marks = read_yaml(_file(tmp_path, "bind:\n  on: pad\nlist:\n  - a\n  - b\n"))
    assert data == {"bind": {"on": "pad"}, "list": ["a", "b"]}
    assert marks[("bind", "on")] == (2, 3) and marks[("list", 1)] == (5, 5)


def test_an_alias_bomb_is_refused_by_its_expanded_size(tmp_path: Path) -> None:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join(f'*a{i - 1}' for _ in range(10))}]" for i in range(1, 9)]
    with pytest.raises(SpecError, match=f"more than {MAX_NODES:,} values"):
        read_yaml(_file(tmp_path, "\n".join(lines) + "\n"))


@pytest.mark.parametrize("depth", [MAX_DEPTH + 2, 5_000])  # lists in lists: the innermost at depth - 1
def test_deep_nesting_is_refused(tmp_path: Path, depth: int) -> None:
    with pytest.raises(SpecError, match=f"nested more than {MAX_DEPTH} levels"):
        read_yaml(_file(tmp_path, "[" * depth + "]" * depth + "\n"))


def test_a_file_past_the_size_limit_is_refused_before_it_is_parsed(tmp_path: Path) -> None:
    path = _file(tmp_path, "k: v\n" * (MAX_BYTES // 5 + 1))
    with pytest.raises(SpecError, match=f"a spec file has at most {MAX_BYTES:,}"):
        read_yaml(path)
    read_yaml(_file(tmp_path, "k: v\n#" + "x" * (MAX_BYTES - 7) + "\n", "ok.yaml"))  # exactly at the limit


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"name: a\nsize: [1, 2]\x00\n", r"spec.yaml:2: a NUL byte"),
        (b"name: caf\xe9\n", r"spec.yaml:1:10: not UTF-8 \(byte 0xe9\)"),
    ],
)
def test_binary_content_is_one_located_line(tmp_path: Path, content: bytes, message: str) -> None:
    with pytest.raises(SpecError, match=message):
        read_yaml(_file(tmp_path, content))


def test_a_folder_or_a_missing_file_is_one_line(tmp_path: Path) -> None:
    with pytest.raises(SpecError, match="is a folder, not a spec file"):
        read_yaml(tmp_path)
    with pytest.raises(SpecError, match="no such file"):
        read_yaml(tmp_path / "nope.yaml")


_FUZZ = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
_scalars = st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=12)
_trees = st.recursive(
    _scalars,
    lambda kids: st.lists(kids, max_size=4) | st.dictionaries(st.text(max_size=8), kids, max_size=4),
    max_leaves=20,
)


def _loads_or_spec_error(path: Path) -> None:
    for load in LOADERS.values():
        with contextlib.suppress(SpecError):
            load(path)


@_FUZZ
@given(content=st.binary(max_size=400))
def test_arbitrary_bytes_load_or_raise_a_spec_error(tmp_path: Path, content: bytes) -> None:
    _loads_or_spec_error(_file(tmp_path, content))


@_FUZZ
@given(tree=_trees)
def test_arbitrary_yaml_trees_load_or_raise_a_spec_error(tmp_path: Path, tree: object) -> None:
    _loads_or_spec_error(_file(tmp_path, yaml.safe_dump(tree)))


@_FUZZ
@given(kind=st.sampled_from(sorted(LOADERS)), data=st.data())
def test_shipped_specs_with_a_value_replaced_load_or_raise_a_spec_error(
    tmp_path: Path, kind: str, data: st.DataObject
) -> None:
    files = sorted((ROOT / kind).glob("*.yaml"))
    spec = yaml.safe_load(data.draw(st.sampled_from(files)).read_text())
    node = spec
    for _ in range(data.draw(st.integers(1, 3))):  # walk down to a random mapping
        if not isinstance(node, dict) or not node:
            break
        key = data.draw(st.sampled_from(sorted(node, key=str)))
        if isinstance(node[key], dict):
            node = node[key]
        else:
            node[key] = data.draw(_trees)
            break
    with contextlib.suppress(SpecError):
        LOADERS[kind](_file(tmp_path, yaml.safe_dump(spec)))
