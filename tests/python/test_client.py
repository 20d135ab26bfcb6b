"""The Python client (kinedyn.client), its CLI, scripted fights and the load test, against the
real `kinedyn-server` on an ephemeral loopback port (issue 8's tests)."""

import json
import math
import os
import time

import grpc
import numpy as np
import pytest
from PIL import Image

from conftest import REPO, run_cli
from kinedyn import fight, loadtest
from kinedyn.client import Client, KinedynError, connect, decode_pose_block, dequantize_quaternions
from kinedyn.client.connection import Session
from kinedyn.client.recording import read_frames
from kinedyn.client.skeleton import Skeleton

SEGMENTS = 18  # data/models/humanoid.json


@pytest.fixture
def client(server):
    c = connect(server.address, name="test-client")
    yield c
    c.close()


def frame_at(stream, tick, limit=300):
    for _ in range(limit):
        f = next(stream)
        if f.tick >= tick:
            return f
    raise AssertionError(f"no frame for tick {tick}")


def events_until(stream, pred, limit=300):
    """Events of frames read until `pred(event)` holds for one; returns (all events, that event)."""
    seen = []
    for _ in range(limit):
        for e in next(stream).events:
            seen.append(e)
            if pred(e):
                return seen, e
    raise AssertionError(f"no such event in {limit} frames: {[str(e) for e in seen]}")


# ---- decoding, no server -------------------------------------------------------------------


def quantize_reference(q):
    """The smallest-three layout as frames.proto spells it (a second reading, for the test)."""
    c = list(q)
    largest = max(range(4), key=lambda i: abs(c[i]))
    sign = -1.0 if c[largest] < 0 else 1.0
    bits, shift = largest << 30, 20
    for i in range(4):
        if i != largest:
            u = min(max(round((sign * c[i] / math.sqrt(0.5) + 1) * 0.5 * 1023), 0), 1023)
            bits |= u << shift
            shift -= 10
    return bits


