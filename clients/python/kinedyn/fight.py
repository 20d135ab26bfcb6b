"""Scripted fights against a live server (`kinedyn fight SCRIPT.yaml --server ADDR --out DIR`).

A script (YAML, see clients/python/kinedyn/scripts/):

    name: punch-step
    duration: 4.0                 # s after the start (default: the last entry + 2 s)
    half_extent: 10               # the world's bounds, m (default: the server's)
    camera: {azimuth: -60, elevation: 12, scale: 133}   # the GIF: degrees, pixels per metre
    characters:
      - name: red
        model: humanoid           # default humanoid
        position: [0, 0]          # X, Z on the ground, m (or [X, 0, Z])
        heading: 0                # rad about +Y (0 faces +Z); or heading_deg
        garment: skirt            # optional
    timeline:                     # in time order; `at` s after every character has spawned
      - {at: 0.5, character: red, action: punch, transition: BLEND, timing: IMMEDIATE,
         retry: true}             # retry with the other transition when rejected
      - {at: 0.9, character: blue, impulse: [0, 0, -60], segment: chest, point: [0, 0.1, 0]}
      - {at: 1.0, character: blue, force: [0, 0, -200], duration: 0.3, segment: chest}
      - {at: 1.5, character: red, load: {hand: right, mass: 5}}
      - {at: 2.5, character: red, release: right}

Frames are recorded as they arrive (DIR/frames.kdframes), events printed and written to
DIR/events.jsonl (server events, and the client's own requests and their answers), and
DIR/fight.gif drawn from the recording.  A rejected action is reported with the server's reason
and the script goes on.

A lost server stops the fight: the client reconnects for up to `reconnect_seconds` (a broken
connection to a server that stayed up resumes the fight, frames in the gap missing), but a
server that restarted has lost the fight's world, and one that does not come back is gone.
Then a SERVER_LOST record is written, the recording and the GIF of what arrived are closed and
drawn, and FightStopped is raised (`kinedyn fight` exits with status 3).  A lost session stops
it the same way, with a SESSION_LOST record: the server refused the fight's session (closed as
idle after the client stopped reading for --session-idle-seconds, e.g. stopped in a debugger),
and the fight's world closed with it; the client has opened a new session, but the fight is
gone.
"""

from __future__ import annotations

import dataclasses
import json
import math
import pathlib
import threading
import time

import grpc

from kinedyn.client import (
    Backoff,
    KinedynError,
    ServerLostError,
    SessionResetError,
    WorldGoneError,
    connect,
)
from kinedyn.client.frames import TopologyCache, decode_frame
from kinedyn.client.recording import RecordingWriter


class ScriptError(ValueError):
    """A script that does not say what the runner needs; the message names the field."""


class FightStopped(Exception):
    """The server (or the fight's session) was lost mid-fight.  `error` is why (a
    KinedynError), `kind` "SERVER_LOST" or "SESSION_LOST", `result` what was written (a
    FightResult over the frames that arrived), `tick` the last tick received."""

    def __init__(self, error, result, tick: int):
        self.error, self.result, self.tick = error, result, tick
        self.kind = lost_kind(error)
        what = "session" if self.kind == "SESSION_LOST" else "server"
        super().__init__(
            f"{what} lost at tick {tick}: {error}; stopped after {result.frames} frames and "
            f"{len(result.events)} events"
        )


def lost_kind(exc: KinedynError) -> str:
    """SESSION_LOST when the server refused the session (it closed it: its worlds are gone),
    SERVER_LOST otherwise."""
    back = getattr(exc, "reconnect", None)
    return "SESSION_LOST" if back is not None and back.cause == "closed" else "SERVER_LOST"


def server_lost(exc: KinedynError) -> bool:
    """Whether a failed call means the fight's server (or its world) is gone."""
    return isinstance(exc, (ServerLostError, SessionResetError, WorldGoneError)) or (
        exc.code == grpc.StatusCode.UNAVAILABLE
    )


@dataclasses.dataclass
class CharacterSpec:
    name: str
    model: str = "humanoid"
    position: tuple = (0.0, 0.0, 0.0)
    heading: float = 0.0
    garment: str = ""


@dataclasses.dataclass
class Step:
    at: float
    character: str
    kind: str  # action, impulse, force, load, release
    args: dict


@dataclasses.dataclass
class Script:
    name: str
    characters: list
    timeline: list
    duration: float
    half_extent: float = 0.0
    camera: dict = dataclasses.field(default_factory=dict)


