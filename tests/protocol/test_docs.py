"""docs/protocol.md stays true: its examples decode, and it names every key and kind."""

from __future__ import annotations

import json
import re
from pathlib import Path

from touchpath.protocol import MESSAGE_TYPES, from_map, keys

DOC = Path(__file__).resolve().parents[2] / "docs" / "protocol.md"


def _examples() -> list[dict[str, object]]:
    blocks = re.findall(r"```json\n(.*?)\n```", DOC.read_text(), flags=re.DOTALL)
    return [json.loads(b) for b in blocks]


def test_every_example_in_the_doc_is_a_valid_message() -> None:
    """Each JSON example validates as the message its kind names."""
    examples = _examples()
    kinds = {from_map(obj).KIND for obj in examples}
    assert kinds == {cls.KIND for cls in MESSAGE_TYPES}


def test_doc_lists_every_key() -> None:
    """Every key suffix of touchpath.protocol.keys appears in the doc's key table."""
    text = DOC.read_text()
    cell = "c"
    for key in (
        keys.trajectory(cell),
        keys.result(cell),
        keys.state(cell),
        keys.command(cell),
        keys.info(cell),
        keys.check(cell),
        keys.planner_job(cell),
    ):
        assert f"`{key.removeprefix('touchpath/c/')}`" in text
    for suffix in ("planner/events/<run_id>", "heartbeat/<role>", "alive/<role>"):
        assert f"`{suffix}`" in text
