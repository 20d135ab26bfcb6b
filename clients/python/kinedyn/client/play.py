"""Play (play.proto): a game client's commands and its world's frames on one bidirectional
stream.  Commands are answered by results with the same request_id, ahead of queued frames.

    with client.play(world_id) as game:
        me = game.spawn((0, 0, 0)).character_id      # blocks for the result
        game.apply_impulse(me, "chest", (0, 0, -20))
        for frame in game.frames():
            ...

A failed command raises KinedynError (its status and message) and the stream goes on.

With reconnect on (the client's reconnect_policy), a Play stream survives the server going away
or refusing its session as StreamFrames does (frames.FrameStream): once the client has
reconnected it joins its world again, with the same subscription, if the server has a world of
the same id and name, and the frames go on from the new stream's tick (`resubscribes` counts
the joins, `last_reconnect` is the client's Reconnected); if not, reading frames raises
WorldGoneError (NOT_FOUND), or ServerLostError if the server did not come back.  A command in
flight when the stream broke is not sent again: its result raises SessionResetError when the
session was lost (its characters are gone), else KinedynError UNAVAILABLE (it may or may not
have been applied).
"""

from __future__ import annotations

import collections
import concurrent.futures
import itertools
import threading

import grpc

from kinedyn._proto.v1 import actions_pb2, forces_pb2, play_pb2, worlds_pb2
from kinedyn.client.connection import ActionDecision, Spawned, hand, timing, transition, vec3
from kinedyn.client.errors import KinedynError, SessionResetError
from kinedyn.client.frames import Frame, TopologyCache, check_world_back, frame_from_message
from kinedyn.client.reconnect import log

_END = object()


class _Requests:
    """The request iterator gRPC pulls from: blocks until a message or the end is queued."""

    def __init__(self):
        self._cv = threading.Condition()
        self._items = collections.deque()

    def put(self, item):
        with self._cv:
            self._items.append(item)
            self._cv.notify()

    def __iter__(self):
        return self

    def __next__(self):
        with self._cv:
            while not self._items:
                self._cv.wait()
            item = self._items.popleft()
        if item is _END:
            raise StopIteration
        return item