def _number(v, where: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ScriptError(f"{where}: expected a finite number, got {v!r}")
    return float(v)


def _vector(v, where: str, n: int = 3) -> tuple:
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise ScriptError(f"{where}: expected a list of {n} numbers, got {v!r}")
    return tuple(_number(x, f"{where}[{i}]") for i, x in enumerate(v))


def _enum(v, choices, where: str) -> str:
    s = str(v).upper()
    if s not in choices:
        raise ScriptError(f"{where}: '{v}' is not one of {', '.join(choices)}")
    return s


def parse_script(data, source: str = "script") -> Script:
    """A parsed YAML document → Script, or ScriptError naming the field."""
    if not isinstance(data, dict):
        raise ScriptError(f"{source}: expected a mapping at the top")
    chars_raw = data.get("characters")
    if not isinstance(chars_raw, list) or not chars_raw:
        raise ScriptError(f"{source}: characters: expected a non-empty list")
    characters = []
    for i, c in enumerate(chars_raw):
        where = f"{source}: characters[{i}]"
        if not isinstance(c, dict) or not c.get("name"):
            raise ScriptError(f"{where}: expected a mapping with a name")
        pos = c.get("position", [0, 0])
        if isinstance(pos, (list, tuple)) and len(pos) == 2:
            x, z = _vector(pos, f"{where}.position", 2)
            pos = (x, 0.0, z)
        else:
            pos = _vector(pos, f"{where}.position")
        heading = c.get("heading")
        if heading is None and "heading_deg" in c:
            heading = math.radians(_number(c["heading_deg"], f"{where}.heading_deg"))
        spec = CharacterSpec(
            name=str(c["name"]),
            model=str(c.get("model", "humanoid")),
            position=pos,
            heading=_number(heading if heading is not None else 0.0, f"{where}.heading"),
            garment=str(c.get("garment") or ""),
        )
        if spec.name in (x.name for x in characters):
            raise ScriptError(f"{where}.name: '{spec.name}' is used twice")
        characters.append(spec)
    names = {c.name for c in characters}
    timeline = []
    for i, e in enumerate(data.get("timeline") or []):
        where = f"{source}: timeline[{i}]"
        if not isinstance(e, dict):
            raise ScriptError(f"{where}: expected a mapping")
        at = _number(e.get("at"), f"{where}.at")
        if at < 0:
            raise ScriptError(f"{where}.at: must be >= 0")
        who = str(e.get("character", ""))
        if who not in names:
            raise ScriptError(
                f"{where}.character: '{who}' is not one of the characters ({', '.join(sorted(names))})"
            )
        kinds = [k for k in ("action", "impulse", "force", "load", "release") if k in e]
        if len(kinds) != 1:
            raise ScriptError(f"{where}: expected exactly one of action, impulse, force, load, release")
        kind = kinds[0]
        args = {}
        if kind == "action":
            args["action"] = str(e["action"])
            args["transition"] = _enum(
                e.get("transition", "BLEND"), ("BLEND", "CONNECT"), f"{where}.transition"
            )
            args["timing"] = _enum(
                e.get("timing", "AFTER_CURRENT"), ("AFTER_CURRENT", "IMMEDIATE"), f"{where}.timing"
            )
            args["retry"] = bool(e.get("retry", False))
        elif kind in ("impulse", "force"):
            args["vector"] = _vector(e[kind], f"{where}.{kind}")
            args["segment"] = str(e.get("segment", "chest"))
            args["point"] = _vector(e.get("point", [0, 0, 0]), f"{where}.point")
            if kind == "force":
                args["duration"] = _number(e.get("duration"), f"{where}.duration")
        elif kind == "load":
            load = e["load"]
            if not isinstance(load, dict):
                raise ScriptError(f"{where}.load: expected {{hand, mass}}")
            args["hand"] = _enum(load.get("hand", "right"), ("RIGHT", "LEFT"), f"{where}.load.hand")
            args["mass"] = _number(load.get("mass"), f"{where}.load.mass")
        else:
            args["hand"] = _enum(e["release"], ("RIGHT", "LEFT"), f"{where}.release")
        timeline.append(Step(at, who, kind, args))
    timeline.sort(key=lambda s: s.at)
    last = timeline[-1].at if timeline else 0.0
    duration = _number(data.get("duration", last + 2.0), f"{source}: duration")
    if duration <= 0 or duration > 120:
        raise ScriptError(f"{source}: duration: must be in (0, 120] s")
    return Script(
        name=str(data.get("name", source)),
        characters=characters,
        timeline=timeline,
        duration=duration,
        half_extent=_number(data.get("half_extent", 0.0), f"{source}: half_extent"),
        camera=dict(data.get("camera") or {}),
    )


def load_script(path) -> Script:
    import yaml

    path = pathlib.Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ScriptError(f"{path}: not YAML: {exc}") from None
    return parse_script(data, str(path))


class _Recorder(threading.Thread):
    """Reads the world's frames: records them, forwards events, tracks the latest tick."""

    def __init__(self, stream, writer, on_events):
        super().__init__(daemon=True)
        self.stream, self.writer, self.on_events = stream, writer, on_events
        self.tick = 0
        self.error = None
        self.frames = 0
        self.done = False
        self.tick_seen = threading.Condition()
        self._topology = TopologyCache()

    def run(self):
        try:
            while True:
                raw = self.stream.next_raw()
                self.writer.write(raw)
                f = decode_frame(raw, self._topology, decode_poses=False)
                self.frames += 1
                if f.events:
                    self.on_events(f)
                with self.tick_seen:
                    self.tick = f.tick
                    self.tick_seen.notify_all()
        except StopIteration:
            pass
        except KinedynError as exc:
            if exc.code != grpc.StatusCode.CANCELLED:
                self.error = exc
        finally:
            with self.tick_seen:
                self.done = True
                self.tick_seen.notify_all()

    def raise_if_failed(self):
        """The stream's error, once the recorder has stopped on one."""
        if self.done and self.error:
            raise self.error

    def wait_for_tick(self, tick: int, timeout: float = 30.0) -> bool:
        deadline = time.monotonic() + timeout
        with self.tick_seen:
            while self.tick < tick and not self.done:
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self.tick_seen.wait(left)
            return self.tick >= tick


@dataclasses.dataclass
class FightResult:
    out: pathlib.Path
    frames: int
    events: list  # the JSON records written to events.jsonl
    rejected: list  # (step, reason) of actions the server rejected (after any retry)
    gif: pathlib.Path | None


def run_fight(
    script: Script, address: str, out, secret=None, gif=True, echo=print, reconnect_seconds: float = 10.0
) -> FightResult:
    """Runs `script` on the server at `address`, writing DIR/events.jsonl, DIR/frames.kdframes
    and DIR/fight.gif.  Raises FightStopped (after writing what it had) when the server is lost
    for longer than `reconnect_seconds` (0: at once) or restarts."""
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    records = []
    lock = threading.Lock()
    names = {}  # character id → script name
    events_file = open(out / "events.jsonl", "w")

    def log(rec: dict, text: str):
        with lock:
            records.append(rec)
            events_file.write(json.dumps(rec) + "\n")
            events_file.flush()
            echo(text)

    def on_events(frame):
        for e in frame.events:
            rec = {"source": "server", "time": round(frame.time, 4), **e.to_json()}
            who = names.get(e.character_id)
            if who:
                rec["name"] = who
            log(rec, f"[t {frame.time:6.2f}] {who or e.character_id}: {e}")

    policy = Backoff(max_elapsed=reconnect_seconds) if reconnect_seconds > 0 else None
    client = connect(
        address, secret=secret, name=f"fight-{script.name}"[:64].replace(" ", "_"), reconnect=policy
    )
    rejected = []
    stream = recorder = writer = lost = None
    try:
        try:
            world = client.create_world(
                script.name[:64].replace(" ", "_") or "fight", half_extent=script.half_extent
            )
            stream = client.frames(world.world_id, encoding="FULL", cloth="TESSELLATED")
            writer = RecordingWriter(out / "frames.kdframes")
            recorder = _Recorder(stream, writer, on_events)
            recorder.start()
            ids = {}
            start = 0
            for spec in script.characters:
                try:
                    s = client.spawn(world.world_id, spec.position, spec.heading, spec.model, spec.garment)
                except KinedynError as exc:
                    if not spec.garment or exc.code != grpc.StatusCode.UNIMPLEMENTED:
                        raise
                    log({"source": "client", "kind": "GARMENT_UNAVAILABLE", "name": spec.name, "garment": spec.garment,
                         "status": exc.code.name, "detail": exc.message},
                        f"{spec.name}: garment '{spec.garment}' not available ({exc.code.name}: {exc.message}); "
                        "spawning without")  # fmt: skip
                    s = client.spawn(world.world_id, spec.position, spec.heading, spec.model, "")
                ids[spec.name] = s.character_id
                names[s.character_id] = spec.name
                start = max(start, s.spawn_tick)
            hz = client.tick_hz
            if not recorder.wait_for_tick(start):
                recorder.raise_if_failed()
                raise KinedynError(
                    grpc.StatusCode.DEADLINE_EXCEEDED, f"no frame for tick {start}", "StreamFrames"
                )
            for step in script.timeline:
                recorder.wait_for_tick(start + int(round(step.at * hz)) - 1)
                recorder.raise_if_failed()
                _run_step(client, step, ids[step.character], log, rejected, recorder.tick, hz)
            recorder.wait_for_tick(start + int(round(script.duration * hz)))
            recorder.raise_if_failed()
        except KinedynError as exc:
            if not server_lost(exc):
                raise
            lost = exc
            tick = recorder.tick if recorder else 0
            kind = lost_kind(exc)
            log({"source": "client", "kind": kind, "tick": tick, "status": exc.code.name,
                 "detail": exc.message, "frames": recorder.frames if recorder else 0},
                f"{kind.split('_')[0].lower()} lost at tick {tick}: {exc.code.name}: {exc.message}; stopping")  # fmt: skip
        if stream:
            stream.cancel()
        if recorder:
            recorder.join(timeout=10)
        if writer:
            writer.close()
        if lost is None:
            if recorder.error:
                raise recorder.error
            client.close_world(world.world_id)
    finally:
        client.close()
        events_file.close()
    frames = recorder.frames if recorder else 0
    gif_path = None
    if gif and frames > 0:
        gif_path = out / "fight.gif"
        write_gif(out / "frames.kdframes", gif_path, script.camera)
    result = FightResult(out, frames, records, rejected, gif_path)
    if lost is not None:
        raise FightStopped(lost, result, recorder.tick if recorder else 0)
    return result


def _run_step(client, step: Step, cid: int, log, rejected, tick: int, hz: float):
    a = step.args
    when = f"[t {tick / hz:6.2f}] {step.character}"
    base = {"source": "client", "name": step.character, "character": cid, "at": step.at}
    try:
        if step.kind == "action":
            d = client.request_action(cid, a["action"], a["transition"], a["timing"])
            tried = [(a["transition"], d)]
            if not d.accepted and a["retry"]:
                other = "CONNECT" if a["transition"] == "BLEND" else "BLEND"
                tried.append((other, client.request_action(cid, a["action"], other, a["timing"])))
            for transition, dec in tried:
                rec = {**base, "kind": "ACTION_REQUEST", "action": a["action"], "transition": transition,
                       "timing": a["timing"], "accepted": dec.accepted}  # fmt: skip
                if dec.accepted:
                    rec["start_tick"] = dec.start_tick
                    log(
                        rec, f"{when}: {a['action']} ({transition}) accepted, starts at tick {dec.start_tick}"
                    )
                else:
                    rec["reason"] = dec.reason
                    log(rec, f"{when}: {a['action']} ({transition}) REJECTED: {dec.reason}")
            if not tried[-1][1].accepted:
                rejected.append((step, tried[-1][1].reason))
        elif step.kind == "impulse":
            t = client.apply_impulse(cid, a["segment"], a["vector"], a["point"])
            log({**base, "kind": "IMPULSE_SENT", "segment": a["segment"], "vector": list(a["vector"]), "tick": t},
                f"{when}: impulse {a['vector']} N·s on {a['segment']} (tick {t})")  # fmt: skip
        elif step.kind == "force":
            t = client.apply_force(cid, a["segment"], a["vector"], a["duration"], a["point"])
            log({**base, "kind": "FORCE_SENT", "segment": a["segment"], "vector": list(a["vector"]),
                 "duration": a["duration"], "tick": t}, f"{when}: force {a['vector']} N for {a['duration']} s")  # fmt: skip
        elif step.kind == "load":
            t = client.attach_load(cid, a["hand"], a["mass"])
            log({**base, "kind": "LOAD_SENT", "hand": a["hand"].lower(), "mass": a["mass"], "tick": t},
                f"{when}: {a['mass']} kg in the {a['hand'].lower()} hand")  # fmt: skip
        else:
            t, mass = client.release_load(cid, a["hand"])
            log({**base, "kind": "RELEASE_SENT", "hand": a["hand"].lower(), "mass": mass, "tick": t},
                f"{when}: releases the {a['hand'].lower()} hand ({mass} kg)")  # fmt: skip
    except KinedynError as exc:
        if server_lost(exc):
            raise  # the fight stops (run_fight)
        # A refused command (bad segment, a hand already holding a load...): reported, the script goes on.
        log({**base, "kind": "COMMAND_FAILED", "step": step.kind, "status": exc.code.name, "detail": exc.message},
            f"{when}: {step.kind} failed: {exc.code.name}: {exc.message}")  # fmt: skip
        rejected.append((step, f"{exc.code.name}: {exc.message}"))


def write_gif(recording, path, camera: dict | None = None, fps: int = 15):
    """The recording as an animated GIF at `fps` (every other 30 Hz frame by default)."""
    from kinedyn import render
    from kinedyn.client.recording import read_frames
    from kinedyn.render_frames import fit_view, render_frames

    frames = list(read_frames(recording))
    drawn = render_frames(frames)[:: max(1, round(30 / fps))]
    camera = camera or {}
    cam = render.Camera(camera.get("azimuth", -60.0), camera.get("elevation", 12.0))
    # 3 m of height at most, less when a character falls or steps out of that view.
    scale, center = fit_view(drawn, cam)
    render.render_gif(drawn, path, camera=cam, fps=fps, scale=camera.get("scale", scale), center_xz=center)
    return path
