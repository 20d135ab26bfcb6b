"""Faults on the network (issue 10, section 4), against the real `kinedyn-server` on loopback:
subscribers that stop reading, clients killed with SIGKILL mid-stream, one client opening 1,000
streams, requests just under and over every limit, and the server going away and coming back
while the Python client and the scripted fight client run.  Through each, the world keeps its
tick rate: GetStats' tick counter advances with wall time and the tick p99 stays inside one
period.  See docs/RELIABILITY.md, "Faults on the network".
"""

import json
import logging
import os
import random
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time

import grpc
import pytest
import yaml
from grpc_health.v1 import health_pb2, health_pb2_grpc
from test_server import Client, Server, status_of, wait_for

from conftest import MOCAP, REPO
from kinedyn import fight
from kinedyn._proto.v1 import (
    actions_pb2,
    animation_pb2_grpc,
    common_pb2,
    forces_pb2,
    frames_pb2,
    session_pb2,
    worlds_pb2,
)
from kinedyn.client import (
    Backoff,
    KinedynError,
    ServerLostError,
    SessionResetError,
    WorldGoneError,
    connect,
)
from kinedyn.client.recording import read_frames

TICK_HZ = 30.0
PERIOD_MS = 1000.0 / TICK_HZ
# "The world keeps its tick rate": a tick held up by a client stops the counter outright (a
# stalled stream fills within a frames or two of its queue, a held lock holds every tick), so a
# counter at half the wall-clock ticks or more is a world that kept ticking; what it misses
# beyond that is the scheduler of a shared 2-core machine (a tick late by more than a period
# restarts the schedule instead of bursting).  And tick durations stay within one period at
# p99, read once GetStats' window holds 100 ticks or more: over fewer, the nearest-rank p99 is
# the maximum, and one tick preempted by another process would decide it.
MIN_TICK_FRACTION = 0.5
P99_MIN_WINDOW = 100


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory):
    """The shipped models and the actions every character starts in (as test_server.py)."""
    d = tmp_path_factory.mktemp("faults_data")
    shutil.copytree(REPO / "data" / "models", d / "models")
    (d / "clips").mkdir()
    shutil.copy(REPO / "data" / "clips" / "games105_idle.clip.json", d / "clips")
    (d / "actions").mkdir()
    for name in ("squat.json", "still.json"):
        shutil.copy(REPO / "data" / "actions" / name, d / "actions")
    return d


@pytest.fixture(scope="module")
def server(data_dir):
    s = Server("--subscriber-queue", 4, data_dir=data_dir)
    yield s
    s.stop()


class TickWatch:
    """GetStats of one world at the start and the end of a fault: the tick counter against
    wall time, and the tick time p99."""

    def __init__(self, client, world_id):
        self.client, self.world_id = client, world_id
        self.t0 = time.monotonic()
        self.tick0 = self._stats().tick_time.ticks

    def _stats(self):
        return self.client.stats(self.world_id).worlds[0]

    def assert_kept_ticking(self):
        time.sleep(max(0.0, self.t0 + 1.0 - time.monotonic()))  # a second at least: 30 ticks to count
        s = self._stats()
        wall = time.monotonic() - self.t0
        expected = wall * TICK_HZ
        ticks = s.tick_time.ticks - self.tick0
        assert ticks >= MIN_TICK_FRACTION * expected - 1, (
            f"{ticks} ticks in {wall:.2f} s (expected ~{expected:.0f}; late {s.tick_time.late_ticks})"
        )
        while s.tick_time.window < P99_MIN_WINDOW:
            time.sleep((P99_MIN_WINDOW - s.tick_time.window) / TICK_HZ)
            s = self._stats()
        assert s.tick_time.p99_ms < PERIOD_MS, s.tick_time
        # The figures of docs/RELIABILITY.md (shown with pytest -s).
        test = os.environ.get("PYTEST_CURRENT_TEST", "?").split("::")[-1].split(" ")[0]
        print(f"[faults] {test}: {ticks} ticks in {wall:.2f} s ({ticks / expected:.0%} of {TICK_HZ:g} Hz), "
              f"tick p50 {s.tick_time.p50_ms:.2f} ms p99 {s.tick_time.p99_ms:.2f} ms max {s.tick_time.max_ms:.2f} ms "
              f"over {s.tick_time.window}, late {s.tick_time.late_ticks}")  # fmt: skip
        return ticks, wall, s


# ---- a subscriber that stops reading -------------------------------------------------------


