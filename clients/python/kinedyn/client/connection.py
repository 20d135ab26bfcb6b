"""Client: one session on a kinedyn server (proto/kinedyn/v1/animation.proto).

    from kinedyn.client import connect
    with connect("127.0.0.1:50051") as c:
        world = c.create_world("arena").world_id
        me = c.spawn(world, (0, 0, 0)).character_id
        decision = c.request_action(me, "punch", "BLEND", "IMMEDIATE")
        for frame in c.frames(world):
            ...

Every call adds the session's bearer token; failures raise KinedynError (status + message).

When the server goes away (UNAVAILABLE), or refuses the session's token (UNAUTHENTICATED: it
restarted while the client was quiet, or closed the session as idle), a client from connect()
reconnects with bounded, jittered exponential backoff (connect(reconnect=Backoff(...)); None
turns it off), opening a new session when the old one is gone, and frame streams resubscribe;
what survives and what does not is in reconnect.py.
"""

from __future__ import annotations

import dataclasses
import math
import pathlib
import random
import threading
import time
from collections.abc import Iterable, Sequence

import grpc

from kinedyn._proto.v1 import (
    actions_pb2,
    animation_pb2_grpc,
    common_pb2,
    forces_pb2,
    frames_pb2,
    session_pb2,
    stats_pb2,
    worlds_pb2,
)
from kinedyn.client.errors import KinedynError, ServerLostError, SessionResetError
from kinedyn.client.frames import FrameStream
from kinedyn.client.reconnect import Backoff, Reconnected, log

Vec = Sequence[float]

_CHANNEL_OPTIONS = [
    ("grpc.max_receive_message_length", 64 << 20),
    ("grpc.max_send_message_length", 64 << 20),
]


def keepalive_options(seconds: float | None) -> list:
    """HTTP/2 pings every `seconds` while a call is open, and the connection declared dead
    (UNAVAILABLE: the client reconnects) when one goes unanswered for min(seconds, 5 s): a
    network that drops packets without a reset would otherwise stall a frame stream forever.
    The server accepts pings every 5 s or more (server/net/animation_server.cpp)."""
    if seconds is None:
        return []
    if not (math.isfinite(seconds) and seconds > 0):
        raise ValueError(f"keepalive: must be a finite number of seconds > 0 or None, got {seconds!r}")
    ms = int(seconds * 1000)
    return [
        ("grpc.keepalive_time_ms", ms),
        ("grpc.keepalive_timeout_ms", min(ms, 5000)),
        ("grpc.keepalive_permit_without_calls", 0),
        ("grpc.http2.max_pings_without_data", 0),  # a frame stream's client sends no data
        ("grpc.http2.min_time_between_pings_ms", ms),
        ("grpc.http2.ping_timeout_ms", min(ms, 5000)),
    ]


# connect()'s reconnect policy: try for 30 s, waits from 0.1 s doubling to 5 s, ±20 %.
DEFAULT_RECONNECT = Backoff()

# Calls that change nothing: sent again after a reconnect.  Others are not (the server may or
# may not have applied them before it went away) and fail with what the reconnect found.
_READ_ONLY = frozenset({"ListWorlds", "ListActions", "GetStats"})
# Calls that need nothing of the old session: sent again on the new session when the server
# refused the old token (UNAUTHENTICATED: then it applied nothing of the call).
_SESSION_FREE = _READ_ONLY | {"CreateWorld", "UploadClip"}
# Reconnect attempts that fail with these are tried again; anything else ends the reconnect.
_RETRIABLE = frozenset(
    {grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.DEADLINE_EXCEEDED, grpc.StatusCode.RESOURCE_EXHAUSTED}
)


def session_refused(error: KinedynError) -> bool:
    """Whether `error` is the server refusing the session (UNAUTHENTICATED on a call that sent
    the token: unknown after a restart, or closed by the idle reaper / CloseSession).  The server
    applies nothing of a call it refuses so."""
    return error.code == grpc.StatusCode.UNAUTHENTICATED and error.rpc != "OpenSession"


class ReconnectAborted(Exception):
    """A reconnect given up because its caller went away (a cancelled stream, a closed client)."""


@dataclasses.dataclass(frozen=True)
class _Link:
    """The channel, session and stubs in use, swapped as one by a reconnect."""

    channel: grpc.Channel
    session: object  # Session
    stub: animation_pb2_grpc.AnimationStub
    metadata: tuple
    raw_frames: object
    generation: int  # 0, then +1 at every reconnect


