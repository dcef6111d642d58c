"""--secure with real processes: `touchpath sim` and `touchpath planner` on mutual TLS and
access control, an authorised `touchpath run`, and three kinds of intruder.

The intruders are an outsider with no certificate (plain TCP, and TLS without a client
certificate), one with a certificate of another CA (claiming the planner role), and the cell's
own `monitor` certificate. Each tries what an intruder did on the plain bus (issue #11): a
trajectory under a forged planner presence and heartbeat, the commands, a job, and forged
`reached` Results for the run's predictable trajectory ids. None moves the arm, changes the
run or gets a job accepted; the authorised run succeeds with its own results only.

Figures are printed (``pytest -s``): motions, forged results stored, jobs accepted.
"""

from __future__ import annotations

import json
import subprocess
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import zenoh

from touchpath.bridge.executor_client import ExecutorClient
from touchpath.cli.certs import make_certs
from touchpath.cli.services import Service, start, stop_all, touchpath_argv
from touchpath.planner.store import RunStore
from touchpath.protocol import keys
from touchpath.protocol.codec import decode, encode
from touchpath.protocol.liveliness import PeerWatcher, Presence
from touchpath.protocol.messages import (
    Command,
    ExecutorState,
    JobRequest,
    Result,
    Trajectory,
)
from touchpath.protocol.node_loop import reliable_publisher
from touchpath.protocol.secure import secure_config
from touchpath.protocol.session import free_loopback_port, make_config, open_session

from .cell import Client

pytestmark = [pytest.mark.integration, pytest.mark.timeout(300)]

WALL = str(Path(__file__).parent / "data" / "wall" / "task.json")
EXECUTOR_SENDER = "mujoco"


@dataclass
class SecureCell:
    """A secure cell: its name, hub port, certificate folders, store, logs and processes."""

    name: str
    port: int
    certs: Path
    other_ca: Path
    store: Path
    logs: Path
    services: dict[str, Service] = field(default_factory=dict)

    def start(self, what: str, *args: str) -> Service:
        argv = touchpath_argv(
            what, *args, "--cell", self.name, "--port", str(self.port), "--secure", str(self.certs)
        )
        self.services[what] = start(what, argv, self.logs / f"{what}.log")
        return self.services[what]

    def config(self, role: str, ca: Path | None = None) -> zenoh.Config:
        """A session of this test as ``role``: it never takes the hub port (the simulator,
        started first, owns it), so a later node finding it taken expects a peer."""
        return secure_config(
            ca or self.certs, role, self.name, self.port, listen=["tls/127.0.0.1:0"]
        )

    def client(self, *args: str, certs: Path | None = None) -> Client:
        argv = touchpath_argv(
            "run", *args, "--cell", self.name, "--port", str(self.port),
            "--secure", str(certs or self.certs),
        )  # fmt: skip
        return Client(argv)

    def log_tail(self, n: int = 40) -> str:
        out = []
        for f in sorted(self.logs.glob("*.log")):
            lines = f.read_text(errors="replace").splitlines()[-n:]
            out.append(f"--- {f.name}\n" + "\n".join(lines))
        return "\n".join(out)


class Observer:
    """The cell's monitor: every Result and the executor's modes, as they come."""

    def __init__(self, session: zenoh.Session, cell: str) -> None:
        self.results: list[Result] = []
        self.modes: list[tuple[str, str | None]] = []
        self._lock = threading.Lock()

        def on_result(sample: zenoh.Sample) -> None:
            with self._lock:
                self.results.append(decode(sample.payload.to_bytes(), Result))

        def on_state(sample: zenoh.Sample) -> None:
            st = decode(sample.payload.to_bytes(), ExecutorState)
            with self._lock:
                self.modes.append((st.mode, st.trajectory_id))

        self._subs = [
            session.declare_subscriber(keys.result(cell), on_result),
            session.declare_subscriber(keys.state(cell), on_state),
        ]

    def moved(self, prefix: str) -> int:
        """State samples executing a trajectory whose id starts with ``prefix``."""
        with self._lock:
            return sum(
                1 for m, t in self.modes if m == "executing" and (t or "").startswith(prefix)
            )

    def results_for(self, prefix: str) -> list[Result]:
        with self._lock:
            return [r for r in self.results if r.trajectory_id.startswith(prefix)]

    def states(self) -> int:
        with self._lock:
            return len(self.modes)

    def close(self) -> None:
        for s in self._subs:
            s.undeclare()