def test_a_subscriber_that_stops_reading_loses_frames_not_the_tick(server):
    c = Client(server, "slow")
    w = c.world(max_characters=10)
    for i in range(10):  # a row 1.2 m apart: standing, not colliding
        c.spawn(w, -6.0 + 1.2 * i, 0.0)
    # Full floats (10 × 292 bytes a frame) and no BDP probing: the stream's 64 KiB HTTP/2
    # window (and the socket) fill within ~30 unread frames, then the server's queue (4) overflows.
    opts = [("grpc.http2.bdp_probe", 0)]
    with grpc.insecure_channel(server.address, options=opts) as ch:
        stub = animation_pb2_grpc.AnimationStub(ch)
        sub = frames_pb2.Subscription(pose_encoding=common_pb2.POSE_ENCODING_FULL)
        frames = stub.StreamFrames(
            frames_pb2.StreamFramesRequest(world_id=w, subscription=sub), metadata=c.md
        )
        first = next(frames)
        # A second subscriber that does read: it keeps getting every tick meanwhile.
        reader = c.stream(w)
        seen = []

        def read():
            try:
                seen.extend(f.tick for f in reader)
            except grpc.RpcError as exc:  # cancelled at the end
                assert exc.code() == grpc.StatusCode.CANCELLED

        pump = threading.Thread(target=read, daemon=True)
        pump.start()
        watch = TickWatch(c, w)
        time.sleep(3.0)  # not reading
        ticks, wall, _ = watch.assert_kept_ticking()
        got = []  # the ~30 frames the transport held (window + socket), then the drop
        while len(got) < 60 and not any(f.frames_dropped for f in got):
            got.append(next(frames))
        dropped = [f for f in got if f.frames_dropped > 0]
        assert dropped, [f.tick for f in got]
        d = dropped[0]
        # What it lost is exactly the gap in ticks before the frame that reports it.
        before = ([first] + got)[([first] + got).index(d) - 1]
        assert d.tick - before.tick - 1 == d.frames_dropped
        assert got[-1].frames_dropped_total >= d.frames_dropped >= 0.5 * ticks
        stats = c.stats(w).worlds[0]
        assert stats.frames_dropped >= d.frames_dropped and stats.subscribers == 2
        assert len(seen) >= MIN_TICK_FRACTION * ticks, (len(seen), ticks)
        print(f"[faults] stalled 3 s: {d.frames_dropped} frames dropped (reported after {len(got)} held ones), "
              f"the reading subscriber got {len(seen)} frames")  # fmt: skip
        reader.cancel()
        frames.cancel()
        pump.join(5)
    c.call("CloseWorld", worlds_pb2.CloseWorldRequest(world_id=w))


# ---- clients killed with SIGKILL mid-stream -----------------------------------------------

KILLED_CHILD = """
import sys
from kinedyn.client import connect
addr, world = sys.argv[1], int(sys.argv[2])
c = connect(addr, name="doomed")
frames = c.frames(world)
play = c.play(world)
for i in range(3):
    next(frames)
    play.next_frame(timeout=10)
print("streaming", flush=True)
for f in frames:  # until SIGKILL
    pass
"""


def test_clients_killed_with_sigkill_mid_stream_free_their_subscriptions(server):
    c = Client(server, "survivor")
    w = c.world()
    c.spawn(w)
    mine = c.stream(w)  # a subscriber that stays
    next(mine)
    env = {**os.environ, "PYTHONPATH": str(REPO / "clients" / "python")}
    kids = [
        subprocess.Popen([sys.executable, "-c", KILLED_CHILD, server.address, str(w)],
                         stdout=subprocess.PIPE, text=True, env=env)
        for _ in range(3)
    ]  # fmt: skip
    for k in kids:
        assert k.stdout.readline().strip() == "streaming"
    assert c.stats(w).worlds[0].subscribers == 1 + 2 * len(kids)  # a StreamFrames and a Play each
    watch = TickWatch(c, w)
    closed_before = len(server.log_events("stream_closed"))
    t_kill = time.monotonic()
    for k in kids:
        k.send_signal(signal.SIGKILL)
    for k in kids:
        k.wait()
    # The kernel closes a killed process's sockets: the server sees the streams end at once.
    assert wait_for(lambda: c.stats(w).worlds[0].subscribers == 1, timeout=5, step=0.01)
    freed_s = time.monotonic() - t_kill
    assert freed_s < 2.0, freed_s
    print(f"[faults] SIGKILL: {2 * len(kids)} streams freed {freed_s * 1000:.0f} ms after the kill")
    assert wait_for(lambda: len(server.log_events("stream_closed")) >= closed_before + len(kids))
    watch.assert_kept_ticking()
    # The stream that stayed kept receiving consecutive ticks.
    ticks = [next(mine).tick for _ in range(5)]
    assert ticks == list(range(ticks[0], ticks[0] + 5))
    mine.cancel()


# ---- one client opening 1,000 streams ------------------------------------------------------