def _enum(enum_type, prefix: str, value, field: str) -> int:
    """'BLEND', 'blend', 'TRANSITION_BLEND' or the number → the enum's number."""
    if isinstance(value, int):
        return value
    name = str(value).upper()
    if not name.startswith(prefix):
        name = prefix + name
    try:
        return enum_type.Value(name)
    except ValueError:
        choices = [n.removeprefix(prefix) for n in enum_type.keys() if not n.endswith("UNSPECIFIED")]
        raise ValueError(f"{field}: '{value}' is not one of {', '.join(choices)}") from None


def transition(value) -> int:
    return _enum(common_pb2.Transition, "TRANSITION_", value, "transition")


def timing(value) -> int:
    return _enum(common_pb2.Timing, "TIMING_", value, "timing")


def hand(value) -> int:
    return _enum(common_pb2.Hand, "HAND_", value, "hand")


def pose_encoding(value) -> int:
    return _enum(common_pb2.PoseEncoding, "POSE_ENCODING_", value, "encoding")


def cloth_detail(value) -> int:
    return _enum(common_pb2.ClothDetail, "CLOTH_DETAIL_", value, "cloth")


def garment_encoding(value) -> int:
    return _enum(common_pb2.ClothEncoding, "CLOTH_ENCODING_", value, "cloth_encoding")


def vec3(v: Vec, field: str = "vector") -> common_pb2.Vec3:
    v = list(v)
    if len(v) != 3:
        raise ValueError(f"{field}: expected 3 numbers, got {len(v)}")
    return common_pb2.Vec3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


@dataclasses.dataclass
class Session:
    token: str
    session_id: int
    tick_hz: float
    limits: session_pb2.ServerLimits
    server_instance: str = ""  # the server process's random id: another after a restart


@dataclasses.dataclass
class WorldInfo:
    world_id: int
    name: str
    characters: int
    max_characters: int
    subscribers: int
    tick: int
    tick_hz: float
    half_extent: float
    owned: bool

    @classmethod
    def from_proto(cls, w) -> WorldInfo:
        return cls(
            w.world_id, w.name, w.characters, w.max_characters, w.subscribers, w.tick, w.tick_hz,
            w.half_extent, w.owned,
        )  # fmt: skip


@dataclasses.dataclass
class Spawned:
    character_id: int
    spawn_tick: int  # the tick at which it appears in frames (with a SPAWNED event)


@dataclasses.dataclass
class ActionDecision:
    """The synthesizer's answer: a rejection is a normal reply with the reason."""

    accepted: bool
    reason: str
    start_tick: int

    def __bool__(self) -> bool:
        return self.accepted


@dataclasses.dataclass
class ActionInfo:
    name: str
    source: str  # "actions", "clips" or "upload"


@dataclasses.dataclass
class UploadedClip:
    action: ActionInfo
    frames: int
    t_total: float
    t_init: float
    t_term: float
    import_report: str


