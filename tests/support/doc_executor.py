"""An executor written from docs/protocol.md and docs/conventions.md alone.

No touchpath code: zenoh, msgpack and numpy only, so it shows what a bridge author who reads
the two documents has to write, and the tests that run the real planner service against it
keep the documents honest. The "arm" is kinematic and analytic: the TCP follows the samples
exactly, the held object is a set of points in the TCP frame, the obstacles are axis-aligned
boxes, and a point inside a box is pushed out through the nearest face by a linear spring.
The wrench is the one section 4 defines: force on the object (pointing out of the obstacle),
moment ``(p - p_tcp) x f`` about the TCP, both in ``base``.

It behaves as a real arm does where it matters to a planner: it never jumps (a trajectory
whose first pose is away from the TCP is rejected), it retraces the executed path after a
contact, and after a stop or a lost planner it holds where it stopped until ``home``.

    python tests/support/doc_executor.py --cell C --port P --scene scene.json

``scene.json``: ``{"boxes": [[x0, y0, z0, x1, y1, z1], ...], "points": [[x, y, z], ...],
"start": [x, y, z, rx, ry, rz], "start_ref_xyzw": [x, y, z, w], "stiffness_n_m": 2000}``.
``--moment-sign -1`` and ``--frame tool`` build the two mistakes a bridge author can make
(the moment negated; the rotation vector applied in the tool frame, ``R_ref Rot(r)``), for the
tests that show the planner then fails.
"""

from __future__ import annotations

import argparse
import json
import math
import queue
import signal
import sys
import threading
import time
import uuid
from collections import OrderedDict
from typing import Any

import msgpack
import numpy as np
import zenoh

VERSION = 1
HEADER = ("protocol_version", "sender", "seq", "msg_id", "frame", "stamp_ns", "kind")
MAX_BYTES = 4 * 1024 * 1024
SUBSTEP_M = 0.001  # contact is looked for every millimetre ...
SUBSTEP_RAD = 0.005  # ... and every 0.3 degrees of turn
OWN_SPEED_M_S = 1.0
WORKSPACE = (np.array([-1.5, -1.5, -0.5]), np.array([1.5, 1.5, 2.0]))
PLANNER_TIMEOUT_S = 0.5


# --- section 4: rotations ----------------------------------------------------------------


def rot(r: np.ndarray) -> np.ndarray:
    """Rodrigues: the rotation matrix of rotation vector ``r`` (rad)."""
    phi = float(np.linalg.norm(r))
    if phi < 1e-12:
        return np.eye(3)
    k = np.asarray(r) / phi
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(phi) * K + (1 - math.cos(phi)) * (K @ K)


def quat_matrix(q: list[float]) -> np.ndarray:
    """Rotation matrix of a unit quaternion ``[x, y, z, w]`` (scalar last)."""
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def rotvec(R: np.ndarray) -> np.ndarray:
    """The rotation vector of rotation matrix ``R`` (inverse of :func:`rot`)."""
    c = max(-1.0, min(1.0, (np.trace(R) - 1) / 2))
    phi = math.acos(c)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if phi < 1e-9:
        return v / 2
    if phi > math.pi - 1e-6:  # near pi: the axis from the symmetric part
        k = np.sqrt(np.maximum(np.diag(R) + 1, 0) / 2)
        k[1] = math.copysign(k[1], R[0, 1] + R[1, 0]) if k[0] > 0 else k[1]
        k[2] = math.copysign(k[2], R[0, 2] + R[2, 0]) if k[0] > 0 else k[2]
        return phi * k / np.linalg.norm(k)
    return phi * v / (2 * math.sin(phi))


# --- the analytic cell -------------------------------------------------------------------