def test_a_client_opening_1000_streams_gets_resource_exhausted_past_the_cap(server):
    cap = 64  # --max-subscribers default
    greedy = connect(server.address, name="greedy", reconnect=None)
    w = greedy.create_world("crowded").world_id
    greedy.spawn(w)
    watch = TickWatch(Client(server, "observer"), w)
    streams = [greedy.frames(w) for _ in range(1000)]
    accepted, refused = [], []
    t0 = time.monotonic()
    for s in streams:
        try:
            next(s)
            accepted.append(s)
        except KinedynError as exc:
            refused.append(exc)
    print(
        f"[faults] 1000 streams: {len(accepted)} served, {len(refused)} refused, {time.monotonic() - t0:.2f} s"
    )
    assert len(accepted) == cap and len(refused) == 1000 - cap
    assert {(e.code, e.rpc, e.message) for e in refused} == {
        (grpc.StatusCode.RESOURCE_EXHAUSTED, "StreamFrames", f"subscribers per world: world {w} has {cap} of {cap}")
    }  # fmt: skip
    # The server stays healthy: health, other sessions, the tick.
    health = health_pb2_grpc.HealthStub(server.channel)
    assert health.Check(health_pb2.HealthCheckRequest(service=""), timeout=5).status == 1
    other = Client(server, "bystander")
    ow = other.world("elsewhere")
    other.spawn(ow)
    assert next(other.stream(ow)).world_id == ow
    watch.assert_kept_ticking()
    # 64 unread streams: the world does not wait for them (it goes on sending).
    sent = greedy.get_stats(w).worlds[0].frames_sent
    assert wait_for(lambda: greedy.get_stats(w).worlds[0].frames_sent >= sent + 64, timeout=5)
    for s in accepted:
        s.cancel()
    assert wait_for(lambda: greedy.get_stats(w).worlds[0].subscribers == 0, timeout=5)
    again = greedy.frames(w)  # the cap is free again
    assert next(again).world_id == w
    again.cancel()
    greedy.close()


# ---- requests just under and over every limit ---------------------------------------------


def short_bvh(frames=40):
    """The first `frames` frames of a shipped BVH (games105 walkF, 60 fps): a small real clip."""
    lines = (MOCAP / "games105" / "walkF.bvh").read_text().splitlines(keepends=True)
    motion = lines.index("MOTION\n")
    head = [*lines[: motion + 1], f"Frames: {frames}\n", lines[motion + 2]]
    return "".join(head + lines[motion + 3 : motion + 3 + frames]).encode()


@pytest.fixture(scope="module")
def tight(data_dir):
    clip = len(short_bvh())
    s = Server(
        "--max-characters", 3, "--max-session-characters", 2, "--max-subscribers", 2,
        "--max-message-bytes", 65536, "--max-clip-bytes", clip, "--max-worlds", 3,
        "--max-sessions", 4, data_dir=data_dir,
    )  # fmt: skip
    yield s
    s.stop()


def refused(fn, *args, **kw):
    code, details = status_of(fn, *args, **kw)
    return code.name, details


def test_characters_worlds_subscribers_and_sessions_at_and_over_their_limits(tight):
    a, b = Client(tight, "a"), Client(tight, "b")
    # CreateWorld.max_characters: the server's limit is accepted, one more is not.
    assert refused(a.world, "big", max_characters=4) == (
        "INVALID_ARGUMENT", "max_characters: 4 is above the server's limit 3")  # fmt: skip
    w = a.world("limits", max_characters=3)
    watch = TickWatch(a, w)
    # Characters per session (2), then per world (3).
    a.spawn(w, 0.0)
    a.spawn(w, 1.0)
    assert refused(a.spawn, w, 2.0) == (
        "RESOURCE_EXHAUSTED", f"characters per session: session {a.session_id} has 2 of 2")  # fmt: skip
    b.spawn(w, 3.0)
    assert refused(b.spawn, w, 4.0) == ("RESOURCE_EXHAUSTED", f"characters per world: world {w} has 3 of 3")
    # Subscribers per world (2).
    s1, s2 = a.stream(w), b.stream(w)
    next(s1), next(s2)
    assert refused(lambda: next(a.stream(w))) == (
        "RESOURCE_EXHAUSTED", f"subscribers per world: world {w} has 2 of 2")  # fmt: skip
    s2.cancel()
    assert wait_for(lambda: a.stats(w).worlds[0].subscribers == 1)
    s3 = b.stream(w)
    assert next(s3).world_id == w
    # Worlds (3 in the server).
    a.world("two")
    b.world("three")
    assert refused(b.world, "four") == ("RESOURCE_EXHAUSTED", "worlds: 3 exist, the limit")
    # Sessions (4): a and b, two more, then none.
    c, d = Client(tight, "c"), Client(tight, "d")
    assert refused(Client, tight, "e") == ("RESOURCE_EXHAUSTED", "sessions: 4 open, the limit")
    d.call("CloseSession", session_pb2.CloseSessionRequest())
    e = Client(tight, "e")  # a closed session frees its place
    watch.assert_kept_ticking()
    s1.cancel()
    s3.cancel()
    for x in (a, b, c, e):  # the next test of this server opens its own
        x.call("CloseSession", session_pb2.CloseSessionRequest())


