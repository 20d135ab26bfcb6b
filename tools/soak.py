"""The soak test (issue 10, section 4; `make soak`): a real kinedyn-server with one world of
500 characters, 16 subscribers of every character and random commands for SOAK_MINUTES (30 by
default).  Every SAMPLE seconds it reads the server's resident memory (VmRSS) and open file
descriptors from /proc and the world's tick times from GetStats.  After the warm-up it fits a
line to the resident memory (the slope, MB per hour), compares the tick p99 of the first and
last thirds, and the descriptors' range; it fails (exit 1) when memory grows, the p99 drifts or
descriptors leak.

The commands are what a game sends: impulses, forces, hand loads, action requests, and churn —
a character despawned and another spawned in its place, and a subscriber that leaves and comes
back — so that anything kept per character or per stream would show as growth.

    SOAK_MINUTES=30 nice -n 10 .venv/bin/python tools/soak.py --out out/soak
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import multiprocessing
import os
import pathlib
import random
import sys
import threading
import time

import grpc

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "clients" / "python"))

from kinedyn._proto.v1 import common_pb2, frames_pb2  # noqa: E402
from kinedyn.client import KinedynError, connect  # noqa: E402
from kinedyn.server_process import LocalServer  # noqa: E402

SEGMENTS = [
    "pelvis",
    "abdomen",
    "chest",
    "head",
    "r_upper_arm",
    "l_upper_arm",
    "r_hand",
    "l_thigh",
    "r_shank",
]
ACTIONS = ["punch", "jab", "kick", "squat", "step_forward", "step_back", "still"]


def proc_status(pid: int) -> tuple[float, int, int]:
    """(resident MB, open file descriptors, threads) of process `pid`."""
    rss_kb, threads = 0, 0
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                rss_kb = int(line.split()[1])
            elif line.startswith("Threads:"):
                threads = int(line.split()[1])
    return rss_kb / 1024.0, len(os.listdir(f"/proc/{pid}/fd")), threads


ARENA_HEAP_BYTES = 64 << 20  # glibc's HEAP_MAX_SIZE on 64-bit: a thread arena's heap is one aligned mapping


def memory_regions(pid: int) -> dict:
    """Resident memory of process `pid` by kind of mapping (/proc/PID/smaps), MB: `heap` (the
    main arena, [heap]), `arenas` (glibc's thread arenas: anonymous mappings that start on a
    64 MiB boundary, each arena's heap being one such reservation) with `arena_count`, `anon` (every
    other anonymous mapping: chunks above the mmap threshold, thread stacks, gRPC's own) and
    `file` (the binary and libraries)."""
    out = {"heap": 0.0, "arenas": 0.0, "arena_count": 0, "anon": 0.0, "file": 0.0}
    kind = None
    with open(f"/proc/{pid}/smaps") as f:
        for line in f:
            head = line.split()
            if "-" in head[0] and len(head) >= 5 and not head[0].endswith(":"):
                start = int(head[0].split("-")[0], 16)
                name = head[5] if len(head) > 5 else ""
                if name == "[heap]":
                    kind = "heap"
                elif name.startswith("/"):
                    kind = "file"
                elif not name and start % ARENA_HEAP_BYTES == 0 and head[1].startswith("rw"):
                    kind = "arenas"
                    out["arena_count"] += 1
                else:
                    kind = "anon"
            elif head[0] == "Rss:" and kind:
                out[kind] += int(head[1]) / 1024.0
    return {k: round(v, 2) if isinstance(v, float) else v for k, v in out.items()}


def heap_report(log_lines, warmup_end_unix_s) -> dict:
    """What the allocator holds, from the server's `malloc_heap` lines (mallinfo2 once a minute,
    server/app/allocator_policy.cpp): `in_use_mb` is the live heap.  Resident memory that grows
    while the live heap is flat is the allocator's (free pages kept, reserved pages first
    written); a live heap that grows is memory the server holds on to."""
    points = []
    for line in log_lines:
        if "event=malloc_heap" not in line:
            continue
        fields = dict(f.split("=", 1) for f in line.split()[1:] if "=" in f)
        stamp = datetime.datetime.fromisoformat(line.split()[0].replace("Z", "+00:00")).timestamp()
        points.append(
            (stamp, float(fields["in_use_mb"]), float(fields["free_mb"]), float(fields["mmapped_mb"]))
        )
    steady = [p for p in points if p[0] >= warmup_end_unix_s]
    if len(steady) < 2:
        return {}
    return {
        "heap_in_use_mb_after_warmup": [steady[0][1], steady[-1][1]],
        "heap_in_use_slope_mb_per_hour": round(
            fit_slope([p[0] / 3600.0 for p in steady], [p[1] for p in steady]), 3
        ),
        "heap_free_mb_after_warmup": [steady[0][2], steady[-1][2]],
        "heap_mmapped_mb_after_warmup": [steady[0][3], steady[-1][3]],
    }


def fit_slope(xs, ys) -> float:
    """Least-squares slope of ys over xs."""
    n = len(xs)
    if n < 2:
        return 0.0
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else 0.0


def open_stream(address, token, world_id):
    channel = grpc.insecure_channel(address, [("grpc.max_receive_message_length", 64 << 20)])
    call = channel.unary_stream(
        "/kinedyn.v1.Animation/StreamFrames",
        request_serializer=frames_pb2.StreamFramesRequest.SerializeToString,
        response_deserializer=None,  # raw bytes: the soak counts them, it does not decode poses
    )
    sub = frames_pb2.Subscription(pose_encoding=common_pb2.POSE_ENCODING_QUANTIZED)  # every character
    req = frames_pb2.StreamFramesRequest(world_id=world_id, subscription=sub)
    return channel, call(req, metadata=(("authorization", f"Bearer {token}"),))


def _subscribers(address, token, world_id, count, frames, errors, stop_event):
    """`count` steady subscribers (threads of this process), counting frames into `frames`."""

    def read(k):
        channel, call = open_stream(address, token, world_id)
        try:
            for _raw in call:
                frames[k] += 1
        except grpc.RpcError as err:
            if not stop_event.is_set():
                errors[k] += 1
                print(f"subscriber {k}: {err.code().name}: {err.details()}", file=sys.stderr)
        channel.close()

    streams = [threading.Thread(target=read, args=(k,), daemon=True) for k in range(count)]
    for t in streams:
        t.start()
    stop_event.wait()
    # The server's shutdown ends the streams; the process exits after.


def run_soak(
    address, pid, minutes, characters, subscribers, skirts, command_rate, sample_s, seed, out, churn=0.03
):
    rng = random.Random(seed)
    client = connect(address, name="soak", reconnect=None)
    half = 64.0
    world = client.create_world("soak", max_characters=characters + 16, half_extent=half).world_id
    side = math.ceil(math.sqrt(characters))
    spacing = 2.0

    def grid(i):
        return (spacing * (i % side - side / 2), 0.0, spacing * (i // side - side / 2))

    ids = {}  # slot → character id
    for i in range(characters):
        garment = "skirt" if i < skirts else ""
        ids[i] = client.spawn(
            world, grid(i), rng.uniform(-math.pi, math.pi), "humanoid", garment
        ).character_id

    ctx = multiprocessing.get_context("spawn")
    steady = subscribers - 1  # the last one churns: it leaves and comes back
    frames = ctx.Array("q", max(steady, 1), lock=False)
    sub_errors = ctx.Array("q", max(steady, 1), lock=False)
    stop_event = ctx.Event()
    proc = ctx.Process(target=_subscribers, args=(address, client.session.token, world, steady, frames, sub_errors,
                                                  stop_event), daemon=True)  # fmt: skip
    proc.start()

    stop = threading.Event()
    counts = {"commands": 0, "rejected": 0, "errors": 0, "respawns": 0, "resubscribes": 0, "churn_frames": 0}
    error_texts = {}
    loads = {}  # character id → set of hands holding a load

    def churn_subscriber():
        while not stop.is_set():
            channel, call = open_stream(address, client.session.token, world)
            deadline = time.monotonic() + 20.0
            try:
                for _raw in call:
                    counts["churn_frames"] += 1
                    if time.monotonic() > deadline or stop.is_set():
                        break
            except grpc.RpcError:
                pass
            call.cancel()
            channel.close()
            counts["resubscribes"] += 1

    def one_command(local):
        slot = local.randrange(characters)
        cid = ids[slot]
        r = local.random()
        if r < 0.30:
            mag = local.uniform(5.0, 120.0)
            ang = local.uniform(-math.pi, math.pi)
            client.apply_impulse(
                cid,
                local.choice(SEGMENTS),
                (mag * math.cos(ang), local.uniform(-20, 20), mag * math.sin(ang)),
            )
        elif r < 0.45:
            ang = local.uniform(-math.pi, math.pi)
            mag = local.uniform(20.0, 400.0)
            client.apply_force(cid, local.choice(SEGMENTS), (mag * math.cos(ang), 0.0, mag * math.sin(ang)),
                               local.uniform(0.05, 1.0))  # fmt: skip
        elif r < 0.55:
            hand = local.choice(["RIGHT", "LEFT"])
            held = loads.setdefault(cid, set())
            if hand in held:
                client.release_load(cid, hand)
                held.discard(hand)
            else:
                client.attach_load(cid, hand, local.uniform(1.0, 20.0))
                held.add(hand)
        elif r < 1.0 - churn:
            d = client.request_action(cid, local.choice(ACTIONS), local.choice(["BLEND", "CONNECT"]),
                                      local.choice(["AFTER_CURRENT", "IMMEDIATE"]))  # fmt: skip
            if not d.accepted:
                counts["rejected"] += 1
        else:  # churn: this character goes, a new one takes its place
            client.despawn(cid)
            loads.pop(cid, None)
            garment = "skirt" if slot < skirts else ""
            ids[slot] = client.spawn(
                world, grid(slot), local.uniform(-math.pi, math.pi), "humanoid", garment
            ).character_id
            counts["respawns"] += 1

    def commander():
        local = random.Random(seed + 1)
        period = 1.0 / command_rate
        next_t = time.monotonic()
        while not stop.is_set():
            now = time.monotonic()
            if now < next_t:
                stop.wait(next_t - now)
                continue
            next_t = max(next_t + period, now - 1.0)
            try:
                one_command(local)
                counts["commands"] += 1
            except KinedynError as exc:
                counts["errors"] += 1
                key = f"{exc.rpc}: {exc.code.name}: {exc.message}"[:160]
                error_texts[key] = error_texts.get(key, 0) + 1

    threads = [
        threading.Thread(target=commander, daemon=True),
        threading.Thread(target=churn_subscriber, daemon=True),
    ]
    for t in threads:
        t.start()

    samples = []
    t0 = time.monotonic()
    end = t0 + minutes * 60.0
    next_sample = t0
    try:
        while time.monotonic() < end:
            now = time.monotonic()
            if now < next_sample:
                time.sleep(min(1.0, next_sample - now))
                continue
            next_sample += sample_s
            rss, fds, nthreads = proc_status(pid)
            regions = memory_regions(pid)
            stats = client.get_stats(world)
            w = stats.worlds[0]
            s = {
                "t_s": round(now - t0, 1),
                "unix_s": round(time.time(), 1),
                "rss_mb": round(rss, 2),
                "fds": fds,
                "threads": nthreads,
                "tick": w.tick,
                "p50_ms": round(w.tick_time.p50_ms, 3),
                "p99_ms": round(w.tick_time.p99_ms, 3),
                "max_ms": round(w.tick_time.max_ms, 3),
                "late_ticks": w.tick_time.late_ticks,
                "characters": w.characters,
                "subscribers": w.subscribers,
                "frames_sent": w.frames_sent,
                "frames_dropped": w.frames_dropped,
                "commands": counts["commands"],
                "rss_regions_mb": regions,
            }
            samples.append(s)
            print(json.dumps(s), flush=True)
    finally:
        stop.set()
        stop_event.set()
        for t in threads:
            t.join(timeout=30)
    final_stats = client.get_stats(world)
    client.close()
    proc.join(timeout=10)
    if proc.is_alive():
        proc.kill()

    warm = minutes * 60.0 * 0.2  # the first fifth warms up (pools, caches, allocator arenas)
    steady_samples = [s for s in samples if s["t_s"] >= warm] or samples
    xs = [s["t_s"] / 3600.0 for s in steady_samples]
    slope_mb_per_h = fit_slope(xs, [s["rss_mb"] for s in steady_samples])
    # Per simulated time too: what grows per character grows with the ticks it lived (the
    # reactions it went through), so a machine that gives the server few ticks a second stretches
    # the warm-up over the whole run (docs/RELIABILITY.md, "Soak").
    slope_mb_per_kilotick = fit_slope([s["tick"] / 1000.0 for s in steady_samples],
                                      [s["rss_mb"] for s in steady_samples])  # fmt: skip
    third = max(1, len(steady_samples) // 3)
    first_p99 = sorted(s["p99_ms"] for s in steady_samples[:third])
    last_p99 = sorted(s["p99_ms"] for s in steady_samples[-third:])
    median = lambda v: v[len(v) // 2]  # noqa: E731
    fds = [s["fds"] for s in steady_samples]
    rss = [s["rss_mb"] for s in steady_samples]
    report = {
        "minutes": minutes,
        "characters": characters,
        "skirts": skirts,
        "subscribers": subscribers,
        "command_rate_per_s": command_rate,
        "churn": churn,
        "warmup_s": warm,
        "samples": len(samples),
        "rss_mb_after_warmup": [min(rss), max(rss)],
        "rss_slope_mb_per_hour": round(slope_mb_per_h, 3),
        "rss_growth_over_run_mb": round(slope_mb_per_h * (xs[-1] - xs[0]), 3) if xs else 0.0,
        "rss_slope_mb_per_1000_ticks": round(slope_mb_per_kilotick, 4),
        "ticks_at_end_of_warmup": steady_samples[0]["tick"],
        "warmup_end_unix_s": steady_samples[0]["unix_s"],
        "tick_p99_ms_first_third_median": median(first_p99),
        "tick_p99_ms_last_third_median": median(last_p99),
        "tick_p99_ms_range": [
            min(s["p99_ms"] for s in steady_samples),
            max(s["p99_ms"] for s in steady_samples),
        ],
        "tick_p50_ms_median": median(sorted(s["p50_ms"] for s in steady_samples)),
        "fds_after_warmup": [min(fds), max(fds)],
        # Where the resident memory is (memory_regions): at the end of the warm-up and at the end.
        "rss_regions_mb_after_warmup": [
            steady_samples[0]["rss_regions_mb"],
            steady_samples[-1]["rss_regions_mb"],
        ],
        "rss_slope_mb_per_hour_by_region": {
            k: round(fit_slope(xs, [s["rss_regions_mb"][k] for s in steady_samples]), 3)
            for k in ("heap", "arenas", "anon", "file")
        },
        "threads_after_warmup": [
            min(s["threads"] for s in steady_samples),
            max(s["threads"] for s in steady_samples),
        ],
        "ticks": final_stats.worlds[0].tick,
        "late_ticks": final_stats.worlds[0].tick_time.late_ticks,
        "frames_sent": final_stats.worlds[0].frames_sent,
        "frames_dropped": final_stats.worlds[0].frames_dropped,
        "subscriber_frames": sum(frames) + counts["churn_frames"],
        "subscriber_errors": sum(sub_errors),
        **counts,
        "command_errors": error_texts,
    }
    # Flat: under 1% of the resident size per hour; stable p99: the last third within 25% (and
    # 2 ms) of the first; descriptors: within 8 of each other (a reconnecting stream holds a few).
    checks = {
        "rss_flat": abs(slope_mb_per_h) <= max(0.01 * max(rss), 5.0),
        "p99_stable": median(last_p99) <= max(1.25 * median(first_p99), median(first_p99) + 2.0),
        "fds_flat": max(fds) - min(fds) <= 8,
        "subscribers_ok": sum(sub_errors) == 0,
    }
    report["checks"] = checks
    report["ok"] = all(checks.values())
    if out:
        out = pathlib.Path(out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "report.json").write_text(json.dumps(report, indent=1) + "\n")
        (out / "samples.jsonl").write_text("".join(json.dumps(s) + "\n" for s in samples))
    return report


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--minutes", type=float, default=float(os.environ.get("SOAK_MINUTES", "30")),
                    help="length of the run (default $SOAK_MINUTES or 30)")  # fmt: skip
    ap.add_argument("--characters", type=int, default=500)
    ap.add_argument("--subscribers", type=int, default=16)
    ap.add_argument("--skirts", type=int, default=10, help="characters wearing the skirt")
    ap.add_argument("--command-rate", type=float, default=50.0, help="random commands per second")
    ap.add_argument("--sample", type=float, default=30.0, help="seconds between samples")
    ap.add_argument("--threads", type=int, default=0, help="server --threads (0: its default)")
    ap.add_argument("--churn", type=float, default=0.03,
                    help="share of the commands that despawn a character and spawn another (0: none)")  # fmt: skip
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default="out/soak")
    args = ap.parse_args(argv)
    if args.minutes <= 0 or args.characters < 1 or args.subscribers < 2:
        ap.error("--minutes > 0, --characters >= 1, --subscribers >= 2")
    n = str(args.characters + 16)
    flags = ["--max-characters", n, "--max-session-characters", n, "--max-subscribers", str(args.subscribers + 8),
             "--max-request-rate", "100000", "--max-request-burst", "100000", "--log-level", "info"]  # fmt: skip
    if args.threads:
        flags += ["--threads", str(args.threads)]
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with LocalServer(*flags, log_path=out / "server.log") as server:
        report = run_soak(server.address, server.proc.pid, args.minutes, args.characters, args.subscribers,
                          args.skirts, args.command_rate, min(args.sample, args.minutes * 60 / 6), args.seed,
                          out, args.churn)  # fmt: skip
    # The allocator's trims (server/app/allocator_policy.cpp logs a summary every 10 minutes and
    # at the end): how long malloc_trim held the arenas.
    log_lines = (out / "server.log").read_text().splitlines()
    trims = [line for line in log_lines if "event=malloc_trim" in line]
    if trims:
        report["malloc_trim_last_summary"] = trims[-1].split("event=malloc_trim", 1)[1].strip()
    report.update(heap_report(log_lines, report["warmup_end_unix_s"]))
    (out / "report.json").write_text(json.dumps(report, indent=1) + "\n")
    print(json.dumps({k: v for k, v in report.items() if k != "command_errors"}, indent=1))
    print(f"wrote {out}/report.json and {out}/samples.jsonl")
    return 0 if report["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
