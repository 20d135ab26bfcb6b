"""Frames as Python objects: poses and cloth meshes as numpy arrays, events as dataclasses,
and FrameStream, the iterator over a StreamFrames call."""

from __future__ import annotations

import dataclasses
import threading

import grpc
import numpy as np

from kinedyn._proto.v1 import frames_pb2
from kinedyn.client.errors import KinedynError, WorldGoneError
from kinedyn.client.poses import Poses, decode_pose_block
from kinedyn.client.reconnect import log

HANDS = {0: "", 1: "right", 2: "left"}


def event_kind_name(kind: int) -> str:
    """EVENT_KIND_PROTECTIVE_STEP → "PROTECTIVE_STEP"."""
    return frames_pb2.EventKind.Name(kind).removeprefix("EVENT_KIND_")


def _vec(v) -> np.ndarray:
    return np.array([v.x, v.y, v.z])


@dataclasses.dataclass
class Event:
    character_id: int
    tick: int
    kind: str  # the EventKind name without its prefix: "SPAWNED", "FALL", ...
    segment: str = ""
    hand: str = ""  # "right", "left" or ""
    point: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(3))  # segment frame, m
    vector: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(3))  # N·s or N
    value: float = 0.0  # kg, s or an index, per kind
    action: str = ""
    detail: str = ""  # e.g. the reason of ACTION_REJECTED

    @classmethod
    def from_proto(cls, e) -> Event:
        return cls(
            character_id=e.character_id,
            tick=e.tick,
            kind=event_kind_name(e.kind),
            segment=e.segment,
            hand=HANDS.get(e.hand, str(e.hand)),
            point=_vec(e.point),
            vector=_vec(e.vector),
            value=e.value,
            action=e.action,
            detail=e.detail,
        )

    def to_json(self) -> dict:
        """A flat JSON-able dict with only the fields that say something."""
        d = {"tick": self.tick, "character": self.character_id, "kind": self.kind}
        for name in ("segment", "hand", "action", "detail"):
            if getattr(self, name):
                d[name] = getattr(self, name)
        if self.point.any():
            d["point"] = self.point.tolist()
        if self.vector.any():
            d["vector"] = self.vector.tolist()
        if self.value:
            d["value"] = self.value
        return d

    def __str__(self) -> str:
        parts = [f"tick {self.tick}", f"character {self.character_id}", self.kind]
        if self.action:
            parts.append(self.action)
        if self.segment:
            parts.append(f"on {self.segment}")
        if self.hand:
            parts.append(f"{self.hand} hand")
        if self.vector.any():
            parts.append("vector (" + ", ".join(f"{c:.3g}" for c in self.vector) + ")")
        if self.value:
            parts.append(f"value {self.value:g}")
        if self.detail:
            parts.append(f"({self.detail})")
        return " ".join(parts)


@dataclasses.dataclass
class Garment:
    character_id: int
    garment: str
    detail: int  # ClothDetail: 1 coarse, 2 tessellated
    positions: np.ndarray  # (V, 3) world, m
    normals: np.ndarray  # (V, 3) unit
    triangles: np.ndarray | None  # (T, 3) vertex indices; None until the stream has seen them
    topology_version: int


@dataclasses.dataclass
class Diagnostics:
    character_id: int
    center_of_mass: np.ndarray
    zmp: np.ndarray | None
    zmp_inside_support: bool | None
    joint_stress: np.ndarray  # per DOF (empty until the dynamics runs in the world)
    control_accelerations: np.ndarray  # per DOF, rad/s²
    right_hand_load: float
    left_hand_load: float
    active_forces: int
    message: object = dataclasses.field(repr=False, default=None)  # the CharacterDiagnostics, for every field


@dataclasses.dataclass
class Frame:
    world_id: int
    tick: int
    time: float
    poses: dict  # model name → Poses
    events: list  # [Event], in the order they happened
    garments: list  # [Garment]
    diagnostics: list  # [Diagnostics]
    frames_dropped: int  # frames this subscriber lost just before this one
    frames_dropped_total: int
    nbytes: int  # the serialized frame's size
    raw: bytes = dataclasses.field(repr=False, default=b"")  # the frame as received
    # With target=True: model name → Poses of the characters' target (input) motion (2.4).
    targets: dict = dataclasses.field(default_factory=dict)

    def pose_of(self, character_id: int):
        """(root position (3,), rotations (S, 4)) of one character; KeyError if absent."""
        for p in self.poses.values():
            if character_id in p.ids:
                i = p.index_of(character_id)
                return p.positions[i], p.rotations[i]
        raise KeyError(f"character {character_id} is not in frame {self.tick}")

    def target_of(self, character_id: int):
        """(root position (3,), rotations (S, 4)) of a character's target motion; KeyError if
        absent (subscribe with target=True)."""
        for p in self.targets.values():
            if character_id in p.ids:
                i = p.index_of(character_id)
                return p.positions[i], p.rotations[i]
        raise KeyError(f"no target of character {character_id} in frame {self.tick}")

    @property
    def character_count(self) -> int:
        return sum(len(p) for p in self.poses.values())


