"""`touchpath certs --out DIR [--cell CELL]`: a cell's certificate authority and one
certificate per role, for Zenoh's mutual TLS and access control (``--secure DIR``).

What it writes into DIR (keys readable by their owner only)::

    ca.pem  ca.key                 the cell CA (keep ca.key offline once the roles are issued)
    planner.pem  planner.key       one certificate + key per role; the role is the
    executor.pem executor.key      certificate's common name (CN), which the access-control
    operator.pem operator.key      rules of touchpath.protocol.secure match
    monitor.pem  monitor.key
    router.pem   router.key        the Zenoh router of the container deployment (CN router)
    cell.json                      the cell name and the roles, for humans and tools

Every end-entity certificate is what rustls (Zenoh's TLS) needs on either side of a link,
since a peer both listens and connects: X.509 v3, ECDSA P-256 / SHA-256, basicConstraints
CA:false, keyUsage digitalSignature (critical), extendedKeyUsage serverAuth + clientAuth, and
subjectAltName DNS:localhost, IP:127.0.0.1 (plus ``--host`` names; the router also DNS:router,
its name in docker-compose.yml). The CA has basicConstraints CA:true, pathlen 0 and keyUsage
keyCertSign + cRLSign. The subject's O is ``touchpath``, its OU the cell, so a certificate
says which cell it belongs to; each cell gets its own CA, and a certificate of another cell's
CA is refused at the TLS handshake.
"""

from __future__ import annotations

import argparse
import datetime as dt
import ipaddress
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from touchpath.protocol import keys
from touchpath.protocol.secure import CERT_ROLES

if TYPE_CHECKING:
    from cryptography.hazmat.primitives.asymmetric.ec import EllipticCurvePrivateKey

VALID_DAYS = 825
"""Validity of every certificate, days (about 27 months)."""
DEFAULT_HOSTS = ("localhost", "127.0.0.1")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of `touchpath certs`."""
    parser.add_argument("--out", type=Path, required=True, help="folder to write into")
    parser.add_argument("--cell", default=keys.DEFAULT_CELL, help="robot cell name")
    parser.add_argument(
        "--host",
        action="append",
        default=[],
        metavar="NAME_OR_IP",
        help="extra subjectAltName for every certificate (repeatable; localhost and "
        "127.0.0.1 are always in)",
    )
    parser.add_argument("--force", action="store_true", help="overwrite an existing CA in --out")


def _san(hosts: Sequence[str]) -> list[object]:
    from cryptography import x509

    names: list[object] = []
    for host in dict.fromkeys(hosts):  # ordered, no duplicates
        try:
            names.append(x509.IPAddress(ipaddress.ip_address(host)))
        except ValueError:
            names.append(x509.DNSName(host))
    return names


def _name(cn: str, cell: str) -> object:
    from cryptography import x509
    from cryptography.x509.oid import NameOID

    return x509.Name(
        [
            x509.NameAttribute(NameOID.ORGANIZATION_NAME, "touchpath"),
            x509.NameAttribute(NameOID.ORGANIZATIONAL_UNIT_NAME, cell),
            x509.NameAttribute(NameOID.COMMON_NAME, cn),
        ]
    )


def _write_key(path: Path, key: object) -> None:
    from cryptography.hazmat.primitives import serialization

    pem = key.private_bytes(  # type: ignore[attr-defined]
        serialization.Encoding.PEM,
        serialization.PrivateFormat.PKCS8,
        serialization.NoEncryption(),
    )
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "wb") as f:
        f.write(pem)
    os.chmod(path, 0o600)


def _write_cert(path: Path, cert: object) -> None:
    from cryptography.hazmat.primitives import serialization

    path.write_bytes(cert.public_bytes(serialization.Encoding.PEM))  # type: ignore[attr-defined]


def _key_usage(ca: bool) -> object:
    """keyUsage: digitalSignature, plus keyCertSign and cRLSign for the CA."""
    from cryptography import x509

    return x509.KeyUsage(
        digital_signature=True,
        content_commitment=False,
        key_encipherment=False,
        data_encipherment=False,
        key_agreement=False,
        key_cert_sign=ca,
        crl_sign=ca,
        encipher_only=False,
        decipher_only=False,
    )


def _ca_cert(
    ca_key: EllipticCurvePrivateKey, ca_name: object, now: dt.datetime, until: dt.datetime
) -> object:
    """The self-signed cell CA (CA:true, pathlen 0) of ``ca_key``."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes

    ca_ski = x509.SubjectKeyIdentifier.from_public_key(ca_key.public_key())
    return (
        x509.CertificateBuilder()
        .subject_name(ca_name)  # type: ignore[arg-type]
        .issuer_name(ca_name)  # type: ignore[arg-type]
        .public_key(ca_key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now)
        .not_valid_after(until)
        .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
        .add_extension(_key_usage(ca=True), critical=True)  # type: ignore[arg-type]
        .add_extension(ca_ski, critical=False)
        .sign(ca_key, hashes.SHA256())
    )