class Cell:
    """Boxes, the held object's points, and the wrench section 4 defines."""

    def __init__(self, scene: dict[str, Any], moment_sign: float, frame: str) -> None:
        self.boxes = [(np.array(b[:3], float), np.array(b[3:], float)) for b in scene["boxes"]]
        self.points = np.array(scene.get("points", [[0.0, 0.0, 0.0]]), float)
        self.k = float(scene.get("stiffness_n_m", 2000.0))
        self.moment_sign = moment_sign
        self.frame = frame

    def orientation(self, r: np.ndarray, R_ref: np.ndarray) -> np.ndarray:
        """Absolute TCP orientation: ``Rot(r) R_ref`` (the relative rotation applied in base);
        ``--frame tool`` builds the mistake ``R_ref Rot(r)``."""
        return R_ref @ rot(r) if self.frame == "tool" else rot(r) @ R_ref

    def wrench(self, pose: np.ndarray, R_ref: np.ndarray) -> np.ndarray:
        """Force and moment the boxes exert on the object at ``pose``, base frame, moment
        about the TCP."""
        p = pose[:3]
        pts = p + self.points @ self.orientation(pose[3:], R_ref).T
        f_sum, n_sum = np.zeros(3), np.zeros(3)
        for lo, hi in self.boxes:
            inside = np.all((pts > lo) & (pts < hi), axis=1)
            for q in pts[inside]:
                depths = np.concatenate([q - lo, hi - q])  # to the -x,-y,-z,+x,+y,+z faces
                face = int(np.argmin(depths))
                normal = np.zeros(3)
                normal[face % 3] = -1.0 if face < 3 else 1.0  # out of the box
                f = self.k * depths[face] * normal
                f_sum += f
                n_sum += np.cross(q - p, f)
        return np.concatenate([f_sum, self.moment_sign * n_sum])


# --- section 3: encoding -----------------------------------------------------------------


class Codec:
    """Header stamping (sender, seq across all keys, msg_id, stamp) and the receive checks."""

    def __init__(self, sender: str) -> None:
        self.sender = sender
        self.seq = 0
        self.lock = threading.Lock()

    def encode(self, kind: str, fields: dict[str, Any]) -> bytes:
        with self.lock:
            seq, self.seq = self.seq, self.seq + 1
        msg = {
            "protocol_version": VERSION,
            "sender": self.sender,
            "seq": seq,
            "msg_id": uuid.uuid4().hex,
            "frame": "base",
            "stamp_ns": time.time_ns(),
            "kind": kind,
            **fields,
        }
        return bytes(msgpack.packb(msg, use_bin_type=True))

    @staticmethod
    def decode(data: bytes, kind: str) -> dict[str, Any]:
        """The message map, or ValueError with the reason (section 3's order of checks)."""
        if not data or len(data) > MAX_BYTES:
            raise ValueError(f"payload of {len(data)} bytes: empty or over 4 MiB")
        try:
            msg = msgpack.unpackb(data, raw=False)
        except Exception as exc:
            raise ValueError(f"not msgpack: {exc}") from None
        if not isinstance(msg, dict):
            raise ValueError("not a msgpack map")
        if msg.get("protocol_version") != VERSION:
            raise ValueError(f"protocol_version {msg.get('protocol_version')!r}, expected 1")
        missing = [h for h in HEADER if h not in msg]
        if missing:
            raise ValueError(f"missing header fields {missing}")
        if msg["kind"] != kind:
            raise ValueError(f"kind {msg['kind']!r}, expected {kind!r}")
        return msg


def finite_poses(msg: dict[str, Any]) -> np.ndarray:
    poses = np.asarray(msg["poses"], dtype=float)
    times = np.asarray(msg["times"], dtype=float)
    if poses.ndim != 2 or poses.shape[1] != 6 or len(poses) < 2 or times.shape != (len(poses),):
        raise ValueError("poses must be M x 6 (M >= 2) with M times")
    if not (np.isfinite(poses).all() and np.isfinite(times).all()):
        raise ValueError("NaN or Inf in poses or times")
    if times[0] != 0.0 or np.any(np.diff(times) <= 0):
        raise ValueError("times must start at 0 and increase strictly")
    return poses


