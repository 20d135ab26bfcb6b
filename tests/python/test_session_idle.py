"""Idle sessions (docs/RELIABILITY.md, "Security"): a session with no request and no frame read
from its streams for --session-idle-seconds is closed as CloseSession closes it (its worlds
closed, its characters despawned, its token unknown, its place freed), and its streams end with
UNAUTHENTICATED saying why; a viewer that only reads, or a client that only asks, stays open.
CloseSession ends the session's streams in every world the same way.
Against the real kinedyn-server on an ephemeral loopback port (test_server.py's helpers), with a
2 s idle time.
"""

import queue
import shutil
import subprocess
import threading
import time

import grpc
import pytest
from test_server import Client, Server, server_binary, status_of, wait_for

from conftest import REPO
from kinedyn._proto.v1 import (
    animation_pb2_grpc,
    common_pb2,
    frames_pb2,
    play_pb2,
    session_pb2,
    worlds_pb2,
)

IDLE = 2.0  # --session-idle-seconds here; the reaper looks every IDLE / 4


def reason(session_id):
    return (
        f"session {session_id} closed: no request and no frame read for {IDLE:g} s "
        "(--session-idle-seconds); open a new session"
    )


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory):
    """The shipped models and the still posture: enough to spawn."""
    d = tmp_path_factory.mktemp("idle_data")
    shutil.copytree(REPO / "data" / "models", d / "models")
    (d / "actions").mkdir()
    shutil.copy(REPO / "data" / "actions" / "still.json", d / "actions")
    (d / "clips").mkdir()
    return d


@pytest.fixture
def server(data_dir):
    """One server per test, so that no session of another test is counted or reaped here."""
    s = Server("--session-idle-seconds", IDLE, "--max-sessions", 3, data_dir=data_dir)
    yield s
    s.stop()


def reaped_line(server, session_id):
    lines = [line for line in server.log_events("session_reaped") if f" session={session_id} " in line]
    return lines[0] if lines else None


def list_worlds(client):
    return {w.world_id: w for w in client.call("ListWorlds", worlds_pb2.ListWorldsRequest()).worlds}


class UnreadPlay:
    """A raw Play stream that joins a world and then neither sends nor reads."""

    def __init__(self, stub, md, world_id):
        self._out = queue.Queue()
        sub = frames_pb2.Subscription(pose_encoding=common_pb2.POSE_ENCODING_FULL)
        self._out.put(play_pb2.PlayRequest(join=play_pb2.PlayJoin(world_id=world_id, subscription=sub)))
        self.responses = stub.Play(iter(self._out.get, None), metadata=md, timeout=60)

    def send(self, request_id, **command):
        self._out.put(play_pb2.PlayRequest(command=play_pb2.PlayCommand(request_id=request_id, **command)))

    def close(self):
        self._out.put(None)
        self.responses.cancel()


def drain(stream, limit=2000):
    """Reads a stream to its end: (messages read, the RpcError it ended with)."""
    n = 0
    try:
        for _ in stream:
            n += 1
            assert n < limit, "the stream did not end"
    except grpc.RpcError as err:
        return n, err
    raise AssertionError(f"the stream ended without a status after {n} messages")