def test_message_and_clip_sizes_at_and_over_their_limits(tight):
    a = Client(tight, "sizes")
    limit = 65536

    # A request of exactly --max-message-bytes reaches the handler (which judges the name); one
    # byte more is refused by gRPC before any handler runs.
    def world_request(size):
        req = worlds_pb2.CreateWorldRequest(name="")
        req.name = "n" * (size - 4)  # tag + 3-byte length + name
        assert req.ByteSize() == size
        return req

    assert refused(a.call, "CreateWorld", world_request(limit)) == (
        "INVALID_ARGUMENT", "name: longer than 64 characters")  # fmt: skip
    code, details = refused(a.call, "CreateWorld", world_request(limit + 1))
    assert code == "RESOURCE_EXHAUSTED" and f"({limit + 1} vs. {limit})" in details, details
    # UploadClip: a BVH of exactly --max-clip-bytes is imported, one byte more is refused.
    bvh = short_bvh()
    up = a.call("UploadClip", actions_pb2.UploadClipRequest(name="at_limit", bvh=bvh))
    assert up.action.name == "at_limit" and up.frames > 0
    assert refused(a.call, "UploadClip", actions_pb2.UploadClipRequest(name="over", bvh=bvh + b"\n")) == (
        "RESOURCE_EXHAUSTED", f"bvh: {len(bvh) + 1} bytes is above the clip limit of {len(bvh)} bytes")  # fmt: skip


def test_input_bounds_at_and_over_their_limits(server):
    """The bounds of InputLimits (core/world/command_checks.hpp) and of a world's extent and
    names: the bound itself is accepted, just past it INVALID_ARGUMENT naming the field."""
    c = Client(server, "bounds")
    w = c.world("bounds", half_extent=10)
    watch = TickWatch(c, w)
    cid = c.spawn(w, 10.0, -10.0).character_id  # on the corner of |x|, |z| <= 10
    assert refused(c.spawn, w, 10.001, 0.0) == (
        "INVALID_ARGUMENT", "position: (10.001, 0) is outside the world's bounds |x|, |z| <= 10 m")  # fmt: skip

    def v(x):
        return common_pb2.Vec3(x=x, y=0.0, z=0.0)

    def impulse(n, point=0.0):
        return forces_pb2.ApplyImpulseRequest(character_id=cid, segment="chest", point=v(point), impulse=v(n))

    def force(n, duration):
        return forces_pb2.ApplyForceRequest(character_id=cid, segment="chest", point=v(0.0), force=v(n),
                                            duration=duration)  # fmt: skip

    def load(kg):
        return forces_pb2.AttachLoadRequest(character_id=cid, hand=common_pb2.HAND_RIGHT, mass=kg)

    c.call("ApplyImpulse", impulse(1000.0, point=1.0))
    assert refused(c.call, "ApplyImpulse", impulse(1000.5)) == (
        "INVALID_ARGUMENT", "impulse: magnitude 1000.5 N·s exceeds the limit 1000 N·s")  # fmt: skip
    assert refused(c.call, "ApplyImpulse", impulse(1.0, point=1.001)) == (
        "INVALID_ARGUMENT", "point: magnitude 1.001 m exceeds the limit 1 m")  # fmt: skip
    c.call("ApplyForce", force(10000.0, 10.0))
    assert refused(c.call, "ApplyForce", force(10000.5, 1.0)) == (
        "INVALID_ARGUMENT", "force: magnitude 10000.5 N exceeds the limit 10000 N")  # fmt: skip
    assert refused(c.call, "ApplyForce", force(1.0, 10.5)) == (
        "INVALID_ARGUMENT", "duration: 10.5 s is outside (0, 10] s")  # fmt: skip
    c.call("AttachLoad", load(50.0))
    c.call("ReleaseLoad", forces_pb2.ReleaseLoadRequest(character_id=cid, hand=common_pb2.HAND_RIGHT))
    assert refused(c.call, "AttachLoad", load(50.5)) == (
        "INVALID_ARGUMENT",
        "mass: 50.5 kg is outside (0, 50] kg",
    )
    c.world("w" * 64)
    assert refused(c.world, "w" * 65) == ("INVALID_ARGUMENT", "name: longer than 64 characters")
    watch.assert_kept_ticking()


