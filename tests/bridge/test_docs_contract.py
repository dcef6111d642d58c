"""docs/protocol.md and docs/conventions.md stay true for a bridge author who reads only them:
every field their tables name exists, the task-file example loads, the presets listed are the
planner's, and the pointers (touchpath conformance, docs/bridge.md) lead somewhere."""

from __future__ import annotations

import json
import re
from pathlib import Path

from touchpath.protocol import MESSAGE_TYPES, from_map
from touchpath.protocol.messages import ContactReport, ExecutorInfo
from touchpath.scenes.task import TaskSpec, load_task

DOCS = Path(__file__).resolve().parents[2] / "docs"
PROTOCOL = (DOCS / "protocol.md").read_text()
CONVENTIONS = (DOCS / "conventions.md").read_text()


def _section(text: str, heading: str) -> str:
    start = text.index(heading)
    rest = text[start + len(heading) :]
    nxt = re.search(r"^#{2,3} ", rest, flags=re.MULTILINE)
    return rest[: nxt.start()] if nxt else rest


def _table_fields(text: str) -> set[str]:
    """Backticked names in the first column of every table row."""
    names: set[str] = set()
    for line in text.splitlines():
        if line.startswith("| `"):
            first = line.split("|")[1]
            names |= set(re.findall(r"`([a-z_]+)`", first))
    return names


def test_every_field_the_message_tables_name_exists() -> None:
    """Each field in a section 5 table is a field of the message its heading names (or of
    ContactReport, the map inside a Result)."""
    by_kind = {cls.KIND: cls for cls in MESSAGE_TYPES}
    headings = re.findall(r"^### 5\.\d .*$", PROTOCOL, flags=re.MULTILINE)
    checked = 0
    for heading in headings:
        kinds = re.findall(r'`kind: "([a-z_]+)"`', heading)
        if not kinds:
            continue
        known = set().union(*(by_kind[k].model_fields for k in kinds if k in by_kind))
        if "result" in kinds:
            known |= set(ContactReport.model_fields)
        names = _table_fields(_section(PROTOCOL, heading))
        assert names <= known, (heading, sorted(names - known))
        checked += len(names)
    assert checked > 50


def test_the_executor_info_example_decodes_with_workspace_left_out_or_null() -> None:
    """Section 11's ExecutorInfo (with a workspace) also decodes without one or with null."""
    block = _section(PROTOCOL, "### ExecutorInfo")
    example = json.loads(re.findall(r"```json\n(.*?)\n```", block, flags=re.DOTALL)[0])
    assert isinstance(from_map(example), ExecutorInfo)
    assert from_map({**example, "workspace": None}).workspace is None  # type: ignore[attr-defined]
    bare = {k: v for k, v in example.items() if k not in ("workspace", "dh", "features", "scene")}
    assert isinstance(from_map(bare), ExecutorInfo)


def test_the_task_file_example_loads_and_the_tables_name_every_field(tmp_path: Path) -> None:
    """conventions.md's hardware task file loads as it stands (no scene, no held object,
    params auto); its two tables name exactly TaskSpec's fields; the presets it lists are
    the planner's."""
    section = _section(CONVENTIONS, "## Task files")
    example = re.findall(r"```json\n(.*?)\n```", section, flags=re.DOTALL)[0]
    path = tmp_path / "cell7.json"
    path.write_text(example)
    task = load_task(path)
    assert task.params == "auto" and task.held_object == [] and task.scene_xml is None
    assert _table_fields(section) == set(TaskSpec.model_fields)
    from touchpath.method.params import preset_names

    listed = set(
        re.findall(r"`(auto|[a-z]+_[a-z_]+)`", section.split("| `params`")[1].split("\n")[0])
    )
    assert listed == set(preset_names()), listed


def test_section_10_points_to_touchpath_conformance_and_the_bridge_tutorial() -> None:
    """The command section 10 names exists in the base install and docs/bridge.md exists."""
    from touchpath.cli.main import COMMANDS

    assert "touchpath conformance --cell" in _section(PROTOCOL, "## 10.")
    assert COMMANDS["conformance"].module == "touchpath.bridge.conformance"
    assert COMMANDS["conformance"].extra == ""
    assert (DOCS / "bridge.md").is_file()
