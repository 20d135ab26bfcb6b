"""`kinedyn fight SCRIPT.yaml --server ADDR --out DIR`: a scripted fight against a live server
(kinedyn.fight).  --spawn-server starts a local server for the run instead."""

from __future__ import annotations

import pathlib
import sys

from kinedyn.cli import CliError

SCRIPTS = pathlib.Path(__file__).resolve().parent / "scripts"


def resolve_script(name: str) -> pathlib.Path:
    """A path, or the name of a shipped script (kinedyn/scripts/NAME.yaml)."""
    p = pathlib.Path(name)
    if p.is_file():
        return p
    shipped = SCRIPTS / (name if name.endswith(".yaml") else f"{name}.yaml")
    if shipped.is_file():
        return shipped
    have = ", ".join(sorted(s.stem for s in SCRIPTS.glob("*.yaml")))
    raise CliError(f"{name}: no such file (shipped scripts: {have})")


def cmd_fight(args):
    from kinedyn import fight
    from kinedyn.client import KinedynError

    path = resolve_script(args.script)
    try:
        script = fight.load_script(path)
    except fight.ScriptError as exc:
        raise CliError(str(exc)) from None
    if not args.server and not args.spawn_server:
        raise CliError("give --server HOST:PORT or --spawn-server")
    server = None
    try:
        if args.spawn_server:
            from kinedyn.server_process import LocalServer

            try:
                server = LocalServer()
            except (FileNotFoundError, RuntimeError) as exc:
                raise CliError(str(exc)) from None
            print(f"started kinedyn-server on {server.address}", flush=True)
        address = server.address if server else args.server
        print(f"fight '{script.name}': {len(script.characters)} characters, {len(script.timeline)} steps, "
              f"{script.duration:g} s on {address}", flush=True)  # fmt: skip
        result = fight.run_fight(script, address, args.out, gif=not args.no_gif,
                                 echo=lambda s: print(s, flush=True),
                                 reconnect_seconds=args.reconnect_seconds)  # fmt: skip
    except fight.FightStopped as stopped:
        # The server went away: what arrived is written; a distinct status for scripts and CI.
        print(f"kinedyn fight: {stopped}", file=sys.stderr, flush=True)
        _print_written(stopped.result)
        return 3
    except KinedynError as exc:
        raise CliError(str(exc)) from None
    finally:
        if server:
            server.stop()
    print(f"{result.frames} frames, {len(result.events)} events, {len(result.rejected)} rejected")
    _print_written(result)
    return 0


def _print_written(result):
    for name in ("events.jsonl", "frames.kdframes", "fight.gif"):
        if (result.out / name).exists():
            print(f"wrote {result.out / name}")
    sys.stdout.flush()


def register(sub):
    p = sub.add_parser("fight", help="run a scripted fight (YAML) against a live server; events, frames, GIF")
    p.add_argument(
        "script", help="SCRIPT.yaml, or a shipped script's name (punch_step, punch_fall, kick_exchange)"
    )
    p.add_argument("--server", help="HOST:PORT of a running kinedyn-server")
    p.add_argument("--spawn-server", action="store_true", help="start a local server for the run")
    p.add_argument("--out", required=True, help="directory for events.jsonl, frames.kdframes, fight.gif")
    p.add_argument("--no-gif", action="store_true", help="skip drawing fight.gif")
    p.add_argument(
        "--reconnect-seconds", type=float, default=10.0,
        help="how long to try reconnecting when the server goes away (default 10; 0: stop at once); "
        "a server that restarted has lost the fight's world: the fight stops (exit status 3)",
    )  # fmt: skip
    p.set_defaults(func=cmd_fight)