class Client:
    """A session on a server.  Use connect(); close() (or `with`) closes the session."""

    def __init__(
        self,
        channel: grpc.Channel,
        session: Session,
        address: str,
        reconnect: Backoff | None = None,
        open_channel=None,
        name: str = "kinedyn-python",
        secret: str | None = None,
    ):
        """`reconnect`: the backoff policy when the server goes away (None: no reconnect);
        `open_channel()`: a new channel to `address` (each reconnect attempt opens one)."""
        self.address = address
        self.reconnect_policy = reconnect
        self._open_channel = open_channel or (lambda: grpc.insecure_channel(address, _CHANNEL_OPTIONS))
        self._name, self._secret = name, secret
        self._closed = False
        self._closing = threading.Event()
        self._reconnect_lock = threading.Lock()
        self._retired = []  # channels replaced by a reconnect (closed with the client)
        self._world_names = {}  # world id → name, to recognise a world after a restart
        self.last_reconnect: Reconnected | None = None
        self.reconnects = 0
        self._bind(channel, session, 0)

    def _bind(self, channel: grpc.Channel, session: Session, generation: int) -> None:
        stub = animation_pb2_grpc.AnimationStub(channel)
        raw_frames = channel.unary_stream(
            "/kinedyn.v1.Animation/StreamFrames",
            request_serializer=frames_pb2.StreamFramesRequest.SerializeToString,
            response_deserializer=None,  # raw bytes: decoded (and sized) by FrameStream
        )
        metadata = (("authorization", f"Bearer {session.token}"),)
        self._link = _Link(channel, session, stub, metadata, raw_frames, generation)

    # The link's parts, as they are now.
    channel = property(lambda self: self._link.channel)
    session = property(lambda self: self._link.session)
    stub = property(lambda self: self._link.stub)
    metadata = property(lambda self: self._link.metadata)
    generation = property(lambda self: self._link.generation)

    # ---- plumbing --------------------------------------------------------------------
    def call(self, rpc: str, request, timeout: float | None = 30.0, reconnect: bool = True):
        """Any unary RPC by name, with the token; raises KinedynError.  When the server is
        unavailable the client reconnects (if it may), sends a read-only call again, and fails
        any other call with what the reconnect found (SessionResetError after a restart).  When
        the server refuses the token the client opens a new session and sends again a call that
        needs nothing of the old one (read-only, CreateWorld, UploadClip); any other fails with
        SessionResetError (code UNAUTHENTICATED; it was not applied)."""
        if self._closed:
            raise KinedynError(grpc.StatusCode.CANCELLED, "the client is closed", rpc)
        link = self._link
        try:
            return getattr(link.stub, rpc)(request, metadata=link.metadata, timeout=timeout)
        except grpc.RpcError as err:
            error = KinedynError.from_rpc_error(err, rpc)
        if not (reconnect and self.may_reconnect(error)):
            raise error
        try:
            back = self.recover(link.generation, error)
        except ReconnectAborted:
            raise KinedynError(grpc.StatusCode.CANCELLED, "the client is closed", rpc) from None
        refused = session_refused(error)
        if rpc in _READ_ONLY or (refused and rpc in _SESSION_FREE):
            return self.call(rpc, request, timeout, reconnect=False)
        if refused:
            reset = SessionResetError(
                error.code,
                f"{error.message}; {back}; {rpc} was not applied and not sent again: the old session's "
                "characters and worlds are gone",
                rpc,
            )
            reset.reconnect = back
            raise reset
        if back.session_kept:
            raise KinedynError(
                grpc.StatusCode.UNAVAILABLE,
                f"{error.message}; {back}; {rpc} was not sent again (it may or may not have been applied)",
                rpc,
            )
        reset = SessionResetError(
            grpc.StatusCode.UNAVAILABLE,
            f"{error.message}; {back}; {rpc} was not retried: worlds and characters do not survive a "
            "server restart",
            rpc,
        )
        reset.reconnect = back
        raise reset

    def may_reconnect(self, error: KinedynError) -> bool:
        """Whether `error` is the server going away (UNAVAILABLE) or refusing the session
        (session_refused) and this client reconnects."""
        return (
            self.reconnect_policy is not None
            and not self.closing
            and (error.code == grpc.StatusCode.UNAVAILABLE or session_refused(error))
            and not isinstance(error, ServerLostError)
        )

    @property
    def closing(self) -> bool:
        """close() has been called (its streams end without reconnecting)."""
        return self._closed or self._closing.is_set()

    def recover(self, generation: int, error: KinedynError, abort=None) -> Reconnected:
        """Reconnects after `error` hit a call made on link `generation`; returns what it found.
        If another thread reconnected since, returns its result at once.  Raises
        ServerLostError when the backoff budget runs out, ReconnectAborted when `abort()` or
        close() stops it."""

        def aborted() -> bool:
            return self._closing.is_set() or bool(abort and abort())

        while not self._reconnect_lock.acquire(timeout=0.05):
            if aborted():
                raise ReconnectAborted()
        try:
            if self._link.generation != generation and self.last_reconnect is not None:
                return self.last_reconnect
            back = self._reconnect(error, aborted)
            self.last_reconnect = back
            self.reconnects += 1
            return back
        finally:
            self._reconnect_lock.release()

    def _reconnect(self, error: KinedynError, aborted) -> Reconnected:
        policy = self.reconnect_policy
        rng = random.Random()
        start = time.monotonic()
        old = self._link
        refused = session_refused(error)
        log.warning(
            "%s %s (%s: %s); %s session %d (backoff %g s x%g up to %g s, jitter %g, give up after %s)",
            "session refused by" if refused else "lost", self.address, error.code.name, error.message,
            "replacing" if refused else "reconnecting", old.session.session_id, policy.initial,
            policy.multiplier, policy.max_delay, policy.jitter,
            f"{policy.max_elapsed:g} s" if policy.max_elapsed is not None else f"{policy.max_attempts} attempts",
        )  # fmt: skip
        attempt = 0
        while True:
            if aborted():
                raise ReconnectAborted()
            attempt += 1
            try:
                kept, channel, session, why = self._attempt(policy, old, refused, error)
            except KinedynError as exc:
                if exc.code not in _RETRIABLE:
                    log.error("reconnect to %s stopped: %s", self.address, exc)
                    raise
                last = exc
            else:
                self._retired.append(old.channel)
                self._bind(channel, session, old.generation + 1)
                back = Reconnected(kept, old.session.session_id, session.session_id, attempt,
                                   time.monotonic() - start, why, _gone_how(old.session, session, kept))  # fmt: skip
                log.info("reconnected to %s: %s", self.address, back)
                return back
            elapsed = time.monotonic() - start
            delay = policy.delay(attempt - 1, rng)
            if policy.max_elapsed is not None:
                delay = min(delay, policy.max_elapsed - elapsed)
            if (policy.max_attempts is not None and attempt >= policy.max_attempts) or delay <= 0:
                msg = (
                    f"{self.address}: server lost: {attempt} reconnect attempt{'s' if attempt != 1 else ''} "
                    f"over {elapsed:.1f} s failed (last: {last.code.name}: {last.message})"
                )
                log.error("%s", msg)
                raise ServerLostError(grpc.StatusCode.UNAVAILABLE, msg, error.rpc)
            log.warning(
                "reconnect attempt %d to %s failed (%s: %s); next in %.2f s",
                attempt, self.address, last.code.name, last.message, delay,
            )  # fmt: skip
            end = time.monotonic() + delay
            while (left := end - time.monotonic()) > 0:
                if aborted():
                    raise ReconnectAborted()
                time.sleep(min(left, 0.05))

    def _attempt(self, policy: Backoff, old: _Link, refused: bool, error: KinedynError):
        """One try on a fresh channel: the old token still known (session kept), or a new
        session (at once when the server has refused the token).  Returns (kept, channel,
        session, the server's message refusing the old token or ""); raises KinedynError."""
        channel = self._open_channel()
        try:
            stub = animation_pb2_grpc.AnimationStub(channel)
            why = error.message if refused else ""
            if not refused:
                try:
                    stub.ListWorlds(
                        worlds_pb2.ListWorldsRequest(), metadata=old.metadata, timeout=policy.attempt_timeout
                    )
                    return True, channel, old.session, ""
                except grpc.RpcError as err:
                    if err.code() != grpc.StatusCode.UNAUTHENTICATED:
                        raise KinedynError.from_rpc_error(err, "ListWorlds") from None
                    why = err.details() or ""
            return False, channel, _open_session(stub, self._name, self._secret, policy.attempt_timeout), why
        except BaseException:
            channel.close()
            raise

    def _open_frames(self, request, timeout):
        """A StreamFrames call on the current link, and the link's generation."""
        link = self._link
        return link.raw_frames(request, metadata=link.metadata, timeout=timeout), link.generation

    @property
    def tick_hz(self) -> float:
        return self.session.tick_hz

    # ---- worlds ----------------------------------------------------------------------
    def create_world(
        self, name: str = "world", max_characters: int = 0, half_extent: float = 0.0
    ) -> WorldInfo:
        req = worlds_pb2.CreateWorldRequest(name=name, max_characters=max_characters, half_extent=half_extent)
        info = WorldInfo.from_proto(self.call("CreateWorld", req).world)
        self._world_names[info.world_id] = info.name
        return info

    def list_worlds(self) -> list[WorldInfo]:
        worlds = [
            WorldInfo.from_proto(w) for w in self.call("ListWorlds", worlds_pb2.ListWorldsRequest()).worlds
        ]
        self._world_names.update((w.world_id, w.name) for w in worlds)
        return worlds

    def close_world(self, world_id: int):
        return self.call("CloseWorld", worlds_pb2.CloseWorldRequest(world_id=world_id))

    # ---- characters ------------------------------------------------------------------
    def spawn(
        self,
        world_id: int,
        position: Vec = (0.0, 0.0, 0.0),
        heading: float = 0.0,
        model: str = "humanoid",
        garment: str = "",
    ) -> Spawned:
        """A character standing on `position` (y = 0), facing `heading` rad about +Y."""
        req = worlds_pb2.SpawnRequest(
            world_id=world_id,
            model=model,
            position=vec3(position, "position"),
            heading=heading,
            garment=garment,
        )
        r = self.call("Spawn", req)
        return Spawned(r.character_id, r.spawn_tick)

    def despawn(self, character_id: int) -> int:
        return self.call("Despawn", worlds_pb2.DespawnRequest(character_id=character_id)).tick

    # ---- actions ---------------------------------------------------------------------
    def list_actions(self) -> list[ActionInfo]:
        return [
            ActionInfo(a.name, a.source)
            for a in self.call("ListActions", actions_pb2.ListActionsRequest()).actions
        ]

    def request_action(
        self, character_id: int, action: str, transition_type="BLEND", when="AFTER_CURRENT"
    ) -> ActionDecision:
        """Ask for `action` with BLEND or CONNECT, AFTER_CURRENT or IMMEDIATE (3.4).  A
        rejection is returned (accepted False, the reason), not raised."""
        req = actions_pb2.RequestActionRequest(
            character_id=character_id,
            action=action,
            transition=transition(transition_type),
            timing=timing(when),
        )
        r = self.call("RequestAction", req)
        return ActionDecision(r.accepted, r.reason, r.start_tick)

    def upload_clip(
        self,
        name: str,
        bvh: bytes | str | pathlib.Path,
        scale: float = 0.0,
        skip_frames: int = 0,
        joint_map: str = "",
        t_init: float | None = None,
        t_term: float | None = None,
        timeout: float = 120.0,
    ) -> UploadedClip:
        """A BVH file (bytes or a path) imported on the server as a new action."""
        data = bvh if isinstance(bvh, bytes) else pathlib.Path(bvh).read_bytes()
        opts = actions_pb2.ClipOptions(scale=scale, skip_frames=skip_frames, map=joint_map)
        if t_init is not None:
            opts.t_init = t_init
        if t_term is not None:
            opts.t_term = t_term
        r = self.call("UploadClip", actions_pb2.UploadClipRequest(name=name, bvh=data, options=opts), timeout)
        return UploadedClip(ActionInfo(r.action.name, r.action.source), r.frames, r.t_total, r.t_init, r.t_term,
                            r.import_report)  # fmt: skip

    # ---- inputs ----------------------------------------------------------------------
    def apply_impulse(
        self, character_id: int, segment: str, impulse: Vec, point: Vec = (0.0, 0.0, 0.0)
    ) -> int:
        """An impulse (N·s, world) at `point` (segment frame, m); returns the tick it acts at."""
        req = forces_pb2.ApplyImpulseRequest(
            character_id=character_id,
            segment=segment,
            point=vec3(point, "point"),
            impulse=vec3(impulse, "impulse"),
        )
        return self.call("ApplyImpulse", req).tick

    def apply_force(
        self, character_id: int, segment: str, force: Vec, duration: float, point: Vec = (0.0, 0.0, 0.0)
    ) -> int:
        """A force (N, world) for `duration` s; returns the tick it starts at."""
        req = forces_pb2.ApplyForceRequest(
            character_id=character_id, segment=segment, point=vec3(point, "point"), force=vec3(force, "force"),
            duration=duration,
        )  # fmt: skip
        return self.call("ApplyForce", req).tick

    def attach_load(self, character_id: int, hand_name, mass: float) -> int:
        req = forces_pb2.AttachLoadRequest(character_id=character_id, hand=hand(hand_name), mass=mass)
        return self.call("AttachLoad", req).tick

    def release_load(self, character_id: int, hand_name) -> tuple[int, float]:
        r = self.call(
            "ReleaseLoad", forces_pb2.ReleaseLoadRequest(character_id=character_id, hand=hand(hand_name))
        )
        return r.tick, r.mass

    # ---- frames and stats ------------------------------------------------------------
    def frames(
        self,
        world_id: int,
        characters: Iterable[int] = (),
        encoding="QUANTIZED",
        cloth="NONE",
        diagnostics: bool = False,
        decode_poses: bool = True,
        timeout: float | None = None,
        target: bool = False,
        cloth_encoding: str | int = "FULL",
    ) -> FrameStream:
        """The world's frames, one per tick, as an iterator (FrameStream).  With reconnect on,
        the stream resubscribes after the server comes back if its world is still there (same
        id and name) and raises WorldGoneError if not.  `target`: each character's target
        (input) motion too (Frame.targets); `cloth_encoding` "QUANTIZED": compact garment
        vertices (decoded into the same arrays)."""
        sub = frames_pb2.Subscription(
            character_ids=list(characters),
            pose_encoding=pose_encoding(encoding),
            cloth=cloth_detail(cloth),
            diagnostics=diagnostics,
            target=target,
            cloth_encoding=garment_encoding(cloth_encoding),
        )
        req = frames_pb2.StreamFramesRequest(world_id=world_id, subscription=sub)
        if self.reconnect_policy is None:
            return FrameStream(self._open_frames(req, timeout)[0], decode_poses=decode_poses)
        if world_id not in self._world_names:
            try:  # its name, to tell it from another world given the same id after a restart
                self.list_worlds()
            except KinedynError:
                pass  # the stream itself will say what is wrong
        return FrameStream(None, decode_poses=decode_poses, client=self, request=req, timeout=timeout,
                           world_name=self._world_names.get(world_id))  # fmt: skip

    def play(
        self,
        world_id: int,
        characters: Iterable[int] = (),
        encoding="QUANTIZED",
        cloth="NONE",
        diagnostics: bool = False,
        max_frames: int = 64,
        target: bool = False,
        cloth_encoding: str | int = "FULL",
    ):
        """A Play stream on `world_id`: commands and frames on one bidirectional call (PlaySession)."""
        from kinedyn.client.play import PlaySession

        sub = frames_pb2.Subscription(
            character_ids=list(characters),
            pose_encoding=pose_encoding(encoding),
            cloth=cloth_detail(cloth),
            diagnostics=diagnostics,
            target=target,
            cloth_encoding=garment_encoding(cloth_encoding),
        )
        return PlaySession(self, world_id, sub, max_frames=max_frames)

    def get_stats(self, world_id: int = 0) -> stats_pb2.GetStatsResponse:
        return self.call("GetStats", stats_pb2.GetStatsRequest(world_id=world_id))

    # ---- the session -----------------------------------------------------------------
    def close(self) -> None:
        """Closes the session (its characters and worlds go with it) and the channel."""
        if self._closed:
            return
        self._closing.set()  # stops a reconnect in progress
        try:
            self.call("CloseSession", session_pb2.CloseSessionRequest(), timeout=10, reconnect=False)
        except KinedynError:
            pass  # the server may be gone already
        finally:
            self._closed = True
            for ch in [*self._retired, self.channel]:
                ch.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def _gone_how(old: Session, new: Session, kept: bool) -> str:
    """Why the old session is gone: "restarted" (another server instance answers), "closed"
    (the same server closed it: idle, or CloseSession), "" (kept, or the server does not say)."""
    if kept or not old.server_instance or not new.server_instance:
        return ""
    return "restarted" if old.server_instance != new.server_instance else "closed"