def _intruder_configs(cell: SecureCell) -> dict[str, zenoh.Config]:
    no_cert = zenoh.Config()
    for key, value in {
        "mode": "peer",
        "connect/endpoints": [f"tls/127.0.0.1:{cell.port}"],
        "listen/endpoints": [],
        "scouting/multicast/enabled": False,
        # The cell's CA trusted (as if leaked), but no certificate of its own to show.
        "transport/link/tls": {"root_ca_certificate": str(cell.certs / "ca.pem")},
    }.items():
        no_cert.insert_json5(key, json.dumps(value))
    return {
        "no certificate (tcp)": make_config(
            connect=[f"tcp/127.0.0.1:{cell.port}"], listen=["tcp/127.0.0.1:0"]
        ),
        "no certificate (tls)": no_cert,
        "another CA": cell.config("planner", cell.other_ca),
        "monitor": cell.config("monitor"),
    }


def _trajectory(tid: str) -> Trajectory:
    """A short slow move along the wall task's start (well inside the workspace)."""
    task = json.loads(Path(WALL).read_text())
    start = task["control_points"][0]
    end = [start[0], start[1] + 0.02, *start[2:]]
    return Trajectory(
        sender="intruder",
        trajectory_id=tid,
        run_id="intruder",
        attempt=1,
        reference_quat_xyzw=task["reference_quat_xyzw"],
        poses=[start, end],
        times=[0.0, 0.4],
        control_points=[start, end],
        max_tcp_speed_m_s=0.1,
        contact_force_threshold_n=1e9,
    )


def _forged(run_id: str, attempt: int) -> Result:
    return Result(
        sender="intruder",
        trajectory_id=f"{run_id}-a{attempt:03d}",
        run_id=run_id,
        attempt=attempt,
        outcome="reached",
        distance_m=0.5,
        final_joint_positions=[0.0] * 6,
        homing="none",
    )


@dataclass
class Tally:
    """What one intruder got: replies to its commands and job requests."""

    command_replies: int = 0
    job_replies: int = 0
    accepted_jobs: int = 0


def _replies(session: zenoh.Session, key: str, payload: bytes) -> list[zenoh.Reply]:
    return [r for r in session.get(key, payload=payload, timeout=1.0) if r.ok is not None]


def _try_everything(session: zenoh.Session, cell: str, label: str, run_id: str | None) -> Tally:
    """Forge the planner's presence, send a trajectory, every command and a job; forge
    Results for ``run_id``'s first attempts if given."""
    tally = Tally()
    presence = Presence(session, cell, "planner")  # token + heartbeat, as the planner's
    try:
        pub = reliable_publisher(session, keys.trajectory(cell))
        pub.put(encode(_trajectory(f"intruder-{label.replace(' ', '-')}")))
        for action in ("stop", "home", "reset_scene"):
            cmd = Command(sender="intruder", action=action)
            tally.command_replies += len(_replies(session, keys.command(cell), encode(cmd)))
        job = JobRequest(sender="intruder", task="part_extraction", max_attempts=1)
        for rep in _replies(session, keys.planner_job(cell), encode(job)):
            tally.job_replies += 1
            tally.accepted_jobs += '"accepted": true' in rep.ok.payload.to_string()  # type: ignore[union-attr]
        if run_id is not None:
            results = reliable_publisher(session, keys.result(cell))
            for attempt in range(1, 7):
                results.put(encode(_forged(run_id, attempt)))
            results.undeclare()
        pub.undeclare()
    finally:
        presence.close()
    return tally


@pytest.fixture
def cell(tmp_path: Path) -> Iterator[SecureCell]:
    certs, other = tmp_path / "certs", tmp_path / "other-ca"
    name = f"sec{free_loopback_port()}"
    make_certs(certs, name)
    make_certs(other, name)
    c = SecureCell(
        name, free_loopback_port(), certs, other, tmp_path / "store.sqlite3", tmp_path / "logs"
    )
    try:
        yield c
    finally:
        stop_all(list(c.services.values()))


def _wait_alive(session: zenoh.Session, cell: str, role: str, timeout_s: float) -> bool:
    watcher = PeerWatcher(session, cell, role)
    try:
        return watcher.wait_alive(timeout_s)
    finally:
        watcher.close()