def _role_cert(
    role: str,
    cell: str,
    key: EllipticCurvePrivateKey,
    names: Sequence[str],
    ca_key: EllipticCurvePrivateKey,
    ca_name: object,
    now: dt.datetime,
    until: dt.datetime,
) -> object:
    """The end-entity certificate of ``role`` (CN), for ``key``, signed by the CA."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes
    from cryptography.x509.oid import ExtendedKeyUsageOID

    ca_ski = x509.SubjectKeyIdentifier.from_public_key(ca_key.public_key())
    return (
        x509.CertificateBuilder()
        .subject_name(_name(role, cell))  # type: ignore[arg-type]
        .issuer_name(ca_name)  # type: ignore[arg-type]
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now)
        .not_valid_after(until)
        .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
        .add_extension(_key_usage(ca=False), critical=True)  # type: ignore[arg-type]
        .add_extension(
            x509.ExtendedKeyUsage(
                [ExtendedKeyUsageOID.SERVER_AUTH, ExtendedKeyUsageOID.CLIENT_AUTH]
            ),
            critical=False,
        )
        .add_extension(x509.SubjectAlternativeName(_san(names)), critical=False)  # type: ignore[arg-type]
        .add_extension(x509.SubjectKeyIdentifier.from_public_key(key.public_key()), critical=False)
        .add_extension(
            x509.AuthorityKeyIdentifier.from_issuer_subject_key_identifier(ca_ski),
            critical=False,
        )
        .sign(ca_key, hashes.SHA256())
    )


def make_certs(
    out: Path,
    cell: str = keys.DEFAULT_CELL,
    hosts: Sequence[str] = (),
    *,
    roles: Sequence[str] = CERT_ROLES,
    force: bool = False,
) -> list[Path]:
    """Write the cell CA and one certificate per role into ``out``; the files written.

    Refuses (FileExistsError) to replace an existing ``ca.key`` unless ``force``.
    """
    from cryptography.hazmat.primitives.asymmetric import ec

    keys.validate_name(cell)
    out.mkdir(parents=True, exist_ok=True)
    if (out / "ca.key").exists() and not force:
        raise FileExistsError(f"{out / 'ca.key'} exists: this folder already holds a CA (--force)")
    now = dt.datetime.now(dt.UTC) - dt.timedelta(minutes=5)  # clock skew between hosts
    until = now + dt.timedelta(days=VALID_DAYS)
    ca_key = ec.generate_private_key(ec.SECP256R1())
    ca_name = _name(f"touchpath {cell} CA", cell)
    ca = _ca_cert(ca_key, ca_name, now, until)
    written = [out / "ca.pem", out / "ca.key"]
    _write_cert(written[0], ca)
    _write_key(written[1], ca_key)
    for role in roles:
        key = ec.generate_private_key(ec.SECP256R1())
        names = [*DEFAULT_HOSTS, *hosts] + (["router"] if role == "router" else [])
        cert = _role_cert(role, cell, key, names, ca_key, ca_name, now, until)
        _write_cert(out / f"{role}.pem", cert)
        _write_key(out / f"{role}.key", key)
        written += [out / f"{role}.pem", out / f"{role}.key"]
    meta = {"cell": cell, "roles": list(roles), "hosts": [*DEFAULT_HOSTS, *hosts]}
    (out / "cell.json").write_text(json.dumps(meta, indent=1) + "\n")
    written.append(out / "cell.json")
    return written


def run(args: argparse.Namespace) -> int:
    """Write the certificates; exit 0, or 2 when the folder already holds a CA."""
    try:
        written = make_certs(args.out, args.cell, args.host, force=args.force)
    except FileExistsError as exc:
        print(f"touchpath certs: {exc}", file=sys.stderr)
        return 2
    print(
        f"touchpath certs: CA and {len(CERT_ROLES)} role certificates for cell {args.cell!r} "
        f"in {args.out} ({len(written)} files); start each node with --secure {args.out}",
        file=sys.stderr,
    )
    return 0