def test_smallest_three_quaternions_decode_within_the_10_bit_step():
    rng = np.random.default_rng(7)
    q = rng.normal(size=(2000, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    words = np.array([quantize_reference(x) for x in q], dtype=np.uint32)
    d = dequantize_quaternions(words)
    err = np.minimum(np.abs(d - q).max(axis=1), np.abs(d + q).max(axis=1))
    # One 10-bit step spans √2 / 1023 = 1.38e-3; rounding is half of it (plus renormalisation).
    assert err.max() < 1.4e-3 and np.allclose(np.linalg.norm(d, axis=1), 1.0)
    # Identity: the largest (w) is index 0 and the other three sit mid-range.
    assert np.allclose(
        dequantize_quaternions(np.uint32(quantize_reference([1, 0, 0, 0]))), [1, 0, 0, 0], atol=1e-3
    )


def test_the_thin_client_needs_only_grpcio_protobuf_and_numpy():
    import subprocess
    import sys

    code = (
        "import sys, kinedyn.client, kinedyn.client.skeleton, kinedyn.client.recording\n"
        "bad = [m for m in ('PIL', 'yaml', 'kinedyn._core', 'kinedyn.core') if m in sys.modules]\n"
        "print(bad)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=REPO)
    assert out.stdout.strip() == "[]"


def test_malformed_pose_block_is_a_clear_error():
    from kinedyn._proto.v1 import frames_pb2

    block = frames_pb2.PoseBlock(model="humanoid", segment_count=18, encoding=2, character_id_deltas=[3, 1])
    block.data = b"\0" * 78
    with pytest.raises(ValueError, match="78 bytes for 2 QUANTIZED records of 78"):
        decode_pose_block(block)
    block.data = b"\0" * 156
    block.position_bound = 10.0
    p = decode_pose_block(block)
    assert p.ids.tolist() == [3, 4] and np.allclose(p.positions, -10.0)


# ---- the client API ------------------------------------------------------------------------


def test_spawn_act_push_show_in_the_stream(client):
    world = client.create_world("api", half_extent=20)
    assert world.owned and world.tick_hz == client.tick_hz == 30.0
    stream = client.frames(world.world_id, encoding="FULL", diagnostics=True)
    me = client.spawn(world.world_id, (1.0, 0.0, -2.0), heading=0.5)
    f = frame_at(stream, me.spawn_tick)
    assert f.tick == me.spawn_tick and f.time == pytest.approx(f.tick / 30.0)
    assert [(e.kind, e.character_id) for e in f.events] == [("SPAWNED", me.character_id)]
    pos, rot = f.pose_of(me.character_id)
    assert rot.shape == (SEGMENTS, 4) and np.allclose(pos[[0, 2]], [1.0, -2.0], atol=1e-5)
    assert 0.8 < pos[1] < 1.1  # the pelvis of the standing 1.75 m humanoid
    # Heading 0.5 rad about +Y: q = (cos 0.25, 0, sin 0.25, 0).
    assert np.allclose(np.abs(rot[0]), [math.cos(0.25), 0, math.sin(0.25), 0], atol=2e-3)
    # The pose and the model give segment transforms: the soles on the ground, the head on top.
    skel = Skeleton.load(REPO / "data" / "models" / "humanoid.json")
    r, org = skel.world_transforms(pos, rot)
    soles = np.array([org[s] + r[s] @ p for s, p in skel.sole])
    assert abs(soles[:, 1].min()) < 0.02
    assert org[skel.segment_names.index("head")][1] > 1.4

    actions = {a.name: a.source for a in client.list_actions()}
    assert actions["deepmimic_punch"] == "clips" and actions["punch"] == actions["squat"] == "actions"
    # The synthesizer takes a punch from the still posture, and the stream shows it start.
    decision = client.request_action(me.character_id, "punch", "BLEND", "IMMEDIATE")
    assert decision.accepted and decision.reason == "", decision
    seen, started = events_until(stream, lambda e: e.kind == "ACTION_STARTED" and e.action == "punch")
    assert started.character_id == me.character_id and started.tick == decision.start_tick
    assert "ACTION_REJECTED" not in [e.kind for e in seen]
    # Another punch after the current one is answered at once: accepted, or the reason.
    again = client.request_action(me.character_id, "punch", "CONNECT", "AFTER_CURRENT")
    assert again.accepted or again.reason, again

    chest = skel.segment_names.index("chest")
    before = next(stream)  # a frame from before the push reaches the world
    tick = client.apply_impulse(me.character_id, "chest", (0.0, 0.0, -30.0), point=(0.0, 0.1, 0.0))
    f = frame_at(stream, tick)
    hit = [e for e in f.events if e.kind == "IMPULSE_RECEIVED"]
    assert f.tick == tick and len(hit) == 1
    assert (
        hit[0].segment == "chest" and hit[0].vector.tolist() == [0.0, 0.0, -30.0] and hit[0].point[1] == 0.1
    )
    client.attach_load(me.character_id, "right", 4.0)
    f = frame_at(stream, tick + 1)
    assert f.diagnostics[0].right_hand_load in (0.0, 4.0)
    assert client.release_load(me.character_id, "right")[1] == 4.0
    during = [frame_at(stream, tick + k) for k in range(1, 16)]
    later = during[-1]
    pos2, rot2 = later.pose_of(me.character_id)
    assert np.isfinite(pos2).all() and np.allclose(np.linalg.norm(rot2, axis=1), 1.0, atol=1e-5)
    # The push moved the figure: the chest went back along the impulse (world -z; about 10 cm
    # within 5 ticks), against the punch, whose forward direction (heading 0.5 rad) would carry
    # it +z; then the tracking brought it back (within a few cm by 16 ticks: measured 4.9 cm,
    # coming back at 7 mm a tick, the pelvis within 1 mm of its target, the rest in the back's
    # joints; under 3 cm before session 9 bounded the root's target point to 0.5 s ahead,
    # TrackingOptions::max_root_horizon).
    chest_z = [
        skel.world_transforms(*fr.pose_of(me.character_id))[1][chest][2] for fr in [before, f, *during]
    ]
    assert min(chest_z) - chest_z[0] < -0.05 and abs(chest_z[-1] - chest_z[0]) < 0.06, chest_z
    stream.cancel()
    assert list(stream) == []  # a cancelled stream just ends
    client.close_world(world.world_id)


def test_a_rejected_request_carries_the_synthesizers_reason(client):
    w = client.create_world("queue").world_id
    stream = client.frames(w, encoding="NONE")
    me = client.spawn(w)
    frame_at(stream, me.spawn_tick)
    # The queue holds four actions after the current one: the rest are turned down, either at
    # once (the reply) or by the tick (an ACTION_REJECTED event), with the reason either way.
    decisions = [client.request_action(me.character_id, "punch", "BLEND", "AFTER_CURRENT") for _ in range(6)]
    time.sleep(0.2)
    decisions += [client.request_action(me.character_id, "punch", "BLEND", "AFTER_CURRENT")]
    replies = [d.reason for d in decisions if not d.accepted]
    events = []
    for _ in range(12):
        events += [e for e in next(stream).events if e.kind == "ACTION_REJECTED"]
    reasons = replies + [e.detail for e in events]
    assert reasons and all(r.startswith("queue_full") for r in reasons), reasons
    assert all(e.action == "punch" and e.character_id == me.character_id for e in events)
    assert decisions[0].accepted
    stream.cancel()
    client.close_world(w)


def test_quantized_frames_decode_to_the_full_poses(client):
    w = client.create_world("enc", half_extent=30).world_id
    for i in range(5):
        client.spawn(w, (-3.0 + 1.5 * i, 0.0, 2.0), heading=0.4 * i)
    full = client.frames(w, encoding="FULL")
    quant = client.frames(w, encoding="QUANTIZED")
    a = next(full)
    while a.character_count < 5:
        a = next(full)
    b = frame_at(quant, a.tick)
    a = frame_at(full, b.tick) if b.tick > a.tick else a
    assert a.tick == b.tick
    pa, pb = a.poses["humanoid"], b.poses["humanoid"]
    assert pa.ids.tolist() == pb.ids.tolist() and len(pa) == 5
    assert np.abs(pa.positions - pb.positions).max() <= 30.0 / 65535 * 1.01
    dots = np.abs(np.sum(pa.rotations * pb.rotations, axis=-1))
    assert dots.min() > 1 - 2e-6
    assert b.nbytes < a.nbytes
    full.cancel()
    quant.cancel()


def test_server_errors_are_kinedyn_errors_with_the_status(server, client):
    w = client.create_world("errors").world_id
    cid = client.spawn(w).character_id
    with pytest.raises(KinedynError) as info:
        client.request_action(cid, "moonwalk", "BLEND", "IMMEDIATE")
    assert info.value.code == grpc.StatusCode.NOT_FOUND and "no action 'moonwalk'" in info.value.message
    assert info.value.rpc == "RequestAction" and "NOT_FOUND" in str(info.value)
    with pytest.raises(KinedynError) as info:
        client.spawn(w, (0.0, 1.0, 0.0))
    assert info.value.code == grpc.StatusCode.INVALID_ARGUMENT and "position" in info.value.message
    with pytest.raises(KinedynError) as info:
        client.apply_impulse(cid, "tail", (1.0, 0.0, 0.0))
    assert info.value.code == grpc.StatusCode.INVALID_ARGUMENT and "segment" in info.value.message
    other = connect(server.address, name="other")
    with pytest.raises(KinedynError) as info:
        other.apply_impulse(cid, "chest", (1.0, 0.0, 0.0))
    assert info.value.code == grpc.StatusCode.PERMISSION_DENIED
    token = other.session.token
    other.close()
    with pytest.raises(KinedynError) as info:
        other.list_worlds()
    assert info.value.code == grpc.StatusCode.CANCELLED and info.value.message == "the client is closed"
    stale = Client(grpc.insecure_channel(server.address), Session(token, 0, 30.0, None), server.address)
    with pytest.raises(KinedynError) as info:
        stale.list_worlds()  # the closed session's token
    assert (
        info.value.code == grpc.StatusCode.UNAUTHENTICATED
        and "unknown or closed session" in info.value.message
    )
    stale.channel.close()
    with pytest.raises(KinedynError) as info:
        next(client.frames(987654))
    assert info.value.code == grpc.StatusCode.NOT_FOUND and info.value.rpc == "StreamFrames"
    with pytest.raises(ValueError, match="transition: 'SIDEWAYS' is not one of BLEND, CONNECT"):
        client.request_action(cid, "squat", "SIDEWAYS", "IMMEDIATE")


def test_upload_clip_adds_an_action(client):
    bvh = REPO / "data" / "mocap" / "games105" / "idle.bvh"
    name = f"idle_upload_{os.getpid()}"
    up = client.upload_clip(name, bvh)
    assert up.action.name == name and up.action.source == "upload" and up.frames > 10
    assert name in {a.name for a in client.list_actions()}
    stats = client.get_stats()
    assert stats.uptime_s > 0 and stats.threads >= 1


def test_play_carries_commands_and_frames_on_one_stream(client):
    w = client.create_world("play").world_id
    with client.play(w, encoding="FULL") as game:
        me = game.spawn((0.5, 0.0, 0.5), heading=1.0)
        assert me.character_id > 0
        spawned = None
        while spawned is None:
            f = game.next_frame(timeout=5)
            spawned = next((e for e in f.events if e.kind == "SPAWNED"), None)
        assert spawned.character_id == me.character_id and spawned.tick == me.spawn_tick
        with pytest.raises(KinedynError) as info:  # a failed command; the stream goes on
            game.apply_impulse(me.character_id, "wing", (1.0, 0.0, 0.0))
        assert info.value.code == grpc.StatusCode.INVALID_ARGUMENT and info.value.rpc == "Play.apply_impulse"
        assert "segment" in info.value.message
        tick = game.apply_impulse(me.character_id, "head", (0.0, 0.0, 12.0))
        f = game.next_frame(timeout=5)
        while f.tick < tick:
            f = game.next_frame(timeout=5)
        assert f.tick == tick and [e.kind for e in f.events] == ["IMPULSE_RECEIVED"]
        assert f.pose_of(me.character_id)[1].shape == (SEGMENTS, 4)
        decision = game.request_action(me.character_id, "squat", "CONNECT", "IMMEDIATE")
        assert decision.accepted or decision.reason
    client.close_world(w)


# ---- the CLI -------------------------------------------------------------------------------


def cli(*args):
    """The `kinedyn` CLI in this process (its real main()); returns (exit code, stdout, stderr)."""
    import contextlib
    import io

    from kinedyn.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main([str(a) for a in args])
    return code, out.getvalue(), err.getvalue()


def test_cli_spawn_act_push_load(server, tmp_path):
    base = ["client", "--server", server.address, "--session", tmp_path / "session.json"]
    spawned = json.loads(cli(*base, "spawn", "--position", "0.5,1")[1])
    cid, world = spawned["character"], spawned["world"]
    again = json.loads(cli(*base, "spawn", "--position=-0.5,1", "--heading", "3.14")[1])
    assert again["world"] == world  # the stored session and its world are reused
    code, out, _ = cli(*base, "act", cid, "kick", "--timing", "IMMEDIATE", "--retry")
    decision = json.loads(out)
    assert code == 0 and decision["accepted"] and decision["start_tick"] > 0
    # The moonwalk is no action: a clear error (status and the server's message), exit 2.
    code, _, err = cli(*base, "act", cid, "moonwalk")
    assert code == 2 and "NOT_FOUND" in err and "moonwalk" in err
    pushed = json.loads(cli(*base, "push", cid, "--impulse=0,0,-20")[1])
    assert pushed["tick"] > 0
    loaded = json.loads(cli(*base, "load", cid, "--hand", "left", "--mass", "2")[1])
    assert loaded["mass"] == 2.0
    code, _, err = cli(*base, "push", cid, "--segment", "tail", "--impulse", "1,0,0")
    assert code == 2 and "INVALID_ARGUMENT" in err and "segment" in err
    # The real entry point too (a fresh process reusing the stored session).
    again = run_cli(*base, "push", cid, "--impulse", "1,0,0")
    assert json.loads(again.stdout)["impulse"] == [1.0, 0.0, 0.0]


def test_cli_record_render_watch(server, tmp_path):
    base = ["client", "--server", server.address, "--session", tmp_path / "session.json"]
    c = connect(server.address)
    world = c.create_world("rec").world_id
    ids = [c.spawn(world, (x, 0.0, 0.0)).character_id for x in (-0.5, 0.5)]
    rec = tmp_path / "rec.kdframes"
    assert cli(*base, "record", "--world", world, "--out", rec, "--frames", "12")[0] == 0
    frames = list(read_frames(rec))
    assert len(frames) == 12 and frames[-1].tick == frames[0].tick + 11
    assert frames[-1].poses["humanoid"].ids.tolist() == sorted(ids)
    gif = tmp_path / "rec.gif"
    code, out, _ = cli("render", rec, "--out", gif)
    assert code == 0 and "12 frames" in out and Image.open(gif).n_frames == 12
    import threading

    later = threading.Timer(0.4, c.apply_impulse, (ids[0], "head", (5.0, 0.0, 0.0)))
    later.start()
    code, out, _ = cli(*base, "watch", "--world", world, "--seconds", "1.2")
    later.join()
    assert code == 0 and "characters 2" in out and " p99 " in out
    assert f"character {ids[0]} IMPULSE_RECEIVED on head vector (5, 0, 0)" in out, out
    c.close()


# ---- scripted fights -----------------------------------------------------------------------


def test_a_short_scripted_fight_writes_events_frames_and_its_gif(server, tmp_path):
    script = fight.parse_script(
        {
            "name": "short",
            "duration": 1.2,
            "characters": [
                {"name": "red", "position": [0, 0]},
                {"name": "blue", "position": [0, 0.8], "heading_deg": 180},
            ],
            "timeline": [
                {"at": 0.1, "character": "red", "action": "punch", "transition": "BLEND",
                 "timing": "IMMEDIATE", "retry": True},
                {"at": 0.4, "character": "blue", "impulse": [0, 0, 30], "segment": "chest"},
                {"at": 0.5, "character": "blue", "impulse": [0, 0, 1], "segment": "wing"},
                # From still, a walk cannot be blended (its first frame lifts the left foot, 3.4.2):
                # the server's reason is reported and the script retries with CONNECT.
                {"at": 0.6, "character": "blue", "action": "deepmimic_walk", "transition": "BLEND",
                 "timing": "AFTER_CURRENT", "retry": True},
            ],
        }
    )  # fmt: skip
    printed = []
    result = fight.run_fight(script, server.address, tmp_path, echo=printed.append)
    lines = [json.loads(x) for x in (tmp_path / "events.jsonl").read_text().splitlines()]
    kinds = [(r["source"], r["kind"]) for r in lines]
    assert kinds.count(("server", "SPAWNED")) == 2
    assert ("server", "IMPULSE_RECEIVED") in kinds
    hit = next(r for r in lines if r["kind"] == "IMPULSE_RECEIVED")
    assert hit["name"] == "blue" and hit["vector"] == [0.0, 0.0, 30.0]
    requests = [r for r in lines if r["kind"] == "ACTION_REQUEST"]
    assert [(r["name"], r["action"], r["transition"], r["accepted"]) for r in requests] == [
        ("red", "punch", "BLEND", True),
        ("blue", "deepmimic_walk", "BLEND", False),
        ("blue", "deepmimic_walk", "CONNECT", True),
    ]
    assert requests[1]["reason"].startswith("constraint_mismatch") and "left_foot" in requests[1]["reason"]
    started = [r for r in lines if r["kind"] == "ACTION_STARTED" and r["name"] == "red"]
    assert [(r["action"], r["tick"]) for r in started] == [("punch", requests[0]["start_tick"])]
    assert any("deepmimic_walk (BLEND) REJECTED: constraint_mismatch" in p for p in printed)
    failed = next(r for r in lines if r["kind"] == "COMMAND_FAILED")
    assert failed["status"] == "INVALID_ARGUMENT" and "wing" in failed["detail"]
    assert any("IMPULSE_RECEIVED" in p for p in printed)
    assert result.frames >= 36 and (tmp_path / "frames.kdframes").stat().st_size > 0
    gif = Image.open(tmp_path / "fight.gif")
    assert gif.n_frames >= 18 and gif.size == (400, 400)
    gif.seek(gif.n_frames - 1)
    img = np.asarray(gif.convert("RGB")).astype(int)
    red_fighter = np.all(img > 215, axis=-1).sum()  # the first character: white
    blue_fighter = ((img[..., 2] > 200) & (img[..., 0] < 170) & (img[..., 1] > 150)).sum()
    assert red_fighter > 300 and blue_fighter > 300, (red_fighter, blue_fighter)


def test_shipped_fight_scripts_parse():
    names = sorted(p.stem for p in fight_scripts())
    assert names == ["kick_exchange", "punch_fall", "punch_step"]
    for p in fight_scripts():
        s = fight.load_script(p)
        # Short enough for make demo; kick_exchange plays two 3.6 s kicks one after the other.
        assert len(s.characters) == 2 and s.timeline and s.duration <= 10
    with pytest.raises(fight.ScriptError, match=r"timeline\[0\].character: 'green' is not one of"):
        fight.parse_script({"characters": [{"name": "red"}], "timeline": [{"at": 0, "character": "green",
                                                                            "action": "x"}]})  # fmt: skip


def fight_scripts():
    from kinedyn.cli_fight import SCRIPTS

    return sorted(SCRIPTS.glob("*.yaml"))


# ---- the load test -------------------------------------------------------------------------


def test_a_short_load_test_writes_a_well_formed_report(server, tmp_path):
    # Subscriber 0 in this process, subscriber 1 in a process of its own.
    report = loadtest.run_loadtest(server.address, 24, 2, 1.5, skirts=4, out=tmp_path, command_rate=3.0,
                                   progress=False)  # fmt: skip
    on_disk = json.loads((tmp_path / "report.json").read_text())
    assert on_disk == json.loads(json.dumps(report))
    assert list(on_disk) == [
        "characters", "skirts", "subscribers", "seconds", "tick_ms", "frames_received", "frames_dropped",
        "bytes_per_character_frame", "command_latency_ms", "errors",
    ]  # fmt: skip
    assert (on_disk["characters"], on_disk["subscribers"], on_disk["seconds"]) == (24, 2, 1.5)
    assert 0 <= on_disk["skirts"] <= 4
    t = on_disk["tick_ms"]
    assert 0 < t["p50"] <= t["p99"] <= t["max"]
    assert on_disk["frames_received"] >= 2 * 40  # 2 subscribers, >= 2 s at 30 Hz, minus slack
    # 78 bytes of quantized pose and a one-byte id delta per character, plus the block header.
    assert 79 <= on_disk["bytes_per_character_frame"] <= 81
    lat = on_disk["command_latency_ms"]
    assert 0 < lat["p50"] <= lat["p99"] < 1000
    assert set(on_disk["errors"]) == {"total", "by_message"}
    assert Image.open(tmp_path / "report.png").size == (1100, 420)
