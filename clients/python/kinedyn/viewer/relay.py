"""The viewer's relay: one session and one frame subscription on the server, fanned out to
browser tabs over WebSockets, plus the static page (clients/web/dist).

The C++ server speaks gRPC only (no gRPC-Web), so the browser talks to this process:
- GET /            the built page (index.html and its assets)
- GET /ws          a WebSocket: binary frame messages (wire.py) and JSON text messages both ways

One StreamFrames subscription (full poses and target poses, tessellated cloth quantized by the
server, diagnostics) is opened when the
first tab connects and cancelled when the last one closes; each frame is encoded once and the
same bytes are queued to every tab.  A tab that reads too slowly loses frames (its queue is
bounded, counted in the stats), never the others.  Commands from a tab (spawn, act, push) go
out on the relay's own session, so the viewer commands the characters it spawned and is a
spectator of the rest (the server answers PERMISSION_DENIED, shown on the page).
"""

from __future__ import annotations

import asyncio
import collections
import http
import json
import math
import mimetypes
import pathlib
import sys
import threading
import time

from kinedyn._proto.v1 import frames_pb2
from kinedyn.client import KinedynError
from kinedyn.client.frames import TopologyCache, frame_from_message
from kinedyn.paths import DATA_DIR, REPO_ROOT
from kinedyn.viewer.wire import Hold, ModelInfo, encode_frame, encode_topology

DEFAULT_STATIC = REPO_ROOT / "clients" / "web" / "dist"
MAX_IMPULSE = 60.0  # N·s: the largest push a tab may send (the page caps its drags at this)
TAB_QUEUE = 8  # frames queued per tab before it starts losing them


class Tab:
    """One browser tab: its text messages in order, and its frames latest-first.

    Frames wait in a short deque (the oldest goes when it is full, counted).  A tab that asks for
    flow control ({"op": "flow", "window": N}) gets at most N frames it has not acknowledged
    ({"op": "ack"} per frame it has handled), so a page that draws slowly is sent the newest
    frames instead of a growing backlog in the socket buffers; other tabs get every frame their
    socket takes.
    """

    def __init__(self, ws):
        self.ws = ws
        self.texts: collections.deque = collections.deque()
        self.frames: collections.deque = collections.deque(maxlen=TAB_QUEUE)
        self.wake = asyncio.Event()
        self.window: int | None = None  # frames in flight allowed; None: no flow control
        self.in_flight = 0
        self.dropped = 0
        self.sent = 0

    def offer(self, message, reliable: bool = False) -> None:
        """Text (and `reliable` binary) messages wait in order and are never dropped; frames
        may be."""
        if reliable or isinstance(message, str):
            self.texts.append(message)
        else:
            if len(self.frames) == self.frames.maxlen:
                self.dropped += 1
            self.frames.append(message)
        self.wake.set()

    def ack(self) -> None:
        self.in_flight = max(0, self.in_flight - 1)
        self.wake.set()

    def can_send_frame(self) -> bool:
        return bool(self.frames) and (self.window is None or self.in_flight < self.window)


