"""The Python client when the server refuses its session's token (UNAUTHENTICATED) rather than
going away: the server restarted while the client had nothing in flight (gRPC reconnected the
channel by itself, so the next call reaches the new server with the old token), or the server
closed the session as idle (--session-idle-seconds) while the client was stopped.  The client
opens a new session with backoff, sends again what needs nothing of the old session, and frame
streams resubscribe to their world when it still exists; the scripted fight client reports a
SESSION_LOST and stops cleanly.  Against the real kinedyn-server on loopback ports
(docs/RELIABILITY.md, "Reconnecting").
"""

import json
import logging
import os
import shutil
import signal
import subprocess
import sys
import threading
import time

import grpc
import pytest
from test_faults import FightProcess
from test_server import Client, Server, wait_for

from conftest import REPO
from kinedyn._proto.v1 import worlds_pb2
from kinedyn.client import Backoff, SessionResetError, connect
from kinedyn.client.recording import read_frames

FAST = Backoff(initial=0.05, max_delay=0.2, max_elapsed=15)
UNKNOWN = "authorization: unknown or closed session token"
IDLE = 1.0  # --session-idle-seconds of the reaper tests


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("refused_data")
    shutil.copytree(REPO / "data" / "models", d / "models")
    (d / "clips").mkdir()
    (d / "actions").mkdir()
    for name in ("squat.json", "still.json"):
        shutil.copy(REPO / "data" / "actions" / name, d / "actions")
    return d


def restart(server, data_dir, *flags):
    """SIGTERM, then a new server on the same port."""
    port = server.port
    server.stop()
    return Server("--listen", f"127.0.0.1:{port}", *flags, data_dir=data_dir)


def ready(client):
    """The client's channel has reconnected to whatever listens on its port now."""
    grpc.channel_ready_future(client.channel).result(timeout=15)


def messages(caplog):
    return [r.getMessage() for r in caplog.records if r.name == "kinedyn.client"]


def test_a_client_quiet_across_a_restart_gets_a_new_session_on_its_next_call(data_dir, caplog):
    servers = [Server(data_dir=data_dir)]
    c = connect(servers[0].address, name="quiet", reconnect=FAST)
    try:
        w = c.create_world("arena").world_id
        first = c.session.session_id
        # The server restarts while the client has no call and no stream open; a backend
        # re-creates the room (ids restart at 1); the client's channel reconnects on its own.
        servers.append(restart(servers[0], data_dir))
        backend = Client(servers[-1], "backend")
        assert backend.world("arena") == w
        backend.spawn(w)
        ready(c)
        with caplog.at_level(logging.INFO, logger="kinedyn.client"):
            # A stream opened with the old token: refused, a new session, the stream resubscribes.
            stream = c.frames(w)
            frame = next(stream)
            assert frame.world_id == w and frame.character_count == 1
            back = stream.last_reconnect
            assert stream.resubscribes == 1 and not back.session_kept and back.refused == UNKNOWN
            assert back.cause == "restarted"  # another server instance answered
            assert back.old_session_id == first and c.session.session_id == back.session_id
            assert str(back).startswith(
                f"the server restarted: session {first} is gone, now session {back.session_id} (1 attempt, "
            )
            stream.cancel()
            # The new session works for anything.
            cid = c.spawn(w, (2.0, 0.0, 0.0)).character_id
            assert wait_for(lambda: backend.stats(w).worlds[0].characters == 2)
        log = messages(caplog)
        assert any(m.startswith(f"session refused by {c.address} (UNAUTHENTICATED: {UNKNOWN}); replacing session")
                   for m in log), log  # fmt: skip
        assert any(m.startswith("StreamFrames: resubscribed to world 1 'arena'") for m in log), log

        # Again: a command with the old token fails, says it was not applied, and the session
        # is new; the next command works on it.
        second = c.session.session_id
        servers.append(restart(servers[-1], data_dir))
        ready(c)
        with pytest.raises(SessionResetError) as info:
            c.apply_impulse(cid, "chest", (0.0, 0.0, 10.0))
        e = info.value
        assert e.code == grpc.StatusCode.UNAUTHENTICATED and e.rpc == "ApplyImpulse"
        assert e.message.startswith(f"{UNKNOWN}; the server restarted: session {second} is gone"), e.message
        assert e.message.endswith(
            "ApplyImpulse was not applied and not sent again: the old session's characters and worlds are gone"
        )
        assert e.reconnect.session_id == c.session.session_id != second
        assert c.create_world("after").world_id == 1

        # A call that needs nothing of the old session is simply sent again on the new one.
        third = c.session.session_id
        servers.append(restart(servers[-1], data_dir))
        ready(c)
        assert c.create_world("resent").world_id == 1
        back = c.last_reconnect  # (session ids restart at 1 with each server)
        assert back.old_session_id == third and back.refused == UNKNOWN and back.cause == "restarted"
        assert [w.name for w in c.list_worlds()] == ["resent"]
        assert c.reconnects == 3
    finally:
        c.close()
        for s in servers:
            s.stop()


