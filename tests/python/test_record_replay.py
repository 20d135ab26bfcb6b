"""Deterministic record and replay (issue 10, section 2): a real kinedyn-server on a loopback
port records every command its world applies (`--record`); `kinedyn replay` re-runs the log
without the network.  Two replays with different thread counts give byte-identical frames, and
every frame the live run streamed to a real Python client is byte for byte the replay's frame of
that tick.  A truncated or corrupt log is rejected with a clear error."""

from __future__ import annotations

import hashlib
import pathlib
import struct
import threading
import time

import pytest

from conftest import MOCAP, run_cli
from kinedyn._proto.v1 import frames_pb2
from kinedyn.client import KinedynError, connect
from kinedyn.replay import read_frame_file, replay_binary
from kinedyn.server_process import LocalServer, server_binary

pytestmark = pytest.mark.skipif(
    not server_binary().exists() or not replay_binary().exists(),
    reason="kinedyn-server / kinedyn-replay not built",
)

SUBSCRIPTION = dict(encoding="FULL", cloth="TESSELLATED", diagnostics=True)
REPLAY_FLAGS = ["--encoding", "full", "--cloth", "tessellated", "--diagnostics"]


def wait_ticks(client, world_id, n):
    """Waits until the world has run n more ticks (by its own clock)."""
    start = client.get_stats(world_id).worlds[0].tick
    while client.get_stats(world_id).worlds[0].tick < start + n:
        time.sleep(0.01)


@pytest.fixture(scope="module")
def live_run(tmp_path_factory):
    """A recorded live run: returns (log path, frames the subscriber received as raw bytes)."""
    tmp = tmp_path_factory.mktemp("record")
    log = tmp / "run.kdlog"
    received: list[bytes] = []
    with LocalServer("--record", log, "--threads", "2", "--log-level", "warn") as server:
        client = connect(server.address, name="recorder", reconnect=None)
        world = client.create_world("recorded", half_extent=20.0)
        stream = client.frames(world.world_id, decode_poses=False, **SUBSCRIPTION)
        done = threading.Event()

        def read():
            try:
                for f in stream:
                    received.append(f.raw)
            except KinedynError:
                pass  # the server shutting down ends the stream with UNAVAILABLE
            done.set()

        threading.Thread(target=read, daemon=True).start()
        while not received:  # subscribed: frames flow before anything spawns
            time.sleep(0.01)
        a = client.spawn(world.world_id, (0.0, 0.0, 0.0)).character_id
        b = client.spawn(world.world_id, (0.6, 0.0, 0.3), heading=3.0, garment="skirt").character_id
        c = client.spawn(world.world_id, (-3.0, 0.0, 1.0), heading=1.0).character_id
        upload = client.upload_clip("walk_recorded", MOCAP / "games105" / "walkF.bvh")
        assert upload.frames > 10
        wait_ticks(client, world.world_id, 5)
        assert client.request_action(a, "punch", "BLEND", "AFTER_CURRENT").accepted
        assert client.request_action(c, "walk_recorded", "CONNECT", "AFTER_CURRENT").accepted
        client.apply_impulse(b, "chest", (0.0, 0.0, -60.0), (0.0, 0.1, 0.0))
        wait_ticks(client, world.world_id, 3)
        client.apply_force(a, "head", (150.0, 0.0, 0.0), 0.5)
        client.attach_load(c, "LEFT", 8.0)
        wait_ticks(client, world.world_id, 10)
        client.apply_impulse(a, "pelvis", (0.0, 40.0, 250.0))  # down it goes, onto b
        client.release_load(c, "LEFT")
        wait_ticks(client, world.world_id, 20)
        client.despawn(c)
        wait_ticks(client, world.world_id, 15)
        server.stop()
        assert done.wait(10)
    return log, received


def chunk_offsets(data: bytes) -> list[int]:
    """Where each chunk of a log starts (after the 12-byte magic and version)."""
    offsets, at = [], 12
    while at < len(data):
        offsets.append(at)
        at += 8 + struct.unpack_from("<I", data, at)[0]
    return offsets