def test_intruders_move_nothing_and_change_no_run(cell: SecureCell) -> None:
    """No certificate, another CA's, the monitor's: 0 motions, 0 commands obeyed, 0 jobs, 0
    forged results stored; the authorised run succeeds on its own results."""
    cell.start("sim", "--scene", WALL)
    tallies: dict[str, Tally] = {}
    with open_session(cell.config("monitor")) as watch:
        assert _wait_alive(watch, cell.name, "executor", 60.0), cell.log_tail()
        observer = Observer(watch, cell.name)
        try:
            # The state stream reaches the monitor: it would see a motion.
            deadline = time.monotonic() + 10.0
            while observer.states() == 0:
                assert time.monotonic() < deadline, "no executor state through the monitor"
                time.sleep(0.02)

            # Phase 1, no planner running (the forged presence + trajectory).
            for label, config in _intruder_configs(cell).items():
                with open_session(config) as session:
                    tallies[label] = _try_everything(session, cell.name, label, None)
            # A trajectory that reached the executor gets a Result within its 0.5 s grace for
            # a planner heartbeat (rejected) or after its 0.4 s motion: give it that long.
            time.sleep(1.5)
            assert observer.results_for("intruder") == []
            assert observer.moved("intruder") == 0

            # The same trajectory from the planner's certificate runs: the probe was real.
            with (
                open_session(cell.config("planner")) as planner_session,
                ExecutorClient(planner_session, cell.name, sender="planner") as executor,
            ):
                assert executor.wait_executor(10.0)
                time.sleep(0.3)  # the executor hears our heartbeat (there is no ack)
                ok = executor.run(_trajectory("authorised-probe"), timeout_s=20.0)
            assert ok.outcome == "reached", ok

            # Phase 2: the planner is up, an authorised run goes while the intruders forge.
            cell.start("planner", "--store", str(cell.store))
            assert _wait_alive(watch, cell.name, "planner", 120.0), cell.log_tail()
            client = cell.client(WALL, "--json")
            try:
                client.wait_line("accepted", timeout_s=60)
                run_id = next(ln.split()[1] for ln in client.seen if ln.endswith("accepted"))
                for label, config in _intruder_configs(cell).items():
                    with open_session(config) as session:
                        t = _try_everything(session, cell.name, label, run_id)
                    tallies[label].command_replies += t.command_replies
                    tallies[label].job_replies += t.job_replies
                    tallies[label].accepted_jobs += t.accepted_jobs
                code, summary = client.finish(timeout_s=180)
            finally:
                client.kill()
            motions = observer.moved("intruder")
        finally:
            observer.close()

    assert code == 0, f"{client.seen}\n{cell.log_tail()}"
    assert summary is not None and summary["success"] and summary["corrections"] >= 1
    with RunStore(cell.store) as store:
        runs = [r.run_id for r in store.list_runs()]
        stored = store.results(run_id)
    forged_stored = sum(1 for r in stored if r["sender"] != EXECUTOR_SENDER)
    print(
        "\nintruders: "
        + "; ".join(
            f"{label}: {t.command_replies} command replies, {t.job_replies} job replies, "
            f"{t.accepted_jobs} jobs accepted"
            for label, t in tallies.items()
        )
        + f"\nmotions by intruders {motions}, forged results stored {forged_stored} of "
        f"{len(stored)}, runs in the store {runs}"
    )
    assert motions == 0
    assert forged_stored == 0 and len(stored) == summary["attempts"]
    assert runs == [run_id]
    assert all(t.command_replies == 0 and t.job_replies == 0 for t in tallies.values()), tallies


def test_a_refused_certificate_is_one_clear_line_and_exit_2(cell: SecureCell) -> None:
    """`touchpath run` / `touchpath sim` with another CA's certificates: "connected to
    nothing", exit 2, instead of waiting for peers that will never answer."""
    cell.start("sim", "--scene", WALL)
    with open_session(cell.config("monitor")) as watch:
        assert _wait_alive(watch, cell.name, "executor", 60.0), cell.log_tail()
    client = cell.client(WALL, certs=cell.other_ca)
    code, _ = client.finish(timeout_s=60)
    assert code == 2, client.seen
    lines = [ln for ln in client.seen if ln.startswith("touchpath run:")]
    assert len(lines) == 1 and "connected to nothing" in lines[0], client.seen
    second = subprocess.run(
        touchpath_argv(
            "sim", "--cell", cell.name, "--port", str(cell.port), "--secure", str(cell.other_ca)
        ),
        capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL,
    )  # fmt: skip
    assert second.returncode == 2, second.stderr
    assert "connected to nothing" in second.stderr.strip().splitlines()[-1], second.stderr
