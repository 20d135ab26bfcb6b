"""`kinedyn view --server ADDR [--world W] [--listen 127.0.0.1:8080]`: the live viewer.

Serves the built page (clients/web/dist, `make web`) and relays the world's frame stream to
browser tabs over a WebSocket (kinedyn.viewer.relay).  Needs the `view` extra (websockets).
"""

from __future__ import annotations

import asyncio
import pathlib

from kinedyn.cli import CliError
from kinedyn.cli_client import DEFAULT_SERVER


def parse_listen(text: str) -> tuple[str, int]:
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or int(port) > 65535:
        raise CliError(f"--listen '{text}': expected HOST:PORT (e.g. 127.0.0.1:8080)")
    return host.strip("[]"), int(port)


def run_view(args) -> int:
    try:
        import websockets  # noqa: F401
    except ImportError:
        raise CliError("kinedyn view needs the websockets package: pip install 'kinedyn[view]'") from None
    from kinedyn.client import connect
    from kinedyn.viewer.relay import DEFAULT_STATIC, Relay, choose_world

    host, port = parse_listen(args.listen)
    static = pathlib.Path(args.static) if args.static else DEFAULT_STATIC
    if not (static / "index.html").is_file():
        raise CliError(f"{static}/index.html: the page is not built (run `make web`)")
    secret = pathlib.Path(args.secret_file).read_text().strip() if args.secret_file else None
    client = connect(args.server, secret=secret, name="kinedyn-view")
    try:
        world = choose_world(client, args.world)
        relay = Relay(
            client, world, static, cloth_encoding=args.cloth_encoding.upper(), cloth_detail=args.cloth.upper()
        )

        def ready(h, p):
            shown = f"[{h}]" if ":" in h else h
            print(f"viewer on http://{shown}:{p}/ (world {world} of {args.server})", flush=True)

        try:
            asyncio.run(relay.serve(host, port, ready))
        except KeyboardInterrupt:
            pass
    finally:
        client.close()
    return 0


def register(sub) -> None:
    p = sub.add_parser("view", help="the live viewer: serve the page and relay a world's frames to browsers")
    p.add_argument("--server", default=DEFAULT_SERVER, help="the kinedyn server, HOST:PORT")
    p.add_argument(
        "--world", type=int, default=None, help="the world to show (default: the first, else a new one)"
    )
    p.add_argument(
        "--listen", default="127.0.0.1:8080", help="where the page is served (loopback by default)"
    )
    p.add_argument("--static", default=None, help="the built page (default clients/web/dist)")
    p.add_argument("--secret-file", default=None, help="the server's --auth-secret-file contents")
    p.add_argument(
        "--cloth-encoding", choices=("quantized", "full"), default="quantized",
        help="garment vertices as the server quantizes them (8 bytes a vertex, the default) or full float32",
    )  # fmt: skip
    p.add_argument(
        "--cloth", choices=("tessellated", "coarse"), default="tessellated",
        help="garments as the tessellated surface (default) or the coarse simulated mesh (fewer triangles)",
    )  # fmt: skip
    p.set_defaults(func=run_view)