def replay(log, out, threads, *extra, check=True):
    return run_cli("replay", log, "--out", out, "--threads", threads, *REPLAY_FLAGS, *extra, check=check)


def test_replays_with_different_thread_counts_are_byte_identical(live_run, tmp_path):
    log, _ = live_run
    replay(log, tmp_path / "one", 1)
    replay(log, tmp_path / "four", 4)
    one = (tmp_path / "one" / "world-1.frames").read_bytes()
    four = (tmp_path / "four" / "world-1.frames").read_bytes()
    assert hashlib.sha256(one).hexdigest() == hashlib.sha256(four).hexdigest()
    assert one == four
    frames = read_frame_file(tmp_path / "one" / "world-1.frames")
    ticks = [frames_pb2.Frame.FromString(f).tick for f in frames]
    assert ticks == list(range(1, len(frames) + 1)) and len(frames) > 50
    # The run did what it was asked: spawns, a punch, a fall, a despawn, garments all along.
    kinds = {e.kind for f in frames for e in frames_pb2.Frame.FromString(f).events}
    for k in ("SPAWNED", "ACTION_STARTED", "IMPULSE_RECEIVED", "FORCE_STARTED", "LOAD_ATTACHED",
              "LOAD_RELEASED", "DESPAWNED", "FALL"):  # fmt: skip
        assert frames_pb2.EventKind.Value(f"EVENT_KIND_{k}") in kinds, k


def test_replay_gives_the_frames_the_live_run_streamed(live_run, tmp_path):
    log, received = live_run
    replay(log, tmp_path / "r", 2)
    replayed = read_frame_file(tmp_path / "r" / "world-1.frames")
    assert len(received) > 45
    compared = 0
    for raw in received:
        live = frames_pb2.Frame.FromString(raw)
        assert 1 <= live.tick <= len(replayed), live.tick
        mine = replayed[live.tick - 1]
        if live.frames_dropped_total == 0:
            assert raw == mine, f"tick {live.tick} differs"
        else:  # the subscriber's drop counters are appended to the shared bytes
            live.ClearField("frames_dropped")
            live.ClearField("frames_dropped_total")
            assert live == frames_pb2.Frame.FromString(mine), f"tick {live.tick} differs"
        compared += 1
    with_characters = [r for r in received if frames_pb2.Frame.FromString(r).poses]
    assert compared == len(received) and len(with_characters) > 40


def test_truncated_or_corrupt_logs_are_rejected(live_run, tmp_path):
    log, _ = live_run
    data = pathlib.Path(log).read_bytes()
    last = chunk_offsets(data)[-1]  # the end record
    cases = {
        "cut.kdlog": (data[: len(data) - 7], "truncated"),
        "noend.kdlog": (data[:last], "without its end record"),
        "flipped.kdlog": (data[:200] + bytes([data[200] ^ 0x40]) + data[201:], "corrupt: CRC mismatch"),
        "magic.kdlog": (b"NOTALOG!" + data[8:], "not a kinedyn command log"),
        "version.kdlog": (data[:8] + b"\x09\x00\x00\x00" + data[12:], "format version 9"),
        "trailing.kdlog": (data + b"\x00", "after the end record"),
    }
    for name, (content, message) in cases.items():
        bad = tmp_path / name
        bad.write_bytes(content)
        proc = replay(bad, tmp_path / "out", 1, check=False)
        assert proc.returncode == 2, (name, proc.stderr)
        assert message in proc.stderr, (name, proc.stderr)
        assert proc.stderr.startswith("kinedyn: error: ") and proc.stderr.count("\n") == 1, proc.stderr
    # A log whose server died (no end record, cut on a record boundary) replays with --partial.
    proc = replay(tmp_path / "noend.kdlog", tmp_path / "partial", 1, "--partial", check=False)
    assert proc.returncode == 0, proc.stderr