def test_request_rate_and_burst_at_and_over_their_limits(data_dir):
    s = Server("--max-request-rate", 1, "--max-request-burst", 5, data_dir=data_dir)
    try:
        a = Client(s, "metered")
        ask = (a.call, "ListWorlds", worlds_pb2.ListWorldsRequest())
        for _ in range(5):  # the burst
            ask[0](*ask[1:])
        message = f"request rate: session {a.session_id} is above 1 requests/s (burst 5)"
        assert refused(*ask) == ("RESOURCE_EXHAUSTED", message)
        time.sleep(1.1)  # one token back at 1 request/s
        ask[0](*ask[1:])
        assert refused(*ask) == ("RESOURCE_EXHAUSTED", message)
        # Play's commands draw on the same bucket and are refused the same way, the stream going on.
        player = connect(s.address, name="player", reconnect=None)
        w = player.create_world("metered").world_id  # 1 request
        with player.play(w) as play:  # 2
            for i in range(3):  # 3, 4, 5
                play.spawn((2.0 * i, 0.0, 0.0))
            with pytest.raises(KinedynError) as info:
                for i in range(3, 6):  # the 6th (a 7th should a token have come back meanwhile)
                    play.spawn((2.0 * i, 0.0, 0.0))
            assert info.value.code == grpc.StatusCode.RESOURCE_EXHAUSTED and info.value.rpc == "Play.spawn"
            assert (
                info.value.message
                == f"request rate: session {player.session.session_id} is above 1 requests/s (burst 5)"
            )
            assert play.next_frame(timeout=5).world_id == w
        player.close()
    finally:
        s.stop()


# ---- the server going away and coming back --------------------------------------------------


class Relay:
    """A TCP relay 127.0.0.1:port → a server: the network between a client and the server,
    which a test cuts (open connections reset, new ones closed at once) and restores."""

    def __init__(self, target_port):
        self.target_port = target_port
        self._listener = socket.create_server(("127.0.0.1", 0))
        self.port = self._listener.getsockname()[1]
        self.address = f"127.0.0.1:{self.port}"
        self._up = threading.Event()
        self._up.set()
        self._lock = threading.Lock()
        self._open = set()
        self._silent = set()  # connections whose bytes are dropped, both ways
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self):
        while True:
            try:
                downstream, _ = self._listener.accept()
            except OSError:
                return
            if not self._up.is_set():
                downstream.close()
                continue
            try:
                upstream = socket.create_connection(("127.0.0.1", self.target_port), timeout=2)
                upstream.settimeout(None)
            except OSError:
                downstream.close()
                continue
            with self._lock:
                self._open |= {downstream, upstream}
            for a, b in ((downstream, upstream), (upstream, downstream)):
                threading.Thread(target=self._pump, args=(a, b), daemon=True).start()

    def _pump(self, a, b):
        try:
            while data := a.recv(65536):
                if a not in self._silent:
                    b.sendall(data)
        except OSError:
            pass
        finally:
            self._drop(a, b)

    def _drop(self, *socks):
        for s in socks:
            with self._lock:
                self._open.discard(s)
            try:
                s.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            s.close()

    def silence(self):
        """The open connections go silent: bytes are dropped both ways, nothing is closed or
        reset (a partitioned network).  New connections go through."""
        with self._lock:
            self._silent |= self._open

    def cut(self):
        self._up.clear()
        with self._lock:
            socks = list(self._open)
        self._drop(*socks)

    def restore(self, target_port=None):
        if target_port is not None:
            self.target_port = target_port
        self._up.set()

    def close(self):
        self.cut()
        self._listener.close()


class StreamReader(threading.Thread):
    """Reads a FrameStream until it ends: the frames' (world, tick) and how it ended."""

    def __init__(self, stream):
        super().__init__(daemon=True)
        self.stream, self.frames, self.error = stream, [], None
        self.arrived = threading.Condition()

    def run(self):
        try:
            for f in self.stream:
                with self.arrived:
                    self.frames.append((f.world_id, f.tick))
                    self.arrived.notify_all()
        except KinedynError as exc:
            self.error = exc
        with self.arrived:
            self.arrived.notify_all()

    def wait_frames(self, n, timeout=10.0):
        deadline = time.monotonic() + timeout
        with self.arrived:
            while len(self.frames) < n and self.is_alive():
                left = deadline - time.monotonic()
                if left <= 0:
                    break
                self.arrived.wait(left)
        return len(self.frames) >= n


FAST = Backoff(initial=0.05, multiplier=2.0, max_delay=0.4, jitter=0.2, max_elapsed=15.0)


