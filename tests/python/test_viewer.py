"""The live viewer (issue 9): `kinedyn view`'s relay against the real server on a loopback port,
and the page in headless Chromium (playwright-core from clients/web/node_modules), skipped only
when Chromium or the page's build is absent."""

import asyncio
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import time
import urllib.error
import urllib.request

import numpy as np
import pytest

from conftest import REPO
from kinedyn.client import connect
from kinedyn.client.skeleton import Skeleton
from kinedyn.viewer.wire import segment_world_transforms, unpack

WEB = REPO / "clients" / "web"
MODEL = REPO / "data" / "models" / "humanoid.json"
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")


class Viewer:
    """`kinedyn view` as a child process on an ephemeral loopback port."""

    def __init__(self, server_address, *flags):
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "kinedyn", "view", "--server", server_address, "--listen", "127.0.0.1:0",
             *flags],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=REPO,
        )  # fmt: skip
        line = self.proc.stdout.readline()
        m = re.match(r"viewer on (http://127\.0\.0\.1:(\d+)/) \(world (\d+) of ", line)
        if not m:
            self.proc.kill()
            raise AssertionError(f"kinedyn view did not start: {line!r} {self.proc.stderr.read()}")
        self.url, self.port, self.world = m.group(1), int(m.group(2)), int(m.group(3))

    def stop(self):
        self.proc.terminate()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


@pytest.fixture
def viewer(server):
    if not (WEB / "dist" / "index.html").is_file():
        pytest.skip("the page is not built (make web): clients/web/dist/index.html is missing")
    with connect(server.address, name="world-owner") as owner:
        world = owner.create_world("viewer-test").world_id
        v = Viewer(server.address, "--world", str(world))
        yield v, owner
        v.stop()


def subscribers(client, world):
    return client.get_stats(world).worlds[0].subscribers