def _open_session(stub, name: str, secret: str | None, timeout: float) -> Session:
    try:
        r = stub.OpenSession(
            session_pb2.OpenSessionRequest(client_name=name, secret=secret or ""), timeout=timeout
        )
    except grpc.RpcError as err:
        raise KinedynError.from_rpc_error(err, "OpenSession") from None
    if not math.isfinite(r.tick_hz) or r.tick_hz <= 0:
        raise KinedynError(grpc.StatusCode.INTERNAL, f"server reported tick_hz {r.tick_hz}", "OpenSession")
    return Session(r.token, r.session_id, r.tick_hz, r.limits, r.server_instance)


def connect(
    address: str,
    secret: str | None = None,
    name: str = "kinedyn-python",
    root_certificates: bytes | None = None,
    timeout: float = 10.0,
    reconnect: Backoff | None = DEFAULT_RECONNECT,
    keepalive: float | None = 10.0,
) -> Client:
    """Opens a session on the server at `address` ("host:port").  `secret`: the server's
    --auth-secret-file contents; `root_certificates`: PEM to trust for a TLS server;
    `reconnect`: the backoff when the server goes away (None: fail instead, see reconnect.py);
    `keepalive`: seconds between pings on an open stream (keepalive_options; None: none)."""
    options = _CHANNEL_OPTIONS + keepalive_options(keepalive)

    def open_channel() -> grpc.Channel:
        if root_certificates is not None:
            return grpc.secure_channel(address, grpc.ssl_channel_credentials(root_certificates), options)
        return grpc.insecure_channel(address, options)

    channel = open_channel()
    try:
        session = _open_session(animation_pb2_grpc.AnimationStub(channel), name, secret, timeout)
    except KinedynError:
        channel.close()
        raise
    return Client(channel, session, address, reconnect=reconnect, open_channel=open_channel, name=name,
                  secret=secret)  # fmt: skip