def test_backoff_is_exponential_bounded_and_jittered():
    b = Backoff(initial=0.1, multiplier=2.0, max_delay=1.0, jitter=0.25)
    rng = random.Random(7)
    for k, base in enumerate([0.1, 0.2, 0.4, 0.8, 1.0, 1.0, 1.0]):
        waits = [b.delay(k, rng) for _ in range(200)]
        assert base * 0.75 <= min(waits) < max(waits) <= base * 1.25, (k, min(waits), max(waits))
    assert b.delay(10_000) <= 1.25  # no overflow far out
    for bad, field in [({"initial": 0}, "initial"), ({"jitter": 1.0}, "jitter"),
                       ({"multiplier": 0.5}, "multiplier"), ({"max_attempts": 0}, "max_attempts")]:  # fmt: skip
        with pytest.raises(ValueError, match=f"reconnect.{field}:"):
            Backoff(**bad)


def test_a_broken_connection_resumes_the_same_session_and_stream(server, caplog):
    relay = Relay(server.port)
    c = connect(relay.address, name="blip", reconnect=FAST)
    try:
        w = c.create_world("blip").world_id
        c.spawn(w)
        reader = StreamReader(c.frames(w))
        reader.start()
        assert reader.wait_frames(3)
        watch = TickWatch(Client(server, "blip-observer"), w)
        session = c.session.session_id
        with caplog.at_level(logging.INFO, logger="kinedyn.client"):
            relay.cut()
            time.sleep(0.5)  # the client retries, refused by the cut network
            n = len(reader.frames)
            relay.restore()
            assert reader.wait_frames(n + 5), reader.error
        back = reader.stream.last_reconnect
        assert back.session_kept and back.session_id == session == c.session.session_id
        assert reader.stream.resubscribes == 1 and reader.error is None
        assert [x for x, _ in reader.frames] == [w] * len(reader.frames)
        ticks = [t for _, t in reader.frames]
        assert ticks == sorted(ticks) and ticks[n] - ticks[n - 1] >= 10  # the gap: ~0.5 s of ticks
        messages = [r.getMessage() for r in caplog.records if r.name == "kinedyn.client"]
        assert any(m.startswith("lost ") for m in messages)
        assert any(m.startswith("reconnect attempt 1 ") for m in messages)
        assert any(
            m.startswith(f"reconnected to {relay.address}: reconnected, session {session} kept")
            for m in messages
        )
        assert [x.world_id for x in c.list_worlds() if x.owned] == [w]  # the same session's world
        watch.assert_kept_ticking()
        reader.stream.cancel()
        reader.join(5)
    finally:
        c.close()
        relay.close()


def test_a_network_that_goes_silent_is_noticed_by_keepalive_and_the_stream_resumes(server, caplog):
    relay = Relay(server.port)
    c = connect(relay.address, name="partitioned", reconnect=FAST, keepalive=1.0)
    try:
        w = c.create_world("partitioned").world_id
        c.spawn(w)
        reader = StreamReader(c.frames(w))
        reader.start()
        assert reader.wait_frames(3)
        watch = TickWatch(Client(server, "partition-observer"), w)
        with caplog.at_level(logging.INFO, logger="kinedyn.client"):
            relay.silence()  # no reset, no close: without keepalive the stream would wait forever
            n = len(reader.frames)
            t0 = time.monotonic()
            assert reader.wait_frames(n + 5, timeout=15), reader.error
            took = time.monotonic() - t0
        print(f"[faults] silent network: the stream resumed {took:.2f} s later (keepalive 1 s)")
        assert took < 6.0, took
        back = reader.stream.last_reconnect
        assert back.session_kept and reader.stream.resubscribes == 1
        lost = [r.getMessage() for r in caplog.records if r.getMessage().startswith("lost ")]
        assert lost and "UNAVAILABLE" in lost[0], lost
        watch.assert_kept_ticking()
        reader.stream.cancel()
        reader.join(5)
    finally:
        c.close()
        relay.close()


def start_on(port, data_dir):
    return Server("--listen", f"127.0.0.1:{port}", data_dir=data_dir)