class PlaySession:
    """One Play stream (Client.play).  Frames are buffered up to `max_frames`; older ones are
    dropped locally (counted in `frames_dropped_locally`) if the caller does not read them."""

    def __init__(self, client, world_id: int, subscription, max_frames: int = 64, decode_poses: bool = True):

        self._client = client
        self._world_id = world_id
        self._subscription = subscription
        self._ids = itertools.count(1)
        self._pending = {}
        self._lock = threading.Lock()  # the call, its request queue, the pending commands
        self._frames = collections.deque()
        self._frame_cv = threading.Condition()
        self._max_frames = max_frames
        self._decode_poses = decode_poses
        self._topology = TopologyCache()
        self._error = None
        self._ended = False
        self._cancelled = threading.Event()
        self.frames_dropped_locally = 0
        self.resubscribes = 0
        self.last_reconnect = None  # the client's Reconnected that the last resubscribe followed
        self._world_name = None
        if client.reconnect_policy is not None:
            if world_id not in client._world_names:
                try:  # its name, to tell it from another world given the same id after a restart
                    client.list_worlds()
                except KinedynError:
                    pass  # the stream itself will say what is wrong
            self._world_name = client._world_names.get(world_id)
        self._open()
        self._reader = threading.Thread(target=self._read, daemon=True, name="kinedyn-play")
        self._reader.start()

    # ---- the stream --------------------------------------------------------------------
    def _open(self, lost: KinedynError | None = None) -> None:
        """A new Play call on the client's current link, joined to the world.  Commands still
        pending (sent to the old call, which will not answer them) fail with `lost`."""
        client = self._client
        requests = _Requests()
        requests.put(
            play_pb2.PlayRequest(
                join=play_pb2.PlayJoin(world_id=self._world_id, subscription=self._subscription)
            )
        )
        call = client.channel.stream_stream(
            "/kinedyn.v1.Animation/Play",
            request_serializer=play_pb2.PlayRequest.SerializeToString,
            response_deserializer=None,
        )
        with self._lock:
            self._requests, self._generation = requests, client.generation
            self._call = call(requests, metadata=client.metadata)
            pending, self._pending = self._pending, {}
        for fut in pending.values():
            fut.set_exception(lost)

    def _read(self):
        try:
            while True:
                try:
                    self._read_call()
                    return  # the world closed (status OK)
                except grpc.RpcError as err:
                    if self._cancelled.is_set() and err.code() == grpc.StatusCode.CANCELLED:
                        return
                    error = KinedynError.from_rpc_error(err, "Play")
                if self._cancelled.is_set():
                    return
                client = self._client
                if client.closing and error.code in (
                    grpc.StatusCode.UNAUTHENTICATED,
                    grpc.StatusCode.CANCELLED,
                ):
                    return  # close() ended the session, and with it this stream
                if not client.may_reconnect(error):
                    self._error = error
                    return
                try:
                    self._resubscribe(error)
                except KinedynError as exc:  # WorldGoneError, ServerLostError, ...
                    self._error = exc
                    return
                except StopIteration:
                    return
        finally:
            self._fail_pending(
                self._error or KinedynError(grpc.StatusCode.CANCELLED, "the stream ended", "Play")
            )
            with self._frame_cv:
                self._ended = True
                self._frame_cv.notify_all()

    def _read_call(self):
        for raw in self._call:
            resp = play_pb2.PlayResponse.FromString(raw)
            if resp.HasField("result"):
                with self._lock:
                    fut = self._pending.pop(resp.result.request_id, None)
                if fut is not None:
                    fut.set_result(resp.result)
            elif resp.HasField("frame"):
                frame = frame_from_message(resp.frame, len(raw), self._topology, self._decode_poses)
                with self._frame_cv:
                    if len(self._frames) >= self._max_frames:
                        self._frames.popleft()
                        self.frames_dropped_locally += 1
                    self._frames.append(frame)
                    self._frame_cv.notify_all()

    def _fail_pending(self, error: KinedynError) -> None:
        with self._lock:
            pending, self._pending = self._pending, {}
        for fut in pending.values():
            fut.set_exception(error)

    def _resubscribe(self, error: KinedynError) -> None:
        from kinedyn.client.connection import ReconnectAborted

        client = self._client
        try:
            back = client.recover(self._generation, error, abort=self._cancelled.is_set)
            worlds = client.list_worlds()
        except ReconnectAborted:
            raise StopIteration from None
        # The commands the broken stream carried: not sent again (the client never guesses
        # whether a command took effect).
        if back.session_kept:
            lost = KinedynError(
                grpc.StatusCode.UNAVAILABLE,
                f"{error.message}; {back}; the command was not sent again (it may or may not have been applied)",
                "Play",
            )
        else:
            lost = SessionResetError(
                error.code,
                f"{error.message}; {back}; the command was not sent again: the old session's characters "
                "and worlds are gone",
                "Play",
            )
            lost.reconnect = back
        self._fail_pending(lost)
        if self._cancelled.is_set():
            raise StopIteration
        check_world_back(worlds, self._world_id, self._world_name, back, "Play")
        self._open(lost)
        if self._cancelled.is_set():
            self._call.cancel()
            raise StopIteration
        self._topology = TopologyCache()
        self.resubscribes += 1
        self.last_reconnect = back
        named = f" '{self._world_name}'" if self._world_name else ""
        log.info("Play: joined world %d%s again (%s)", self._world_id, named, back)

    def next_frame(self, timeout: float | None = None) -> Frame:
        """The oldest buffered frame; waits up to `timeout` s.  StopIteration when the stream
        ended cleanly, KinedynError when it failed, TimeoutError when nothing came."""
        with self._frame_cv:
            if not self._frame_cv.wait_for(lambda: self._frames or self._ended, timeout):
                raise TimeoutError(f"no frame within {timeout} s")
            if self._frames:
                return self._frames.popleft()
        if self._error:
            raise self._error
        raise StopIteration

    def frames(self):
        """An iterator of frames until the stream ends."""
        while True:
            try:
                yield self.next_frame()
            except StopIteration:
                return

    # ---- commands ----------------------------------------------------------------------
    def send(self, **command) -> concurrent.futures.Future:
        """One PlayCommand (e.g. send(apply_impulse=ApplyImpulseRequest(...))); the Future
        resolves to its PlayCommandResult."""
        fut = concurrent.futures.Future()
        with self._lock:
            if self._ended:
                raise self._error or KinedynError(grpc.StatusCode.CANCELLED, "the stream ended", "Play")
            request_id = next(self._ids)
            self._pending[request_id] = fut
            requests = self._requests
        requests.put(play_pb2.PlayRequest(command=play_pb2.PlayCommand(request_id=request_id, **command)))
        return fut

    def _run(self, name: str, request, timeout: float = 30.0):
        result = self.send(**{name: request}).result(timeout)
        if result.code != 0:
            raise KinedynError.from_code_number(result.code, result.message, f"Play.{name}")
        return getattr(result, name)

    def spawn(
        self, position=(0.0, 0.0, 0.0), heading: float = 0.0, model: str = "humanoid", garment: str = ""
    ):
        req = worlds_pb2.SpawnRequest(
            model=model, position=vec3(position, "position"), heading=heading, garment=garment
        )
        r = self._run("spawn", req)
        return Spawned(r.character_id, r.spawn_tick)

    def despawn(self, character_id: int) -> int:
        return self._run("despawn", worlds_pb2.DespawnRequest(character_id=character_id)).tick

    def request_action(self, character_id: int, action: str, transition_type="BLEND", when="AFTER_CURRENT"):
        req = actions_pb2.RequestActionRequest(
            character_id=character_id,
            action=action,
            transition=transition(transition_type),
            timing=timing(when),
        )
        r = self._run("request_action", req)
        return ActionDecision(r.accepted, r.reason, r.start_tick)

    def apply_impulse(self, character_id: int, segment: str, impulse, point=(0.0, 0.0, 0.0)) -> int:
        req = forces_pb2.ApplyImpulseRequest(
            character_id=character_id,
            segment=segment,
            point=vec3(point, "point"),
            impulse=vec3(impulse, "impulse"),
        )
        return self._run("apply_impulse", req).tick

    def apply_force(
        self, character_id: int, segment: str, force, duration: float, point=(0.0, 0.0, 0.0)
    ) -> int:
        req = forces_pb2.ApplyForceRequest(
            character_id=character_id,
            segment=segment,
            point=vec3(point, "point"),
            force=vec3(force, "force"),
            duration=duration,
        )
        return self._run("apply_force", req).tick

    def attach_load(self, character_id: int, hand_name, mass: float) -> int:
        return self._run(
            "attach_load",
            forces_pb2.AttachLoadRequest(character_id=character_id, hand=hand(hand_name), mass=mass),
        ).tick

    def release_load(self, character_id: int, hand_name) -> tuple:
        r = self._run(
            "release_load", forces_pb2.ReleaseLoadRequest(character_id=character_id, hand=hand(hand_name))
        )
        return r.tick, r.mass

    # ---- the end -----------------------------------------------------------------------
    def close(self) -> None:
        self._cancelled.set()
        with self._lock:
            requests, call = self._requests, self._call
        requests.put(_END)
        call.cancel()
        self._reader.join(timeout=5)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