def test_a_session_closed_as_idle_is_reopened_on_the_next_call(data_dir):
    s = Server("--session-idle-seconds", IDLE, data_dir=data_dir)
    c = connect(s.address, name="sleeper", reconnect=FAST)
    try:
        w = c.create_world("mine").world_id
        c.spawn(w)
        first = c.session.session_id
        assert wait_for(lambda: any(f" session={first} " in x for x in s.log_events("session_reaped")),
                        timeout=IDLE + 10)  # fmt: skip
        # Its world closed with it; the list is answered on a new session.
        assert c.list_worlds() == []
        back = c.last_reconnect
        assert c.session.session_id == back.session_id != first and back.refused == UNKNOWN
        assert back.cause == "closed" and str(back).startswith(
            f"the server closed session {first} ({UNKNOWN}); now session {back.session_id} (1 attempt, "
        )
        assert c.create_world("again").world_id == 2
    finally:
        c.close()
        s.stop()


# A client process that streams a world of another session, printing one JSON line per frame
# (its session and the tick), and after a resubscribe spawns on the new session and exits.
STREAMER = """
import json, logging, sys
from kinedyn.client import Backoff, connect
logging.basicConfig(level=logging.INFO, stream=sys.stderr, format="%(name)s %(message)s")
c = connect(sys.argv[1], name="stopped-client", reconnect=Backoff(initial=0.05, max_delay=0.2, max_elapsed=15))
stream = c.frames(int(sys.argv[2]), encoding="FULL", cloth="TESSELLATED")
resumed = 0
for f in stream:
    print(json.dumps({"session": c.session.session_id, "tick": f.tick, "resubscribes": stream.resubscribes}),
          flush=True)
    resumed += stream.resubscribes > 0
    if resumed == 10:
        print(json.dumps({"spawned": c.spawn(f.world_id, (3.0, 0.0, 3.0)).character_id}), flush=True)
        break
stream.cancel()
c.close()
"""