def test_a_server_restart_while_a_client_streams(data_dir, caplog):
    """The client reconnects with a new session; its stream resubscribes when the world is
    back (re-created under the same id and name), and raises WorldGoneError when it is not."""
    first = Server(data_dir=data_dir)
    relay = Relay(first.port)
    c = connect(relay.address, name="survivor", reconnect=FAST)
    servers = [first]
    try:
        w = c.create_world("arena").world_id
        c.spawn(w)
        reader = StreamReader(c.frames(w))
        reader.start()
        assert reader.wait_frames(3)
        old_session = c.session.session_id
        # The server restarts (SIGTERM) while the network is down; a game backend re-creates
        # the room on the new server before the client gets through.
        with caplog.at_level(logging.INFO, logger="kinedyn.client"):
            relay.cut()
            first.stop()
            second = Server(data_dir=data_dir)
            servers.append(second)
            backend = Client(second, "backend")
            assert backend.world("arena") == w  # ids restart at 1 with the server
            backend.spawn(w)
            watch = TickWatch(backend, w)
            n = len(reader.frames)
            relay.restore(second.port)
            assert reader.wait_frames(n + 5), reader.error
            back = reader.stream.last_reconnect
            assert not back.session_kept and back.old_session_id == old_session
            assert c.session.session_id == back.session_id != backend.session_id
            assert reader.stream.resubscribes == 1
            ticks = [t for _, t in reader.frames[n:]]
            assert ticks[0] < reader.frames[n - 1][1] + 30  # the new world's clock
            assert backend.stats(w).worlds[0].subscribers == 1
            # A command of the old session (its character is gone) fails with what happened.
            with pytest.raises(KinedynError) as info:
                c.request_action(1, "squat")
            assert info.value.code == grpc.StatusCode.PERMISSION_DENIED  # the backend's character now
            watch.assert_kept_ticking()

            # Again, and this time nobody re-creates the world: the stream says so.
            relay.cut()
            second.stop()
            third = Server(data_dir=data_dir)
            servers.append(third)
            relay.restore(third.port)
            reader.join(10)
        assert isinstance(reader.error, WorldGoneError) and reader.error.code == grpc.StatusCode.NOT_FOUND
        # The session it had on the second server is the one the third does not know.
        gone = (
            f"world {w} 'arena' is gone: the server restarted: session {back.session_id} is gone, now session"
        )
        assert reader.error.message.startswith(gone), reader.error.message
        assert reader.error.message.endswith("worlds do not survive a server restart")
        messages = [r.getMessage() for r in caplog.records if r.name == "kinedyn.client"]
        assert sum(m.startswith("reconnected to ") for m in messages) == 2
        assert any(m.startswith("StreamFrames: resubscribed to world 1 'arena'") for m in messages)
        # The client works on its new session.
        w2 = c.create_world("after").world_id
        assert next(c.frames(w2)).world_id == w2
    finally:
        c.close()
        relay.close()
        for s in servers:
            s.stop()


def test_calls_during_a_restart_fail_clearly_and_a_lost_server_ends_the_retries(data_dir, caplog):
    s = Server(data_dir=data_dir)
    c = connect(s.address, name="caller", reconnect=Backoff(initial=0.05, max_delay=0.2, max_elapsed=15))
    port = s.port
    servers = [s]
    try:
        w = c.create_world("room").world_id
        cid = c.spawn(w).character_id
        s.proc.send_signal(signal.SIGKILL)  # a crash
        s.proc.wait()
        s.stop()

        def restart():
            time.sleep(0.3)
            servers.append(start_on(port, data_dir))

        threading.Thread(target=restart).start()
        # A command: the client reconnects (a new session) and does not resend it.
        with pytest.raises(SessionResetError) as info:
            c.apply_impulse(cid, "chest", (0.0, 0.0, 10.0))
        e = info.value
        assert e.code == grpc.StatusCode.UNAVAILABLE and e.rpc == "ApplyImpulse"
        assert "the server restarted: session 1 is gone, now session 1" in e.message
        assert e.message.endswith(
            "ApplyImpulse was not retried: worlds and characters do not survive a server restart"
        )
        # A read-only call is simply answered on the new session.
        assert c.list_worlds() == []
        # A server that does not come back: bounded retries, then ServerLostError.
        c.reconnect_policy = Backoff(initial=0.05, max_delay=0.2, max_elapsed=1.0)
        servers[-1].proc.send_signal(signal.SIGKILL)
        servers[-1].proc.wait()
        t0 = time.monotonic()
        with caplog.at_level(logging.WARNING, logger="kinedyn.client"):
            with pytest.raises(ServerLostError) as info:
                c.get_stats()
        took = time.monotonic() - t0
        assert 0.9 <= took < 3.0, took
        assert info.value.code == grpc.StatusCode.UNAVAILABLE
        assert (
            f"127.0.0.1:{port}: server lost: " in info.value.message
            and " reconnect attempts over " in info.value.message
        )
        waits = [float(r.getMessage().rsplit("next in ", 1)[1].split()[0]) for r in caplog.records
                 if "next in" in r.getMessage()]  # fmt: skip
        assert len(waits) >= 4 and max(waits) <= 0.2 * 1.2 + 1e-9, waits
        assert waits[1] > waits[0] * 1.2, waits  # growing (×2, ±20 %)
    finally:
        c.close()
        for x in servers:
            x.stop()


# ---- the scripted fight client when its server goes away ----------------------------------