def _floats(b: bytes, width: int = 1) -> np.ndarray:
    a = np.frombuffer(b, dtype="<f4").astype(np.float64)
    return a.reshape(-1, width) if width > 1 else a


CLOTH_ENCODING_QUANTIZED = 1  # common.proto ClothEncoding


def oct_decode(uv: np.ndarray) -> np.ndarray:
    """(..., 2) int8 octahedral normals (frames.proto, GarmentFrame.quantized_normals) → (..., 3)
    unit vectors."""
    a = np.asarray(uv, dtype=np.float64) / 127.0
    u, v = a[..., 0], a[..., 1]
    z = 1.0 - np.abs(u) - np.abs(v)
    low = z < 0
    su, sv = np.where(u < 0, -1.0, 1.0), np.where(v < 0, -1.0, 1.0)
    u, v = np.where(low, (1.0 - np.abs(a[..., 1])) * su, u), np.where(low, (1.0 - np.abs(a[..., 0])) * sv, v)
    n = np.stack([u, v, z], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def garment_vertices(g) -> tuple[np.ndarray, np.ndarray]:
    """A GarmentFrame's (V, 3) positions and normals, from the full floats or the quantized
    encoding (uint16 in the box, octahedral int8 normals)."""
    if g.encoding != CLOTH_ENCODING_QUANTIZED:
        return _floats(g.positions, 3), _floats(g.normals, 3)
    lo = np.array([g.box_min.x, g.box_min.y, g.box_min.z])
    hi = np.array([g.box_max.x, g.box_max.y, g.box_max.z])
    q = np.frombuffer(g.quantized_positions, dtype="<u2").reshape(-1, 3).astype(np.float64)
    uv = np.frombuffer(g.quantized_normals, dtype=np.int8).reshape(-1, 2)
    return lo + (hi - lo) * q / 65535.0, oct_decode(uv)


class TopologyCache:
    """Garment triangles are sent only when they change and once a second: remember them."""

    def __init__(self):
        self._known = {}

    def triangles(self, g) -> np.ndarray | None:
        key = (g.character_id, g.garment, g.detail)
        if g.indices:
            tris = np.frombuffer(g.indices, dtype="<u4").astype(np.int64).reshape(-1, 3)
            self._known[key] = (g.topology_version, tris)
            return tris
        known = self._known.get(key)
        return known[1] if known and known[0] == g.topology_version else None


def decode_frame(raw: bytes, topology: TopologyCache | None = None, decode_poses: bool = True) -> Frame:
    """Serialized kinedyn.v1.Frame bytes → Frame."""
    return frame_from_message(frames_pb2.Frame.FromString(raw), len(raw), topology, decode_poses, raw)


def frame_from_message(
    f, nbytes: int, topology=None, decode_poses: bool = True, raw: bytes = b"", decode_cloth: bool = True
) -> Frame:
    """A parsed kinedyn.v1.Frame message → Frame.  decode_cloth=False leaves the garments'
    positions and normals empty (for a reader that forwards the message's own bytes)."""
    topology = topology or TopologyCache()
    poses = {}
    if decode_poses:
        for block in f.poses:
            p = decode_pose_block(block)
            poses[p.model] = p
    garments = [
        Garment(
            g.character_id,
            g.garment,
            g.detail,
            *(garment_vertices(g) if decode_cloth else (np.zeros((0, 3)), np.zeros((0, 3)))),
            topology.triangles(g),
            g.topology_version,
        )
        for g in f.garments
    ]
    targets = {}
    if decode_poses:
        for block in f.targets:
            p = decode_pose_block(block)
            targets[p.model] = p
    diagnostics = [
        Diagnostics(
            d.character_id,
            _vec(d.center_of_mass),
            _vec(d.zmp) if d.HasField("zmp") else None,
            d.zmp_inside_support if d.HasField("zmp_inside_support") else None,
            _floats(d.joint_stress),
            _floats(d.control_accelerations),
            d.right_hand_load,
            d.left_hand_load,
            d.active_forces,
            d,
        )
        for d in f.diagnostics
    ]
    return Frame(
        world_id=f.world_id,
        tick=f.tick,
        time=f.time,
        poses=poses,
        events=[Event.from_proto(e) for e in f.events],
        garments=garments,
        diagnostics=diagnostics,
        frames_dropped=f.frames_dropped,
        frames_dropped_total=f.frames_dropped_total,
        nbytes=nbytes,
        raw=raw,
        targets=targets,
    )


def check_world_back(worlds, world_id: int, world_name: str | None, back, rpc: str) -> None:
    """After a reconnect (`back`, a Reconnected): returns if the server has world `world_id`
    under the same name, else raises WorldGoneError (NOT_FOUND) saying why it is gone."""
    now = next((w for w in worlds if w.world_id == world_id), None)
    if now is not None and (world_name is None or now.name == world_name):
        return
    named = f" '{world_name}'" if world_name else ""
    if back.session_kept:
        why = f"world {world_id}{named} no longer exists ({back})"
    elif back.cause == "closed":
        why = f"world {world_id}{named} is gone: {back}; a session's worlds close with it"
    elif not back.cause:
        why = (
            f"world {world_id}{named} is gone: {back}; a session's worlds close with it and "
            "do not survive a server restart"
        )
    else:
        why = f"world {world_id}{named} is gone: {back}; worlds do not survive a server restart"
    gone = WorldGoneError(grpc.StatusCode.NOT_FOUND, why, rpc)
    gone.reconnect = back
    raise gone


class FrameStream:
    """An iterator of Frames from StreamFrames; cancel() (or leaving a `with`) ends it.

    Iteration ends when the world closes (status OK), the stream is cancelled or its client is
    closed; any other end raises KinedynError (e.g. UNAVAILABLE when the server shuts down).  A
    stream of a client that reconnects (Client.reconnect_policy) survives the server going away
    or refusing its session (UNAUTHENTICATED: restarted, or the session closed as idle) instead:
    after the reconnect it resubscribes to its world if the server still has it (same id and
    name), and raises WorldGoneError (NOT_FOUND) if not, or ServerLostError if the server did not
    come back.  Frames resume at the new stream's tick; `resubscribes` counts the restarts.
    """

    def __init__(self, call, decode_poses: bool = True, client=None, request=None, timeout=None,
                 world_name: str | None = None):  # fmt: skip
        self._decode_poses = decode_poses
        self._topology = TopologyCache()
        self._cancelled = threading.Event()
        self._swap = threading.Lock()  # cancel() and a resubscribe's new call
        self._client, self._request, self._timeout = client, request, timeout
        self._world_name = world_name
        self._generation = 0
        self.resubscribes = 0
        self.last_reconnect = None  # the client's Reconnected that the last resubscribe followed
        if call is None:
            call, self._generation = client._open_frames(request, timeout)
        self._call = call

    def __iter__(self):
        return self

    def __next__(self) -> Frame:
        return decode_frame(self.next_raw(), self._topology, self._decode_poses)

    def next_raw(self) -> bytes:
        """The next frame's serialized bytes, undecoded (for recording and counting)."""
        while True:
            try:
                return next(self._call)
            except grpc.RpcError as err:
                if self._cancelled.is_set() and err.code() == grpc.StatusCode.CANCELLED:
                    raise StopIteration from None
                error = KinedynError.from_rpc_error(err, "StreamFrames")
            if self._cancelled.is_set():
                raise StopIteration
            if (
                self._client is not None
                and self._client.closing
                and error.code in (grpc.StatusCode.UNAUTHENTICATED, grpc.StatusCode.CANCELLED)
            ):
                raise StopIteration  # close() ended the session, and with it this stream
            if self._client is None or not self._client.may_reconnect(error):
                raise error
            self._resubscribe(error)

    def _resubscribe(self, error: KinedynError) -> None:
        from kinedyn.client.connection import ReconnectAborted

        client, world_id = self._client, self._request.world_id
        try:
            back = client.recover(self._generation, error, abort=self._cancelled.is_set)
            worlds = client.list_worlds()
        except ReconnectAborted:
            raise StopIteration from None
        if self._cancelled.is_set():
            raise StopIteration
        check_world_back(worlds, world_id, self._world_name, back, "StreamFrames")
        named = f" '{self._world_name}'" if self._world_name else ""
        call, generation = client._open_frames(self._request, self._timeout)
        with self._swap:
            if self._cancelled.is_set():
                call.cancel()
                raise StopIteration
            self._call, self._generation = call, generation
        self._topology = TopologyCache()
        self.resubscribes += 1
        self.last_reconnect = back
        log.info("StreamFrames: resubscribed to world %d%s (%s)", world_id, named, back)

    def cancel(self) -> None:
        with self._swap:
            self._cancelled.set()
            self._call.cancel()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.cancel()
        return False


__all__ = ["Event", "Frame", "FrameStream", "Garment", "Diagnostics", "Poses", "decode_frame"]
