"""Play streams (commands and frames on one bidirectional call) across a server restart, as
StreamFrames streams (test_faults.py, test_session_refused.py): the client reconnects with a new
session and the stream joins its world again when the server has a world of the same id and
name (a backend re-created it), with its subscription, and commands go on on the new stream;
when no such world exists reading raises WorldGoneError.  Against the real kinedyn-server on
loopback ports (docs/RELIABILITY.md, "Reconnecting").
"""

import logging

import grpc
import pytest
from test_faults import FAST, Relay, TickWatch, data_dir  # noqa: F401  (data_dir: the fixture)
from test_server import Client, Server, wait_for

from kinedyn.client import KinedynError, WorldGoneError, connect

UNKNOWN = "authorization: unknown or closed session token"


def frame_of_new_world(game, ticks_before, timeout=20.0):
    """Frames until one of the re-created world (its clock started again), after a rejoin."""
    while True:
        f = game.next_frame(timeout=timeout)
        if game.resubscribes and f.tick < ticks_before:
            return f


def test_a_play_stream_joins_its_world_again_after_a_server_restart(data_dir, caplog):  # noqa: F811
    first = Server(data_dir=data_dir)
    relay = Relay(first.port)
    c = connect(relay.address, name="player", reconnect=FAST)
    servers = [first]
    try:
        w = c.create_world("arena").world_id
        game = c.play(w, encoding="FULL")
        me = game.spawn((0.0, 0.0, 0.0)).character_id
        for _ in range(40):  # the old world's clock past 40
            f = game.next_frame(timeout=10)
        assert f.character_count == 1 and game.resubscribes == 0
        old_session, last_tick = c.session.session_id, f.tick
        with caplog.at_level(logging.INFO, logger="kinedyn.client"):
            # The server restarts (SIGTERM) while the network is down; a game backend re-creates
            # the room on the new server (ids restart at 1) before the client gets through.
            relay.cut()
            first.stop()
            second = Server(data_dir=data_dir)
            servers.append(second)
            backend = Client(second, "backend")
            assert backend.world("arena") == w
            backend.spawn(w)
            watch = TickWatch(backend, w)
            relay.restore(second.port)
            f = frame_of_new_world(game, last_tick)
            assert f.world_id == w and f.character_count == 1  # the backend's character
            assert game.resubscribes == 1
            back = game.last_reconnect
            assert not back.session_kept and back.cause == "restarted" and back.old_session_id == old_session
            assert c.session.session_id == back.session_id != backend.session_id
            assert f.poses["humanoid"].positions.shape == (1, 3)  # the subscription kept
            # Commands go on on the new stream, as the new session.
            mine = game.spawn((2.0, 0.0, 0.0)).character_id
            assert wait_for(lambda: backend.stats(w).worlds[0].characters == 2)
            assert game.apply_impulse(mine, "chest", (0.0, 0.0, 5.0)) > 0
            # The old session's character is gone (its id is the backend's character now).
            with pytest.raises(KinedynError) as info:
                game.apply_impulse(me, "chest", (0.0, 0.0, 5.0))
            assert info.value.code == grpc.StatusCode.PERMISSION_DENIED
            assert backend.stats(w).worlds[0].subscribers == 1
            watch.assert_kept_ticking()

            # Again, and this time nobody re-creates the world: reading says so.
            relay.cut()
            second.stop()
            third = Server(data_dir=data_dir)
            servers.append(third)
            relay.restore(third.port)
            with pytest.raises(WorldGoneError) as gone:
                while True:
                    game.next_frame(timeout=20)
        e = gone.value
        assert e.code == grpc.StatusCode.NOT_FOUND and e.rpc == "Play"
        assert e.message.startswith(
            f"world {w} 'arena' is gone: the server restarted: session {back.session_id} is gone, now session"
        ), e.message
        assert e.message.endswith("worlds do not survive a server restart")
        with pytest.raises(WorldGoneError):  # and a command on the ended stream says the same
            game.spawn((1.0, 0.0, 0.0))
        messages = [r.getMessage() for r in caplog.records if r.name == "kinedyn.client"]
        assert any(m.startswith("Play: joined world 1 'arena' again (the server restarted") for m in messages)
        game.close()
        assert c.create_world("after").world_id == 1  # the client works on its new session
    finally:
        c.close()
        relay.close()
        for s in servers:
            s.stop()


def test_a_play_stream_opened_with_a_refused_token_joins_on_a_new_session(data_dir):  # noqa: F811
    """The server restarted while the client had nothing open (its channel reconnected by
    itself): the Play call carries the old token, is refused (UNAUTHENTICATED), and the stream
    joins the re-created world on a new session."""
    first = Server(data_dir=data_dir)
    c = connect(first.address, name="quiet-player", reconnect=FAST)
    servers = [first]
    try:
        w = c.create_world("arena").world_id
        old_session = c.session.session_id
        port = first.port
        first.stop()
        second = Server("--listen", f"127.0.0.1:{port}", data_dir=data_dir)
        servers.append(second)
        backend = Client(second, "backend")
        assert backend.world("arena") == w
        grpc.channel_ready_future(c.channel).result(timeout=15)
        game = c.play(w)
        f = game.next_frame(timeout=20)
        assert f.world_id == w
        assert game.resubscribes == 1
        back = game.last_reconnect
        assert back.refused == UNKNOWN and back.cause == "restarted" and back.old_session_id == old_session
        spawned = game.spawn((0.0, 0.0, 0.0)).character_id
        assert wait_for(lambda: backend.stats(w).worlds[0].characters == 1)
        assert spawned == 1
        game.close()
    finally:
        c.close()
        for s in servers:
            s.stop()
