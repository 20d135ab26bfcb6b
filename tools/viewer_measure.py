"""Measures the live viewer (docs/viewer.md): a server with N characters in skirts playing
actions, `kinedyn view`, and headless Chromium (clients/web/tests/measure.mjs) reading fps and
latency; also the page's weight.  Writes a screenshot when --shot is given.

    .venv/bin/python tools/viewer_measure.py --characters 20 --seconds 10 [--shot docs/images/viewer.png]
"""

from __future__ import annotations

import argparse
import gzip
import json
import math
import os
import pathlib
import re
import subprocess
import sys

from kinedyn.client import connect
from kinedyn.server_process import LocalServer

REPO = pathlib.Path(__file__).resolve().parents[1]
WEB = REPO / "clients" / "web"


def page_weight() -> dict:
    files = [p for p in (WEB / "dist").rglob("*") if p.is_file()]
    raw = sum(p.stat().st_size for p in files)
    gz = sum(len(gzip.compress(p.read_bytes(), 9)) for p in files)
    return {"files": len(files), "bytes": raw, "gzip_bytes": gz}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--characters", type=int, default=20)
    ap.add_argument("--skirts", type=int, default=-1, help="characters in skirts (default: all)")
    ap.add_argument("--seconds", type=float, default=10)
    ap.add_argument("--shot", default=None)
    ap.add_argument("--action", default="", help="an action every character plays (default: none)")
    ap.add_argument("--cloth-encoding", default="quantized", choices=("quantized", "full"),
                    help="what the relay asks the server for (kinedyn view --cloth-encoding)")
    ap.add_argument("--ghost", action="store_true", help="the target motion ghost on")
    ap.add_argument("--cloth", default="tessellated", choices=("tessellated", "coarse"), help="kinedyn view --cloth")
    args = ap.parse_args()
    skirts = args.characters if args.skirts < 0 else args.skirts
    with LocalServer("--max-request-rate", 100000, "--max-request-burst", 100000) as server:
        with connect(server.address, name="viewer-measure") as c:
            world = c.create_world("measure").world_id
            side = max(1, math.ceil(math.sqrt(args.characters)))
            ids = []
            for k in range(args.characters):
                x, z = (k % side - (side - 1) / 2) * 1.6, (k // side - (side - 1) / 2) * 1.6
                ids.append(c.spawn(world, (x, 0, z), garment="skirt" if k < skirts else "").character_id)
            if args.action:
                for i in ids:
                    c.request_action(i, args.action, "BLEND", "IMMEDIATE")
            view = subprocess.Popen(
                [sys.executable, "-m", "kinedyn", "view", "--server", server.address, "--world", str(world),
                 "--listen", "127.0.0.1:0", "--cloth-encoding", args.cloth_encoding, "--cloth", args.cloth],
                stdout=subprocess.PIPE, text=True,
            )  # fmt: skip
            try:
                url = re.match(r"viewer on (\S+)", view.stdout.readline()).group(1)
                cmd = ["node", "tests/measure.mjs", url, str(args.seconds)]
                if args.shot:
                    cmd.append(str(pathlib.Path(args.shot).resolve()))
                env = {**os.environ, **({"GHOST": "1"} if args.ghost else {})}
                out = subprocess.run(cmd, cwd=WEB, capture_output=True, text=True, timeout=120 + args.seconds,
                                     env=env)  # fmt: skip
                if out.returncode != 0:
                    print(out.stderr, file=sys.stderr)
                    return 1
                result = json.loads(out.stdout.strip().splitlines()[-1])
                stats = c.get_stats(world).worlds[0]
            finally:
                view.terminate()
                view.wait(timeout=10)
    result["server_tick_ms"] = {"p50": stats.tick_time.p50_ms, "p99": stats.tick_time.p99_ms}
    result["page_weight"] = page_weight()
    result["requested"] = {"characters": args.characters, "skirts": skirts, "cloth_encoding": args.cloth_encoding, "cloth": args.cloth,
                           "ghost": args.ghost}  # fmt: skip
    result["load_average"] = os.getloadavg()
    print(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
