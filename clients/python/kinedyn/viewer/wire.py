"""The relay's messages to the browser (clients/web/src/wire.js reads them).

A frame from the server (frames.proto) becomes one binary WebSocket message, built once and
sent to every tab:

    uint32 LE  H, the length of the header
    H bytes    the header, UTF-8 JSON, space-padded so that 4 + H is a multiple of 4
    blob       little-endian float32 / uint32 arrays the header points into (byte offsets)

The relay does the kinematics (kinedyn.client.skeleton's chain of joint rotations), so the page
gets every segment's world transform and only interpolates:

    header = {"type": "frame", "world", "tick", "time", "relay_ms" (wall clock when the relay
              had encoded it, ms since the epoch), "recv_ms" (when it came out of the server's
              stream, or null), "dropped" (frames the relay's subscription lost),
              "chars":    [{"id", "model", "seg": offset of S × 7 float32 (x, y, z, qx, qy, qz, qw),
                            "target": the same for the character's target (input) motion
                            (frames.proto, Frame.targets), absent when the stream has none}],
              "garments": [{"id", "name", "n" vertices, "pos", "nrm" offsets of n × 3 float32
                            (full floats), or, as the server quantized them (the relay's default,
                            CLOTH_ENCODING_QUANTIZED): "box" [min x, y, z, max x, y, z], "qpos"
                            offset of n × 3 uint16 (p = min + (max − min) · q / 65535), "qnrm"
                            offset of n × 2 int8 (octahedral, frames.proto),
                            "idx" offset of 3·ntri uint32 or -1 (unchanged; the relay sends
                            the triangles in "topology" messages instead), "ntri", "topo"}],
              "diag":     [{"id", "com", "zmp" | null, "mmp" | null, "inside" | null,
                            "poly" [[x, z], ...], "passive", "arms", "back", "pelvis", "regime",
                            "fell", "max_ratio", "stress": offset of S × 4 float32: the joint's
                            stress torque (eq. 2.9) as a world vector, N·m, and the largest
                            |τ| / available torque (eq. 2.2) of its DOFs,
                            "held": {"passive", "arms", "back", "pelvis", "stress"}: what
                            acted in the last second, while nothing acts now (Hold)}],
              "events":   [Event.to_json()]}

A "topology" message has the same layout: header {"type": "topology", "garments": [{"id", "name",
"topo", "ntri", "idx" offset of 3·ntri uint32}]}.  The relay sends one to every tab when a
garment's triangles first appear or change, and one with every garment's to a tab that
connects; unlike frames these are never dropped (a tab under flow control loses frames, and the
stream repeats the triangles only once a second).

Text messages are JSON: {"type": "hello" | "stats" | "reply" | "owned" | "models" | "events" |
"error", ...}; "events" repeats a frame's events ({"tick", "events"}) as text, which the relay never
drops, so a tab under flow control that loses frames still gets every event.  From the page:
commands {"op": "spawn" | "act" | "push" | "stats", "id", ...}, {"op": "flow", "window": N} and
{"op":"ack"} per frame handled (relay.py, Tab).
"""

from __future__ import annotations

import json
import struct
import time

import numpy as np

from kinedyn.client.frames import CLOTH_ENCODING_QUANTIZED
from kinedyn.client.skeleton import Skeleton, quaternion_matrices

AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