def test_an_idle_session_is_closed_as_close_session_closes_it(server):
    keeper = Client(server, "keeper")
    kw = keeper.world("keeper-world", max_characters=12)
    keeper.spawn(kw, 0.0, 3.0)
    idle = Client(server, "idle")
    iw = idle.world("idle-world")
    idle.spawn(iw, -1.0)
    idle.spawn(iw, 1.0)
    for i in range(10):  # in the keeper's world: a row 1.2 m apart
        idle.spawn(kw, -6.0 + 1.2 * i, 0.0)
    # The idle session's streams of the keeper's world, a StreamFrames read once and a joined
    # Play, then neither read nor sent to: full floats of 11 characters and no BDP probing fill
    # the connection's 64 KiB window within ~30 frames (test_faults.py), after which no write
    # completes: the session shows no sign of life.
    with grpc.insecure_channel(server.address, options=[("grpc.http2.bdp_probe", 0)]) as ch:
        stub = animation_pb2_grpc.AnimationStub(ch)
        sub = frames_pb2.Subscription(pose_encoding=common_pb2.POSE_ENCODING_FULL)
        frames = stub.StreamFrames(
            frames_pb2.StreamFramesRequest(world_id=kw, subscription=sub), metadata=idle.md, timeout=60
        )
        assert next(frames).world_id == kw
        play = UnreadPlay(stub, idle.md, kw)
        quiet_since = time.monotonic()
        list_worlds(keeper)

        # The keeper asks every 0.1 s meanwhile (and so stays open).
        def reaped():
            list_worlds(keeper)
            return reaped_line(server, idle.session_id) is not None

        assert wait_for(reaped, timeout=IDLE + 20, step=0.1), server.log_events("session_reaped")
        waited = time.monotonic() - quiet_since
        assert waited >= IDLE, waited  # not before its idle time
        line = reaped_line(server, idle.session_id)
        for field in ("client=idle", "streams_ended=2", "characters_despawned=12", "worlds_closed=1"):
            assert f" {field}" in line, line

        # What CloseSession does: its world closed, its characters gone (the keeper's stays),
        # its token unknown, its place among --max-sessions (3) free again.
        assert set(list_worlds(keeper)) == {kw}
        assert wait_for(lambda: keeper.stats(kw).worlds[0].characters == 1)
        assert keeper.stats().sessions == 1
        assert status_of(idle.call, "ListWorlds", worlds_pb2.ListWorldsRequest()) == (
            grpc.StatusCode.UNAUTHENTICATED, "authorization: unknown or closed session token")  # fmt: skip
        others = [Client(server, "new-1"), Client(server, "new-2")]
        assert status_of(Client, server, "new-3")[0] == grpc.StatusCode.RESOURCE_EXHAUSTED
        assert wait_for(lambda: server.log_events("session_closed"))
        assert not reaped_line(server, keeper.session_id)

        # Its streams, read now, give what the transport held and then say why they ended.
        held, err = drain(frames)
        assert (err.code(), err.details()) == (grpc.StatusCode.UNAUTHENTICATED, reason(idle.session_id))
        assert held < 200, held
        held, err = drain(play.responses)
        assert (err.code(), err.details()) == (grpc.StatusCode.UNAUTHENTICATED, reason(idle.session_id))
        play.close()
        print(f"[idle] session reaped {waited:.2f} s after its last read (idle time {IDLE:g} s)")
    for c in [keeper, *others]:
        c.call("CloseSession", session_pb2.CloseSessionRequest())


def test_a_viewer_that_only_reads_and_a_client_that_only_asks_stay_open(server):
    viewer = Client(server, "viewer")
    w = viewer.world("watched")
    viewer.spawn(w)
    asker = Client(server, "asker")
    silent = Client(server, "silent")  # does nothing at all: closed meanwhile
    stream = viewer.stream(w)
    ticks, errors = [], []

    def read():
        try:
            ticks.extend(f.tick for f in stream)
        except grpc.RpcError as err:
            if err.code() != grpc.StatusCode.CANCELLED:
                errors.append(err)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    start = time.monotonic()
    while time.monotonic() - start < 3 * IDLE:  # three idle times: one request every IDLE / 4
        asker.call("ListWorlds", worlds_pb2.ListWorldsRequest())
        time.sleep(IDLE / 4)
    assert wait_for(lambda: reaped_line(server, silent.session_id) is not None, timeout=10)
    assert reaped_line(server, viewer.session_id) is None and reaped_line(server, asker.session_id) is None
    assert not errors, errors
    # Ticks kept coming to the viewer the whole time, and its world is still its own.
    assert len(ticks) >= 0.5 * 3 * IDLE * 30 and ticks[-1] - ticks[0] >= 0.5 * 3 * IDLE * 30, len(ticks)
    worlds = list_worlds(viewer)
    assert worlds[w].owned and worlds[w].characters == 1
    assert (
        status_of(silent.call, "ListWorlds", worlds_pb2.ListWorldsRequest())[0]
        == grpc.StatusCode.UNAUTHENTICATED
    )
    stream.cancel()
    reader.join(5)
    for c in (viewer, asker):
        c.call("CloseSession", session_pb2.CloseSessionRequest())


