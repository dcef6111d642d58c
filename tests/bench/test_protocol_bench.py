"""`touchpath bench bus`: the CLI contract and the JSON figures."""

from __future__ import annotations

import argparse
import json

import pytest

from touchpath.bench import protocol as bench


@pytest.mark.integration
def test_bench_bus_prints_messages_p50_p99_as_json(capsys: pytest.CaptureFixture[str]) -> None:
    """run(--json -n 50) times 50 messages through a child process and prints the figures."""
    parser = argparse.ArgumentParser()
    bench.add_arguments(parser)
    assert bench.run(parser.parse_args(["--json", "-n", "50", "--rate", "1000"])) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["messages"] == 50
    assert 0 < figures["p50_ms"] <= figures["p99_ms"] < 1000