class ModelInfo:
    """A body model as the relay needs it: the skeleton and each DOF's segment and axis."""

    def __init__(self, path):
        self.skeleton = Skeleton.load(path)
        model = json.loads(open(path).read())
        self.dof_segment = []
        self.dof_axis = []
        for i, seg in enumerate(model["segments"]):
            for dof in seg.get("dofs", []):
                self.dof_segment.append(i)
                self.dof_axis.append(AXES[dof["axis"]])
        self.dof_segment = np.array(self.dof_segment, dtype=np.int64)
        self.dof_axis = np.array(self.dof_axis, dtype=np.float64).reshape(-1, 3)

    def to_json(self) -> dict:
        s = self.skeleton
        return {
            "name": s.name,
            "segments": [
                {
                    "name": s.segment_names[i],
                    "parent": int(s.parents[i]),
                    "p0": s.capsules[i, 0].tolist(),
                    "p1": s.capsules[i, 1].tolist(),
                    "radius": float(s.radii[i]),
                }
                for i in range(s.segment_count)
            ],
        }


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products of (..., 4) quaternions (w, x, y, z)."""
    aw, ax, ay, az = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bw, bx, by, bz = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = aw * bw - ax * bx - ay * by - az * bz
    out[..., 1] = aw * bx + ax * bw + ay * bz - az * by
    out[..., 2] = aw * by - ax * bz + ay * bw + az * bx
    out[..., 3] = aw * bz + ax * by - ay * bx + az * bw
    return out


def segment_world_transforms(skeleton: Skeleton, positions: np.ndarray, rotations: np.ndarray):
    """(N, 3) root positions and (N, S, 4) joint rotations → (N, S, 4) world quaternions
    (w, x, y, z) and (N, S, 3) segment origins, the chain of skeleton.py for N characters."""
    n, s = rotations.shape[:2]
    if s != skeleton.segment_count:
        raise ValueError(f"pose has {s} rotations, model '{skeleton.name}' {skeleton.segment_count} segments")
    q = np.empty((n, s, 4))
    o = np.empty((n, s, 3))
    q[:, 0], o[:, 0] = rotations[:, 0], positions
    for i in range(1, s):  # parents come before their children
        q[:, i] = quat_mul(q[:, skeleton.parents[i]], rotations[:, i])
    mats = quaternion_matrices(q)  # once for every segment of every character
    for i in range(1, s):
        p = skeleton.parents[i]
        o[:, i] = o[:, p] + mats[:, p] @ skeleton.offsets[i]
    return q, o


class _Blob:
    def __init__(self):
        self.parts = []
        self.size = 0

    def add(self, array: np.ndarray, dtype: str) -> int:
        return self.add_bytes(np.ascontiguousarray(array, dtype=dtype).tobytes())

    def add_bytes(self, data: bytes) -> int:
        """Appends at a multiple of 4 bytes (so that every typed array view is aligned)."""
        if self.size % 4:
            pad = 4 - self.size % 4
            self.parts.append(b"\0" * pad)
            self.size += pad
        offset = self.size
        self.parts.append(data)
        self.size += len(data)
        return offset


def _vec(v) -> list | None:
    return None if v is None else [round(float(x), 5) for x in v]


def pack(header: dict, blob: bytes = b"") -> bytes:
    """The binary message: length-prefixed JSON header padded to 4 bytes, then the blob."""
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    return struct.pack("<I", len(text)) + text + blob


def unpack(message: bytes) -> tuple[dict, bytes]:
    """pack's inverse (for tests and tools)."""
    (h,) = struct.unpack_from("<I", message)
    return json.loads(message[4 : 4 + h]), message[4 + h :]


HOLD_TICKS = 30  # what acted is repeated for a second at 30 Hz (Hold)


class Hold:
    """The controls and the stress arrows a character showed lately, kept for HOLD_TICKS ticks.

    They often act for a few ticks only (a push: 0.2 s), and a tab under flow control may not
    get those frames; each frame repeats them as "held" (the controls that acted, the strongest
    stress) until HOLD_TICKS after they stopped."""

    def __init__(self):
        self.by_character = {}  # id → [until tick, flags dict, stress (S, 4) or None, its size]

    def update(self, tick: int, entry: dict, stress) -> dict | None:
        flags = {k: bool(entry[k]) for k in ("passive", "arms", "back", "pelvis")}
        size = 0.0
        if stress is not None:
            norms = np.linalg.norm(stress[1:, :3], axis=1)
            size = float(norms.max()) if (norms >= 1.0).any() else 0.0
        held = self.by_character.get(entry["id"])
        if held is not None and tick > held[0]:
            held = None
        if any(flags.values()) or size > 0:
            if held is None:
                held = [0, dict.fromkeys(flags, False), None, 0.0]
            held[0] = tick + HOLD_TICKS
            for k, v in flags.items():
                held[1][k] = held[1][k] or v
            if size > held[3]:
                held[2], held[3] = stress, size
            self.by_character[entry["id"]] = held
            return None
        if held is None:
            self.by_character.pop(entry["id"], None)
            return None
        return {"flags": held[1], "stress": held[2]}


