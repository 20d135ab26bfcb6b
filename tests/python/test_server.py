"""The animation server end to end: the real `kinedyn-server` binary on an ephemeral loopback
port, driven through the generated kinedyn.v1 stubs (issue 7's tests).

Every RPC, ownership, each error case, limits, a client killed mid-stream, SIGTERM during
streaming, health, reflection, TLS and the shared secret.  A subscriber that stops reading, and
the other faults on the network, are in test_faults.py.
"""

import math
import os
import pathlib
import re
import shutil
import signal
import struct
import subprocess
import sys
import threading
import time

import grpc
import numpy as np
import pytest
from grpc_health.v1 import health_pb2, health_pb2_grpc
from grpc_reflection.v1alpha import reflection_pb2, reflection_pb2_grpc

from conftest import MOCAP, REPO
from kinedyn._proto.v1 import (
    actions_pb2,
    animation_pb2_grpc,
    common_pb2,
    forces_pb2,
    frames_pb2,
    play_pb2,
    session_pb2,
    stats_pb2,
    worlds_pb2,
)

SEGMENTS = 18  # data/models/humanoid.json
TICK_HZ = 30.0


def server_binary() -> pathlib.Path:
    if os.environ.get("KINEDYN_SERVER_BIN"):
        return pathlib.Path(os.environ["KINEDYN_SERVER_BIN"])
    build = pathlib.Path(os.environ.get("KINEDYN_BUILD_DIR", REPO / "build"))
    if not build.is_absolute():
        build = REPO / build
    return build / "kinedyn-server"