def test_a_stopped_client_whose_session_was_closed_resubscribes_when_it_resumes(data_dir, tmp_path):
    s = Server("--session-idle-seconds", IDLE, data_dir=data_dir)
    keeper = Client(s, "keeper")
    w = keeper.world("lobby", max_characters=11)
    for i in range(10):  # tessellated skirts, ~0.3 MB a frame: the connection's window fills at once
        keeper.spawn(w, -9.0 + 2.0 * i, 0.0, garment="skirt")
    stop_keeping = threading.Event()

    def keep_alive():  # the keeper asks now and then, and so stays open
        while not stop_keeping.wait(IDLE / 4):
            keeper.call("ListWorlds", worlds_pb2.ListWorldsRequest())

    threading.Thread(target=keep_alive, daemon=True).start()
    env = {**os.environ, "PYTHONUNBUFFERED": "1", "PYTHONPATH": str(REPO / "clients" / "python")}
    errors = open(tmp_path / "stderr.txt", "w+")
    proc = subprocess.Popen([sys.executable, "-c", STREAMER, s.address, str(w)], stdout=subprocess.PIPE,
                            stderr=errors, text=True, env=env)  # fmt: skip
    lines, got = [], threading.Condition()

    def read():
        for line in proc.stdout:
            with got:
                lines.append(json.loads(line))
                got.notify_all()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        with got:
            assert got.wait_for(lambda: len(lines) >= 5, timeout=30), lines
        first = lines[0]["session"]
        # Stopped (as in a debugger): it reads nothing, its window fills, it shows no sign of
        # life, and the server closes its session after the idle time.
        proc.send_signal(signal.SIGSTOP)
        stopped_at = time.monotonic()
        assert wait_for(lambda: any(f" session={first} " in x for x in s.log_events("session_reaped")),
                        timeout=IDLE + 20)  # fmt: skip
        print(f"[refused] session reaped {time.monotonic() - stopped_at:.2f} s after the client stopped")
        proc.send_signal(signal.SIGCONT)
        proc.wait(timeout=30)
        reader.join(5)
    finally:
        stop_keeping.set()
        if proc.poll() is None:
            proc.kill()
        s.stop()
    errors.seek(0)
    err = errors.read()
    assert proc.returncode == 0, (err, s.log_lines[-15:])
    frames = [x for x in lines if "tick" in x]
    after = [x for x in frames if x["resubscribes"] == 1]
    assert after and all(x["session"] != first for x in after), lines
    assert all(x["session"] == first for x in frames if x["resubscribes"] == 0)
    assert "spawned" in lines[-1] and lines[-1]["spawned"] > 10, lines[-1]
    # It said what happened: the stream's end, the new session, the resubscribe.
    reason = f"session {first} closed: no request and no frame read for {IDLE:g} s (--session-idle-seconds)"
    assert f"session refused by {s.address} (UNAUTHENTICATED: {reason}" in err, (err, s.log_lines[-15:])
    assert (
        f"StreamFrames: resubscribed to world 1 'lobby' (the server closed session {first} ({reason}" in err
    ), err


FIGHT = """
name: paused
duration: 20.0
characters:
  - {name: red, position: [0, 0], garment: skirt}  # tessellated cloth: big frames, a full window soon
  - {name: blue, position: [0, 0.8], heading_deg: 180}
timeline:
  - {at: 0.1, character: red, action: squat, transition: BLEND, timing: IMMEDIATE}
  - {at: 15.0, character: blue, impulse: [0, 0, 20], segment: chest}
"""


def test_kinedyn_fight_stopped_past_the_idle_time_reports_its_lost_session_and_exits_3(data_dir, tmp_path):
    s = Server("--session-idle-seconds", IDLE, data_dir=data_dir)
    script = tmp_path / "fight.yaml"
    script.write_text(FIGHT)
    out = tmp_path / "out"
    f = FightProcess(script, s.address, out, tmp_path, "--no-gif")
    try:
        assert f.going.wait(30), f.lines
        time.sleep(0.3)
        f.proc.send_signal(signal.SIGSTOP)
        assert wait_for(lambda: s.log_events("session_reaped"), timeout=IDLE + 20)
        f.proc.send_signal(signal.SIGCONT)
        f.proc.wait(timeout=30)
    finally:
        f.kill_if_running()
        s.stop()
    err, printed = f.output()
    assert f.proc.returncode == 3, (printed, err)
    last = err.strip().splitlines()[-1]
    assert last.startswith("kinedyn fight: session lost at tick "), err
    assert "world 1 'paused' is gone: the server closed session 1 (" in last, last
    assert "; a session's worlds close with it; stopped after " in last, last
    records = [json.loads(x) for x in (out / "events.jsonl").read_text().splitlines()]
    lost = records[-1]
    assert lost["kind"] == "SESSION_LOST" and lost["source"] == "client" and lost["status"] == "NOT_FOUND", (
        lost
    )
    frames = list(read_frames(out / "frames.kdframes"))
    assert len(frames) >= 5 and 0 < lost["frames"] <= len(frames)
    assert f"wrote {out / 'events.jsonl'}" in printed and f"wrote {out / 'frames.kdframes'}" in printed
