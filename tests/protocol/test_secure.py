"""--secure: the certificates of `touchpath certs`, Zenoh's mutual TLS and the access-control
rules of touchpath.protocol.secure, over real Zenoh sessions on loopback (in this process)."""

from __future__ import annotations

import json
import queue
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import zenoh
from cryptography import x509
from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

from touchpath.cli.certs import make_certs
from touchpath.protocol import keys
from touchpath.protocol.secure import (
    CERT_ROLES,
    MAX_MESSAGE_BYTES,
    SecureError,
    acl,
    connected,
    connection_problem,
    secure_config,
    templates,
)
from touchpath.protocol.session import free_loopback_port, make_config, open_session

REPO = Path(__file__).resolve().parents[2]
CELL = "sec"


@pytest.fixture(scope="module")
def certs(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """This cell's certificates, and another CA's with the same role names."""
    base = tmp_path_factory.mktemp("certs")
    make_certs(base / "cell", CELL)
    make_certs(base / "other", CELL)
    return base / "cell", base / "other"


def _wait(predicate, timeout_s: float = 5.0) -> bool:  # type: ignore[no-untyped-def]
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.02)
    return True


def test_certificates_carry_the_role_sans_and_usages(certs: tuple[Path, Path]) -> None:
    """CN = role, OU = cell, SAN localhost + 127.0.0.1, server+client auth, signed by the CA;
    private keys readable by their owner only."""
    cell, _ = certs
    ca = x509.load_pem_x509_certificate((cell / "ca.pem").read_bytes())
    assert ca.extensions.get_extension_for_class(x509.BasicConstraints).value.ca
    for role in CERT_ROLES:
        cert = x509.load_pem_x509_certificate((cell / f"{role}.pem").read_bytes())
        assert cert.subject.get_attributes_for_oid(NameOID.COMMON_NAME)[0].value == role
        assert (
            cert.subject.get_attributes_for_oid(NameOID.ORGANIZATIONAL_UNIT_NAME)[0].value == CELL
        )
        san = cert.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
        assert "localhost" in san.get_values_for_type(x509.DNSName)
        assert [str(ip) for ip in san.get_values_for_type(x509.IPAddress)] == ["127.0.0.1"]
        eku = cert.extensions.get_extension_for_class(x509.ExtendedKeyUsage).value
        assert {ExtendedKeyUsageOID.SERVER_AUTH, ExtendedKeyUsageOID.CLIENT_AUTH} <= set(eku)
        assert not cert.extensions.get_extension_for_class(x509.BasicConstraints).value.ca
        cert.verify_directly_issued_by(ca)
        assert (cell / f"{role}.key").stat().st_mode & 0o077 == 0
    assert json.loads((cell / "cell.json").read_text())["cell"] == CELL


def test_an_existing_ca_is_not_overwritten(certs: tuple[Path, Path]) -> None:
    """A second `touchpath certs` into the same folder refuses (the roles would be orphaned)."""
    with pytest.raises(FileExistsError):
        make_certs(certs[0], CELL)


def test_missing_files_are_one_clear_error(tmp_path: Path) -> None:
    """--secure on a folder without the role's files names the file and the command."""
    with pytest.raises(SecureError, match=r"no ca\.pem.*touchpath certs"):
        secure_config(tmp_path, "planner", CELL, 7447)


def test_certificates_of_another_cell_are_refused_naming_both(
    certs: tuple[Path, Path],
) -> None:
    """--secure with this cell's folder on another --cell is one clear error naming both
    cells (a planner of the first cell could otherwise drive the second's arm)."""
    assert secure_config(certs[0], "executor", CELL, 7447) is not None
    with pytest.raises(SecureError, match=rf"made for cell '{CELL}', not 'other_cell'"):
        secure_config(certs[0], "executor", "other_cell", 7447)


