"""`kinedyn client spawn|act|push|load|watch|record|worlds|actions|stats`: the server from the
command line, through kinedyn.client.

Characters belong to the session that spawned them, so the session is kept between commands:
its token is stored in a session file (--session, default ~/.cache/kinedyn/session-HOST_PORT.json)
and reused while the server still knows it.
"""

from __future__ import annotations

import json
import os
import pathlib
import sys
import time

import grpc

from kinedyn.cli import CliError

DEFAULT_SERVER = os.environ.get("KINEDYN_SERVER", "127.0.0.1:50051")


def parse_vec(text: str, field: str, n: int = 3) -> tuple:
    try:
        v = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise CliError(f"{field} '{text}': expected {n} comma-separated numbers") from None
    if len(v) != n:
        raise CliError(f"{field} '{text}': expected {n} comma-separated numbers, got {len(v)}")
    return v


def session_path(args) -> pathlib.Path:
    if args.session:
        return pathlib.Path(args.session)
    base = pathlib.Path(os.environ.get("XDG_CACHE_HOME", pathlib.Path.home() / ".cache")) / "kinedyn"
    return base / f"session-{args.server.replace(':', '_').replace('/', '_')}.json"


def open_client(args, fresh: bool = False):
    """A Client on args.server, reusing the stored session when the server still knows it."""
    from kinedyn.client import KinedynError, connect
    from kinedyn.client.connection import _CHANNEL_OPTIONS, Client, Session

    secret = pathlib.Path(args.secret_file).read_text().strip() if args.secret_file else None
    ca = pathlib.Path(args.tls_ca).read_bytes() if getattr(args, "tls_ca", None) else None
    path = session_path(args)
    if not fresh and path.is_file():
        try:
            stored = json.loads(path.read_text())
            channel = (
                grpc.secure_channel(args.server, grpc.ssl_channel_credentials(ca), _CHANNEL_OPTIONS)
                if ca
                else grpc.insecure_channel(args.server, _CHANNEL_OPTIONS)
            )
            c = Client(
                channel, Session(stored["token"], stored["session_id"], stored["tick_hz"], None), args.server
            )
            c.list_worlds()  # still valid?
            return c
        except KinedynError as exc:
            if exc.code != grpc.StatusCode.UNAUTHENTICATED:
                raise CliError(str(exc)) from None
        except (ValueError, KeyError):
            pass
    try:
        c = connect(args.server, secret=secret, name="kinedyn-cli", root_certificates=ca)
    except KinedynError as exc:
        raise CliError(f"{args.server}: {exc}") from None
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"token": c.session.token, "session_id": c.session.session_id,
                                "tick_hz": c.session.tick_hz}))  # fmt: skip
    os.chmod(path, 0o600)
    return c


def _emit(obj) -> None:
    print(json.dumps(obj))


def _world_or_default(c, world) -> int:
    if world:
        return world
    worlds = c.list_worlds()
    if not worlds:
        raise CliError("the server has no world (spawn creates one, or pass --world)")
    return worlds[0].world_id


def cmd_spawn(args, c):
    world = args.world
    if not world:
        mine = [w for w in c.list_worlds() if w.owned]
        world = mine[0].world_id if mine else c.create_world(args.world_name).world_id
    x, z = parse_vec(args.position, "--position", 2)
    s = c.spawn(world, (x, 0.0, z), args.heading, args.model, args.garment or "")
    _emit({"world": world, "character": s.character_id, "spawn_tick": s.spawn_tick})
    return 0


def cmd_act(args, c):
    d = c.request_action(args.character, args.action, args.transition, args.timing)
    result = {"character": args.character, "action": args.action, "transition": args.transition.upper(),
              "accepted": d.accepted}  # fmt: skip
    if not d.accepted and args.retry:
        other = "CONNECT" if args.transition.upper() == "BLEND" else "BLEND"
        result["first_reason"] = d.reason
        d = c.request_action(args.character, args.action, other, args.timing)
        result.update(transition=other, accepted=d.accepted, retried=True)
    result["start_tick" if d.accepted else "reason"] = d.start_tick if d.accepted else d.reason
    _emit(result)
    return 0 if d.accepted else 1