FIGHT = """
name: interrupted
duration: 6.0
characters:
  - {name: red, position: [0, 0]}
  - {name: blue, position: [0, 0.8], heading_deg: 180}
timeline:
  - {at: 0.1, character: red, action: squat, transition: BLEND, timing: IMMEDIATE}
  - {at: 3.0, character: blue, impulse: [0, 0, 20], segment: chest}
"""


class FightProcess:
    """`kinedyn fight SCRIPT --server ADDR --out OUT [ARGS]` in a process of its own, its standard
    output read by a thread: `going` is set once the script's squat has been accepted."""

    def __init__(self, script, address, out, tmp_path, *args):
        env = {**os.environ, "PYTHONUNBUFFERED": "1", "PYTHONPATH": str(REPO / "clients" / "python")}
        self.errors = open(tmp_path / "stderr.txt", "w+")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "kinedyn", "fight", str(script), "--server", address, "--out", str(out), *args],
            stdout=subprocess.PIPE, stderr=self.errors, text=True, cwd=REPO, env=env,
        )  # fmt: skip
        self.lines, self.going = [], threading.Event()
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.append(line)
            if "squat (BLEND)" in line:
                self.going.set()

    def kill_if_running(self):
        if self.proc.poll() is None:
            self.proc.kill()

    def output(self):
        """(standard error, standard output) once the process has ended."""
        self.reader.join(5)
        self.errors.seek(0)
        return self.errors.read(), "".join(self.lines)


def check_what_the_fight_wrote(out):
    records = [json.loads(x) for x in (out / "events.jsonl").read_text().splitlines()]
    lost = records[-1]
    assert lost["kind"] == "SERVER_LOST" and lost["source"] == "client", lost
    assert ("server", "SPAWNED") in {(r["source"], r["kind"]) for r in records}
    frames = list(read_frames(out / "frames.kdframes"))
    assert len(frames) >= 5 and 0 < lost["frames"] <= len(frames)  # ~0.4 s of frames arrived
    assert frames[-1].tick <= lost["tick"] + 1 and (out / "fight.gif").is_file()
    return lost


def test_the_fight_client_stops_cleanly_when_its_server_crashes(data_dir, tmp_path):
    s = Server(data_dir=data_dir)
    going = threading.Event()

    def echo(line):
        if "squat (BLEND)" in line:  # the first command has gone through
            going.set()

    outcome = {}

    def run():
        try:
            outcome["result"] = fight.run_fight(
                fight.parse_script(yaml.safe_load(FIGHT)),
                s.address,
                tmp_path,
                echo=echo,
                reconnect_seconds=1.0,
            )
        except Exception as exc:  # noqa: BLE001 - what the test inspects
            outcome["error"] = exc

    runner = threading.Thread(target=run)
    runner.start()
    try:
        assert going.wait(30)
        time.sleep(0.3)
        s.proc.send_signal(signal.SIGKILL)
        t0 = time.monotonic()
        runner.join(15)
        took = time.monotonic() - t0
    finally:
        s.stop()
    stopped = outcome.get("error")
    assert isinstance(stopped, fight.FightStopped), outcome
    assert isinstance(stopped.error, ServerLostError) and 1.0 <= took < 4.0, (stopped, took)
    assert str(stopped).startswith(
        f"server lost at tick {stopped.tick}: StreamFrames: UNAVAILABLE: {s.address}: server lost: "
    )
    lost = check_what_the_fight_wrote(tmp_path)
    assert lost["status"] == "UNAVAILABLE" and lost["tick"] == stopped.tick
    assert stopped.result.frames == lost["frames"] and stopped.result.gif == tmp_path / "fight.gif"


def test_kinedyn_fight_exits_3_when_its_server_restarts(data_dir, tmp_path):
    s = Server(data_dir=data_dir)
    servers = [s]
    script = tmp_path / "fight.yaml"
    script.write_text(FIGHT)
    out = tmp_path / "out"
    f = FightProcess(script, s.address, out, tmp_path, "--reconnect-seconds", "5")
    try:
        assert f.going.wait(30), f.lines
        time.sleep(0.3)
        s.proc.send_signal(signal.SIGKILL)
        s.proc.wait()
        servers.append(start_on(s.port, data_dir))  # back on the same port, without the fight's world
        f.proc.wait(timeout=20)
    finally:
        f.kill_if_running()
        for x in servers:
            x.stop()
    err, printed = f.output()
    assert f.proc.returncode == 3, (printed, err)
    last = err.strip().splitlines()[-1]
    assert last.startswith("kinedyn fight: server lost at tick "), err
    assert "world 1 'interrupted' is gone: the server restarted: session 1 is gone, now session 1" in last, (
        last
    )
    lost = check_what_the_fight_wrote(out)
    assert lost["status"] == "NOT_FOUND"
    for name in ("events.jsonl", "frames.kdframes", "fight.gif"):
        assert f"wrote {out / name}" in printed