class _Executor:
    """A stand-in executor node on the hub (executor certificate): what it received."""

    def __init__(self, cell_dir: Path, port: int) -> None:
        self.session = zenoh.open(secure_config(cell_dir, "executor", CELL, port))
        self.got: queue.Queue[tuple[str, bytes]] = queue.Queue()

        def on(kind: str):  # type: ignore[no-untyped-def]
            return lambda s: self.got.put((kind, s.payload.to_bytes()))

        def on_query(q: zenoh.Query) -> None:
            self.got.put(("command", q.payload.to_bytes() if q.payload else b""))
            q.reply(q.key_expr, b"ok")

        s = self.session
        self.entities = [
            s.declare_subscriber(keys.trajectory(CELL), on("trajectory")),
            s.declare_subscriber(keys.heartbeat(CELL, "planner"), on("heartbeat")),
            s.declare_subscriber(keys.result(CELL), on("result")),
            s.declare_queryable(keys.command(CELL), on_query),
            s.liveliness().declare_token(keys.alive(CELL, "executor")),
        ]
        self.presence: queue.Queue[str] = queue.Queue()
        self.entities.append(
            s.liveliness().declare_subscriber(
                keys.alive(CELL, "planner"), lambda smp: self.presence.put(str(smp.kind))
            )
        )

    def drain(self) -> list[tuple[str, bytes]]:
        out = []
        while not self.got.empty():
            out.append(self.got.get())
        return out

    def close(self) -> None:
        for e in self.entities:
            e.undeclare()  # type: ignore[attr-defined]
        self.session.close()


@pytest.fixture
def executor(certs: tuple[Path, Path]) -> Iterator[tuple[_Executor, int]]:
    port = free_loopback_port()
    ex = _Executor(certs[0], port)
    try:
        yield ex, port
    finally:
        ex.close()


def _probe(session: zenoh.Session, role: str) -> list[bytes]:
    """What a node with ``session`` tries: a trajectory, a planner heartbeat and token, a
    forged result, a command query. Returns the command replies it got."""
    session.put(keys.trajectory(CELL), role.encode())
    session.put(keys.heartbeat(CELL, "planner"), role.encode())
    session.put(keys.result(CELL), role.encode())
    token = session.liveliness().declare_token(keys.alive(CELL, "planner"))
    replies = [
        r.ok.payload.to_bytes()
        for r in session.get(keys.command(CELL), payload=b"stop", timeout=1.0)
        if r.ok is not None
    ]
    time.sleep(0.3)  # the token's declaration, if routed, arrives within this
    token.undeclare()
    return replies


@pytest.mark.parametrize("role", ["monitor", "operator", "executor", "router"])
def test_roles_without_the_right_are_dropped_by_the_receiver(
    certs: tuple[Path, Path], executor: tuple[_Executor, int], role: str
) -> None:
    """A monitor, an operator, a second executor or the router's certificate used on the hub
    (valid certificates of this cell): their trajectory, planner heartbeat and token and
    command never arrive, nor a forged result but an executor's (its right)."""
    ex, port = executor
    with open_session(secure_config(certs[0], role, CELL, port)) as session:
        assert _wait(lambda: connected(session)), "no TLS session with a valid certificate"
        replies = _probe(session, role)
    got = [kind for kind, _ in ex.drain()]
    assert replies == [] and ex.presence.empty(), replies
    assert got == (["result"] if role == "executor" else []), got


def test_the_planner_may_drive_the_executor(
    certs: tuple[Path, Path], executor: tuple[_Executor, int]
) -> None:
    """The planner's trajectory, heartbeat, token and command arrive; its result does not."""
    ex, port = executor
    with open_session(secure_config(certs[0], "planner", CELL, port)) as session:
        assert _wait(lambda: connected(session))
        replies = _probe(session, "planner")
    got = sorted({kind for kind, _ in ex.drain()})
    assert replies == [b"ok"]
    assert got == ["command", "heartbeat", "trajectory"]  # not "result": only executors
    assert ex.presence.get(timeout=2.0) == str(zenoh.SampleKind.PUT)


