"""``--secure DIR``: Zenoh's own mutual TLS and access control for one cell.

DIR holds what ``touchpath certs`` writes: the cell CA (``ca.pem``) and per role a certificate
and key (``<role>.pem``, ``<role>.key``) whose common name is the role. With ``--secure`` a
node

* speaks **TLS only** (``transport.link.protocols: ["tls"]``): it listens and connects on
  ``tls/127.0.0.1:<port>`` (the hub scheme of docs/protocol.md section 1, TLS instead of
  TCP), with mutual authentication (``enable_mtls``) against the cell CA and name
  verification on connect, so a peer without a certificate of this cell's CA never gets a
  session;
* applies **access-control rules, default deny**, to every message from and to each peer,
  the peer identified by its certificate's common name (:func:`acl`):

  ======== ==============================================================================
  role     may originate (ingress at the receiving node)
  ======== ==============================================================================
  planner  put trajectories, its heartbeat and job events; query ``executor/check``,
           ``executor/command`` and ``executor/info``; its ``alive/planner`` token; serve
           (and answer) ``planner/job``
  executor put results, state and its heartbeat; its ``alive/executor`` token; serve (and
           answer) ``executor/command``, ``executor/info`` and ``executor/check``; query
           ``executor/info`` (the one-executor-per-cell check)
  operator query ``planner/job`` (submit and resume runs)
  monitor  nothing but subscribing
  ======== ==============================================================================

  Every role may subscribe (data, liveliness) under ``touchpath/<cell>/**``; nothing is
  allowed outside the cell's keys. A message a peer may not originate is dropped by the
  receiving node (Zenoh access control acts on the first hop; in the container deployment
  the router, where every message enters, holds the rules);
* drops any message larger than :data:`MAX_MESSAGE_BYTES` in the transport
  (``transport.link.rx.max_message_size``), before it is reassembled or reaches Python.

A node whose certificate a peer refuses still opens its session (Zenoh retries in the
background): :func:`connection_problem` tells "connected to nothing" apart so the CLI can say
so (exit 2).
"""

from __future__ import annotations

import json
import socket
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import zenoh

from touchpath.protocol import keys
from touchpath.protocol.errors import ProtocolError
from touchpath.protocol.session import MAX_MESSAGE_BYTES

ROLES = ("planner", "executor", "operator", "monitor")
"""The roles of a cell's nodes; each has a certificate whose common name is the role."""
CERT_ROLES = (*ROLES, "router")
"""The certificates `touchpath certs` issues (the router: the container deployment's)."""
MESSAGES = (
    "put",
    "delete",
    "declare_subscriber",
    "query",
    "declare_queryable",
    "reply",
    "liveliness_token",
    "declare_liveliness_subscriber",
    "liveliness_query",
)
"""Every message kind Zenoh 1.x access control knows."""


class SecureError(ProtocolError):
    """An unusable ``--secure`` folder (the message names the missing file or role)."""


def cert_files(cert_dir: str | Path, role: str) -> dict[str, str]:
    """Paths of the CA certificate and ``role``'s certificate and key in ``cert_dir``."""
    if role not in CERT_ROLES:
        raise SecureError(f"unknown role {role!r}; roles: {', '.join(CERT_ROLES)}")
    base = Path(cert_dir)
    files = {"ca": base / "ca.pem", "cert": base / f"{role}.pem", "key": base / f"{role}.key"}
    for path in files.values():
        if not path.is_file():
            raise SecureError(
                f"--secure {cert_dir}: no {path.name} (make the cell's certificates with "
                f"`touchpath certs --out {cert_dir}`)"
            )
    return {name: str(path.resolve()) for name, path in files.items()}


def check_cell(cert_dir: str | Path, cell: str) -> None:
    """Refuse certificates made for another cell: ``touchpath certs`` records the cell in
    ``cell.json`` (a folder without one, made by other tools, is not checked)."""
    meta = Path(cert_dir) / "cell.json"
    if not meta.is_file():
        return
    try:
        made_for = json.loads(meta.read_text()).get("cell")
    except (OSError, ValueError, AttributeError) as exc:
        raise SecureError(f"--secure {cert_dir}: unreadable cell.json ({exc})") from None
    if made_for != cell:
        raise SecureError(
            f"--secure {cert_dir}: these certificates were made for cell {made_for!r}, "
            f"not {cell!r} (make this cell's with `touchpath certs --out DIR --cell {cell}`)"
        )


