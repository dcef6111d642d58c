"""Session config defaults, config files, CLI flags and a loopback exchange."""

from __future__ import annotations

import argparse
import json
import os
import signal
import threading
from pathlib import Path

import pytest
from zenoh import open as zenoh_open

from touchpath.protocol import Heartbeat, decode, encode
from touchpath.protocol.session import (
    add_session_arguments,
    config_from_args,
    endpoint,
    install_stop_handlers,
    make_config,
    open_session,
)


def _get(config: object, key: str) -> object:
    return json.loads(config.get_json(key))  # type: ignore[attr-defined]


def test_default_config_is_loopback_peer_without_multicast() -> None:
    """Default config: peer, loopback hub + ephemeral listen, connect to hub, no multicast."""
    config = make_config(port=17001)
    assert _get(config, "mode") == "peer"
    assert _get(config, "listen/endpoints") == ["tcp/127.0.0.1:17001", "tcp/127.0.0.1:0"]
    assert _get(config, "listen/exit_on_failure") is False
    assert _get(config, "connect/endpoints") == ["tcp/127.0.0.1:17001"]
    assert _get(config, "scouting/multicast/enabled") is False


def test_hub_flag_does_not_change_defaults() -> None:
    """Every node gets the same defaults, so two 'hub' callers can share a port."""
    assert str(make_config(hub=True, port=17002)) == str(make_config(hub=False, port=17002))


def test_explicit_endpoints_replace_defaults() -> None:
    """--listen/--connect lists replace the defaults; a failing explicit listen is fatal."""
    config = make_config(listen=["tcp/127.0.0.1:17008"], connect=["tcp/127.0.0.1:17009"])
    assert _get(config, "listen/endpoints") == ["tcp/127.0.0.1:17008"]
    assert _get(config, "listen/exit_on_failure") in (None, True)
    assert _get(config, "connect/endpoints") == ["tcp/127.0.0.1:17009"]


def test_default_port_comes_from_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    """TOUCHPATH_ZENOH_PORT replaces 7447 in the default endpoint."""
    monkeypatch.delenv("TOUCHPATH_ZENOH_PORT", raising=False)
    assert endpoint() == "tcp/127.0.0.1:7447"
    monkeypatch.setenv("TOUCHPATH_ZENOH_PORT", "17003")
    assert endpoint() == "tcp/127.0.0.1:17003"


def test_config_file_and_env_variable_replace_defaults(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A JSON5 file (argument or $ZENOH_CONFIG) is used as is; explicit lists override it."""
    path = tmp_path / "zenoh.json5"
    path.write_text(
        '{ mode: "peer", // a comment, JSON5\n'
        ' connect: { endpoints: ["tcp/127.0.0.1:17004"] },'
        " scouting: { multicast: { enabled: false } } }"
    )
    config = make_config(hub=False, config_file=path)
    assert _get(config, "connect/endpoints") == ["tcp/127.0.0.1:17004"]
    monkeypatch.setenv("ZENOH_CONFIG", str(path))
    config = make_config(hub=True, listen=["tcp/127.0.0.1:17005"])
    assert _get(config, "connect/endpoints") == ["tcp/127.0.0.1:17004"]
    assert _get(config, "listen/endpoints") == ["tcp/127.0.0.1:17005"]


def test_cli_flags_build_the_config() -> None:
    """--cell/--connect/--listen/--port/--zenoh-config parse and produce the config."""
    parser = argparse.ArgumentParser()
    add_session_arguments(parser)
    args = parser.parse_args(["--cell", "c2", "--connect", "tcp/127.0.0.1:17006"])
    assert args.cell == "c2"
    config = config_from_args(args, hub=False)
    assert _get(config, "connect/endpoints") == ["tcp/127.0.0.1:17006"]
    args = parser.parse_args(["--port", "17007"])
    assert _get(config_from_args(args), "connect/endpoints") == ["tcp/127.0.0.1:17007"]


def test_cli_refuses_invalid_cell() -> None:
    """A cell name with a wildcard is refused before any session opens."""
    parser = argparse.ArgumentParser()
    add_session_arguments(parser)
    with pytest.raises(Exception, match="cell"):
        config_from_args(parser.parse_args(["--cell", "a*"]), hub=True)


def test_two_sessions_exchange_a_message_on_loopback(port: int) -> None:
    """Two sessions with the default config on 127.0.0.1:<port> deliver a put."""
    got = threading.Event()
    seen: list[Heartbeat] = []

    def on_sample(sample: object) -> None:
        seen.append(decode(sample.payload.to_bytes(), Heartbeat))  # type: ignore[attr-defined]
        got.set()

    with (
        open_session(make_config(port=port)) as hub,
        open_session(make_config(port=port)) as peer,
    ):
        sub = hub.declare_subscriber("touchpath/test/x", on_sample)
        pub = peer.declare_publisher("touchpath/test/x")
        matched = threading.Event()
        listener = pub.declare_matching_listener(lambda s: matched.set() if s.matching else None)
        assert matched.wait(10)
        pub.put(encode(Heartbeat(role="r", period_s=0.1)))
        assert got.wait(5)
        listener.undeclare()
        pub.undeclare()
        sub.undeclare()
    assert seen[0].role == "r"


def test_stop_handlers_turn_sigterm_into_an_event() -> None:
    """After install_stop_handlers, SIGTERM sets the event instead of killing."""
    old_int, old_term = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    try:
        stop = install_stop_handlers()
        os.kill(os.getpid(), signal.SIGTERM)
        assert stop.wait(2)
    finally:
        signal.signal(signal.SIGINT, old_int)
        signal.signal(signal.SIGTERM, old_term)


def test_nodes_stay_linked_after_the_hub_port_owner_closes(port: int) -> None:
    """Two peers keep talking after the session owning the hub port closes."""
    owner = zenoh_open(make_config(port=port))
    with open_session(make_config(port=port)) as a, open_session(make_config(port=port)) as b:
        try:
            got = threading.Event()
            sub = a.declare_subscriber("touchpath/test/m", lambda _s: got.set())
            pub = b.declare_publisher("touchpath/test/m")
            matched = threading.Event()
            listener = pub.declare_matching_listener(
                lambda s: matched.set() if s.matching else None
            )
            assert matched.wait(10)
        finally:
            owner.close()
        pub.put(b"x")
        assert got.wait(5)
        listener.undeclare()
        pub.undeclare()
        sub.undeclare()