def closed_by_close_session(session_id):
    return f"session {session_id} closed: CloseSession; its streams end with it; open a new session"


def test_close_session_ends_its_streams_in_every_world(server):
    """CloseSession ends every stream the session opened, in its own worlds and in others',
    with UNAUTHENTICATED saying why; the other sessions' streams of the same worlds go on."""
    host = Client(server, "host")
    hw = host.world("hosted")
    host.spawn(hw)
    guest = Client(server, "guest")
    gw = guest.world("guest-world")
    guest.spawn(gw)
    host_frames = host.stream(hw, timeout=60)
    host_ticks = [next(host_frames).tick]
    # The guest's streams: StreamFrames of the host's world and of its own, a Play in the host's.
    in_host = guest.stream(hw, timeout=60)
    in_own = guest.stream(gw, timeout=60)
    assert next(in_host).world_id == hw and next(in_own).world_id == gw
    play = UnreadPlay(server.stub, guest.md, hw)
    play.send(1, spawn=worlds_pb2.SpawnRequest(model="humanoid", position=common_pb2.Vec3(x=1.0)))
    result = next(r.result for r in play.responses if r.HasField("result"))
    assert result.request_id == 1 and result.code == 0 and result.spawn.character_id > 0
    assert wait_for(lambda: host.stats(hw).worlds[0].subscribers == 3)

    resp = guest.call("CloseSession", session_pb2.CloseSessionRequest())
    assert (resp.streams_ended, resp.worlds_closed, resp.characters_despawned) == (3, 1, 2)

    # The log line is read from the server's stderr by a thread: wait for it to arrive.
    def closed_line():
        lines = [x for x in server.log_events("session_closed") if f" session={guest.session_id} " in x]
        return lines[0] if lines else None

    assert wait_for(lambda: closed_line() is not None, timeout=10)
    assert " streams_ended=3" in closed_line(), closed_line()
    why = (grpc.StatusCode.UNAUTHENTICATED, closed_by_close_session(guest.session_id))
    for stream in (in_host, in_own, play.responses):
        held, err = drain(stream)
        assert (err.code(), err.details()) == why, (held, err)
        assert held < 200, held
    play.close()
    # The host's world, its character and its own stream are untouched.
    assert wait_for(lambda: host.stats(hw).worlds[0].subscribers == 1)
    assert wait_for(lambda: host.stats(hw).worlds[0].characters == 1)  # the Play spawn went with the guest
    assert set(list_worlds(host)) == {hw}
    for f in host_frames:  # (unread meanwhile, it lost frames: its queue holds 4)
        host_ticks.append(f.tick)
        if len(host_ticks) >= 10:
            break
    assert host_ticks == sorted(set(host_ticks)) and len(host_ticks) == 10, host_ticks
    # A stream opened with the closed token is refused, like any request.
    assert status_of(lambda: next(guest.stream(hw, timeout=10))) == (
        grpc.StatusCode.UNAUTHENTICATED, "authorization: unknown or closed session token")  # fmt: skip
    host_frames.cancel()
    host.call("CloseSession", session_pb2.CloseSessionRequest())


def test_the_idle_time_flag_is_checked_and_documented():
    for value, expected in (("-1", "--session-idle-seconds: -1 is outside [0, 1e+09]"),
                            ("soon", "--session-idle-seconds: 'soon' is not a number")):  # fmt: skip
        proc = subprocess.run([str(server_binary()), "--session-idle-seconds", value], capture_output=True,
                              text=True, timeout=10)  # fmt: skip
        assert proc.returncode == 2 and expected in proc.stderr, proc.stderr
    proc = subprocess.run([str(server_binary()), "--help"], capture_output=True, text=True, timeout=10)
    assert "--session-idle-seconds S" in proc.stdout and "(default 600; 0: never)" in proc.stdout