def encode_topology(garments) -> bytes:
    """[(character id, garment name, topology version, little-endian uint32 triangle bytes)] →
    a "topology" message."""
    blob = _Blob()
    entries = [
        {"id": cid, "name": name, "topo": topo, "ntri": len(idx) // 12, "idx": blob.add_bytes(idx)}
        for cid, name, topo, idx in garments
    ]
    return pack({"type": "topology", "garments": entries}, b"".join(blob.parts))


def encode_frame(
    frame,
    message,
    models: dict,
    model_for,
    relay_ms: float | None = None,
    hold: Hold | None = None,
    received_ms: float | None = None,
    with_indices: bool = True,
) -> bytes:
    """A kinedyn.client Frame (and the kinedyn.v1.Frame `message` it came from, for the garments'
    triangles, sent only when they change) → the binary message.  `models`: name → ModelInfo;
    `model_for(name)` loads one not yet known."""
    blob = _Blob()
    chars = []
    segs_of = {}  # character id → (model, world quaternions (S, 4), origins (S, 3))
    for name, p in frame.poses.items():
        if len(p.ids) == 0:
            continue
        info = models.get(name) or model_for(name)
        q, o = segment_world_transforms(info.skeleton, p.positions, p.rotations)
        for k, cid in enumerate(p.ids.tolist()):
            rec = np.concatenate([o[k], q[k][:, [1, 2, 3, 0]]], axis=1)  # x y z qx qy qz qw
            chars.append({"id": cid, "model": name, "seg": blob.add(rec, "<f4")})
            segs_of[cid] = (info, q[k])
    by_id = {c["id"]: c for c in chars}
    for name, p in frame.targets.items():
        if len(p.ids) == 0:
            continue
        info = models.get(name) or model_for(name)
        q, o = segment_world_transforms(info.skeleton, p.positions, p.rotations)
        for k, cid in enumerate(p.ids.tolist()):
            if cid in by_id:
                rec = np.concatenate([o[k], q[k][:, [1, 2, 3, 0]]], axis=1)
                by_id[cid]["target"] = blob.add(rec, "<f4")
    garments = []
    for g, raw in zip(frame.garments, message.garments):
        entry = {"id": g.character_id, "name": g.garment, "n": int(raw.vertex_count)}
        if raw.encoding == CLOTH_ENCODING_QUANTIZED:
            # Forwarded as the server wrote them: 8 bytes a vertex instead of 24.
            lo, hi = raw.box_min, raw.box_max
            entry["box"] = [lo.x, lo.y, lo.z, hi.x, hi.y, hi.z]
            entry["qpos"] = blob.add_bytes(raw.quantized_positions)
            entry["qnrm"] = blob.add_bytes(raw.quantized_normals)
        else:
            entry["pos"] = blob.add_bytes(raw.positions)  # little-endian float32 already
            entry["nrm"] = blob.add_bytes(raw.normals)
        entry.update({"idx": -1, "ntri": 0, "topo": g.topology_version})
        if raw.indices and with_indices:
            tris = np.frombuffer(raw.indices, dtype="<u4")
            entry["idx"] = blob.add(tris, "<u4")
            entry["ntri"] = len(tris) // 3
        garments.append(entry)
    diag = []
    for d in frame.diagnostics:
        m = d.message
        poly = (
            np.frombuffer(m.support_polygon, dtype="<f4").reshape(-1, 2)
            if m.support_polygon
            else np.zeros((0, 2))
        )
        entry = {
            "id": d.character_id,
            "com": _vec(d.center_of_mass),
            "zmp": _vec(d.zmp),
            "mmp": _vec([m.mmp.x, m.mmp.y, m.mmp.z]) if m.HasField("mmp") else None,
            "inside": d.zmp_inside_support,
            "poly": [[round(float(x), 4), round(float(z), 4)] for x, z in poly],
            "passive": m.passive_control,
            "arms": m.arms_control,
            "back": m.back_control,
            "pelvis": m.pelvis_control,
            "regime": m.regime,
            "fell": m.fell,
            "max_ratio": round(m.max_stress_ratio, 4),
        }
        stress = None
        if d.character_id in segs_of and len(d.joint_stress):
            info, q = segs_of[d.character_id]
            ratio = np.frombuffer(m.stress_ratio, dtype="<f4")
            stress = joint_stress_vectors(info, q, d.joint_stress, ratio)
            entry["stress"] = blob.add(stress, "<f4")
        held = hold.update(frame.tick, entry, stress) if hold is not None else None
        if held is not None:
            entry["held"] = dict(held["flags"])
            if held["stress"] is not None:
                entry["held"]["stress"] = blob.add(held["stress"], "<f4")
        diag.append(entry)
    header = {
        "type": "frame",
        "world": frame.world_id,
        "tick": frame.tick,
        "time": frame.time,
        "relay_ms": time.time() * 1000.0 if relay_ms is None else relay_ms,
        "recv_ms": received_ms,
        "dropped": frame.frames_dropped,
        "chars": chars,
        "garments": garments,
        "diag": diag,
        "events": [e.to_json() for e in frame.events],
    }
    return pack(header, b"".join(blob.parts))


def joint_stress_vectors(info: ModelInfo, world_q: np.ndarray, stress, ratio) -> np.ndarray:
    """(S, 4): per segment the stress torque of its joint's DOFs as a world vector (each DOF's
    τ_stress, eq. 2.9, along its axis in the segment's frame; the Euler sequence's intermediate
    rotations are neglected: a drawing, not a measurement) and the largest stress ratio."""
    s = info.skeleton.segment_count
    stress = np.asarray(stress, dtype=np.float64)
    ratio = np.asarray(ratio, dtype=np.float64) if len(ratio) else np.zeros_like(stress)
    out = np.zeros((s, 4))
    if len(stress) != len(info.dof_segment):
        return out  # a model whose DOFs the relay does not know: no arrows
    mats = quaternion_matrices(world_q)  # (S, 3, 3)
    world_axes = np.einsum("dij,dj->di", mats[info.dof_segment], info.dof_axis)
    np.add.at(out[:, :3], info.dof_segment, world_axes * stress[:, None])
    np.maximum.at(out[:, 3], info.dof_segment, np.minimum(ratio, 1e3))
    return out
