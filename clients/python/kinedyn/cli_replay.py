"""`kinedyn replay FILE --out DIR [--threads N]`: re-runs a command log of
`kinedyn-server --record FILE` without the network and writes every world's frames (see
kinedyn.replay)."""

from __future__ import annotations

import json

from kinedyn.cli import CliError


def cmd_replay(args):
    from kinedyn.replay import ReplayError, run_replay

    if args.threads < 1:
        raise CliError("--threads: must be >= 1")
    try:
        summary = run_replay(
            args.file, args.out, threads=args.threads, encoding=args.encoding, cloth=args.cloth,
            diagnostics=args.diagnostics, partial=args.partial, data_dir=args.data_dir,
        )  # fmt: skip
    except (ReplayError, FileNotFoundError) as exc:
        raise CliError(str(exc)) from None
    print(json.dumps(summary, indent=1))
    return 0


def register(sub):
    p = sub.add_parser("replay", help="re-run a kinedyn-server --record log offline and write its frames")
    p.add_argument("file", help="the command log (kinedyn-server --record FILE)")
    p.add_argument("--out", required=True, help="directory for world-<id>.frames and replay.json")
    p.add_argument("--threads", type=int, default=1, help="world threads (the frames do not depend on it)")
    p.add_argument("--encoding", choices=["full", "quantized", "none"], default="full", help="pose encoding")
    p.add_argument("--cloth", choices=["none", "coarse", "tessellated"], default="tessellated",
                   help="garment detail")  # fmt: skip
    p.add_argument("--diagnostics", action="store_true", help="include per-character diagnostics")
    p.add_argument("--partial", action="store_true", help="replay a log whose server did not stop cleanly")
    p.add_argument("--data-dir", help="data directory (default: the one the log names)")
    p.set_defaults(func=cmd_replay)