def _rule(rid: str, messages: Sequence[str], key_exprs: Sequence[str], flow: str) -> dict[str, Any]:
    return {
        "id": rid,
        "permission": "allow",
        "flows": [flow],
        "messages": list(messages),
        "key_exprs": list(key_exprs),
    }


def acl(cell: str, trust_router: bool = False) -> dict[str, Any]:
    """The ``access_control`` section for ``cell``: default deny, the rules of the module
    docstring, subjects matched by certificate common name. ``trust_router``: a peer with
    the ``router`` certificate may relay anything within the cell's keys (only for a node
    that joins the container deployment's router; elsewhere that certificate gets nothing,
    so whoever holds ``router.key`` cannot drive the arm of a hub cell)."""
    keys.validate_name(cell)
    p = keys.prefix(cell)
    everything = f"{p}/**"
    read = ["declare_subscriber", "declare_liveliness_subscriber", "liveliness_query"]
    rules = [
        # What each node may send to any authenticated peer: the receiver's ingress rules
        # decide what it accepts, so egress is open within the cell's keys.
        _rule("egress", MESSAGES, [everything], "egress"),
        _rule("read", read, [everything], "ingress"),
        _rule(
            "planner",
            ["put"],
            [keys.trajectory(cell), keys.heartbeat(cell, "planner"), f"{p}/planner/events/*"],
            "ingress",
        ),
        _rule(
            "planner-queries",
            ["query"],
            [keys.check(cell), keys.command(cell), keys.info(cell)],
            "ingress",
        ),
        _rule("planner-token", ["liveliness_token"], [keys.alive(cell, "planner")], "ingress"),
        _rule(
            "planner-serves", ["declare_queryable", "reply"], [keys.planner_job(cell)], "ingress"
        ),
        _rule(
            "executor",
            ["put"],
            [keys.result(cell), keys.state(cell), keys.heartbeat(cell, "executor")],
            "ingress",
        ),
        _rule("executor-token", ["liveliness_token"], [keys.alive(cell, "executor")], "ingress"),
        _rule(
            "executor-serves",
            ["declare_queryable", "reply"],
            [keys.command(cell), keys.info(cell), keys.check(cell)],
            "ingress",
        ),
        _rule("executor-queries", ["query"], [keys.info(cell)], "ingress"),
        _rule("operator-jobs", ["query"], [keys.planner_job(cell)], "ingress"),
        # Liveliness replies (a token's owner answering a liveliness query) are replies on
        # the token's key: only the role owning that token may give them.
        _rule("planner-alive-reply", ["reply"], [keys.alive(cell, "planner")], "ingress"),
        _rule("executor-alive-reply", ["reply"], [keys.alive(cell, "executor")], "ingress"),
        # A router relays what its clients sent; it checked each message's origin on its own
        # first hop (its ingress rules), so a node linked to it accepts what it forwards.
        _rule("relay", MESSAGES, [everything], "ingress"),
    ]
    policies = {
        "planner": ["planner", "planner-queries", "planner-token", "planner-serves",
                    "planner-alive-reply"],
        "executor": ["executor", "executor-token", "executor-serves", "executor-queries",
                     "executor-alive-reply"],
        "operator": ["operator-jobs"],
        "monitor": [],
    }  # fmt: skip
    subjects = [{"id": role, "cert_common_names": [role]} for role in CERT_ROLES]
    return {
        "enabled": True,
        "default_permission": "deny",
        "rules": rules,
        "subjects": subjects,
        "policies": [
            {"id": f"{role}-policy", "rules": ["egress", "read", *own], "subjects": [role]}
            for role, own in policies.items()
        ]
        + (
            # The router of the container deployment forwards what the others sent (its own
            # ingress rules decided what enters): trusted to relay within the cell's keys.
            [{"id": "router-policy", "rules": ["egress", "relay"], "subjects": ["router"]}]
            if trust_router
            else []
        ),
    }