def cmd_push(args, c):
    point = parse_vec(args.point, "--point")
    if args.impulse:
        tick = c.apply_impulse(args.character, args.segment, parse_vec(args.impulse, "--impulse"), point)
        _emit(
            {"character": args.character, "impulse": list(parse_vec(args.impulse, "--impulse")), "tick": tick}
        )
    else:
        if args.duration is None:
            raise CliError("--force needs --duration S")
        force = parse_vec(args.force, "--force")
        tick = c.apply_force(args.character, args.segment, force, args.duration, point)
        _emit({"character": args.character, "force": list(force), "duration": args.duration, "tick": tick})
    return 0


def cmd_load(args, c):
    if args.release:
        tick, mass = c.release_load(args.character, args.hand)
        _emit({"character": args.character, "hand": args.hand, "released_kg": mass, "tick": tick})
    else:
        if args.mass is None:
            raise CliError("--mass KG is required (or --release)")
        tick = c.attach_load(args.character, args.hand, args.mass)
        _emit({"character": args.character, "hand": args.hand, "mass": args.mass, "tick": tick})
    return 0


def _status_line(c, world, frames, nbytes, dropped, last_tick, chars, elapsed) -> str:
    try:
        st = c.get_stats(world).worlds[0].tick_time
        tick_part = f"tick p50 {st.p50_ms:.2f} ms p99 {st.p99_ms:.2f} ms late {st.late_ticks}"
    except Exception:  # noqa: BLE001 - the status line must not end the watch
        tick_part = "tick ?"
    return (f"[{elapsed:6.1f}s] tick {last_tick} characters {chars} frames {frames}/s "
            f"{nbytes / 1024:.1f} KiB/s dropped {dropped} | {tick_part}")  # fmt: skip


def cmd_watch(args, c):
    world = _world_or_default(c, args.world)
    chars = [int(x) for x in args.characters.split(",")] if args.characters else []
    stream = c.frames(world, chars, encoding=args.encoding)
    t0 = last = time.monotonic()
    frames = nbytes = 0
    dropped_total = 0
    try:
        for f in stream:
            frames += 1
            nbytes += f.nbytes
            dropped_total = f.frames_dropped_total
            for e in f.events:
                print(f"event {e}", flush=True)
            now = time.monotonic()
            if now - last >= 1.0:
                line = _status_line(c, world, frames, nbytes / (now - last), dropped_total, f.tick,
                                    f.character_count, now - t0)  # fmt: skip
                print(line, flush=True)
                frames = nbytes = 0
                last = now
            if args.seconds and now - t0 >= args.seconds:
                break
    except KeyboardInterrupt:
        pass
    finally:
        stream.cancel()
    return 0


def cmd_record(args, c):
    from kinedyn.client.recording import RecordingWriter

    world = _world_or_default(c, args.world)
    chars = [int(x) for x in args.characters.split(",")] if args.characters else []
    stream = c.frames(world, chars, encoding=args.encoding, cloth=args.cloth)
    t0 = time.monotonic()
    with RecordingWriter(args.out) as rec:
        try:
            while True:
                rec.write(stream.next_raw())
                if args.frames and rec.frames >= args.frames:
                    break
                if args.seconds and time.monotonic() - t0 >= args.seconds:
                    break
        except (StopIteration, KeyboardInterrupt):
            pass
        finally:
            stream.cancel()
    print(f"wrote {args.out} ({rec.frames} frames)", file=sys.stderr)
    return 0


def cmd_worlds(args, c):
    for w in c.list_worlds():
        _emit(vars(w))
    return 0


def cmd_actions(args, c):
    for a in c.list_actions():
        _emit(vars(a))
    return 0


def cmd_stats(args, c):
    from google.protobuf import json_format

    print(json_format.MessageToJson(c.get_stats(args.world or 0), preserving_proto_field_name=True))
    return 0


def _run(fn):
    def run(args):
        from kinedyn.client import KinedynError

        c = open_client(args)
        try:
            return fn(args, c)
        except KinedynError as exc:
            raise CliError(str(exc)) from None
        except ValueError as exc:
            raise CliError(str(exc)) from None
        finally:
            c.channel.close()  # not CloseSession: the session outlives the command

    return run