def wait_for(pred, timeout=5.0, what="condition"):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def test_segment_transforms_match_the_skeleton_chain():
    sk = Skeleton.load(MODEL)
    rng = np.random.default_rng(3)
    q = rng.normal(size=(2, sk.segment_count, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    pos = rng.normal(size=(2, 3))
    wq, wo = segment_world_transforms(sk, pos, q)
    from kinedyn.client.skeleton import quaternion_matrices

    for n in range(2):
        rot, org = sk.world_transforms(pos[n], q[n])
        np.testing.assert_allclose(wo[n], org, atol=1e-12)
        np.testing.assert_allclose(quaternion_matrices(wq[n]), rot, atol=1e-12)


def test_what_acted_is_held_for_a_second_of_frames():
    from kinedyn.viewer.wire import HOLD_TICKS, Hold

    hold = Hold()
    quiet = {"id": 1, "passive": False, "arms": False, "back": False, "pelvis": False}
    stress = np.zeros((18, 4))
    stress[5] = [0, 0, 30, 1.2]  # 30 N·m at the right forearm's joint
    assert hold.update(10, quiet, np.zeros((18, 4))) is None  # nothing acted yet
    assert hold.update(11, {**quiet, "arms": True}, stress) is None  # acting now: nothing held
    assert hold.update(12, {**quiet, "back": True}, stress * 0.5) is None
    held = hold.update(13, quiet, np.zeros((18, 4)))
    assert held["flags"] == {"passive": False, "arms": True, "back": True, "pelvis": False}
    np.testing.assert_array_equal(held["stress"], stress)  # the strongest stress of the burst
    assert hold.update(12 + HOLD_TICKS, quiet, None) is not None
    assert hold.update(13 + HOLD_TICKS, quiet, None) is None  # a second later: gone


@pytest.mark.skipif(shutil.which("node") is None, reason="node is absent")
def test_the_pages_snapshot_interpolation():
    """clients/web/tests/interp.test.mjs: the render time a fixed delay behind, late frames,
    frames that stop, segment blends (node's own test runner, no packages needed)."""
    r = subprocess.run(
        ["node", "--test", "tests/interp.test.mjs"], cwd=WEB, capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    assert "# pass 5" in r.stdout and "# fail 0" in r.stdout


@pytest.mark.skipif(shutil.which("node") is None, reason="node is absent")
def test_the_pages_cloth_decoding():
    """clients/web/tests/wire.test.mjs: octahedral normals within 1°, box-quantized positions."""
    r = subprocess.run(
        ["node", "--test", "tests/wire.test.mjs"], cwd=WEB, capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    assert "# pass 2" in r.stdout and "# fail 0" in r.stdout


def test_unknown_view_options_are_clear_errors(server, tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "kinedyn", "view", "--server", server.address, "--world", "999999",
         "--listen", "127.0.0.1:0"],
        capture_output=True, text=True, cwd=REPO, timeout=30,
    )  # fmt: skip
    assert r.returncode == 2 and "--world 999999: no such world" in r.stderr
    r = subprocess.run(
        [sys.executable, "-m", "kinedyn", "view", "--server", server.address, "--listen", "nonsense"],
        capture_output=True, text=True, cwd=REPO, timeout=30,
    )  # fmt: skip
    assert r.returncode == 2 and "--listen 'nonsense': expected HOST:PORT" in r.stderr
    r = subprocess.run(
        [sys.executable, "-m", "kinedyn", "view", "--server", server.address, "--static", str(tmp_path)],
        capture_output=True, text=True, cwd=REPO, timeout=30,
    )  # fmt: skip
    assert r.returncode == 2 and "the page is not built (run `make web`)" in r.stderr


def test_the_relay_serves_the_page_and_nothing_outside_it(viewer):
    v, _ = viewer
    page = urllib.request.urlopen(v.url, timeout=5).read().decode()
    assert '<canvas id="view">' in page
    script = re.search(r'src="\./(assets/[^"]+\.js)"', page).group(1)
    r = urllib.request.urlopen(v.url + script, timeout=5)
    assert r.headers["Content-Type"] == "text/javascript" and len(r.read()) > 100_000
    for bad in ("nope.html", "..%2F..%2Fpyproject.toml", "../README.md"):
        with pytest.raises(urllib.error.HTTPError) as err:
            urllib.request.urlopen(v.url + bad, timeout=5)
        assert err.value.code == 404


def test_one_subscription_fans_out_to_every_tab_and_ends_with_the_last(viewer):
    from websockets.asyncio.client import connect as ws_connect

    v, owner = viewer
    assert subscribers(owner, v.world) == 0

    async def tabs():
        uri = f"ws://127.0.0.1:{v.port}/ws"
        async with ws_connect(uri) as a, ws_connect(uri) as b:
            hello = json.loads(await a.recv())
            assert hello["type"] == "hello" and hello["world"] == v.world and "punch" in hello["actions"]
            assert "pelvis" == hello["models"]["humanoid"]["segments"][0]["name"]
            json.loads(await b.recv())
            await a.send(json.dumps({"op": "spawn", "id": 7, "position": [1, 0, 2]}))

            async def frames_with(ws, cid, n):
                got, replies = [], []
                end = time.monotonic() + 8
                while len(got) < n:
                    assert time.monotonic() < end, f"no frames with character {cid}: {replies}"
                    m = await asyncio.wait_for(ws.recv(), 5)
                    if isinstance(m, str):
                        replies.append(json.loads(m))
                        continue
                    header, blob = unpack(m)
                    if any(c["id"] == cid for c in header["chars"]):
                        got.append((header, blob))
                return got, replies

            # The spawn's reply comes to the tab that asked; the character is ours.
            end = time.monotonic() + 8
            while time.monotonic() < end:
                raw = await asyncio.wait_for(a.recv(), 5)
                m = json.loads(raw) if isinstance(raw, str) else {}
                if m.get("type") == "reply":
                    break
            assert m["ok"] and m["id"] == 7 and m["op"] == "spawn"
            cid = m["character"]
            fa, _ = await frames_with(a, cid, 5)
            fb, _ = await frames_with(b, cid, 5)
            # The same frames (same ticks, same bytes) to both tabs, from one subscription.
            ticks_a = {h["tick"]: blob for h, blob in fa}
            common = [h["tick"] for h, blob in fb if h["tick"] in ticks_a and ticks_a[h["tick"]] == blob]
            assert common, (sorted(ticks_a), [h["tick"] for h, _ in fb])
            header, blob = fa[-1]
            ch = next(c for c in header["chars"] if c["id"] == cid)
            seg = np.frombuffer(blob, dtype="<f4", count=18 * 7, offset=ch["seg"]).reshape(18, 7)
            np.testing.assert_allclose(seg[0, [0, 2]], [1, 2], atol=0.05)  # the pelvis over (1, 2)
            np.testing.assert_allclose(np.linalg.norm(seg[:, 3:], axis=1), 1, atol=1e-5)
            # The target (input) motion's segments too: standing still, where the figure is.
            tgt = np.frombuffer(blob, dtype="<f4", count=18 * 7, offset=ch["target"]).reshape(18, 7)
            np.testing.assert_allclose(tgt[0, [0, 2]], [1, 2], atol=0.05)
            np.testing.assert_allclose(np.linalg.norm(tgt[:, 3:], axis=1), 1, atol=1e-5)
            assert subscribers(owner, v.world) == 1
            # A push on our character: acknowledged with the tick, then an event in the stream.
            await a.send(json.dumps({"op": "push", "id": 8, "character": cid, "segment": "chest",
                                     "impulse": [0, 0, -10], "point": [0, 0.1, 0.1]}))  # fmt: skip
            # Over the cap, not finite, or someone else's: refused with the reason.
            await a.send(json.dumps({"op": "push", "id": 9, "character": cid, "segment": "chest",
                                     "impulse": [0, 0, 500]}))  # fmt: skip
            other = owner.spawn(v.world, (-1, 0, -1)).character_id
            await a.send(json.dumps({"op": "push", "id": 10, "character": other, "segment": "chest",
                                     "impulse": [0, 0, 5]}))  # fmt: skip
            replies, impulse_events = {}, []
            end = time.monotonic() + 8
            while (len(replies) < 3 or not impulse_events) and time.monotonic() < end:
                m = await asyncio.wait_for(a.recv(), 5)
                if isinstance(m, str):
                    r = json.loads(m)
                    if r.get("type") == "reply":
                        replies[r["id"]] = r
                else:
                    header, _ = unpack(m)
                    impulse_events += [e for e in header["events"] if e["kind"] == "IMPULSE_RECEIVED"]
            assert replies[8]["ok"] and replies[8]["tick"] > 0
            assert impulse_events and impulse_events[0]["character"] == cid
            assert impulse_events[0]["segment"] == "chest"
            assert not replies[9]["ok"] and "over the viewer's cap of 60 N·s" in replies[9]["error"]
            assert not replies[10]["ok"] and replies[10]["error"].startswith("PERMISSION_DENIED")

    asyncio.run(tabs())
    wait_for(lambda: subscribers(owner, v.world) == 0, what="the relay to end its subscription")


def test_the_relay_forwards_the_servers_quantized_cloth(viewer):
    """Skirts reach the page as the server quantized them (8 bytes a vertex: uint16 positions in
    the garment's box, int8 octahedral normals), decoded here as the page decodes them."""
    from websockets.asyncio.client import connect as ws_connect

    from kinedyn.client.frames import oct_decode

    v, owner = viewer
    cid = owner.spawn(v.world, (-2, 0, 1), garment="skirt").character_id

    async def one_tab():
        async with ws_connect(f"ws://127.0.0.1:{v.port}/ws", max_size=1 << 24) as ws:
            end = time.monotonic() + 15
            triangles, after = None, 0
            while time.monotonic() < end:
                m = await asyncio.wait_for(ws.recv(), 5)
                if isinstance(m, str):
                    continue
                header, blob = unpack(m)
                g = next((g for g in header["garments"] if g["id"] == cid), None)
                if header["type"] == "topology" and g is not None:
                    triangles = np.frombuffer(blob, dtype="<u4", count=3 * g["ntri"], offset=g["idx"])
                elif g is not None and triangles is not None:
                    assert g["idx"] == -1  # the triangles come in "topology" messages
                    after += 1
                    if after == 40:  # frames go on after it (more than a second of them)
                        return header, blob, g, triangles
            raise AssertionError("no skirt (or no triangles) in the relay's messages")

    header, blob, g, triangles = asyncio.run(one_tab())
    assert len(triangles) > 300 and triangles.max() == g["n"] - 1
    assert "pos" not in g and "nrm" not in g
    n = g["n"]
    box = np.array(g["box"])
    q = np.frombuffer(blob, dtype="<u2", count=3 * n, offset=g["qpos"]).reshape(n, 3)
    pos = box[:3] + (box[3:] - box[:3]) * q / 65535.0
    assert n > 100 and np.all(pos >= box[:3] - 1e-9) and np.all(pos <= box[3:] + 1e-9)
    np.testing.assert_allclose(pos.min(axis=0), box[:3], atol=1e-9)  # the box is the skirt's own
    assert (
        abs(pos[:, 0].mean() + 2) < 0.3 and abs(pos[:, 2].mean() - 1) < 0.3 and 0.2 < pos[:, 1].mean() < 1.2
    )
    nrm = oct_decode(np.frombuffer(blob, dtype=np.int8, count=2 * n, offset=g["qnrm"]).reshape(n, 2))
    np.testing.assert_allclose(np.linalg.norm(nrm, axis=1), 1, atol=1e-9)
    owner.despawn(cid)


def browser_missing() -> str | None:
    if not pathlib.Path(CHROMIUM).exists():
        return f"{CHROMIUM} is absent (apt-get install chromium; `make test` does it as root)"
    if not (WEB / "node_modules" / "playwright-core").is_dir():
        return "clients/web/node_modules/playwright-core is absent (make web)"
    if not shutil.which("node"):
        return "node is absent"
    return None


@pytest.mark.skipif(browser_missing() is not None, reason=browser_missing() or "")
def test_the_page_draws_pushes_and_requests_in_a_real_browser(viewer, tmp_path):
    v, owner = viewer
    shot = tmp_path / "viewer.png"
    r = subprocess.run(
        ["node", "tests/viewer_e2e.mjs", v.url, str(shot)],
        cwd=WEB, capture_output=True, text=True, timeout=90, env={**os.environ, "CHROMIUM": CHROMIUM},
    )  # fmt: skip
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["errors"] == []
    cid = out["character"]
    # The character is drawn where the projection puts it: not the background colour there,
    # and a picture with more than a handful of colours.
    px = out["pixels"]
    assert shot.stat().st_size > 20_000
    assert px["pelvis"] != px["background"] and px["chest"] != px["background"], px
    assert px["distinct"] > 20, px
    # The drag became an ApplyImpulse the server acknowledged (a reply with its tick, then the
    # IMPULSE_RECEIVED event of the stream, listed on the page).
    push = out["push"]
    assert push["reply"]["ok"] and push["reply"]["character"] == cid and push["reply"]["tick"] > 0
    assert push["event"]["segment"] == push["reply"]["segment"] and push["listed"] >= 1
    # The figure moved after the push: the canvas around it changed.
    assert out["moved"]["changed"] > 20, out["moved"]
    # The action menu's request: accepted with its start tick, or rejected with the reason.
    act = out["act"]
    assert act["reply"]["ok"], act
    if act["reply"]["accepted"]:
        assert act["text"] == f"accepted: punch starts at tick {act['reply']['start_tick']}"
    else:
        assert act["text"] == f"rejected: {act['reply']['reason']}" and act["reply"]["reason"]
    # Requests beyond the synthesizer's queue: the rejection and its reason shown in the row.
    rejected = out["rejected"]
    reasons = [reason for accepted, reason in rejected["replies"] if not accepted]
    assert rejected["text"].startswith("rejected: ") and len(rejected["text"]) > len("rejected: ")
    assert rejected["text"].removeprefix("rejected: ") in reasons or "queue" in rejected["text"], rejected
    # The target motion ghost: the toggle turns it on, it is drawn from the stream's targets
    # (one instance per segment of the character) and covers pixels.
    ghost = out["ghost"]
    assert ghost["overlay"] and ghost["has_target"] and ghost["instances"] >= 18, ghost
    assert ghost["changed"] > 500, ghost
    page = out["page"]
    assert page["frames"] > 30 and page["rendered"] > 30
    assert page["stats"]["subscribers"] >= 1 and page["stats"]["relay"]["tabs"] == 1
    # Closing the tab ended the relay's subscription.
    wait_for(lambda: subscribers(owner, v.world) == 0, what="the relay to end its subscription")