@pytest.mark.parametrize("outsider", ["plain tcp", "tls without certificate", "another CA"])
def test_outsiders_get_no_session(
    certs: tuple[Path, Path], executor: tuple[_Executor, int], outsider: str, tmp_path: Path
) -> None:
    """No certificate, or one of another CA: zenoh.open succeeds but links to nothing, nothing
    arrives, and connection_problem says a node listens but refused the handshake."""
    ex, port = executor
    if outsider == "plain tcp":
        config = make_config(connect=[f"tcp/127.0.0.1:{port}"], listen=["tcp/127.0.0.1:0"])
    elif outsider == "another CA":
        config = secure_config(certs[1], "planner", CELL, port)
    else:
        config = zenoh.Config()
        config.insert_json5("mode", '"peer"')
        config.insert_json5("connect/endpoints", json.dumps([f"tls/127.0.0.1:{port}"]))
        config.insert_json5("listen/endpoints", "[]")
        config.insert_json5("scouting/multicast/enabled", "false")
        tls = {"root_ca_certificate": str(certs[0] / "ca.pem"), "verify_name_on_connect": True}
        config.insert_json5("transport/link/tls", json.dumps(tls))
    with open_session(config) as session:
        problem = connection_problem(session, tmp_path, port, expect_peer=True, timeout_s=1.0)
        replies = _probe(session, outsider)
        assert not connected(session)
    assert problem is not None and "handshake failed" in problem
    assert replies == [] and ex.drain() == [] and ex.presence.empty()


def test_oversized_messages_are_dropped_in_the_transport(
    certs: tuple[Path, Path], executor: tuple[_Executor, int]
) -> None:
    """A put above MAX_MESSAGE_BYTES never reaches the subscriber; one below does."""
    ex, port = executor
    hb = keys.heartbeat(CELL, "planner")
    with open_session(secure_config(certs[0], "planner", CELL, port)) as session:
        assert _wait(lambda: connected(session))
        # Probe until the executor's subscriber declaration has reached us, then drain; the
        # puts below are ordered behind an end marker, so nothing waits on a clock.
        assert _wait(lambda: session.put(hb, b"p") or not ex.got.empty())
        assert _wait(lambda: _drained(ex.got))
        session.put(hb, b"x" * (2 * MAX_MESSAGE_BYTES))
        session.put(hb, b"y" * (1024 * 1024))
        session.put(hb, b"end")
        seen = [ex.got.get(timeout=5.0)]
        while seen[-1][1] != b"end":
            seen.append(ex.got.get(timeout=5.0))
    sizes = [(kind, len(payload), payload[:1]) for kind, payload in seen if payload != b"p"]
    assert sizes == [("heartbeat", 1024 * 1024, b"y"), ("heartbeat", 3, b"e")]


def test_deploy_templates_are_the_generated_ones() -> None:
    """deploy/zenoh/secure/ holds exactly what `python -m touchpath.protocol.secure` writes,
    and each file is a config Zenoh accepts (paths aside)."""
    folder = REPO / "deploy" / "zenoh" / "secure"
    expected = templates()
    assert sorted(p.name for p in folder.glob("*.json5")) == sorted(expected)
    for name, text in expected.items():
        assert (folder / name).read_text() == text, (
            f"regenerate {name}: python -m touchpath.protocol.secure"
        )
        body = json.loads("\n".join(ln for ln in text.splitlines() if not ln.startswith("//")))
        config = zenoh.Config()
        for key in ("mode", "access_control"):
            if key in body:
                config.insert_json5(key, json.dumps(body[key]))