class Server:
    """A kinedyn-server process on 127.0.0.1:<ephemeral>, its stderr log collected."""

    def __init__(self, *flags, data_dir):
        binary = server_binary()
        if not binary.exists():
            pytest.fail(f"{binary} not built (run `make build`, or set KINEDYN_BUILD_DIR)")
        self.proc = subprocess.Popen(
            [str(binary), "--listen", "127.0.0.1:0", "--data-dir", str(data_dir), *map(str, flags)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        first = self.proc.stdout.readline()
        m = re.fullmatch(r"listening on (127\.0\.0\.1:(\d+))\n", first)
        if not m:
            self.proc.kill()
            raise AssertionError(f"unexpected first line {first!r}; stderr: {self.proc.stderr.read()}")
        self.address = m.group(1)
        self.port = int(m.group(2))
        self.log_lines = []
        self._reader = threading.Thread(target=self._read_log, daemon=True)
        self._reader.start()
        self.channel = grpc.insecure_channel(self.address)
        self.stub = animation_pb2_grpc.AnimationStub(self.channel)

    def _read_log(self):
        for line in self.proc.stderr:
            self.log_lines.append(line.rstrip("\n"))

    def log_events(self, event):
        return [line for line in self.log_lines if f" event={event}" in line]

    def stop(self):
        self.channel.close()
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._reader.join(timeout=5)


def metadata(token):
    return (("authorization", f"Bearer {token}"),)


class Client:
    """One session on a server: `call(name, request)` adds the bearer token."""

    def __init__(self, server, name="test-client", secret=""):
        self.server = server
        self.stub = server.stub
        resp = self.stub.OpenSession(session_pb2.OpenSessionRequest(client_name=name, secret=secret))
        self.token = resp.token
        self.session_id = resp.session_id
        self.limits = resp.limits
        self.md = metadata(self.token)

    def call(self, rpc, request, timeout=10, **kw):
        return getattr(self.stub, rpc)(request, metadata=self.md, timeout=timeout, **kw)

    def world(self, name="arena", **kw):
        return self.call("CreateWorld", worlds_pb2.CreateWorldRequest(name=name, **kw)).world.world_id

    def spawn(self, world_id, x=0.0, z=0.0, heading=0.0, model="humanoid", garment=""):
        req = worlds_pb2.SpawnRequest(
            world_id=world_id,
            model=model,
            position=common_pb2.Vec3(x=x, y=0.0, z=z),
            heading=heading,
            garment=garment,
        )
        return self.call("Spawn", req)

    def stream(
        self,
        world_id,
        encoding=common_pb2.POSE_ENCODING_QUANTIZED,
        ids=(),
        diagnostics=False,
        cloth=common_pb2.CLOTH_DETAIL_NONE,
        **kw,
    ):
        sub = frames_pb2.Subscription(
            character_ids=list(ids), pose_encoding=encoding, diagnostics=diagnostics, cloth=cloth
        )
        req = frames_pb2.StreamFramesRequest(world_id=world_id, subscription=sub)
        return self.stub.StreamFrames(req, metadata=self.md, **kw)

    def stats(self, world_id=0):
        return self.call("GetStats", stats_pb2.GetStatsRequest(world_id=world_id))


def status_of(fn, *args, **kw):
    """The gRPC status code and details an RPC fails with."""
    with pytest.raises(grpc.RpcError) as info:
        fn(*args, **kw)
    return info.value.code(), info.value.details()


def wait_for(predicate, timeout=10.0, step=0.05):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(step)
    return predicate()


def frame_for_tick(frames, tick, limit=200):
    for _ in range(limit):
        f = next(frames)
        if f.tick >= tick:
            return f
    raise AssertionError(f"no frame for tick {tick}")


# ---- decoding the pose layouts of frames.proto ---------------------------------------------


def ids_of(block):
    return np.cumsum(np.array(block.character_id_deltas, dtype=np.int64)).tolist()


def decode_full(block):
    rec = 3 + 4 * block.segment_count
    a = np.frombuffer(block.data, dtype="<f4").reshape(-1, rec)
    return a[:, :3].astype(np.float64), a[:, 3:].reshape(len(a), block.segment_count, 4).astype(np.float64)


def dequantize_quaternion(bits):
    largest = bits >> 30
    rest = [((bits >> s) & 1023) / 1023 * 2 - 1 for s in (20, 10, 0)]
    rest = [c * math.sqrt(0.5) for c in rest]
    big = math.sqrt(max(0.0, 1.0 - sum(c * c for c in rest)))
    q = rest[:largest] + [big] + rest[largest:]
    return np.array(q)


def decode_quantized(block):
    rec = 6 + 4 * block.segment_count
    raw = block.data
    n = len(raw) // rec
    assert n * rec == len(raw)
    b = block.position_bound
    pos, rot = np.zeros((n, 3)), np.zeros((n, block.segment_count, 4))
    for i in range(n):
        chunk = raw[i * rec : (i + 1) * rec]
        q = struct.unpack("<3H", chunk[:6])
        pos[i] = [-b + 2 * b * v / 65535 for v in q]
        words = struct.unpack(f"<{block.segment_count}I", chunk[6:])
        rot[i] = [dequantize_quaternion(w) for w in words]
    return pos, rot


def same_rotation(q1, q2, tol):
    return min(np.abs(q1 - q2).max(), np.abs(q1 + q2).max()) <= tol


# ---- fixtures ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory):
    """A data directory: the shipped models, one shipped clip, the still action (where every
    character's synthesizer starts) and one more shipped keyframed action."""
    d = tmp_path_factory.mktemp("server_data")
    shutil.copytree(REPO / "data" / "models", d / "models")
    (d / "clips").mkdir()
    shutil.copy(REPO / "data" / "clips" / "games105_idle.clip.json", d / "clips")
    (d / "actions").mkdir()
    shutil.copy(REPO / "data" / "actions" / "squat.json", d / "actions")
    shutil.copy(REPO / "data" / "actions" / "still.json", d / "actions")
    return d


@pytest.fixture(scope="module")
def server(data_dir):
    s = Server("--max-characters", 400, "--subscriber-queue", 4, data_dir=data_dir)
    yield s
    s.stop()


@pytest.fixture
def client(server):
    return Client(server)


# ---- the process ---------------------------------------------------------------------------


def test_prints_the_ephemeral_port_and_logs_structured_lines(server):
    assert server.port > 0
    assert wait_for(lambda: server.log_events("server_started"))
    line = server.log_events("server_started")[0]
    assert re.match(r"^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z level=info event=server_started ", line)
    assert f"listen=127.0.0.1:{server.port}" in line and "tick_hz=30" in line


def test_bad_command_line_is_a_clear_error(data_dir):
    for args, expected in [
        (["--tick-hz", "fast"], "--tick-hz: 'fast' is not a number"),
        (["--threads", "0"], "--threads: 0 is outside [1, 256]"),
        (["--bogus", "1"], "unknown flag --bogus"),
        (["--tls-cert", "x.pem"], "--tls-cert and --tls-key: give both or neither"),
        (["--auth-secret-file", str(data_dir / "missing")], "--auth-secret-file: cannot read"),
    ]:
        proc = subprocess.run([str(server_binary()), *args], capture_output=True, text=True, timeout=10)
        assert proc.returncode == 2, args
        assert proc.stderr.startswith("kinedyn-server: error: ") and expected in proc.stderr, proc.stderr


def test_health_and_reflection_answer(server):
    health = health_pb2_grpc.HealthStub(server.channel)
    for service in ("", "kinedyn.v1.Animation"):
        resp = health.Check(health_pb2.HealthCheckRequest(service=service), timeout=5)
        assert resp.status == health_pb2.HealthCheckResponse.SERVING
    refl = reflection_pb2_grpc.ServerReflectionStub(server.channel)
    responses = refl.ServerReflectionInfo(
        iter([reflection_pb2.ServerReflectionRequest(list_services="")]), timeout=5
    )
    names = {s.name for r in responses for s in r.list_services_response.service}
    assert {"kinedyn.v1.Animation", "grpc.health.v1.Health"} <= names
    # The descriptors are served too: a reflection client can build requests without stubs.
    req = reflection_pb2.ServerReflectionRequest(file_containing_symbol="kinedyn.v1.Animation")
    resp = next(refl.ServerReflectionInfo(iter([req]), timeout=5))
    assert resp.file_descriptor_response.file_descriptor_proto


# ---- every RPC -----------------------------------------------------------------------------


def test_sessions_worlds_and_characters(server):
    c = Client(server, "lifecycle")
    assert len(c.token) == 32 and c.limits.max_characters_per_world == 400
    created = c.call(
        "CreateWorld", worlds_pb2.CreateWorldRequest(name="room-1", max_characters=10, half_extent=20)
    )
    w = created.world
    assert (w.name, w.max_characters, w.half_extent, w.tick_hz, w.owned) == ("room-1", 10, 20.0, 30.0, True)
    spawned = c.spawn(w.world_id, 1.5, -2.0, heading=0.5)
    assert spawned.character_id > 0 and spawned.spawn_tick >= 1
    listed = {x.world_id: x for x in c.call("ListWorlds", worlds_pb2.ListWorldsRequest()).worlds}
    assert listed[w.world_id].characters == 1
    assert wait_for(lambda: c.stats(w.world_id).worlds[0].characters == 1)
    gone = c.call("Despawn", worlds_pb2.DespawnRequest(character_id=spawned.character_id))
    assert gone.tick > spawned.spawn_tick
    assert wait_for(lambda: c.stats(w.world_id).worlds[0].characters == 0)
    c.spawn(w.world_id)
    closed = c.call("CloseWorld", worlds_pb2.CloseWorldRequest(world_id=w.world_id))
    assert closed.characters_despawned == 1
    assert w.world_id not in {x.world_id for x in c.call("ListWorlds", worlds_pb2.ListWorldsRequest()).worlds}
    # CloseSession forgets the token and takes the session's worlds and characters with it.
    w2 = c.world("room-2")
    c.spawn(w2)
    c.spawn(w2, 1.0)
    bye = c.call("CloseSession", session_pb2.CloseSessionRequest())
    assert (bye.characters_despawned, bye.worlds_closed) == (2, 1)
    code, details = status_of(c.call, "ListWorlds", worlds_pb2.ListWorldsRequest())
    assert code == grpc.StatusCode.UNAUTHENTICATED and "unknown or closed session" in details


def test_list_actions_names_the_shipped_files(client):
    actions = client.call("ListActions", actions_pb2.ListActionsRequest()).actions
    assert [(a.name, a.source) for a in actions] == [
        ("games105_idle", "clips"),
        ("squat", "actions"),
        ("still", "actions"),
    ]


def request(client, cid, action, transition, timing):
    return client.call(
        "RequestAction",
        actions_pb2.RequestActionRequest(
            character_id=cid, action=action, transition=transition, timing=timing
        ),
    )


def test_request_action_is_judged_by_the_synthesizer(client):
    """Every character starts in the still posture; the synthesizer's rules (3.4.2, 3.4.3) judge
    a request at once from the state its last tick published, with the tick it starts at, and
    ACTION_STARTED follows at that tick.  A prediction also sees the requests accepted before it
    that the tick has not applied yet."""
    w = client.world()
    cid = client.spawn(w).character_id
    frames = client.stream(w, common_pb2.POSE_ENCODING_NONE)
    events = []

    def next_frame():
        f = next(frames)
        events.extend(e for e in f.events if e.character_id == cid)
        return f

    next_frame()
    next_frame()
    resp = request(client, cid, "squat", common_pb2.TRANSITION_BLEND, common_pb2.TIMING_IMMEDIATE)
    assert resp.accepted and resp.reason == "" and resp.start_tick >= 1
    started = resp.start_tick
    while next_frame().tick < started:
        pass
    # Queued behind the squat (3 s): starts where its terminal phase begins, 2.7 s = 81 ticks on.
    resp = request(client, cid, "games105_idle", common_pb2.TRANSITION_BLEND, common_pb2.TIMING_AFTER_CURRENT)
    assert resp.accepted and abs(resp.start_tick - started - 81) <= 1, (resp, started)
    # The queue behind the current action holds four: the fifth is a normal rejection with a
    # machine-readable reason.
    # Sent back to back, faster than the tick: each prediction sees the ones accepted before it.
    for _ in range(3):
        assert request(
            client, cid, "squat", common_pb2.TRANSITION_CONNECT, common_pb2.TIMING_AFTER_CURRENT
        ).accepted
    resp = request(client, cid, "squat", common_pb2.TRANSITION_BLEND, common_pb2.TIMING_AFTER_CURRENT)
    assert not resp.accepted and resp.reason.startswith("queue_full: "), resp.reason
    starts = [(e.action, e.tick) for e in events if e.kind == frames_pb2.EVENT_KIND_ACTION_STARTED]
    assert ("squat", started) in starts, starts
    assert not [e for e in events if e.kind == frames_pb2.EVENT_KIND_ACTION_REJECTED]
    code, details = status_of(
        client.call,
        "RequestAction",
        actions_pb2.RequestActionRequest(
            character_id=cid, action="moonwalk", transition=1, timing=common_pb2.TIMING_AFTER_CURRENT
        ),
    )
    assert code == grpc.StatusCode.NOT_FOUND and "action: no action 'moonwalk'" in details
    frames.cancel()


def test_upload_clip_imports_a_bvh_into_a_new_action(server):
    c = Client(server, "uploader")
    bvh = (MOCAP / "games105" / "walkF.bvh").read_bytes()
    resp = c.call("UploadClip", actions_pb2.UploadClipRequest(name="walk2", bvh=bvh), timeout=60)
    assert (resp.action.name, resp.action.source) == ("walk2", "upload")
    # walkF.bvh: 60 Hz for 5.3 s, resampled to 30 Hz by the importer.
    assert resp.frames == round(resp.t_total * 30) + 1 and resp.t_total > 1.0
    assert 0 < resp.t_init <= resp.t_total / 3 and 0 < resp.t_term <= resp.t_total / 3
    assert '"unit"' in resp.import_report
    names = {a.name: a.source for a in c.call("ListActions", actions_pb2.ListActionsRequest()).actions}
    assert names["walk2"] == "upload"
    code, details = status_of(c.call, "UploadClip", actions_pb2.UploadClipRequest(name="walk2", bvh=bvh))
    assert code == grpc.StatusCode.ALREADY_EXISTS and details == "name: an action 'walk2' exists (upload)"
    code, _ = status_of(c.call, "UploadClip", actions_pb2.UploadClipRequest(name="squat", bvh=bvh))
    assert code == grpc.StatusCode.ALREADY_EXISTS
    # The uploaded action is requestable like any other: the walk starts with a foot off
    # the ground, so it cannot be blended after still (3.4.2) but can be connected (3.4.3).
    w = c.world()
    cid = c.spawn(w).character_id
    req = actions_pb2.RequestActionRequest(character_id=cid, action="walk2", transition=1, timing=1)
    resp = c.call("RequestAction", req)
    assert not resp.accepted and resp.reason.startswith("constraint_mismatch: "), resp.reason
    assert "_foot is supporting at the end of still" in resp.reason
    req = actions_pb2.RequestActionRequest(character_id=cid, action="walk2", transition=2, timing=1)
    assert c.call("RequestAction", req).accepted


def test_upload_clip_errors_name_the_line(client):
    bvh = (MOCAP / "games105" / "walkF.bvh").read_bytes()
    broken = bvh.replace(b"Frame Time:", b"Frame Tim:")
    code, details = status_of(
        client.call, "UploadClip", actions_pb2.UploadClipRequest(name="bad", bvh=broken)
    )
    assert code == grpc.StatusCode.INVALID_ARGUMENT
    assert re.match(r"bvh: bad\.bvh:\d+: ", details), details
    truncated = bvh[: len(bvh) // 2]
    code, details = status_of(
        client.call, "UploadClip", actions_pb2.UploadClipRequest(name="cut", bvh=truncated)
    )
    assert code == grpc.StatusCode.INVALID_ARGUMENT and details.startswith("bvh: cut.bvh:"), details
    code, details = status_of(client.call, "UploadClip", actions_pb2.UploadClipRequest(name="", bvh=bvh))
    assert code == grpc.StatusCode.INVALID_ARGUMENT and details == "name: empty"
    opts = actions_pb2.ClipOptions(scale=float("nan"))
    code, details = status_of(
        client.call, "UploadClip", actions_pb2.UploadClipRequest(name="x", bvh=bvh, options=opts)
    )
    assert code == grpc.StatusCode.INVALID_ARGUMENT and details.startswith("options.scale:")
    opts = actions_pb2.ClipOptions(map="no_such_map")
    code, details = status_of(
        client.call, "UploadClip", actions_pb2.UploadClipRequest(name="y", bvh=bvh, options=opts)
    )
    assert code == grpc.StatusCode.INVALID_ARGUMENT and "no_such_map" in details, details
    assert "kinedyn-upload-" not in details  # the temporary file's path stays private


def test_inputs_are_applied_at_the_next_tick_and_reported_in_that_frame(client):
    w = client.world()

    def three_inputs(x):
        """An impulse, a force and a load sent back to back to a new character."""
        cid = client.spawn(w, x, 3.0).character_id
        frames = client.stream(w, ids=[cid], diagnostics=True)
        next(frames)
        hit = client.call(
            "ApplyImpulse",
            forces_pb2.ApplyImpulseRequest(
                character_id=cid,
                segment="head",
                point=common_pb2.Vec3(x=0.0, y=0.1, z=0.05),
                impulse=common_pb2.Vec3(x=0.0, y=0.0, z=-25.0),
            ),
        )
        push = client.call(
            "ApplyForce",
            forces_pb2.ApplyForceRequest(
                character_id=cid, segment="chest", force=common_pb2.Vec3(x=40.0, y=0.0, z=0.0), duration=0.1
            ),
        )
        load = client.call(
            "AttachLoad", forces_pb2.AttachLoadRequest(character_id=cid, hand=common_pb2.HAND_LEFT, mass=3.5)
        )
        return cid, frames, hit, push, load

    # Three RPCs can straddle a tick boundary on a loaded machine: then try a fresh character.
    for attempt in range(5):
        cid, frames, hit, push, load = three_inputs(2.0 + 1.5 * attempt)
        if hit.tick == push.tick == load.tick:
            break
        frames.cancel()
    assert hit.tick == push.tick == load.tick  # all queued for the same next tick
    f = frame_for_tick(frames, hit.tick)
    assert f.tick == hit.tick  # the command shows up exactly at the tick it was given
    kinds = [e.kind for e in f.events if e.character_id == cid]
    assert kinds == [
        frames_pb2.EVENT_KIND_IMPULSE_RECEIVED,
        frames_pb2.EVENT_KIND_FORCE_STARTED,
        frames_pb2.EVENT_KIND_LOAD_ATTACHED,
    ]
    impulse = f.events[0]
    assert impulse.segment == "head" and impulse.tick == hit.tick
    assert (impulse.vector.z, impulse.point.y) == (-25.0, 0.1)
    assert f.events[2].hand == common_pb2.HAND_LEFT and f.events[2].value == 3.5
    diag = f.diagnostics[0]
    assert diag.character_id == cid and diag.left_hand_load == 3.5 and diag.active_forces == 1
    # The centre of mass of the standing humanoid is above its ground point.
    assert abs(diag.center_of_mass.x - (2.0 + 1.5 * attempt)) < 0.05
    assert abs(diag.center_of_mass.z - 3.0) < 0.1
    assert 0.8 < diag.center_of_mass.y < 1.2
    # 0.1 s at 30 Hz: the force acts for three ticks.
    ended = None
    while ended is None:
        f = next(frames)
        ended = next((e for e in f.events if e.kind == frames_pb2.EVENT_KIND_FORCE_ENDED), None)
    assert ended.tick == push.tick + 2 and ended.vector.x == 40.0
    released = client.call(
        "ReleaseLoad", forces_pb2.ReleaseLoadRequest(character_id=cid, hand=common_pb2.HAND_LEFT)
    )
    assert released.mass == 3.5
    f = frame_for_tick(frames, released.tick)
    assert [e.kind for e in f.events] == [frames_pb2.EVENT_KIND_LOAD_RELEASED]
    frames.cancel()


def test_full_and_quantized_poses_agree_and_fit_80_bytes(client):
    w = client.world(half_extent=50)
    spots = [(-30.0 + 0.6 * i, 0.0, 7.0 - 0.25 * i, 0.3 * i) for i in range(100)]
    ids = [client.spawn(w, x, z, heading=h).character_id for x, _, z, h in spots]
    full = client.stream(w, common_pb2.POSE_ENCODING_FULL)
    quant = client.stream(w, common_pb2.POSE_ENCODING_QUANTIZED)
    f_full = next(full)
    while len(f_full.poses) == 0 or len(ids_of(f_full.poses[0])) < len(ids) or f_full.events:
        f_full = next(full)  # a steady frame: everyone spawned, no events
    f_quant = frame_for_tick(quant, f_full.tick)
    while f_quant.tick < f_full.tick:
        f_quant = next(quant)
    if f_quant.tick > f_full.tick:
        f_full = frame_for_tick(full, f_quant.tick)
    assert f_full.tick == f_quant.tick
    bf, bq = f_full.poses[0], f_quant.poses[0]
    assert (bf.model, bf.segment_count, bq.segment_count) == ("humanoid", SEGMENTS, SEGMENTS)
    assert ids_of(bf) == ids_of(bq) == sorted(ids)
    pf, rf = decode_full(bf)
    pq, rq = decode_quantized(bq)
    standing = pf[0, 1]
    for k, (x, _, z, h) in enumerate(spots):
        assert np.allclose(pf[k], [x, standing, z], atol=1e-5)
        # The root turns by the heading about +Y; the joints are at rest.
        assert same_rotation(rf[k, 0], np.array([math.cos(h / 2), 0.0, math.sin(h / 2), 0.0]), 1e-6)
        assert same_rotation(rf[k, 1], np.array([1.0, 0.0, 0.0, 0.0]), 1e-7)
    assert np.abs(pq - pf).max() <= 2 * 50.0 / 65535
    for k in range(len(ids)):
        for s in range(SEGMENTS):
            assert same_rotation(rq[k, s], rf[k, s], 1.5e-3)
    assert len(bq.data) == len(ids) * (6 + 4 * SEGMENTS)
    # 79 bytes a character (1 id delta + 78 pose) plus ~45 bytes of frame header.
    per_character = len(f_quant.SerializeToString()) / len(ids)
    assert per_character <= 80.0, per_character
    full.cancel()
    quant.cancel()


def test_subscribers_of_one_kind_share_one_encoding(client):
    w = client.world()
    for i in range(3):
        client.spawn(w, float(i))
    a = client.stream(w)
    b = client.stream(w)
    other = client.stream(w, common_pb2.POSE_ENCODING_NONE)
    fa = next(a)
    fb = frame_for_tick(b, fa.tick + 1)
    fa = frame_for_tick(a, fb.tick)
    assert fa.tick == fb.tick and fa.SerializeToString() == fb.SerializeToString()
    fo = frame_for_tick(other, fa.tick)
    assert len(fo.poses) == 0
    stats = client.stats(w).worlds[0]
    assert stats.subscribers == 3 and stats.subscription_kinds == 2
    # Two kinds per tick are encoded, however many subscribers there are.
    assert stats.frames_encoded <= 2 * stats.tick + 2
    assert stats.frames_sent > stats.frames_encoded
    for s in (a, b, other):
        s.cancel()
    assert wait_for(lambda: client.stats(w).worlds[0].subscribers == 0)


def test_stream_of_listed_characters_only(client):
    w = client.world()
    one = client.spawn(w, 1.0).character_id
    client.spawn(w, 2.0)
    s = client.stream(w, common_pb2.POSE_ENCODING_FULL, ids=[one])
    f = next(s)
    while not f.poses:
        f = next(s)
    assert ids_of(f.poses[0]) == [one]
    s.cancel()
    code, details = status_of(lambda: next(client.stream(w, ids=[999999])))
    assert code == grpc.StatusCode.NOT_FOUND and "subscription.character_ids: no character 999999" in details


def test_close_world_ends_its_streams_with_ok(client):
    w = client.world()
    client.spawn(w)
    s = client.stream(w)
    next(s)
    closed = client.call("CloseWorld", worlds_pb2.CloseWorldRequest(world_id=w))
    assert closed.subscribers_ended == 1
    rest = list(s)  # ends without an error
    assert len(rest) <= 4
    assert s.code() == grpc.StatusCode.OK


def test_play_stream_commands_and_frames(client):
    w = client.world()
    requests = []
    cond = threading.Condition()

    def outgoing():
        sent = 0
        while True:
            with cond:
                cond.wait_for(lambda n=sent: len(requests) > n)
                req = requests[sent]
            sent += 1
            if req is None:
                return
            yield req

    def send(req):
        with cond:
            requests.append(req)
            cond.notify_all()

    sub = frames_pb2.Subscription(pose_encoding=common_pb2.POSE_ENCODING_QUANTIZED)
    send(play_pb2.PlayRequest(join=play_pb2.PlayJoin(world_id=w, subscription=sub)))
    responses = client.stub.Play(outgoing(), metadata=client.md, timeout=20)
    spawn = worlds_pb2.SpawnRequest(model="humanoid", position=common_pb2.Vec3(x=1.0))
    send(play_pb2.PlayRequest(command=play_pb2.PlayCommand(request_id=7, spawn=spawn)))
    results, frames = {}, []
    for r in responses:
        if r.HasField("result"):
            results[r.result.request_id] = r.result
        else:
            frames.append(r.frame)
        if 7 in results:
            break
    assert results[7].code == 0 and results[7].spawn.character_id > 0
    cid = results[7].spawn.character_id
    bad = forces_pb2.ApplyImpulseRequest(
        character_id=cid, segment="head", impulse=common_pb2.Vec3(x=float("nan"))
    )
    good = forces_pb2.ApplyImpulseRequest(character_id=cid, segment="head", impulse=common_pb2.Vec3(x=5.0))
    send(play_pb2.PlayRequest(command=play_pb2.PlayCommand(request_id=8, apply_impulse=bad)))
    send(play_pb2.PlayRequest(command=play_pb2.PlayCommand(request_id=9, apply_impulse=good)))
    seen_impulse = None
    for r in responses:
        if r.HasField("result"):
            results[r.result.request_id] = r.result
        elif 9 in results:
            hits = [e for e in r.frame.events if e.kind == frames_pb2.EVENT_KIND_IMPULSE_RECEIVED]
            if hits:
                seen_impulse = r.frame
                break
    assert results[8].code == grpc.StatusCode.INVALID_ARGUMENT.value[0]
    assert results[8].message == "impulse: must be finite (got NaN or Inf)"
    assert results[9].code == 0
    assert seen_impulse.tick == results[9].apply_impulse.tick
    assert ids_of(seen_impulse.poses[0]) == [cid]
    send(None)
    responses.cancel()


def test_play_must_join_first(client):
    cmd = play_pb2.PlayRequest(command=play_pb2.PlayCommand(request_id=1))
    code, details = status_of(lambda: list(client.stub.Play(iter([cmd]), metadata=client.md, timeout=5)))
    assert code == grpc.StatusCode.INVALID_ARGUMENT and details == "Play: the first message must be join"


def test_get_stats_reports_ticks_and_traffic(client):
    w = client.world()
    client.spawn(w)
    s = client.stream(w)
    for _ in range(10):
        next(s)
    st = client.stats(w)
    ws = st.worlds[0]
    # A tick is timed when it ends, after its frame went out: the stats may be one tick behind
    # the frame just read (stats.proto, TickTime.ticks); seen in CI on a loaded machine.
    assert ws.tick >= 10 and ws.tick_time.ticks >= ws.tick - 1
    assert ws.tick_time.window == ws.tick_time.ticks  # fewer than the 1024-tick window
    # Ordered and real; over 10 ticks p99 is the maximum, which one preempted tick decides on a
    # loaded machine: the p50 is what says the tick fits its period.
    assert 0 < ws.tick_time.p50_ms <= ws.tick_time.p99_ms <= ws.tick_time.max_ms
    assert ws.tick_time.p50_ms < 1000.0 / TICK_HZ
    assert ws.frames_sent >= 10 and ws.bytes_sent > 10 * 78 and ws.commands_applied == 1
    assert ws.characters == 1 and ws.garments == 0
    total = client.stats()
    assert total.sessions >= 1 and total.threads >= 1 and total.uptime_s > 0
    assert total.characters >= 1 and total.tick_time.ticks >= ws.tick_time.ticks
    s.cancel()


# ---- ownership -----------------------------------------------------------------------------


def test_another_session_is_denied_but_may_watch(server):
    owner, other = Client(server, "owner"), Client(server, "intruder")
    w = owner.world("owned")
    cid = owner.spawn(w).character_id
    attempts = [
        ("Despawn", worlds_pb2.DespawnRequest(character_id=cid)),
        ("ApplyImpulse", forces_pb2.ApplyImpulseRequest(character_id=cid, segment="head")),
        ("ApplyForce", forces_pb2.ApplyForceRequest(character_id=cid, segment="head", duration=1.0)),
        ("AttachLoad", forces_pb2.AttachLoadRequest(character_id=cid, hand=common_pb2.HAND_RIGHT, mass=1.0)),
        ("ReleaseLoad", forces_pb2.ReleaseLoadRequest(character_id=cid, hand=common_pb2.HAND_RIGHT)),
        (
            "RequestAction",
            actions_pb2.RequestActionRequest(character_id=cid, action="squat", transition=1, timing=1),
        ),
        ("CloseWorld", worlds_pb2.CloseWorldRequest(world_id=w)),
    ]
    for rpc, req in attempts:
        code, details = status_of(other.call, rpc, req)
        assert code == grpc.StatusCode.PERMISSION_DENIED, rpc
        assert "belongs to another session" in details, (rpc, details)
    # A spectator reads the stream; the intruder may spawn its own character in the world.
    f = next(other.stream(w, common_pb2.POSE_ENCODING_FULL))
    assert f.world_id == w
    mine = other.spawn(w, 1.0).character_id
    code, _ = status_of(owner.call, "Despawn", worlds_pb2.DespawnRequest(character_id=mine))
    assert code == grpc.StatusCode.PERMISSION_DENIED
    assert [
        x.owned for x in other.call("ListWorlds", worlds_pb2.ListWorldsRequest()).worlds if x.world_id == w
    ] == [False]


# ---- errors --------------------------------------------------------------------------------


def test_unauthenticated_requests(server):
    req = worlds_pb2.ListWorldsRequest()
    code, details = status_of(server.stub.ListWorlds, req, timeout=5)
    assert code == grpc.StatusCode.UNAUTHENTICATED and details.startswith("authorization: missing")
    code, _ = status_of(server.stub.ListWorlds, req, metadata=metadata("0" * 32), timeout=5)
    assert code == grpc.StatusCode.UNAUTHENTICATED
    code, _ = status_of(server.stub.ListWorlds, req, metadata=(("authorization", "Basic abc"),), timeout=5)
    assert code == grpc.StatusCode.UNAUTHENTICATED
    code, details = status_of(
        lambda: next(server.stub.StreamFrames(frames_pb2.StreamFramesRequest(), timeout=5))
    )
    assert code == grpc.StatusCode.UNAUTHENTICATED


def test_invalid_arguments_name_the_field(client):
    w = client.world()
    cid = client.spawn(w).character_id
    nan, inf = float("nan"), float("inf")
    V = common_pb2.Vec3
    cases = [
        ("OpenSession", session_pb2.OpenSessionRequest(client_name=""), "client_name: empty"),
        ("CreateWorld", worlds_pb2.CreateWorldRequest(name=""), "name: empty"),
        ("CreateWorld", worlds_pb2.CreateWorldRequest(name="a b"), "name: 'a b' has characters outside"),
        ("CreateWorld", worlds_pb2.CreateWorldRequest(name="big", max_characters=100000), "max_characters:"),
        ("CreateWorld", worlds_pb2.CreateWorldRequest(name="x", half_extent=-5), "half_extent: must be in"),
        ("Spawn", worlds_pb2.SpawnRequest(world_id=w, model=""), "model: empty"),
        ("Spawn", worlds_pb2.SpawnRequest(world_id=w, model="../models/x"), "model: must not start with '.'"),
        (
            "Spawn",
            worlds_pb2.SpawnRequest(world_id=w, model="humanoid", position=V(x=nan)),
            "position: must be finite",
        ),
        (
            "Spawn",
            worlds_pb2.SpawnRequest(world_id=w, model="humanoid", position=V(x=1e4)),
            "outside the world's bounds",
        ),
        (
            "Spawn",
            worlds_pb2.SpawnRequest(world_id=w, model="humanoid", position=V(y=1.0)),
            "position.y: must be 0",
        ),
        (
            "Spawn",
            worlds_pb2.SpawnRequest(world_id=w, model="humanoid", heading=inf),
            "heading: must be finite",
        ),
        (
            "ApplyImpulse",
            forces_pb2.ApplyImpulseRequest(character_id=cid, segment="head", impulse=V(x=nan)),
            "impulse: must be finite (got NaN or Inf)",
        ),
        (
            "ApplyImpulse",
            forces_pb2.ApplyImpulseRequest(character_id=cid, segment="head", impulse=V(y=-inf)),
            "impulse: must be finite",
        ),
        (
            "ApplyImpulse",
            forces_pb2.ApplyImpulseRequest(character_id=cid, segment="head", impulse=V(z=5000.0)),
            "impulse: magnitude 5000 N·s exceeds the limit 1000 N·s",
        ),
        (
            "ApplyImpulse",
            forces_pb2.ApplyImpulseRequest(character_id=cid, segment="tail"),
            "segment: 'tail' is not a segment of model humanoid",
        ),
        ("ApplyImpulse", forces_pb2.ApplyImpulseRequest(character_id=cid, segment=""), "segment: empty"),
        (
            "ApplyImpulse",
            forces_pb2.ApplyImpulseRequest(character_id=cid, segment="head", point=V(y=3.0)),
            "point: magnitude 3 m exceeds the limit 1 m",
        ),
        (
            "ApplyForce",
            forces_pb2.ApplyForceRequest(character_id=cid, segment="head", force=V(x=1.0), duration=0.0),
            "duration: 0 s is outside (0, 10] s",
        ),
        (
            "ApplyForce",
            forces_pb2.ApplyForceRequest(character_id=cid, segment="head", force=V(x=1e9), duration=1.0),
            "force: magnitude",
        ),
        (
            "AttachLoad",
            forces_pb2.AttachLoadRequest(character_id=cid, hand=7, mass=1.0),
            "hand: unknown value 7",
        ),
        ("AttachLoad", forces_pb2.AttachLoadRequest(character_id=cid, mass=1.0), "hand: required"),
        (
            "AttachLoad",
            forces_pb2.AttachLoadRequest(character_id=cid, hand=common_pb2.HAND_RIGHT, mass=nan),
            "mass: must be finite",
        ),
        (
            "RequestAction",
            actions_pb2.RequestActionRequest(character_id=cid, action="squat", transition=9, timing=1),
            "transition: unknown value 9",
        ),
        (
            "RequestAction",
            actions_pb2.RequestActionRequest(character_id=cid, action="squat", transition=1),
            "timing: required",
        ),
        ("RequestAction", actions_pb2.RequestActionRequest(character_id=cid, action=""), "action: empty"),
    ]
    for rpc, req, expected in cases:
        if rpc == "OpenSession":
            code, details = status_of(client.stub.OpenSession, req, timeout=5)
        else:
            code, details = status_of(client.call, rpc, req)
        assert code == grpc.StatusCode.INVALID_ARGUMENT, (rpc, details)
        assert expected in details, (rpc, details)
    bad_sub = frames_pb2.StreamFramesRequest(world_id=w, subscription=frames_pb2.Subscription())
    code, details = status_of(lambda: next(client.stub.StreamFrames(bad_sub, metadata=client.md, timeout=5)))
    assert code == grpc.StatusCode.INVALID_ARGUMENT and details.startswith(
        "subscription.pose_encoding: required"
    )
    bad_sub.subscription.pose_encoding = 42
    code, details = status_of(lambda: next(client.stub.StreamFrames(bad_sub, metadata=client.md, timeout=5)))
    assert code == grpc.StatusCode.INVALID_ARGUMENT and "unknown value 42" in details
    # Nothing changed, the world still ticks.
    assert wait_for(lambda: client.stats(w).worlds[0].characters == 1)


def test_unknown_ids_are_not_found(client):
    w = client.world()
    cases = [
        ("CloseWorld", worlds_pb2.CloseWorldRequest(world_id=987654), "world_id: no world 987654"),
        ("Spawn", worlds_pb2.SpawnRequest(world_id=987654, model="humanoid"), "world_id: no world 987654"),
        (
            "Spawn",
            worlds_pb2.SpawnRequest(world_id=w, model="dragon"),
            "model: no model 'dragon' (available: humanoid)",
        ),
        ("Despawn", worlds_pb2.DespawnRequest(character_id=424242), "character_id: no character 424242"),
        (
            "ApplyImpulse",
            forces_pb2.ApplyImpulseRequest(character_id=424242, segment="head"),
            "no character 424242",
        ),
        ("GetStats", stats_pb2.GetStatsRequest(world_id=987654), "world_id: no world 987654"),
    ]
    for rpc, req, expected in cases:
        code, details = status_of(client.call, rpc, req)
        assert code == grpc.StatusCode.NOT_FOUND, (rpc, details)
        assert details == expected or expected in details, (rpc, details)
    code, _ = status_of(lambda: next(client.stream(987654)))
    assert code == grpc.StatusCode.NOT_FOUND


def test_preconditions_and_unimplemented(client):
    w = client.world()
    cid = client.spawn(w).character_id
    code, details = status_of(
        client.call,
        "ReleaseLoad",
        forces_pb2.ReleaseLoadRequest(character_id=cid, hand=common_pb2.HAND_RIGHT),
    )
    assert code == grpc.StatusCode.FAILED_PRECONDITION and details == "hand: HAND_RIGHT holds no load"
    client.call(
        "AttachLoad", forces_pb2.AttachLoadRequest(character_id=cid, hand=common_pb2.HAND_RIGHT, mass=2.0)
    )
    code, details = status_of(
        client.call,
        "AttachLoad",
        forces_pb2.AttachLoadRequest(character_id=cid, hand=common_pb2.HAND_RIGHT, mass=1.0),
    )
    assert code == grpc.StatusCode.FAILED_PRECONDITION and "release it first" in details
    tutu = worlds_pb2.SpawnRequest(world_id=w, model="humanoid", garment="tutu")
    code, details = status_of(client.call, "Spawn", tutu)
    assert code == grpc.StatusCode.NOT_FOUND and "garment: no garment 'tutu' (available: skirt" in details


def pose_of(frame, cid):
    """(root position, rotations) of one character in a FULL frame."""
    for block in frame.poses:
        ids = ids_of(block)
        if cid in ids:
            pos, rot = decode_full(block)
            k = ids.index(cid)
            return pos[k], rot[k]
    raise AssertionError(f"character {cid} not in frame {frame.tick}")


def test_an_impulse_changes_the_streamed_pose_small_is_absorbed_huge_falls(client):
    w = client.world()
    small = client.spawn(w, -2.0, 0.0).character_id
    huge = client.spawn(w, 2.0, 0.0).character_id
    frames = client.stream(w, common_pb2.POSE_ENCODING_FULL, ids=[small, huge], diagnostics=True)
    f = next(frames)
    while len(f.poses) == 0 or len(ids_of(f.poses[0])) < 2:
        f = next(frames)
    p0, r0 = pose_of(f, small)
    point = common_pb2.Vec3(x=0.0, y=0.1, z=0.1)
    hit = client.call(
        "ApplyImpulse",
        forces_pb2.ApplyImpulseRequest(
            character_id=small, segment="chest", point=point, impulse=common_pb2.Vec3(z=-15.0)
        ),
    )
    client.call(
        "ApplyImpulse",
        forces_pb2.ApplyImpulseRequest(
            character_id=huge, segment="chest", point=point, impulse=common_pb2.Vec3(z=-300.0)
        ),
    )
    fell, moved, down = [], False, False
    while f.tick < hit.tick + 150:  # 5 s
        f = next(frames)
        fell += [e.character_id for e in f.events if e.kind == frames_pb2.EVENT_KIND_FALL]
        ph, _ = pose_of(f, huge)
        d = {x.character_id: x for x in f.diagnostics}
        down |= bool(ph[1] < 0.5 and huge in d and d[huge].fell)
        if hit.tick <= f.tick <= hit.tick + 10:
            _, r1 = pose_of(f, small)
            moved |= not all(same_rotation(r1[s], r0[s], 0.05) for s in range(SEGMENTS))
    assert moved  # the push shows in the streamed pose
    assert fell == [huge]
    p2, r2 = pose_of(f, small)
    assert np.abs(p2 - p0).max() < 0.03  # balance regained, standing where it stood
    assert all(same_rotation(r2[s], r0[s], 0.1) for s in range(SEGMENTS))
    # Thrown to the floor (standing: 0.94 m); from there it gets up on its prepared stand-up
    # (3.5.2, docs/reactions.md), so by the end it may be lying, getting up or standing.
    assert down
    diag = {d.character_id: d for d in f.diagnostics}
    assert diag[small].regime == "balanced" and not diag[small].fell
    frames.cancel()


def test_diagnostics_carry_the_dynamic_control(client):
    w = client.world()
    cid = client.spawn(w, 1.0, -1.0, heading=0.4).character_id
    frames = client.stream(w, common_pb2.POSE_ENCODING_NONE, ids=[cid], diagnostics=True)
    f = next(frames)
    while not f.diagnostics:
        f = next(frames)
    d = f.diagnostics[0]
    n = len(d.joint_stress) // 4
    assert n > 18 and len(d.stress_ratio) == len(d.control_accelerations) == 4 * n
    assert d.regime == "balanced" and d.zmp_inside_support and not d.fell
    poly = np.frombuffer(d.support_polygon, dtype="<f4").reshape(-1, 2)
    assert len(poly) >= 4  # both soles on the ground, around the character's ground point
    assert np.abs(poly.mean(axis=0) - [1.0, -1.0]).max() < 0.15
    assert abs(d.zmp.y) < 1e-9 and abs(d.zmp.x - 1.0) < 0.15 and abs(d.zmp.z + 1.0) < 0.15
    ratio = np.frombuffer(d.stress_ratio, dtype="<f4")
    assert np.isfinite(ratio).all() and (ratio >= 0).all() and ratio.max() < 1.0  # standing is easy
    frames.cancel()


def test_a_skirt_streams_a_finite_mesh_that_moves_with_the_character(client):
    w = client.world()
    cid = client.spawn(w, 3.0, 2.0, heading=1.0, garment="skirt").character_id
    coarse = client.stream(w, common_pb2.POSE_ENCODING_FULL, ids=[cid], cloth=common_pb2.CLOTH_DETAIL_COARSE)
    tess = client.stream(
        w, common_pb2.POSE_ENCODING_NONE, ids=[cid], cloth=common_pb2.CLOTH_DETAIL_TESSELLATED
    )
    f = next(coarse)
    while not f.garments:
        f = next(coarse)
    g = f.garments[0]
    assert (g.character_id, g.garment, g.detail, g.vertex_count) == (
        cid,
        "skirt",
        common_pb2.CLOTH_DETAIL_COARSE,
        66,
    )
    x = np.frombuffer(g.positions, dtype="<f4").reshape(-1, 3)
    normals = np.frombuffer(g.normals, dtype="<f4").reshape(-1, 3)
    assert np.isfinite(x).all() and np.allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-3)
    assert len(g.indices) == 108 * 3 * 4  # the first frame carries the triangles
    pelvis, _ = pose_of(f, cid)
    assert np.linalg.norm((x.mean(axis=0) - pelvis)[[0, 2]]) < 0.1
    t = next(tess)
    while not t.garments:
        t = next(tess)
    tg = t.garments[0]
    assert tg.detail == common_pb2.CLOTH_DETAIL_TESSELLATED and tg.vertex_count > 66
    assert len(tg.indices) == 1944 * 3 * 4 and tg.topology_version >= 1
    tx = np.frombuffer(tg.positions, dtype="<f4").reshape(-1, 3)
    assert np.isfinite(tx).all() and len(tx) == tg.vertex_count
    tri = np.frombuffer(tg.indices, dtype="<u4")
    assert tri.max() < tg.vertex_count
    t = next(tess)
    assert t.garments and not t.garments[0].indices  # indices only when they change (or each second)
    # Pushed over, the character falls and the skirt goes with it.
    client.call(
        "ApplyImpulse",
        forces_pb2.ApplyImpulseRequest(
            character_id=cid, segment="chest", impulse=common_pb2.Vec3(x=-150.0, z=-80.0)
        ),
    )
    start = f.tick
    while f.tick < start + 30:
        f = next(coarse)
    x1 = np.frombuffer(f.garments[0].positions, dtype="<f4").reshape(-1, 3)
    pelvis1, _ = pose_of(f, cid)
    assert np.isfinite(x1).all()
    assert np.linalg.norm(x1.mean(axis=0) - x.mean(axis=0)) > 0.2
    assert np.linalg.norm((x1.mean(axis=0) - pelvis1)[[0, 2]]) < 0.5
    stats = client.stats(w).worlds[0]
    assert stats.garments == 1
    coarse.cancel()
    tess.cancel()


def test_malformed_bytes_do_not_crash_the_server(server, client):
    raw = server.channel.unary_unary(
        "/kinedyn.v1.Animation/Spawn", request_serializer=lambda b: b, response_deserializer=lambda b: b
    )
    for junk in (b"\xff\xff\xff\xff", b"\x0a\xff\xff\xff\xff\x0f", os.urandom(64)):
        with pytest.raises(grpc.RpcError):
            raw(junk, metadata=client.md, timeout=5)
    stream_raw = server.channel.unary_stream(
        "/kinedyn.v1.Animation/StreamFrames",
        request_serializer=lambda b: b,
        response_deserializer=lambda b: b,
    )
    code, _ = status_of(lambda: next(stream_raw(b"\x08\xff\xff", metadata=client.md, timeout=5)))
    assert code in (grpc.StatusCode.INVALID_ARGUMENT, grpc.StatusCode.INTERNAL)
    assert server.proc.poll() is None
    assert client.call("ListWorlds", worlds_pb2.ListWorldsRequest()) is not None


# ---- limits --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def tight(data_dir):
    s = Server(
        "--max-characters", 3, "--max-session-characters", 2, "--max-subscribers", 1,
        "--max-message-bytes", 65536, "--max-clip-bytes", 2000, "--max-worlds", 3,
        data_dir=data_dir,
    )  # fmt: skip
    yield s
    s.stop()


def test_limits_are_resource_exhausted(tight):
    a, b = Client(tight, "a"), Client(tight, "b")
    w = a.world()
    a.spawn(w)
    a.spawn(w, 1.0)
    code, details = status_of(a.spawn, w, 2.0)
    assert (
        code == grpc.StatusCode.RESOURCE_EXHAUSTED
        and details == "characters per session: session 1 has 2 of 2"
    )
    b.spawn(w, 3.0)
    code, details = status_of(b.spawn, w, 4.0)
    assert code == grpc.StatusCode.RESOURCE_EXHAUSTED and details.startswith("characters per world:")
    s1 = a.stream(w)
    next(s1)
    code, details = status_of(lambda: next(b.stream(w)))
    assert code == grpc.StatusCode.RESOURCE_EXHAUSTED and details.startswith("subscribers per world:")
    s1.cancel()
    clip = (MOCAP / "games105" / "idle.bvh").read_bytes()[:4000]
    code, details = status_of(a.call, "UploadClip", actions_pb2.UploadClipRequest(name="big", bvh=clip))
    assert code == grpc.StatusCode.RESOURCE_EXHAUSTED and "above the clip limit of 2000 bytes" in details
    huge = actions_pb2.UploadClipRequest(name="huge", bvh=b"x" * 100000)
    code, _ = status_of(a.call, "UploadClip", huge)
    assert code == grpc.StatusCode.RESOURCE_EXHAUSTED  # the message limit, enforced by gRPC itself
    a.world("w2")
    a.world("w3")
    code, details = status_of(a.world, "w4")
    assert code == grpc.StatusCode.RESOURCE_EXHAUSTED and details == "worlds: 3 exist, the limit"


def test_request_rate_is_limited_per_session(data_dir):
    s = Server("--max-request-rate", 5, "--max-request-burst", 5, data_dir=data_dir)
    try:
        a, b = Client(s, "fast"), Client(s, "calm")
        codes = []
        for _ in range(12):
            try:
                a.call("ListWorlds", worlds_pb2.ListWorldsRequest())
                codes.append("ok")
            except grpc.RpcError as e:
                codes.append(e.code())
                details = e.details()
        assert codes[:5] == ["ok"] * 5 and grpc.StatusCode.RESOURCE_EXHAUSTED in codes[5:]
        assert details.startswith("request rate: session 1 is above 5")
        b.call("ListWorlds", worlds_pb2.ListWorldsRequest())  # another session is unaffected
    finally:
        s.stop()


# ---- slow, killed and interrupted clients --------------------------------------------------


# A subscriber that stops reading: tests/python/test_faults.py (issue 10, faults on the network).


CHILD = """
import sys, grpc
from kinedyn._proto.v1 import animation_pb2_grpc, frames_pb2, common_pb2
addr, token, world = sys.argv[1], sys.argv[2], int(sys.argv[3])
stub = animation_pb2_grpc.AnimationStub(grpc.insecure_channel(addr))
sub = frames_pb2.Subscription(pose_encoding=common_pb2.POSE_ENCODING_QUANTIZED)
frames = stub.StreamFrames(frames_pb2.StreamFramesRequest(world_id=world, subscription=sub),
                           metadata=(("authorization", "Bearer " + token),))
for i, f in enumerate(frames):
    if i == 2:
        print("streaming", flush=True)
"""


def test_clients_killed_mid_stream_leave_no_subscriber(server):
    c = Client(server, "victims")
    w = c.world()
    c.spawn(w)
    env = {**os.environ, "PYTHONPATH": str(REPO / "clients" / "python")}
    kids = [
        subprocess.Popen(
            [sys.executable, "-c", CHILD, server.address, c.token, str(w)],
            stdout=subprocess.PIPE,
            text=True,
            env=env,
        )
        for _ in range(3)
    ]
    for k in kids:
        assert k.stdout.readline().strip() == "streaming"
    assert c.stats(w).worlds[0].subscribers == 3
    for k in kids:
        k.kill()
        k.wait()
    assert wait_for(lambda: c.stats(w).worlds[0].subscribers == 0, timeout=15)
    assert wait_for(lambda: len(server.log_events("stream_closed")) >= 3)


def test_sigterm_during_streaming_ends_streams_and_exits_zero(data_dir):
    s = Server(data_dir=data_dir)
    c = Client(s, "watcher")
    w = c.world()
    c.spawn(w)
    frames = c.stream(w)
    play_frames = c.stub.Play(
        iter(
            [
                play_pb2.PlayRequest(
                    join=play_pb2.PlayJoin(world_id=w, subscription=frames_pb2.Subscription(pose_encoding=1))
                )
            ]
        ),
        metadata=c.md,
    )
    for _ in range(3):
        next(frames)
        next(play_frames)
    s.proc.send_signal(signal.SIGTERM)
    with pytest.raises(grpc.RpcError) as info:
        for _ in frames:
            pass
    assert info.value.code() == grpc.StatusCode.UNAVAILABLE and info.value.details() == "server shutting down"
    with pytest.raises(grpc.RpcError) as info:
        for _ in play_frames:
            pass
    assert info.value.code() == grpc.StatusCode.UNAVAILABLE
    assert s.proc.wait(timeout=10) == 0
    s.stop()
    events = [line.split(" event=")[1].split()[0] for line in s.log_lines]
    assert events.index("signal") < events.index("shutdown_started") < events.index("shutdown_complete")
    assert "streams_ended=2" in s.log_events("shutdown_started")[0]


def test_sigint_is_a_clean_stop_too(data_dir):
    s = Server(data_dir=data_dir)
    Client(s, "x").world()
    s.proc.send_signal(signal.SIGINT)
    assert s.proc.wait(timeout=10) == 0
    s.stop()
    assert "signal=SIGINT" in s.log_events("signal")[0] and s.log_events("shutdown_complete")


def test_help_lists_the_flags():
    proc = subprocess.run([str(server_binary()), "--help"], capture_output=True, text=True, timeout=10)
    assert proc.returncode == 0
    for flag in (
        "--listen",
        "--tick-hz",
        "--threads",
        "--max-characters",
        "--auth-secret-file",
        "--tls-cert",
    ):
        assert flag in proc.stdout


# ---- credentials ---------------------------------------------------------------------------


def test_auth_secret_file_guards_open_session(data_dir, tmp_path):
    secret = tmp_path / "secret"
    secret.write_text("s3cr3t-backend-key\n")
    s = Server("--auth-secret-file", secret, data_dir=data_dir)
    try:
        code, details = status_of(
            s.stub.OpenSession, session_pb2.OpenSessionRequest(client_name="x"), timeout=5
        )
        assert code == grpc.StatusCode.UNAUTHENTICATED and details == "secret: this server requires a secret"
        code, details = status_of(
            s.stub.OpenSession, session_pb2.OpenSessionRequest(client_name="x", secret="guess"), timeout=5
        )
        assert code == grpc.StatusCode.UNAUTHENTICATED and details == "secret: wrong secret"
        c = Client(s, "backend", secret="s3cr3t-backend-key")
        assert c.world() > 0
    finally:
        s.stop()


@pytest.mark.skipif(shutil.which("openssl") is None, reason="needs the openssl command")
def test_tls(data_dir, tmp_path):
    cert, key = tmp_path / "cert.pem", tmp_path / "key.pem"
    subprocess.run(
        ["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj", "/CN=localhost",
         "-addext", "subjectAltName=IP:127.0.0.1,DNS:localhost", "-keyout", str(key), "-out", str(cert)],
        check=True, capture_output=True, timeout=60,
    )  # fmt: skip
    s = Server("--tls-cert", cert, "--tls-key", key, data_dir=data_dir)
    try:
        creds = grpc.ssl_channel_credentials(root_certificates=cert.read_bytes())
        with grpc.secure_channel(s.address, creds) as ch:
            stub = animation_pb2_grpc.AnimationStub(ch)
            assert stub.OpenSession(session_pb2.OpenSessionRequest(client_name="tls"), timeout=10).token
        code, _ = status_of(
            s.stub.OpenSession, session_pb2.OpenSessionRequest(client_name="plain"), timeout=3
        )
        assert code == grpc.StatusCode.UNAVAILABLE  # plaintext cannot talk to a TLS port
    finally:
        s.stop()