def tls_section(cert_dir: str | Path, role: str) -> dict[str, Any]:
    """The ``transport.link.tls`` section of ``role`` with the certificates in ``cert_dir``."""
    files = cert_files(cert_dir, role)
    return {
        "root_ca_certificate": files["ca"],
        "listen_private_key": files["key"],
        "listen_certificate": files["cert"],
        "connect_private_key": files["key"],
        "connect_certificate": files["cert"],
        "enable_mtls": True,
        "verify_name_on_connect": True,
    }


def endpoint(port: int, host: str = "127.0.0.1") -> str:
    """A TLS locator ``tls/<host>:<port>``."""
    return f"tls/{host}:{port}"


def secure_config(
    cert_dir: str | Path,
    role: str,
    cell: str,
    port: int,
    *,
    listen: Sequence[str] | None = None,
    connect: Sequence[str] | None = None,
    rules: bool = True,
) -> zenoh.Config:
    """The Zenoh config of a ``role`` node of ``cell`` with ``--secure cert_dir``: peer mode,
    TLS only on loopback (hub ``tls/127.0.0.1:port`` and an ephemeral port, unless
    ``listen``/``connect`` are given), mutual TLS, the access-control rules (unless
    ``rules`` is False), the transport's message size limit. The ``router`` certificate is
    trusted to relay only when ``connect`` is given and ``listen`` is not (the node joins a
    router and listens on nothing); on the hub, or with a ``listen`` of its own, it is
    refused like any unknown role."""
    check_cell(cert_dir, cell)
    hub = endpoint(port)
    config = zenoh.Config()
    values: dict[str, Any] = {
        "mode": "peer",
        "listen/endpoints": list(listen) if listen else [hub, endpoint(0)],
        "connect/endpoints": list(connect) if connect else [hub],
        "scouting/multicast/enabled": False,
        "transport/link/protocols": ["tls"],
        "transport/link/tls": tls_section(cert_dir, role),
        "transport/link/rx/max_message_size": MAX_MESSAGE_BYTES,
    }
    if connect and not listen:
        # Joining a router: listen on nothing, so the relay right given to the router's
        # certificate is on this link alone (nobody can dial in claiming to be the router).
        values["listen/endpoints"] = []
    if not listen:
        values["listen/exit_on_failure"] = False  # the hub port belongs to another node
    if rules:
        # Only a node that dials out and listens on nothing: a router-cert peer dialling in
        # to a --listen port would get the relay right (docs-only safety probe).
        values["access_control"] = acl(cell, trust_router=bool(connect) and not listen)
    for key, value in values.items():
        config.insert_json5(key, json.dumps(value))
    return config


# --- "connected to nothing" -----------------------------------------------------------------


def _listening(host: str, port: int) -> bool:
    try:
        with socket.create_connection((host, port), timeout=0.5):
            return True
    except OSError:
        return False


def hub_taken(port: int, host: str = "127.0.0.1") -> bool:
    """Something accepts TCP connections on the hub port (call before opening a session)."""
    return _listening(host, port)


def connected(session: zenoh.Session) -> bool:
    """The session has a link to at least one peer or router."""
    return bool(list(session.info.peers_zid()) or list(session.info.routers_zid()))


def connection_problem(
    session: zenoh.Session,
    cert_dir: str | Path,
    port: int,
    *,
    expect_peer: bool,
    timeout_s: float = 2.0,
    host: str = "127.0.0.1",
    joins_router: bool = False,
) -> str | None:
    """Why a secure session reaches nobody, or None when it is linked (or need not be).

    ``expect_peer``: this node cannot be alone (a client, or a node that found the hub port
    taken before opening). Waits up to ``timeout_s`` for a link; then says whether a node
    listens on the hub port but refused our certificate, or none listens. A link to a Zenoh
    router when the node was not told to join one (``joins_router``: ``--connect`` given)
    is a problem too: its rules refuse what the router relays, so every query would time out.
    """
    if not expect_peer:
        return None
    deadline = time.monotonic() + timeout_s
    while not connected(session):
        if time.monotonic() >= deadline:
            where = endpoint(port, host)
            if _listening(host, port):
                return (
                    f"connected to nothing: a node listens on {where} but the TLS handshake "
                    f"failed (a certificate in {cert_dir} not of this cell's CA, or the node "
                    "is not secure)"
                )
            return f"connected to nothing: no node listens on {where}"
        time.sleep(0.05)
    if not joins_router and list(session.info.routers_zid()):
        return (
            f"{endpoint(port, host)} is a Zenoh router (the container deployment's?), and on "
            f"the hub, or with a --listen of its own, a node refuses what a router relays: "
            f"pass --connect {endpoint(port, host)} (and no --listen) to join it"
        )
    return None