class Relay:
    def __init__(self, client, world_id: int, static_dir=DEFAULT_STATIC, stats_period: float = 1.0,
                 cloth_encoding: str = "QUANTIZED", cloth_detail: str = "TESSELLATED"):  # fmt: skip
        self.client = client
        self.cloth_encoding = cloth_encoding  # garments as the server quantizes them, or "FULL"
        self.cloth_detail = cloth_detail  # the tessellated surface, or "COARSE" (the particles)
        self.world_id = world_id
        self.static_dir = pathlib.Path(static_dir)
        self.stats_period = stats_period
        self.tabs: set[Tab] = set()
        self.models: dict[str, ModelInfo] = {}
        self.owned: set[int] = set()
        self.frames_relayed = 0
        self.frames_lost_upstream = 0
        self.subscriptions_opened = 0
        self.encode_errors = 0
        self._stream = None
        self._lock = threading.Lock()
        # Every garment's triangles as last sent, (character, name) → (version, uint32 bytes),
        # and the "topology" message of all of them for a tab that connects (reader thread).
        self._triangles: dict = {}
        self._topology_message: bytes | None = None
        # Handed from the reader thread to the event loop (_post, _drain): the newest frame only
        # (a loop that falls behind, on a busy machine, skips stale frames instead of queueing
        # them without bound) and every topology / event message in order.
        self._pending_lock = threading.Lock()
        self._pending_frame: bytes | None = None
        self._pending_reliable: list = []
        self._pending_scheduled = False
        self.frames_superseded = 0
        self._loop: asyncio.AbstractEventLoop | None = None
        self._actions = None
        self.model_for("humanoid")

    # ---- models and actions ------------------------------------------------------------
    def model_for(self, name: str) -> ModelInfo:
        if name not in self.models:
            self.models[name] = ModelInfo(DATA_DIR / "models" / f"{name}.json")
            if self._loop is not None:
                self._loop.call_soon_threadsafe(self._broadcast_json, self._models_message())
        return self.models[name]

    def _models_message(self) -> dict:
        return {"type": "models", "models": {n: m.to_json() for n, m in self.models.items()}}

    def actions(self) -> list[str]:
        if self._actions is None:
            self._actions = [a.name for a in self.client.list_actions()]
        return self._actions

    # ---- the subscription --------------------------------------------------------------
    def _subscribe(self) -> None:
        """Opens the StreamFrames call and reads it on a thread until cancelled."""
        with self._lock:
            if self._stream is not None:
                return
            stream = self.client.frames(
                self.world_id, encoding="FULL", cloth=self.cloth_detail, diagnostics=True, decode_poses=True,
                target=True, cloth_encoding=self.cloth_encoding,
            )  # fmt: skip
            self._stream = stream
            self.subscriptions_opened += 1
        threading.Thread(target=self._read, args=(stream,), daemon=True, name="kinedyn-view-frames").start()

    def _unsubscribe(self) -> None:
        with self._lock:
            stream, self._stream = self._stream, None
        if stream is not None:
            stream.cancel()

    def _read(self, stream) -> None:
        topology = TopologyCache()
        hold = Hold()
        try:
            while True:
                raw = stream.next_raw()
                received_ms = time.time() * 1000.0  # the frame has come out of the server's stream
                message = frames_pb2.Frame.FromString(raw)
                # The garments' bytes are forwarded as they are (wire.py): not decoded here.
                frame = frame_from_message(message, len(raw), topology, decode_cloth=False)
                triangles = self._topology_changes(message)
                try:
                    data = encode_frame(frame, message, self.models, self.model_for, hold=hold,
                                        received_ms=received_ms, with_indices=False)  # fmt: skip
                except Exception as exc:  # a frame the relay cannot draw: said once, then skipped
                    self.encode_errors += 1
                    if self.encode_errors == 1:
                        print(f"kinedyn view: frame {frame.tick} not relayed: {exc!r}", file=sys.stderr)
                        self._loop.call_soon_threadsafe(
                            self._broadcast_json, {"type": "error", "error": f"frame {frame.tick}: {exc}"}
                        )
                    continue
                self.frames_lost_upstream += frame.frames_dropped
                # Events also go as text, which is never dropped: a tab that loses a frame
                # (flow control keeps the newest) still sees every event.
                events = None
                if frame.events:
                    events = json.dumps(
                        {"type": "events", "tick": frame.tick, "events": [e.to_json() for e in frame.events]}
                    )
                self._post(data, events, triangles)
        except StopIteration:
            pass
        except Exception as exc:  # KinedynError (the server went away) or a frame we cannot read
            self._loop.call_soon_threadsafe(
                self._broadcast_json, {"type": "error", "error": f"the frame stream ended: {exc}"}
            )
        finally:
            with self._lock:
                if self._stream is stream:
                    self._stream = None

    def _topology_changes(self, message) -> bytes | None:
        """A "topology" message of the garments whose triangles are new or changed, else None."""
        changed = []
        present = set()
        for g in message.garments:
            key = (g.character_id, g.garment)
            present.add(key)
            known = self._triangles.get(key)
            if g.indices and (known is None or known[0] != g.topology_version):
                self._triangles[key] = (g.topology_version, g.indices)
                changed.append((g.character_id, g.garment, g.topology_version, g.indices))
        for key in [k for k in self._triangles if k not in present]:
            del self._triangles[key]
        if not changed:
            return None
        self._topology_message = encode_topology(
            [(k[0], k[1], v[0], v[1]) for k, v in self._triangles.items()]
        )
        return encode_topology(changed)

    def _post(self, data: bytes, events: str | None, topology: bytes | None) -> None:
        """From the reader thread: queue a frame (replacing one the loop has not taken yet) and
        its topology and events messages (kept, in order) for _drain on the event loop."""
        with self._pending_lock:
            if topology is not None:
                self._pending_reliable.append(topology)
            if events is not None:
                self._pending_reliable.append(events)
            if self._pending_frame is not None:
                self.frames_superseded += 1
            self._pending_frame = data
            schedule = not self._pending_scheduled
            self._pending_scheduled = True
        if schedule:
            self._loop.call_soon_threadsafe(self._drain)

    def _drain(self) -> None:
        with self._pending_lock:
            data, reliable = self._pending_frame, self._pending_reliable
            self._pending_frame, self._pending_reliable, self._pending_scheduled = None, [], False
        if data is not None:
            self.frames_relayed += 1
        for tab in self.tabs:
            for m in reliable:
                tab.offer(m, reliable=True)
            if data is not None:
                tab.offer(data)

    def _broadcast_json(self, obj: dict) -> None:
        text = json.dumps(obj)
        for tab in self.tabs:
            tab.offer(text)

    # ---- tabs --------------------------------------------------------------------------
    async def handle_tab(self, ws) -> None:
        tab = Tab(ws)
        hello = await self._run(self._hello)
        await ws.send(json.dumps(hello))
        if self._topology_message is not None:  # the triangles of the garments already there
            await ws.send(self._topology_message)
        self.tabs.add(tab)
        if len(self.tabs) == 1:
            await self._run(self._subscribe)
        sender = asyncio.create_task(self._send_loop(tab))
        try:
            async for message in ws:
                if not isinstance(message, str):
                    continue
                if message == '{"op":"ack"}':  # the page handled a frame (flow control)
                    tab.ack()
                elif message.startswith('{"op":"flow"'):
                    tab.window = max(1, int(json.loads(message).get("window", 2)))
                    tab.frames = collections.deque(tab.frames, maxlen=2)  # only the newest wait
                    tab.wake.set()
                else:
                    asyncio.create_task(self._command(tab, message))
        except Exception:  # a tab that goes away mid-message
            pass
        finally:
            sender.cancel()
            self.tabs.discard(tab)
            if not self.tabs:
                await self._run(self._unsubscribe)

    async def _send_loop(self, tab: Tab) -> None:
        try:
            while True:
                await tab.wake.wait()
                tab.wake.clear()
                while tab.texts:
                    await tab.ws.send(tab.texts.popleft())
                if tab.can_send_frame():
                    await tab.ws.send(tab.frames.popleft())
                    tab.sent += 1
                    tab.in_flight += 1
                    if tab.can_send_frame() or tab.texts:
                        tab.wake.set()
        except Exception:  # closed: handle_tab cleans up
            pass

    def _hello(self) -> dict:
        return {
            "type": "hello",
            "world": self.world_id,
            "tick_hz": self.client.tick_hz,
            "session": self.client.session.session_id,
            "models": {n: m.to_json() for n, m in self.models.items()},
            "actions": self.actions(),
            "owned": sorted(self.owned),
            "max_impulse": MAX_IMPULSE,
        }

    async def _run(self, fn, *args):
        return await asyncio.get_running_loop().run_in_executor(None, fn, *args)

    async def _command(self, tab: Tab, text: str) -> None:
        try:
            request = json.loads(text)
            reply = await self._run(self.execute, request)
        except KinedynError as exc:
            reply = {"ok": False, "error": f"{exc.code.name}: {exc.message}"}
        except (ValueError, KeyError, TypeError) as exc:
            reply = {"ok": False, "error": f"bad request: {exc}"}
        rid = request.get("id") if isinstance(request, dict) else None
        reply = {
            "type": "reply",
            "id": rid,
            "op": request.get("op") if isinstance(request, dict) else None,
            **reply,
        }
        tab.offer(json.dumps(reply))
        if reply.get("ok") and reply.get("op") == "spawn":
            self._broadcast_json({"type": "owned", "owned": sorted(self.owned)})

    def execute(self, r: dict) -> dict:
        """One command from a tab (runs on an executor thread: the client is blocking)."""
        op = r.get("op")
        c = self.client
        if op == "spawn":
            pos = _vec3(r.get("position", [0, 0, 0]), "position")
            s = c.spawn(self.world_id, pos, float(r.get("heading", 0.0)), r.get("model", "humanoid"),
                        r.get("garment", ""))  # fmt: skip
            self.owned.add(s.character_id)
            return {"ok": True, "character": s.character_id, "tick": s.spawn_tick}
        if op == "act":
            d = c.request_action(int(r["character"]), str(r["action"]), r["transition"], r["timing"])
            return {"ok": True, "accepted": d.accepted, "reason": d.reason, "start_tick": d.start_tick,
                    "character": int(r["character"]), "action": str(r["action"])}  # fmt: skip
        if op == "push":
            impulse = _vec3(r["impulse"], "impulse")
            size = math.sqrt(sum(x * x for x in impulse))
            if size > MAX_IMPULSE:
                raise ValueError(f"impulse: {size:.1f} N·s is over the viewer's cap of {MAX_IMPULSE:g} N·s")
            point = _vec3(r.get("point", [0, 0, 0]), "point")
            tick = c.apply_impulse(int(r["character"]), str(r["segment"]), impulse, point)
            return {"ok": True, "tick": tick, "character": int(r["character"]), "segment": str(r["segment"])}
        if op == "stats":
            return {"ok": True, "stats": self.stats()}
        raise ValueError(f"op: unknown '{op}' (spawn, act, push, stats)")

    def stats(self) -> dict:
        s = c_stats = self.client.get_stats(self.world_id)
        w = c_stats.worlds[0] if c_stats.worlds else None
        tt = w.tick_time if w else s.tick_time
        return {
            "tick": w.tick if w else 0,
            "tick_ms": {"p50": tt.p50_ms, "p99": tt.p99_ms, "max": tt.max_ms},
            "late_ticks": tt.late_ticks,
            "characters": w.characters if w else 0,
            "garments": w.garments if w else 0,
            "subscribers": w.subscribers if w else 0,
            "frames_dropped": w.frames_dropped if w else 0,
            "bytes_sent": w.bytes_sent if w else 0,
            "relay": {
                "tabs": len(self.tabs),
                "frames_relayed": self.frames_relayed,
                "frames_lost_upstream": self.frames_lost_upstream,
                "frames_dropped_to_tabs": sum(t.dropped for t in self.tabs),
                "frames_superseded": self.frames_superseded,  # skipped while the loop was behind
            },
        }

    async def _stats_loop(self) -> None:
        while True:
            await asyncio.sleep(self.stats_period)
            if not self.tabs:
                continue
            try:
                s = await self._run(self.stats)
            except KinedynError as exc:
                s = {"error": str(exc)}
            self._broadcast_json({"type": "stats", "stats": s, "wall_ms": time.time() * 1000.0})

    # ---- HTTP --------------------------------------------------------------------------
    def process_request(self, connection, request):
        """Plain HTTP GETs get the static page; /ws goes on to the WebSocket handshake."""
        path = request.path.split("?", 1)[0]
        if path == "/ws":
            return None
        if path == "/healthz":
            return connection.respond(http.HTTPStatus.OK, "ok\n")
        if not self.static_dir.is_dir():
            return connection.respond(
                http.HTTPStatus.SERVICE_UNAVAILABLE,
                f"the page is not built: {self.static_dir} is missing (run `make web`)\n",
            )
        rel = "index.html" if path in ("", "/") else path.lstrip("/")
        target = (self.static_dir / rel).resolve()
        root = self.static_dir.resolve()
        if root not in target.parents and target != root or not target.is_file():
            return connection.respond(http.HTTPStatus.NOT_FOUND, f"{path}: not found\n")
        from websockets.datastructures import Headers
        from websockets.http11 import Response

        body = target.read_bytes()
        ctype = mimetypes.guess_type(target.name)[0] or "application/octet-stream"
        if target.suffix in (".js", ".mjs"):
            ctype = "text/javascript"
        headers = Headers(
            [("Content-Type", ctype), ("Content-Length", str(len(body))), ("Cache-Control", "no-cache")]
        )
        return Response(200, "OK", headers, body)

    async def serve(self, host: str, port: int, ready=None) -> None:
        """Serves until cancelled; `ready(host, port)` is called once listening."""
        from websockets.asyncio.server import serve

        self._loop = asyncio.get_running_loop()
        async with serve(
            self.handle_tab, host, port, process_request=self.process_request, max_size=1 << 20,
            compression=None,
        ) as server:  # fmt: skip
            sock = next(iter(server.sockets))
            bound = sock.getsockname()
            if ready:
                ready(bound[0], bound[1])
            stats = asyncio.create_task(self._stats_loop())
            try:
                await server.serve_forever()
            finally:
                stats.cancel()
                self._unsubscribe()


def _vec3(v, field: str) -> tuple:
    if not isinstance(v, (list, tuple)) or len(v) != 3:
        raise ValueError(f"{field}: expected 3 numbers")
    out = tuple(float(x) for x in v)
    if not all(math.isfinite(x) for x in out):
        raise ValueError(f"{field}: not finite")
    return out


def choose_world(client, world: int | None) -> int:
    """--world W, else the first world of the server, else a new world named "view"."""
    worlds = client.list_worlds()
    if world is not None:
        if not any(w.world_id == world for w in worlds):
            known = ", ".join(str(w.world_id) for w in worlds) or "none"
            raise ValueError(f"--world {world}: no such world on the server (worlds: {known})")
        return world
    if worlds:
        return worlds[0].world_id
    return client.create_world("view").world_id