def register(sub):
    p = sub.add_parser(
        "client", help="talk to a running kinedyn-server (spawn, act, push, load, watch, record)"
    )
    p.add_argument(
        "--server", default=DEFAULT_SERVER, help="HOST:PORT (default $KINEDYN_SERVER or 127.0.0.1:50051)"
    )
    p.add_argument("--secret-file", help="the server's --auth-secret-file, if it has one")
    p.add_argument("--tls-ca", help="PEM CA certificate to trust: connect over TLS (the server's --tls-cert)")
    p.add_argument("--session", help="session file (default ~/.cache/kinedyn/session-HOST_PORT.json)")
    cs = p.add_subparsers(dest="client_command", required=True)

    s = cs.add_parser("spawn", help="spawn a character (creating a world if the session has none)")
    s.add_argument(
        "--world", type=int, default=0, help="world id (default: the session's first world, or a new one)"
    )
    s.add_argument("--world-name", default="cli", help="name of a world created for it")
    s.add_argument("--position", default="0,0", help="X,Z on the ground, m")
    s.add_argument("--heading", type=float, default=0.0, help="rad about +Y; 0 faces +Z")
    s.add_argument("--model", default="humanoid")
    s.add_argument("--garment", help="e.g. skirt")
    s.set_defaults(func=_run(cmd_spawn))

    a = cs.add_parser("act", help="request an action (exit 1 when the synthesizer rejects it)")
    a.add_argument("character", type=int)
    a.add_argument("action")
    a.add_argument("--transition", default="BLEND", choices=["BLEND", "CONNECT", "blend", "connect"])
    a.add_argument("--timing", default="AFTER_CURRENT",
                   choices=["AFTER_CURRENT", "IMMEDIATE", "after_current", "immediate"])  # fmt: skip
    a.add_argument("--retry", action="store_true", help="on rejection, retry with the other transition")
    a.set_defaults(func=_run(cmd_act))

    u = cs.add_parser("push", help="an impulse (N·s) or a force (N) on a segment")
    u.add_argument("character", type=int)
    u.add_argument("--segment", default="chest")
    g = u.add_mutually_exclusive_group(required=True)
    g.add_argument("--impulse", help="X,Y,Z world, N·s")
    g.add_argument("--force", help="X,Y,Z world, N (with --duration)")
    u.add_argument("--duration", type=float, help="s, for --force")
    u.add_argument("--point", default="0,0,0", help="X,Y,Z in the segment's frame, m")
    u.set_defaults(func=_run(cmd_push))

    lo = cs.add_parser("load", help="hand a character a load, or --release it")
    lo.add_argument("character", type=int)
    lo.add_argument("--hand", default="right", choices=["right", "left"])
    lo.add_argument("--mass", type=float, help="kg")
    lo.add_argument("--release", action="store_true")
    lo.set_defaults(func=_run(cmd_load))

    w = cs.add_parser("watch", help="live events, and a status line per second")
    w.add_argument("--world", type=int, default=0, help="default: the first world")
    w.add_argument("--characters", help="ids, comma-separated (default: all)")
    w.add_argument("--encoding", default="QUANTIZED", choices=["QUANTIZED", "FULL", "NONE"])
    w.add_argument("--seconds", type=float, default=0.0, help="stop after S s (default: until Ctrl-C)")
    w.set_defaults(func=_run(cmd_watch))

    r = cs.add_parser("record", help="frames to a file that `kinedyn render` draws")
    r.add_argument("--world", type=int, default=0, help="default: the first world")
    r.add_argument("--out", required=True, help="the recording (e.g. fight.kdframes)")
    r.add_argument("--characters", help="ids, comma-separated (default: all)")
    r.add_argument("--encoding", default="FULL", choices=["QUANTIZED", "FULL"])
    r.add_argument("--cloth", default="TESSELLATED", choices=["NONE", "COARSE", "TESSELLATED"])
    r.add_argument("--seconds", type=float, default=0.0, help="stop after S s")
    r.add_argument("--frames", type=int, default=0, help="stop after N frames")
    r.set_defaults(func=_run(cmd_record))

    for name, fn, text in (("worlds", cmd_worlds, "list worlds"), ("actions", cmd_actions, "list actions"),
                           ("stats", cmd_stats, "GetStats as JSON")):  # fmt: skip
        q = cs.add_parser(name, help=text)
        if name == "stats":
            q.add_argument("--world", type=int, default=0)
        q.set_defaults(func=_run(fn))