# --- sections 5-8: the executor --------------------------------------------------------


class Executor:
    """Serves one cell: keys of section 2, behaviour of sections 6-8."""

    def __init__(
        self,
        session: zenoh.Session,
        cell: str,
        arm: Cell,
        start: np.ndarray,
        start_ref: np.ndarray,
        time_scale: float = 1.0,
    ) -> None:
        self.s, self.cell, self.arm = session, cell, arm
        self.time_scale = time_scale  # 1: the samples' times, 0: as fast as it computes
        self.codec = Codec("doc-executor")
        self.lock = threading.Lock()
        self.inbox: queue.Queue[tuple[str, Any]] = queue.Queue()
        self.jobs: queue.Queue[tuple[str, Any] | None] = queue.Queue()
        self.results: OrderedDict[str, dict[str, Any]] = OrderedDict()
        self.mode = "idle"
        self.current: str | None = None
        self.halt: str | None = None  # why the running motion must stop
        # The TCP's absolute pose (position, rotation matrix); the state reports it relative
        # to the current trajectory's R_ref (identity before the first).
        self.p, self.R = start[:3].copy(), arm.orientation(start[3:], start_ref)
        self.R_ref = np.eye(3)
        self.executed: list[tuple[np.ndarray, np.ndarray]] = []  # (p, R) passed, for homing
        self.wrench_now = np.zeros(6)
        self.traj_id: str | None = None
        self.progress = 0.0
        self.planner_beat = -1e9
        self.stop_event = threading.Event()

    def key(self, suffix: str) -> str:
        return f"touchpath/{self.cell}/{suffix}"

    # --- lifecycle ---

    def serve(self, stop: threading.Event) -> int:
        # Section 8: one executor per cell; look before declaring anything.
        if list(self.s.liveliness().get(self.key("alive/executor"), timeout=1.0)):
            print(f"doc executor: cell {self.cell!r} already has an executor", file=sys.stderr)
            return 3
        # Section 2's QoS: results reliable, blocking, high priority; state and heartbeat
        # best effort, dropped under congestion; all express.
        self.result_pub = self.s.declare_publisher(
            self.key("executor/result"),
            congestion_control=zenoh.CongestionControl.BLOCK,
            priority=zenoh.Priority.DATA_HIGH,
            express=True,
        )
        drop = zenoh.CongestionControl.DROP
        self.state_pub = self.s.declare_publisher(
            self.key("executor/state"), congestion_control=drop, express=True
        )
        beat_pub = self.s.declare_publisher(
            self.key("heartbeat/executor"), congestion_control=drop, express=True
        )
        ents: list[Any] = [
            self.s.declare_subscriber(
                self.key("executor/trajectory"),
                lambda smp: self.inbox.put(("trajectory", smp.payload.to_bytes())),
            ),
            self.s.declare_subscriber(self.key("heartbeat/planner"), self.on_planner_beat),
            self.s.declare_queryable(
                self.key("executor/info"), lambda q: self.inbox.put(("info", q))
            ),
            self.s.declare_queryable(
                self.key("executor/command"), lambda q: self.inbox.put(("command", q))
            ),
        ]
        threading.Thread(target=self.worker, daemon=True).start()
        threading.Thread(target=self.publish_state, daemon=True).start()
        threading.Thread(target=self.beat, args=(beat_pub,), daemon=True).start()
        token = self.s.liveliness().declare_token(self.key("alive/executor"))  # last
        while not stop.is_set():
            try:
                what, item = self.inbox.get(timeout=0.02)
            except queue.Empty:
                self.watchdog()
                continue
            try:
                self.handle(what, item)
            except Exception as exc:  # keep serving; a query still gets its answer
                print(f"doc executor: {what}: {exc!r}", file=sys.stderr)
                if what in ("info", "command"):
                    self.reply_err(item, f"executor error: {exc}")
            self.watchdog()
        # Shutdown: a running trajectory ends as a fault (section 6), then presence goes.
        self.halt = self.halt or "executor shutting down"
        self.jobs.put(None)
        deadline = time.monotonic() + 5
        while self.current is not None and time.monotonic() < deadline:
            time.sleep(0.01)
        self.stop_event.set()
        token.undeclare()
        for e in ents:
            e.undeclare()
        return 0

    def on_planner_beat(self, sample: zenoh.Sample) -> None:
        try:
            self.codec.decode(sample.payload.to_bytes(), "heartbeat")
        except ValueError:
            return
        self.planner_beat = time.monotonic()

    def planner_alive(self) -> bool:
        return time.monotonic() - self.planner_beat < PLANNER_TIMEOUT_S

    def beat(self, pub: zenoh.Publisher) -> None:
        while not self.stop_event.wait(0.1):
            pub.put(self.codec.encode("heartbeat", {"role": "executor", "period_s": 0.1}))

    def publish_state(self) -> None:
        while not self.stop_event.wait(0.02):
            with self.lock:
                pose = np.concatenate([self.p, rotvec(self.R @ self.R_ref.T)])
                fields = {
                    "mode": self.mode,
                    "joint_positions": pose.tolist(),
                    "tcp_pose": pose.tolist(),
                    "wrench": self.wrench_now.tolist(),
                    "trajectory_id": self.traj_id,
                    "progress": self.progress,
                }
            self.state_pub.put(self.codec.encode("executor_state", fields))

    # --- node thread ---

    def handle(self, what: str, item: Any) -> None:
        if what == "trajectory":
            try:
                msg = self.codec.decode(item, "trajectory")
            except ValueError as exc:
                print(f"doc executor: dropping trajectory: {exc}", file=sys.stderr)
                return
            self.on_trajectory(msg)
        elif what == "info":
            self.reply(
                item,
                "executor_info",
                {
                    "robot": "doc-executor",
                    "dof": 6,
                    "joint_limits": [[-1.5, 1.5]] * 2 + [[-0.5, 2.0]] + [[-math.pi, math.pi]] * 3,
                    "max_tcp_speed_m_s": OWN_SPEED_M_S,
                    "dh": [],
                    "features": [],
                    "scene": None,
                },
            )  # workspace omitted: optional (section 5.6)
        elif what == "command":
            payload = item.payload
            try:
                cmd = self.codec.decode(payload.to_bytes() if payload else b"", "command")
            except ValueError as exc:
                self.reply_err(item, f"command query needs a Command payload: {exc}")
                return
            self.on_command(cmd, item)

    def on_trajectory(self, msg: dict[str, Any]) -> None:
        tid = msg["trajectory_id"]
        if tid in self.results:  # section 7: re-publish, never move again
            self.publish_result(self.results[tid])
            return
        if self.current == tid:
            return  # its result will come
        if self.current is not None:
            self.publish_result(self.ending(msg, "rejected", "busy"))  # not cached
            return
        self.current = tid
        self.jobs.put(("trajectory", msg))

    def on_command(self, cmd: dict[str, Any], query: zenoh.Query) -> None:
        cid, action = cmd["command_id"], cmd["action"]
        if action == "stop":
            self.halt = "stopped by command"
            self.reply(query, "command_reply", {"command_id": cid, "ok": True, "reason": ""})
        elif action == "home":
            if self.current is not None:
                self.reply(
                    query, "command_reply", {"command_id": cid, "ok": False, "reason": "busy"}
                )
                return
            self.current = "home"
            self.jobs.put(("home", (cid, query)))  # replied when the arm is back
        else:
            self.reply(
                query,
                "command_reply",
                {"command_id": cid, "ok": False, "reason": f"{action!r} not supported"},
            )

    def watchdog(self) -> None:
        if self.mode == "executing" and self.halt is None and not self.planner_alive():
            self.halt = "planner heartbeat lost"

    # --- worker thread: motion ---

    def worker(self) -> None:
        while (job := self.jobs.get()) is not None:
            kind, item = job
            if kind == "trajectory":
                result = self.run(item)
                if result["outcome"] != "fault":  # faults are not cached (section 7)
                    self.results[item["trajectory_id"]] = result
                    while len(self.results) > 256:
                        self.results.popitem(last=False)
                self.current = None  # free before the answer goes out
                self.publish_result(result)
            else:
                cid, query = item
                self.retrace()
                self.current = None
                self.reply(query, "command_reply", {"command_id": cid, "ok": True, "reason": ""})

    def run(self, msg: dict[str, Any]) -> dict[str, Any]:
        try:
            poses = finite_poses(msg)
        except ValueError as exc:
            return self.ending(msg, "rejected", str(exc))
        times = np.asarray(msg["times"], dtype=float)
        R_ref = quat_matrix(msg["reference_quat_xyzw"])
        limit = min(float(msg["max_tcp_speed_m_s"]), OWN_SPEED_M_S)
        speed = np.linalg.norm(np.diff(poses[:, :3], axis=0), axis=1) / np.diff(times)
        if np.any(speed > limit * (1 + 1e-6)):
            return self.ending(msg, "rejected", f"too fast: {speed.max():.3f} m/s > {limit} m/s")
        lo, hi = WORKSPACE
        if np.any(poses[:, :3] < lo) or np.any(poses[:, :3] > hi):
            return self.ending(msg, "rejected", "outside the workspace")
        R0 = self.arm.orientation(poses[0, 3:], R_ref)
        away = float(np.linalg.norm(poses[0, :3] - self.p))
        turn = float(np.linalg.norm(rotvec(R0 @ self.R.T)))
        if away > 0.005 or turn > 0.01:  # a real arm never jumps (section 6)
            return self.ending(
                msg,
                "rejected",
                f"first pose {away * 1000:.0f} mm, "
                f"{math.degrees(turn):.1f} deg from the current TCP",
            )
        # A trajectory waits at most one heartbeat timeout for a planner (section 6).
        deadline = time.monotonic() + PLANNER_TIMEOUT_S
        while not self.planner_alive():
            if time.monotonic() > deadline:
                return self.ending(msg, "rejected", "no planner heartbeat")
            time.sleep(0.01)
        with self.lock:
            self.mode, self.R_ref, self.traj_id, self.progress = (
                "executing",
                R_ref,
                msg["trajectory_id"],
                0.0,
            )
            self.executed = [(self.p.copy(), self.R.copy())]
        self.halt = None
        threshold = float(msg["contact_force_threshold_n"])
        distance = 0.0
        t_start = time.monotonic()
        for i in range(1, len(poses)):
            a, b = poses[i - 1], poses[i]
            n = max(
                1,
                math.ceil(
                    max(
                        np.linalg.norm(b[:3] - a[:3]) / SUBSTEP_M,
                        np.linalg.norm(b[3:] - a[3:]) / SUBSTEP_RAD,
                    )
                ),
            )
            for k in range(1, n + 1):
                if self.halt is not None:
                    with self.lock:
                        self.mode = "stopped"
                    return self.ending(msg, "fault", self.halt, distance=distance)
                pose = a + (b - a) * (k / n)
                t = float(times[i - 1] + (times[i] - times[i - 1]) * k / n)
                wait = t_start + t * self.time_scale - time.monotonic()
                if wait > 0:
                    time.sleep(wait)  # follow the samples at their times (section 6)
                wrench = self.arm.wrench(pose, R_ref)
                with self.lock:
                    distance += float(np.linalg.norm(pose[:3] - self.p))
                    self.p, self.R = pose[:3].copy(), self.arm.orientation(pose[3:], R_ref)
                    self.executed.append((self.p.copy(), self.R.copy()))
                    self.wrench_now = wrench
                if np.linalg.norm(wrench[:3]) > threshold:
                    contact = {
                        "pose": pose.tolist(),
                        "wrench": wrench.tolist(),
                        "joint_positions": pose.tolist(),
                        "progress": (i - 1) / (len(poses) - 1),  # last sample reached / (M-1)
                        "sample_index": i - 1,
                        "time_s": t,
                    }
                    self.retrace()
                    return self.ending(msg, "contact", "", contact, distance, "retrace")
            with self.lock:
                self.progress = i / (len(poses) - 1)
        with self.lock:
            self.mode = "idle"
        return self.ending(msg, "reached", "", None, distance)

    def retrace(self) -> None:
        """Back along the executed path to its first pose (the only motion known free)."""
        with self.lock:
            self.mode = "homing"
            back = list(reversed(self.executed))
        for p, R in back:
            with self.lock:
                self.p, self.R, self.wrench_now = p.copy(), R.copy(), np.zeros(6)
        with self.lock:
            self.mode, self.progress = "idle", 0.0
            self.executed = self.executed[:1]
        self.halt = None

    # --- answers ---

    def ending(
        self,
        msg: dict[str, Any],
        outcome: str,
        reason: str,
        contact: dict[str, Any] | None = None,
        distance: float = 0.0,
        homing: str = "none",
    ) -> dict[str, Any]:
        with self.lock:
            joints = np.concatenate([self.p, rotvec(self.R @ self.R_ref.T)]).tolist()
        return {
            "trajectory_id": msg["trajectory_id"],
            "run_id": msg["run_id"],
            "attempt": msg["attempt"],
            "outcome": outcome,
            "reason": reason,
            "contact": contact,
            "distance_m": distance if outcome != "rejected" else 0.0,
            "final_joint_positions": joints,
            "homing": homing,
        }

    def publish_result(self, fields: dict[str, Any]) -> None:
        self.result_pub.put(self.codec.encode("result", fields))

    def reply(self, query: zenoh.Query, kind: str, fields: dict[str, Any]) -> None:
        # Section 2: reply, then drop the query: the client waits until it is finalised.
        try:
            query.reply(query.key_expr, self.codec.encode(kind, fields))
        finally:
            query.drop()

    def reply_err(self, query: zenoh.Query, reason: str) -> None:
        try:
            query.reply_err(reason.encode())
        finally:
            query.drop()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cell", default="cell1")
    ap.add_argument("--port", type=int, default=7447)
    ap.add_argument("--scene", required=True, help="scene JSON (module docstring)")
    ap.add_argument("--moment-sign", type=float, default=1.0, choices=(1.0, -1.0))
    ap.add_argument("--frame", choices=("base", "tool"), default="base")
    ap.add_argument("--time-scale", type=float, default=1.0, help="1 real time, 0 at once")
    args = ap.parse_args(argv)
    with open(args.scene) as f:
        scene = json.load(f)
    # Section 1: peer mode, multicast scouting off, the hub port (failure ignored) plus an
    # ephemeral port, connect to the hub.
    hub = f"tcp/127.0.0.1:{args.port}"
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("listen/endpoints", json.dumps([hub, "tcp/127.0.0.1:0"]))
    conf.insert_json5("listen/exit_on_failure", "false")
    conf.insert_json5("connect/endpoints", json.dumps([hub]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    arm = Cell(scene, args.moment_sign, args.frame)
    start = np.asarray(scene["start"], dtype=float)
    start_ref = quat_matrix(scene.get("start_ref_xyzw", [0.0, 0.0, 0.0, 1.0]))
    session = zenoh.open(conf)
    try:
        print(f"doc executor on cell {args.cell!r}", file=sys.stderr, flush=True)
        return Executor(session, args.cell, arm, start, start_ref, args.time_scale).serve(stop)
    finally:
        session.close()


if __name__ == "__main__":
    sys.exit(main())