# --- the container deployment's configs (deploy/zenoh/secure/) ------------------------------

CONTAINER_CERTS = "/etc/touchpath/certs"
"""Where docker-compose.yml mounts, in each container, the CA and that service's own
certificate and key (the containers take ZENOH_CONFIG, not --secure, so no cell.json)."""


def router_template(
    cell: str = keys.DEFAULT_CELL, cert_dir: str = CONTAINER_CERTS
) -> dict[str, Any]:
    """The router's config: TLS only on all interfaces, mutual TLS, the cell's rules."""
    return {
        "mode": "router",
        "listen": {"endpoints": ["tls/0.0.0.0:7447"]},
        "scouting": {"multicast": {"enabled": False}},
        "transport": {
            "link": {
                "protocols": ["tls"],
                "tls": _container_tls(cert_dir, "router"),
                "rx": {"max_message_size": MAX_MESSAGE_BYTES},
            }
        },
        "access_control": acl(cell),
    }


def client_template(role: str, cert_dir: str = CONTAINER_CERTS) -> dict[str, Any]:
    """A node's config in the container deployment: a client of ``tls/router:7447``."""
    return {
        "mode": "client",
        "connect": {"endpoints": ["tls/router:7447"]},
        "scouting": {"multicast": {"enabled": False}},
        "transport": {
            "link": {
                "protocols": ["tls"],
                "tls": _container_tls(cert_dir, role),
                "rx": {"max_message_size": MAX_MESSAGE_BYTES},
            }
        },
    }


def _container_tls(cert_dir: str, role: str) -> dict[str, Any]:
    return {
        "root_ca_certificate": f"{cert_dir}/ca.pem",
        "listen_private_key": f"{cert_dir}/{role}.key",
        "listen_certificate": f"{cert_dir}/{role}.pem",
        "connect_private_key": f"{cert_dir}/{role}.key",
        "connect_certificate": f"{cert_dir}/{role}.pem",
        "enable_mtls": True,
        "verify_name_on_connect": True,
    }


def templates(cell: str = keys.DEFAULT_CELL) -> dict[str, str]:
    """File name -> JSON5 text of deploy/zenoh/secure/ (router.json5, <role>.json5)."""
    head = (
        f"// Generated by `python -m touchpath.protocol.secure deploy/zenoh/secure {cell}`\n"
        "// (touchpath.protocol.secure); do not edit by hand. Certificates from\n"
        f"// `touchpath certs --out DIR --cell {cell}`, mounted at {CONTAINER_CERTS}\n"
        "// (docker-compose.yml).\n"
    )
    out = {"router.json5": head + json.dumps(router_template(cell), indent=2) + "\n"}
    for role in ("planner", "executor", "operator", "monitor"):
        out[f"{role}.json5"] = head + json.dumps(client_template(role), indent=2) + "\n"
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m touchpath.protocol.secure DIR [CELL]``: write the container configs into
    DIR (the router's rules for CELL, default cell1: docker-compose.yml's default ${CELL})."""
    import argparse

    parser = argparse.ArgumentParser(
        prog="python -m touchpath.protocol.secure",
        description="Write the Zenoh configs of deploy/zenoh/secure/ (router rules for CELL).",
    )
    parser.add_argument("out_dir", type=Path, help="folder to write router.json5, <role>.json5")
    parser.add_argument("cell", nargs="?", default=keys.DEFAULT_CELL, help="cell name")
    args = parser.parse_args(argv)
    args.out_dir.mkdir(parents=True, exist_ok=True)
    for name, text in templates(args.cell).items():
        (args.out_dir / name).write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