def test_the_plain_defaults_drop_oversized_messages_too(port: int) -> None:
    """Without --secure the loopback defaults carry the same transport limit."""
    got: queue.Queue[int] = queue.Queue()
    with (
        open_session(make_config(port=port)) as a,
        open_session(make_config(port=port)) as b,
    ):
        sub = a.declare_subscriber("touchpath/x/big", lambda s: got.put(len(s.payload.to_bytes())))
        assert _wait(lambda: connected(b))
        # Probe until the subscriber's declaration has reached b (a probe arrives), then
        # drain: what follows is ordered behind the marker, so no wait on a clock.
        assert _wait(lambda: b.put("touchpath/x/big", b"p") or not got.empty())
        assert _wait(lambda: _drained(got))
        b.put("touchpath/x/big", b"x" * (2 * MAX_MESSAGE_BYTES))
        b.put("touchpath/x/big", b"y" * 1024)
        b.put("touchpath/x/big", b"end")
        seen = [got.get(timeout=5.0)]
        while seen[-1] != 3:
            seen.append(got.get(timeout=5.0))
        sub.undeclare()
    assert [n for n in seen if n != 1] == [1024, 3]  # late 1-byte probes aside


def _drained(q: queue.Queue[Any]) -> bool:
    """Empty the queue; True once nothing arrived since the previous call (probes settle)."""
    empty = q.empty()
    while not q.empty():
        q.get_nowait()
    return empty


def test_a_node_told_to_connect_listens_on_nothing_and_still_drives_the_executor(
    certs: tuple[Path, Path], executor: tuple[_Executor, int]
) -> None:
    """With --connect (joining a router) a node listens on no endpoint, so the router's
    relay right holds on the link it opened alone; over that link the planner's trajectory,
    heartbeat and command still arrive."""
    ex, port = executor
    config = secure_config(certs[0], "planner", CELL, port, connect=[f"tls/127.0.0.1:{port}"])
    assert json.loads(config.get_json("listen/endpoints")) == []
    with open_session(config) as session:
        assert _wait(lambda: connected(session))
        replies = _probe(session, "planner")
    assert replies == [b"ok"]
    assert {"command", "heartbeat", "trajectory"} <= {kind for kind, _ in ex.drain()}


def test_a_hub_node_linked_to_a_router_is_told_to_pass_connect(
    certs: tuple[Path, Path], port: int
) -> None:
    """A node without --connect whose hub port is a Zenoh router (the container
    deployment's): its rules would refuse what the router relays, so connection_problem
    says so and names the --connect to pass; with --connect it is no problem."""
    router = secure_config(certs[0], "router", CELL, port, listen=[f"tls/127.0.0.1:{port}"])
    router.insert_json5("mode", '"router"')
    with open_session(router):
        with open_session(secure_config(certs[0], "operator", CELL, port)) as hub_node:
            why = connection_problem(hub_node, certs[0], port, expect_peer=True)
        assert why is not None and f"pass --connect tls/127.0.0.1:{port}" in why, why
        joined = secure_config(certs[0], "operator", CELL, port, connect=[f"tls/127.0.0.1:{port}"])
        with open_session(joined) as member:
            assert (
                connection_problem(member, certs[0], port, expect_peer=True, joins_router=True)
                is None
            )


def test_only_a_node_that_joins_a_router_trusts_the_router_certificate(
    certs: tuple[Path, Path],
) -> None:
    """The router's relay right is in a node's rules only when it connects out to a router
    and listens on nothing; on the hub (no --connect), or with a --listen of its own, the
    router certificate matches no policy."""
    hub = acl(CELL)
    joined = acl(CELL, trust_router=True)
    # A node given --connect and a --listen of its own takes calls in: no router trust.
    both = secure_config(certs[0], "planner", CELL, 7447, connect=["tls/a:1"], listen=["tls/b:2"])
    policies = json.loads(both.get_json("access_control"))["policies"]
    assert all("router" not in p["subjects"] for p in policies)
    assert all("router" not in p["subjects"] for p in hub["policies"])
    (relay,) = [p for p in joined["policies"] if p["subjects"] == ["router"]]
    assert relay["rules"] == ["egress", "relay"]
    text = templates()["router.json5"]
    router = json.loads("\n".join(ln for ln in text.splitlines() if not ln.startswith("//")))
    assert all("router" not in p["subjects"] for p in router["access_control"]["policies"])
